//! The packed case file: what `slosh seed` writes and `slosh run` reads.
//!
//! An uncompressed NPZ (zip of `.npy`, readable by `numpy.load`) holding one
//! array per field and `meta.json`. Arrays a scene does not need are absent
//! (e.g. `fluid_velocity` when the fluid starts at rest).

use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Format name written in `meta.json`.
pub const FORMAT_NAME: &str = "slosh-case";
/// Format version; readers refuse other major versions.
pub const FORMAT_VERSION: u32 = 1;

/// Metadata of a case (`meta.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseMeta {
    /// Always [`FORMAT_NAME`].
    pub format: String,
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// Always `"SI"`.
    pub units: String,
    /// Version of the tool that wrote the case.
    pub tool_version: String,
    /// The scene with every default filled in.
    pub scene: Scene,
    /// SHA-256 (hex) of each input file, by path as written in the scene.
    pub input_hashes: BTreeMap<String, String>,
    /// Number of fluid particles.
    pub n_fluid: usize,
    /// Number of boundary elements.
    pub n_boundary: usize,
    /// Particle spacing (m).
    pub dr: f64,
    /// Smoothing length (m).
    pub h: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Reference density (kg/m^3).
    pub rho0: f64,
    /// Free-surface height at t = 0 in the tank frame (m).
    pub fill_level: f64,
    /// Liquid volume fraction.
    pub fill_fraction: f64,
    /// Exact liquid volume below the fill level (m^3).
    pub liquid_volume: f64,
    /// Number of particles times dr^3, before the mass correction (m^3).
    pub lattice_volume: f64,
    /// Tank volume (m^3).
    pub tank_volume: f64,
    /// Tank bounding box in the tank frame (m).
    pub tank_min: [f64; 3],
    pub tank_max: [f64; 3],
    /// Names of the boundary groups, indexed by `boundary_group`.
    pub group_names: Vec<String>,
}

/// Fluid particle arrays (structure of arrays, f32 as the solver stores them).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FluidArrays {
    /// `fluid_position`, n x 3 (m).
    pub position: Vec<[f32; 3]>,
    /// `fluid_velocity`, n x 3 (m/s); empty when the fluid starts at rest.
    pub velocity: Vec<[f32; 3]>,
    /// `fluid_density`, n (kg/m^3).
    pub density: Vec<f32>,
    /// `fluid_mass`, n (kg).
    pub mass: Vec<f32>,
}

/// Boundary element arrays.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BoundaryArrays {
    /// `boundary_centroid`, m x 3 (m).
    pub centroid: Vec<[f32; 3]>,
    /// `boundary_normal`, m x 3, unit, out of the fluid.
    pub normal: Vec<[f32; 3]>,
    /// `boundary_tangent`, m x 3, unit.
    pub tangent: Vec<[f32; 3]>,
    /// `boundary_area`, m (m^2).
    pub area: Vec<f32>,
    /// `boundary_group`, m, index into `CaseMeta::group_names`.
    pub group: Vec<u32>,
}

/// A whole case.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub meta: CaseMeta,
    pub fluid: FluidArrays,
    pub boundary: BoundaryArrays,
}
