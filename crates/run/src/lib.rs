//! The slosh run driver and output writer: steps a solver backend
//! ([`slosh_solver::Backend`]; the CPU [`slosh_solver::Simulation`] by
//! default) under the scene's motion law to the end time, and writes the
//! run folder: `run.json`, `timeseries.csv`, `timeseries_filtered.csv`,
//! snapshots and `checkpoint.npz`, with progress on stderr and orderly
//! stops on Ctrl-C, SIGTERM or SIGHUP.
//!
//! The numerical core, `slosh-solver`, knows nothing of files: this crate
//! turns what a backend reports (loads, energies, snapshots, checkpoints)
//! into the formats of `docs/formats.md`.
pub mod checkpoint;
pub mod driver;
pub mod filter;
pub mod output;
pub mod progress;
pub use driver::*;
