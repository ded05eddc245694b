//! The packed case file: what `slosh seed` writes and `slosh run` reads.
//!
//! An uncompressed NPZ (zip of `.npy`, readable by `numpy.load`) holding one
//! array per field and `meta.json`. Arrays a scene does not need are absent
//! (e.g. `fluid_velocity` when the fluid starts at rest).

use crate::npz::{NpzError, NpzReader, NpzWriter};
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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
    /// Tank bounding box in the tank frame, lower corner (m).
    pub tank_min: [f64; 3],
    /// Tank bounding box in the tank frame, upper corner (m).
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
    /// `meta.json`.
    pub meta: CaseMeta,
    /// The fluid particles.
    pub fluid: FluidArrays,
    /// The boundary elements.
    pub boundary: BoundaryArrays,
}

/// Errors of writing or reading a case file.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The NPZ container is unreadable, or an array is missing, of the
    /// wrong dtype or shape.
    #[error(transparent)]
    Npz(#[from] NpzError),
    /// The file is not a case file (wrong `format` in `meta.json`).
    #[error("{}: not a slosh case file (meta.json format is {found:?}, expected {FORMAT_NAME:?})", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// The format name found.
        found: String,
    },
    /// The case file has another format version.
    #[error("{}: case file version {found} is not supported by this slosh (reads version {FORMAT_VERSION}); re-seed the scene with this version", path.display())]
    Version {
        /// The file.
        path: PathBuf,
        /// The version found.
        found: u64,
    },
    /// `meta.json` does not fit [`CaseMeta`].
    #[error("{}: meta.json: {message}", path.display())]
    Meta {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An array value breaks an invariant (non-finite, non-unit normal,
    /// non-positive mass, ...), or an array's length disagrees with the
    /// counts in `meta.json`.
    #[error("{}: {array}{}: {message}", path.display(), index.map(|i| format!("[{i}]")).unwrap_or_default())]
    Invalid {
        /// The file (empty when checking a case in memory).
        path: PathBuf,
        /// The array (or meta field) at fault.
        array: String,
        /// The offending element, when one is.
        index: Option<usize>,
        /// What is wrong.
        message: String,
    },
}

/// Tolerance on `|normal| = 1` and `|tangent| = 1` and on `normal . tangent = 0`.
pub const UNIT_TOLERANCE: f32 = 1e-3;

fn bad(path: &Path, array: &str, index: Option<usize>, message: String) -> CaseError {
    CaseError::Invalid {
        path: path.to_path_buf(),
        array: array.to_string(),
        index,
        message,
    }
}

fn check_len(
    path: &Path,
    array: &str,
    len: usize,
    expected: usize,
    what: &str,
) -> Result<(), CaseError> {
    if len == expected {
        Ok(())
    } else {
        Err(bad(
            path,
            array,
            None,
            format!("has {len} rows, meta.json {what} = {expected}"),
        ))
    }
}

fn check_vec3(path: &Path, array: &str, v: &[[f32; 3]]) -> Result<(), CaseError> {
    match v.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        Some(i) => Err(bad(
            path,
            array,
            Some(i),
            format!("{:?} is not finite", v[i]),
        )),
        None => Ok(()),
    }
}

fn check_unit(path: &Path, array: &str, v: &[[f32; 3]]) -> Result<(), CaseError> {
    for (i, p) in v.iter().enumerate() {
        let len = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        if (len - 1.0).abs().is_nan() || (len - 1.0).abs() > UNIT_TOLERANCE {
            return Err(bad(
                path,
                array,
                Some(i),
                format!("length {len} of {p:?}, expected 1 within {UNIT_TOLERANCE}"),
            ));
        }
    }
    Ok(())
}

fn check_positive(path: &Path, array: &str, v: &[f32]) -> Result<(), CaseError> {
    match v.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
        Some(i) => Err(bad(
            path,
            array,
            Some(i),
            format!("{} must be finite and > 0", v[i]),
        )),
        None => Ok(()),
    }
}

impl Case {
    /// Check the case's invariants: array lengths match `n_fluid` and
    /// `n_boundary`, every value is finite, normals and tangents are unit
    /// and orthogonal (within [`UNIT_TOLERANCE`]), areas, masses and
    /// densities are positive, group indices are below
    /// `group_names.len()`, and the scalar parameters are positive.
    /// `path` labels errors.
    pub fn check(&self, path: &Path) -> Result<(), CaseError> {
        let m = &self.meta;
        let (n, nb) = (m.n_fluid, m.n_boundary);
        for (name, x) in [("dr", m.dr), ("h", m.h), ("c0", m.c0), ("rho0", m.rho0)] {
            if !(x.is_finite() && x > 0.0) {
                return Err(bad(
                    path,
                    &format!("meta.json {name}"),
                    None,
                    format!("{x} must be finite and > 0"),
                ));
            }
        }
        let f = &self.fluid;
        check_len(path, "fluid_position", f.position.len(), n, "n_fluid")?;
        if !f.velocity.is_empty() {
            check_len(path, "fluid_velocity", f.velocity.len(), n, "n_fluid")?;
        }
        check_len(path, "fluid_density", f.density.len(), n, "n_fluid")?;
        check_len(path, "fluid_mass", f.mass.len(), n, "n_fluid")?;
        check_vec3(path, "fluid_position", &f.position)?;
        check_vec3(path, "fluid_velocity", &f.velocity)?;
        check_positive(path, "fluid_density", &f.density)?;
        check_positive(path, "fluid_mass", &f.mass)?;
        let b = &self.boundary;
        check_len(
            path,
            "boundary_centroid",
            b.centroid.len(),
            nb,
            "n_boundary",
        )?;
        check_len(path, "boundary_normal", b.normal.len(), nb, "n_boundary")?;
        check_len(path, "boundary_tangent", b.tangent.len(), nb, "n_boundary")?;
        check_len(path, "boundary_area", b.area.len(), nb, "n_boundary")?;
        check_len(path, "boundary_group", b.group.len(), nb, "n_boundary")?;
        check_vec3(path, "boundary_centroid", &b.centroid)?;
        check_vec3(path, "boundary_normal", &b.normal)?;
        check_vec3(path, "boundary_tangent", &b.tangent)?;
        check_unit(path, "boundary_normal", &b.normal)?;
        check_unit(path, "boundary_tangent", &b.tangent)?;
        for (i, (nv, t)) in b.normal.iter().zip(&b.tangent).enumerate() {
            let dot = nv[0] * t[0] + nv[1] * t[1] + nv[2] * t[2];
            if dot.abs() > UNIT_TOLERANCE {
                return Err(bad(
                    path,
                    "boundary_tangent",
                    Some(i),
                    format!("not perpendicular to the normal (dot product {dot})"),
                ));
            }
        }
        check_positive(path, "boundary_area", &b.area)?;
        let groups = m.group_names.len();
        if let Some(i) = b.group.iter().position(|&g| g as usize >= groups) {
            return Err(bad(
                path,
                "boundary_group",
                Some(i),
                format!("group {} but meta.json names {groups} groups", b.group[i]),
            ));
        }
        Ok(())
    }

    /// Check the case (see [`Case::check`]) and write it to `path`
    /// atomically: one `.npy` member per array (`fluid_velocity` only when
    /// non-empty) and `meta.json`.
    pub fn write(&self, path: &Path) -> Result<(), CaseError> {
        self.check(path)?;
        let meta = serde_json::to_value(&self.meta).map_err(|e| CaseError::Meta {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut w = NpzWriter::create(path)?;
        w.add_json("meta.json", &meta)?;
        let f = &self.fluid;
        let n = self.meta.n_fluid;
        w.add_vec3_f32("fluid_position", &f.position)?;
        if !f.velocity.is_empty() {
            w.add_vec3_f32("fluid_velocity", &f.velocity)?;
        }
        w.add_f32("fluid_density", &[n], &f.density)?;
        w.add_f32("fluid_mass", &[n], &f.mass)?;
        let b = &self.boundary;
        let nb = self.meta.n_boundary;
        w.add_vec3_f32("boundary_centroid", &b.centroid)?;
        w.add_vec3_f32("boundary_normal", &b.normal)?;
        w.add_vec3_f32("boundary_tangent", &b.tangent)?;
        w.add_f32("boundary_area", &[nb], &b.area)?;
        w.add_u32("boundary_group", &[nb], &b.group)?;
        w.finish()?;
        Ok(())
    }

    /// Read and check a case file (see [`Case::check`]). Refuses files of
    /// another format or version.
    pub fn read(path: &Path) -> Result<Case, CaseError> {
        let r = NpzReader::open(path)?;
        let meta = Case::meta_from(&r)?;
        let (n, nb) = (meta.n_fluid, meta.n_boundary);
        let fluid = FluidArrays {
            position: r.read_vec3_f32("fluid_position", Some(n))?,
            velocity: if r.has_array("fluid_velocity") {
                r.read_vec3_f32("fluid_velocity", Some(n))?
            } else {
                Vec::new()
            },
            density: r.read_1d("fluid_density", Some(n))?,
            mass: r.read_1d("fluid_mass", Some(n))?,
        };
        let boundary = BoundaryArrays {
            centroid: r.read_vec3_f32("boundary_centroid", Some(nb))?,
            normal: r.read_vec3_f32("boundary_normal", Some(nb))?,
            tangent: r.read_vec3_f32("boundary_tangent", Some(nb))?,
            area: r.read_1d("boundary_area", Some(nb))?,
            group: r.read_1d("boundary_group", Some(nb))?,
        };
        let case = Case {
            meta,
            fluid,
            boundary,
        };
        case.check(path)?;
        Ok(case)
    }

    /// Read only `meta.json` of a case file (format and version checked).
    pub fn read_meta(path: &Path) -> Result<CaseMeta, CaseError> {
        Case::meta_from(&NpzReader::open(path)?)
    }

    fn meta_from(r: &NpzReader) -> Result<CaseMeta, CaseError> {
        let path = r.path();
        let value = r.read_json("meta.json")?;
        let format = value.get("format").and_then(|v| v.as_str()).unwrap_or("");
        if format != FORMAT_NAME {
            return Err(CaseError::Format {
                path: path.to_path_buf(),
                found: format.to_string(),
            });
        }
        let version = value.get("version").and_then(|v| v.as_u64());
        match version {
            Some(v) if v == u64::from(FORMAT_VERSION) => {}
            Some(v) => {
                return Err(CaseError::Version {
                    path: path.to_path_buf(),
                    found: v,
                })
            }
            None => {
                return Err(CaseError::Meta {
                    path: path.to_path_buf(),
                    message: "no integer `version`".into(),
                })
            }
        }
        serde_json::from_value(value).map_err(|e| CaseError::Meta {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }
}
