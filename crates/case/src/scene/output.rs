//! `[output]`: what a run writes, and how often.

use serde::{Deserialize, Serialize};

/// Particle fields a snapshot may contain (`output.fields`).
pub const SNAPSHOT_FIELDS: &[&str] = &[
    "velocity",
    "pressure",
    "density",
    "mass",
    "free_surface",
    "normal",
    "shifting",
];

/// Outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Output {
    /// Time-series sampling interval (s).
    pub timeseries_interval: f64,
    /// Snapshot interval (s); none when absent.
    pub snapshot_interval: Option<f64>,
    /// Particle fields in snapshots: any of `velocity`, `pressure`,
    /// `density`, `mass`, `free_surface`, `normal`, `shifting`.
    pub fields: Vec<String>,
    /// Forces and moments on the tank.
    pub loads: bool,
    /// Kinetic and potential energy of the fluid.
    pub energies: bool,
    /// Energy audit: the internal energy and the cumulative work of each
    /// term of the scheme, in the time series.
    pub energy_audit: bool,
    /// Low-pass cut-off of the filtered moment series (Hz).
    pub filter_cutoff: f64,
    /// Wall-clock seconds between checkpoints.
    pub checkpoint_interval: f64,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            timeseries_interval: 0.01,
            snapshot_interval: None,
            fields: vec!["velocity".into(), "pressure".into(), "density".into()],
            loads: true,
            energies: true,
            energy_audit: false,
            filter_cutoff: 15.0,
            checkpoint_interval: 300.0,
        }
    }
}
