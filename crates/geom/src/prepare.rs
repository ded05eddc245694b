//! The standard pipeline from a mesh file to a clean tank mesh: read,
//! convert units, transform, weld, drop degenerate triangles, orient, check.
//! Used by `slosh mesh` and by seeding, so both see the same mesh.

use crate::check::{MeshReport, OrientReport};
use crate::{io, Mesh, Result, Units};
use serde::Serialize;
use std::path::Path;

/// Options of [`prepare_mesh`].
#[derive(Debug, Clone, PartialEq)]
pub struct PrepareOptions {
    /// Unit of the file's coordinates.
    pub units: Units,
    /// Uniform scale applied after unit conversion.
    pub scale: f64,
    /// Rotation in degrees about x, then y, then z, applied after scaling.
    pub rotate_deg: [f64; 3],
    /// Translation (m), applied last.
    pub translate: [f64; 3],
    /// Welding tolerance relative to the bounding-box diagonal.
    pub weld_relative: f64,
    /// Re-orient triangles so that normals point out of the fluid.
    pub orient: bool,
}

impl Default for PrepareOptions {
    fn default() -> Self {
        PrepareOptions {
            units: Units::M,
            scale: 1.0,
            rotate_deg: [0.0; 3],
            translate: [0.0; 3],
            weld_relative: 1e-9,
            orient: false,
        }
    }
}

/// A cleaned mesh and what was done to it.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The mesh after every step.
    pub mesh: Mesh,
    /// Check of the final mesh.
    pub report: MeshReport,
    /// What was done: reader notes, welding, removals, re-orientation.
    pub log: PrepareLog,
}

/// What [`prepare_mesh`] did, for summaries.
#[derive(Debug, Clone, Default, Serialize)]
pub struct PrepareLog {
    /// Notes of the reader (skipped elements and the like).
    pub reader_notes: Vec<String>,
    /// Triangles as read.
    pub triangles_read: usize,
    /// Vertices merged by welding.
    pub vertices_merged: usize,
    /// Absolute welding tolerance used (m).
    pub weld_tolerance: f64,
    /// Degenerate or duplicate triangles removed.
    pub degenerate_removed: usize,
    /// Re-orientation, when requested.
    pub orient: Option<OrientReport>,
}

/// Rotation matrix of `Rz(c) Ry(b) Rx(a)` for angles in degrees: rotate
/// about x first, then y, then z.
pub fn rotation_xyz_deg(deg: [f64; 3]) -> [[f64; 3]; 3] {
    let [a, b, c] = deg.map(f64::to_radians);
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (sc, cc) = c.sin_cos();
    let rx = [[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]];
    let ry = [[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]];
    let rz = [[cc, -sc, 0.0], [sc, cc, 0.0], [0.0, 0.0, 1.0]];
    matmul(rz, matmul(ry, rx))
}

fn matmul(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// Clean an in-memory mesh (units, transform, weld, degenerate removal,
/// orientation, check).
pub fn prepare_mesh(mut mesh: Mesh, opts: &PrepareOptions) -> Result<Prepared> {
    let mut log = PrepareLog {
        triangles_read: mesh.len(),
        ..Default::default()
    };
    if opts.units != Units::M {
        mesh.convert_units(opts.units);
    }
    if opts.scale != 1.0 {
        mesh.scale(opts.scale);
    }
    if opts.rotate_deg != [0.0; 3] || opts.translate != [0.0; 3] {
        mesh.transform(rotation_xyz_deg(opts.rotate_deg), opts.translate);
    }
    let size = mesh.bbox().size();
    let diag = (size[0] * size[0] + size[1] * size[1] + size[2] * size[2]).sqrt();
    log.weld_tolerance = if diag.is_finite() {
        opts.weld_relative * diag
    } else {
        0.0
    };
    log.vertices_merged = mesh.weld(log.weld_tolerance);
    log.degenerate_removed = mesh.remove_degenerate(0.0);
    if mesh.is_empty() {
        return Err(crate::GeomError::InvalidMesh(
            "no triangles left after removing degenerate ones".into(),
        ));
    }
    if opts.orient {
        log.orient = Some(mesh.orient()?);
    }
    let report = mesh.check();
    Ok(Prepared { mesh, report, log })
}

/// Read `path` and clean it with [`prepare_mesh`].
pub fn load_mesh(path: &Path, opts: &PrepareOptions) -> Result<Prepared> {
    let (mesh, notes) = io::read_mesh_with_notes(path)?;
    let mut p = prepare_mesh(mesh, opts)?;
    p.log.reader_notes = notes;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_order_is_x_then_y_then_z() {
        // x axis rotated 90 deg about z goes to y; with a prior 90 deg about
        // x it is unchanged by that first rotation.
        let r = rotation_xyz_deg([90.0, 0.0, 90.0]);
        let x = [r[0][0], r[1][0], r[2][0]];
        assert!((x[0]).abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12 && x[2].abs() < 1e-12);
        // z axis: about x by 90 deg goes to -y, then about z by 90 deg to +x.
        let z = [r[0][2], r[1][2], r[2][2]];
        assert!((z[0] - 1.0).abs() < 1e-12 && z[1].abs() < 1e-12 && z[2].abs() < 1e-12);
    }
}
