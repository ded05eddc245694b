#![warn(missing_docs)]
//! Scene schema (TOML) and packed case file (NPZ) of slosh.
//!
//! - [`scene`]: the schema of `scene.toml`, reading, checking and writing
//!   it, and motion tables.
//! - [`casefile`]: the case file `slosh seed` writes and `slosh run` reads,
//!   stored with [`npz`].
//! - [`vtu`]: ParaView point clouds and collections; [`fsutil`]: atomic writes.
pub mod probes;
pub mod scene;
pub use scene::{Scene, SceneError, TableData};
pub mod casefile;
pub use casefile::{BoundaryArrays, Case, CaseError, CaseMeta, FluidArrays};
pub mod fsutil;
pub use fsutil::{write_atomic, AtomicWriter};
pub mod npz;
pub use npz::{NpzError, NpzReader, NpzWriter};
pub mod vtu;
pub use vtu::{write_points_vtu, write_pvd, VtuField};
