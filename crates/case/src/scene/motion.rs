//! `[motion]`: the prescribed motion of the tank.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Prescribed motion of the tank. Rotation and translation may be combined;
/// a table replaces both.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Motion {
    /// Point the rotation axis passes through, and about which moments are
    /// reported (tank frame, m).
    pub pivot: [f64; 3],
    /// Harmonic rotation about an axis through the pivot.
    pub rotation: Option<Rotation>,
    /// Harmonic translation.
    pub translation: Option<Translation>,
    /// Motion read from a CSV table (replaces rotation and translation).
    pub table: Option<MotionTable>,
}

/// `theta(t) = A ramp(t) sin(2 pi f (t - t0) + phase)` for `t > t0`, 0 before.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rotation {
    /// Rotation axis (normalised on use).
    #[serde(default = "default_axis_y")]
    pub axis: [f64; 3],
    /// Amplitude `A` (degrees).
    pub amplitude_deg: f64,
    /// Frequency `f` (Hz).
    pub frequency: f64,
    /// Static start `t0` (s).
    #[serde(default)]
    pub start: f64,
    /// Amplitude ramp length in periods (smooth, from 0 to 1).
    #[serde(default)]
    pub ramp_periods: f64,
    /// Phase (degrees).
    #[serde(default)]
    pub phase_deg: f64,
}

fn default_axis_y() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

/// `x(t) = a ramp(t) sin(2 pi f (t - t0) + phase)` for `t > t0`, per component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Translation {
    /// Displacement amplitude per world axis (m).
    pub amplitude: [f64; 3],
    /// Frequency (Hz).
    pub frequency: f64,
    #[serde(default)]
    /// Static start `t0` (s).
    pub start: f64,
    #[serde(default)]
    /// Amplitude ramp length in periods (smooth, from 0 to 1).
    pub ramp_periods: f64,
    #[serde(default)]
    /// Phase (degrees).
    pub phase_deg: f64,
}

/// A 6-DOF motion table: CSV with a header and columns
/// `t, roll_deg, pitch_deg, yaw_deg, x, y, z` (rotations about x, y, z,
/// applied as R = Rz(yaw) Ry(pitch) Rx(roll) about the pivot),
/// interpolated with cubic splines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionTable {
    /// CSV file (relative paths are taken from the scene file's directory).
    pub path: PathBuf,
}
