//! The slosh SPH solver: a plan of passes built from the scene, run on a
//! backend (CPU through rayon here) in the tank's frame.
pub mod types;
pub use types::*;
pub mod motion;
pub mod filter;
