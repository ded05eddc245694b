//! Scene schema (TOML) and packed case file (NPZ) of slosh.
pub mod scene;
pub use scene::Scene;
pub mod casefile;
pub use casefile::{BoundaryArrays, Case, CaseMeta, FluidArrays};
