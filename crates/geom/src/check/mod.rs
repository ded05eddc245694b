//! Mesh checks and repairs: welding, degenerate-triangle removal, the
//! topology report, orientation, unit conversion and affine transforms.
//!
//! All operations work on [`Mesh`] in place; edge topology comes from the
//! `topology` module. One concern per file: `weld` (welding and degenerate
//! triangles), `report` (the topology report), `orient` (orientation),
//! `transform` (scale, affine maps, units).

// Index loops over small fixed arrays and parallel arrays read best as such.
#![allow(clippy::needless_range_loop)]

mod orient;
mod report;
mod transform;
mod weld;

use crate::mesh::{Aabb, Mesh};
use serde::Serialize;

/// Topology and size report of a mesh ([`Mesh::check`]); printed as JSON by
/// the command line.
#[derive(Debug, Clone, Serialize)]
pub struct MeshReport {
    /// Number of vertices stored (used or not).
    pub n_vertices: usize,
    /// Number of triangles.
    pub n_triangles: usize,
    /// Number of named groups.
    pub n_groups: usize,
    /// Triangles with a repeated vertex index, zero area or non-finite corners.
    pub n_degenerate: usize,
    /// Edges used by exactly one triangle.
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// No boundary and no non-manifold edge.
    pub closed: bool,
    /// Every edge shared by two triangles is traversed in opposite
    /// directions by them.
    pub consistently_oriented: bool,
    /// Closed, consistently oriented and of positive volume.
    pub outward: bool,
    /// Total area (m^2).
    pub area: f64,
    /// Signed enclosed volume (m^3); meaningful only when closed.
    pub volume: f64,
    /// Bounding box of the used vertices.
    pub bbox: Aabb,
    /// Shortest edge (m), over undirected edges.
    pub edge_min: f64,
    /// Mean edge length (m), over undirected edges.
    pub edge_mean: f64,
    /// Longest edge (m), over undirected edges.
    pub edge_max: f64,
    /// Smallest triangle area (m^2).
    pub tri_area_min: f64,
    /// Mean triangle area (m^2).
    pub tri_area_mean: f64,
    /// Largest triangle area (m^2).
    pub tri_area_max: f64,
    /// Number of connected components (triangles joined through any shared edge).
    pub n_components: usize,
    /// Human-readable findings (open mesh, inverted orientation, ...).
    pub warnings: Vec<String>,
}

/// What [`Mesh::orient`] did.
#[derive(Debug, Clone, Default, Serialize)]
pub struct OrientReport {
    /// Triangles whose winding was reversed.
    pub flipped: usize,
    /// Components (triangles joined through edges shared by exactly two
    /// triangles).
    pub components: usize,
    /// Components that are not closed: made consistent, but their outward
    /// side is only guessed (positive volume about their bounding-box centre).
    pub open_components: usize,
    /// Closed components lying inside another closed component; they are
    /// oriented with negative volume (their normals point out of the fluid,
    /// into the enclosed solid).
    pub nested_components: usize,
    /// Findings worth showing to the user.
    pub warnings: Vec<String>,
}

/// Triangles with a repeated index, non-finite corners or area `<= min_area`.
pub(super) fn is_degenerate(mesh: &Mesh, t: usize, min_area: f64) -> bool {
    let [a, b, c] = mesh.triangles[t];
    if a == b || b == c || a == c {
        return true;
    }
    let area = mesh.triangle_area(t);
    !area.is_finite() || area <= min_area
}
