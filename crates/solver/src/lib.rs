//! The slosh SPH solver: a plan of passes built from the scene, run on a
//! backend (CPU through rayon here) in the tank's frame.
pub mod types;
pub use types::*;
pub mod audit;
pub mod backend;
pub mod checkpoint;
pub mod filter;
pub mod kernel;
pub mod motion;
pub mod neighbours;
pub mod output;
pub mod params;
pub mod passes;
pub mod plan;
pub mod probes;
pub mod progress;
pub mod run;
pub mod sim;
pub mod store;
pub mod walls;
pub use plan::Plan;
pub use sim::Simulation;
pub mod bench;
pub use backend::Backend;
