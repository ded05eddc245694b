//! Boundary elements for the boundary-integral walls.
//!
//! Each element is a one-point quadrature of the wall: centroid, area,
//! unit normal (out of the fluid) and a unit tangent orthogonal to it.
//! Elements need not be conforming. They are sized to a length `size`
//! (the particle spacing times `resolution.element_size`), whatever the
//! size of the mesh triangles:
//!
//! - **Rule.** Elements have an area of about `size^2`: in
//!   `[AREA_MIN, AREA_MAX] size^2 = [0.5, 1.5] size^2` except where a
//!   smooth region is smaller than `0.5 size^2` or a boundary cell cannot
//!   be merged within the limits; every element lies within
//!   `MAX_RADIUS size = 1.06 size` of its centroid (the circumradius of a
//!   square of side `1.5 size`), so the one-point rule stays accurate. (A
//!   boundary cell left unmerged lies within its cell, at most `1.2 size`
//!   a side; the seed's meshes have none beyond the limit.)
//! - **Regions.** The mesh is split into smooth regions: triangles of one
//!   group joined across shared edges whose normals turn by less than
//!   `CREASE_ANGLE_DEG` (30 degrees). Elements never span two regions, so
//!   groups are never merged and creases stay sharp.
//! - **Planar, cylindrical and spherical regions** (box faces, flat heads,
//!   baffles, cylindrical shells, hemispherical heads, spheres) get a grid
//!   in their chart: `size x size` cells on a plane; axial by angular
//!   cells on a cylinder; bands of latitude between planes normal to the
//!   axis on a sphere, each cut into as many sectors as its circumference
//!   holds. Triangles are clipped exactly against the cells, so a mesh
//!   coarser than `size` is refined and a finer one coarsened by the same
//!   rule, and cells cut by the region boundary below `0.5 size^2` are
//!   merged into a neighbour. Such elements are near-squares whose tangent
//!   runs along the grid, which is what the solver's square reconstruction
//!   of an element assumes.
//! - **Other curved regions** (ellipsoidal and torispherical heads,
//!   free-form meshes):
//!   triangles are bisected into pieces of edge at most `size / 2`, the
//!   pieces grouped into `round(A / size^2)` compact clusters (Lloyd's
//!   algorithm on the surface), oversized clusters split and undersized ones
//!   merged.
//! - **Element of a set of fragments**: area the sum of the fragment areas,
//!   centroid the area-weighted centroid, normal the area-weighted mean
//!   normal normalised, tangent the chart's first axis (or the principal
//!   in-plane direction of a cluster) made orthogonal to the normal.
//!
//! Invariants: the total area and the first moment `sum s r` are those of
//! the mesh to round-off; `sum s n` is that of the mesh to round-off on
//! planar regions, and to `(1 - |mean n|) s` per element where an element
//! spans facets of different normals (second order in the angle between
//! them: below `1e-3` of the area for elements `size` wide on a radius of
//! `8 size`).

// Index loops over small fixed arrays and parallel arrays read best as such.
#![allow(clippy::needless_range_loop)]

mod chart;
mod cluster;
mod detect;
mod patch;
mod regions;

use crate::error::{GeomError, Result};
use crate::mesh::Mesh;
use crate::vec3::norm;
use chart::ChartKind;
use patch::Patch;
use rayon::prelude::*;

/// Smallest element area of the rule, in `size^2`.
pub const AREA_MIN: f64 = 0.5;
/// Largest element area of the rule, in `size^2`.
pub const AREA_MAX: f64 = 1.5;
/// Largest distance from an element's centroid to its boundary, in `size`
/// (`1.5 / sqrt 2`: the circumradius of a square of side `1.5 size`).
pub const MAX_RADIUS: f64 = 1.5 * std::f64::consts::FRAC_1_SQRT_2;
/// Normals turning by more than this across an edge make a crease, which
/// elements do not span (degrees).
pub const CREASE_ANGLE_DEG: f64 = 30.0;
/// Smallest `|sum a n| / sum a` of an element (the cosine of the spread of
/// its normals, roughly).
const MIN_FLATNESS: f64 = 0.9;

/// Boundary elements, structure of arrays. Normals point out of the fluid.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BoundaryElements {
    /// Element centroids (m).
    pub centroid: Vec<[f64; 3]>,
    /// Element areas (m^2).
    pub area: Vec<f64>,
    /// Outward (out of the fluid) unit normals.
    pub normal: Vec<[f64; 3]>,
    /// Unit tangents, orthogonal to the normal (along the first edge).
    pub tangent: Vec<[f64; 3]>,
    /// Group index of each element into `group_names`.
    pub group: Vec<u32>,
    /// Group names, as in the source mesh.
    pub group_names: Vec<String>,
}

/// What [`BoundaryElements::from_mesh_with_stats`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ElementStats {
    /// Mesh triangles skipped as degenerate (repeated vertex, non-finite
    /// corner, or area below `4 eps` times the squared longest edge).
    pub skipped_degenerate: usize,
    /// Smooth regions (see the module documentation) meshed as a grid on
    /// a plane.
    pub planar_regions: usize,
    /// Regions meshed as a grid on a cylinder.
    pub cylindrical_regions: usize,
    /// Regions meshed as bands of latitude on a sphere.
    pub spherical_regions: usize,
    /// Regions meshed by clustering the mesh's triangles.
    pub clustered_regions: usize,
    /// Smallest element area (m^2).
    pub area_min: f64,
    /// Largest element area (m^2).
    pub area_max: f64,
    /// Elements below `AREA_MIN size^2` (regions smaller than that, or
    /// boundary cells that could not be merged within the limits).
    pub small_elements: usize,
    /// Elements above `AREA_MAX size^2`.
    pub large_elements: usize,
    /// Largest distance from an element's centroid to its boundary (m);
    /// for grid cells, to the corners of the box in the chart around their
    /// fragments (an upper bound).
    pub max_radius: f64,
}

/// Most elements (or bisection pieces) one call may create (guards against
/// a tiny `size`).
const MAX_ELEMENTS: f64 = 2147483648.0;

impl BoundaryElements {
    /// Elements of `mesh` sized to `size` (m). See
    /// [`BoundaryElements::from_mesh_with_stats`].
    pub fn from_mesh(mesh: &Mesh, size: f64) -> Result<BoundaryElements> {
        Self::from_mesh_with_stats(mesh, size).map(|(e, _)| e)
    }

    /// Elements of `mesh` of about `size^2` area each (m), by the rule of
    /// the module documentation, and statistics. Elements carry the group
    /// of their region; normals follow the mesh's winding (outward for an
    /// outward-oriented mesh). Degenerate triangles are skipped and counted.
    ///
    /// Errors: [`GeomError::InvalidParameter`] when `size` is not a
    /// positive finite number or would create more than 2^31 elements;
    /// [`GeomError::InvalidMesh`] when a triangle refers to a missing vertex
    /// or no element is left.
    pub fn from_mesh_with_stats(
        mesh: &Mesh,
        size: f64,
    ) -> Result<(BoundaryElements, ElementStats)> {
        if !(size > 0.0 && size.is_finite()) {
            return Err(GeomError::param(
                "max_size",
                format!("element size must be a positive number of metres, got {size}"),
            ));
        }
        let nv = mesh.vertices.len();
        if let Some((t, &v)) = mesh
            .triangles
            .iter()
            .enumerate()
            .find_map(|(t, tri)| tri.iter().find(|&&v| v as usize >= nv).map(|v| (t, v)))
        {
            return Err(GeomError::InvalidMesh(format!(
                "triangle {t} refers to vertex {v}, but there are {nv} vertices"
            )));
        }
        let (tris, skipped) = regions::triangles(mesh);
        if tris.is_empty() {
            return Err(GeomError::InvalidMesh(format!(
                "no boundary element: the mesh has {} triangles, {skipped} of them degenerate",
                mesh.triangles.len()
            )));
        }
        let area: f64 = tris.iter().map(|t| t.area).sum();
        let too_many = |what: &str, n: f64| {
            GeomError::param(
                "max_size",
                format!("element size {size} m would create {n:.3e} {what} (at most 2^31)"),
            )
        };
        if area / (size * size) > MAX_ELEMENTS {
            return Err(too_many("elements", area / (size * size)));
        }
        let cos_crease = CREASE_ANGLE_DEG.to_radians().cos();
        let regions = regions::segment(mesh, &tris, cos_crease);
        let grids: Vec<Option<chart::Grid>> = regions
            .list
            .par_iter()
            .map(|r| detect::detect(&tris, r, &regions.open, size))
            .collect();
        let pieces: f64 = regions
            .list
            .iter()
            .zip(&grids)
            .filter(|(_, g)| g.is_none())
            .flat_map(|(r, _)| r.iter())
            .map(|&t| cluster::piece_estimate(&tris[t as usize], cluster::PIECE * size))
            .sum();
        if pieces > MAX_ELEMENTS {
            return Err(too_many("pieces", pieces));
        }
        let patches: Vec<Vec<Patch>> = regions
            .list
            .par_iter()
            .zip(&grids)
            .map(|(r, g)| match g {
                Some(g) => chart::patches(&tris, r, g, size),
                None => cluster::patches(&tris, r, size),
            })
            .collect();
        assemble(mesh, &tris, &regions.list, &grids, &patches, size, skipped)
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.area.len()
    }

    /// True when there is no element.
    pub fn is_empty(&self) -> bool {
        self.area.is_empty()
    }

    /// Sum of the element areas (m^2), compensated (Neumaier) so that
    /// millions of elements add up to round-off of the total.
    pub fn total_area(&self) -> f64 {
        let mut s = Neumaier::default();
        self.area.iter().for_each(|&a| s.add(a));
        s.value()
    }

    /// Sum of `n s` over the elements (m^2), compensated: zero for a closed
    /// surface.
    pub fn area_vector_sum(&self) -> [f64; 3] {
        let mut s = [
            Neumaier::default(),
            Neumaier::default(),
            Neumaier::default(),
        ];
        for (&n, &a) in self.normal.iter().zip(&self.area) {
            for k in 0..3 {
                s[k].add(n[k] * a);
            }
        }
        s.map(|x| x.value())
    }
}

/// Elements from the patches of every region, and the statistics.
fn assemble(
    mesh: &Mesh,
    tris: &[regions::Tri],
    regions: &[Vec<u32>],
    grids: &[Option<chart::Grid>],
    patches: &[Vec<Patch>],
    size: f64,
    skipped: usize,
) -> Result<(BoundaryElements, ElementStats)> {
    let mut stats = ElementStats {
        skipped_degenerate: skipped,
        area_min: f64::INFINITY,
        ..ElementStats::default()
    };
    for g in grids {
        match g.as_ref().map(|g| g.kind()) {
            Some(ChartKind::Plane) => stats.planar_regions += 1,
            Some(ChartKind::Cylinder) => stats.cylindrical_regions += 1,
            Some(ChartKind::Sphere) => stats.spherical_regions += 1,
            None => stats.clustered_regions += 1,
        }
    }
    let mut e = BoundaryElements {
        group_names: if mesh.group_names.is_empty() {
            vec!["wall".to_string()]
        } else {
            mesh.group_names.clone()
        },
        ..BoundaryElements::default()
    };
    for (r, ps) in regions.iter().zip(patches) {
        let group = tris[r[0] as usize].group;
        for p in ps {
            // Zero-area cells (a triangle edge on a grid line) carry
            // nothing.
            if !(p.area > 0.0 && norm(p.nsum) > 0.0) {
                continue;
            }
            let (n, t) = p.frame();
            e.centroid.push(p.centroid());
            e.area.push(p.area);
            e.normal.push(n);
            e.tangent.push(t);
            e.group.push(group);
            stats.area_min = stats.area_min.min(p.area);
            stats.area_max = stats.area_max.max(p.area);
            stats.max_radius = stats.max_radius.max(p.radius());
            stats.small_elements += usize::from(p.area < AREA_MIN * size * size);
            stats.large_elements += usize::from(p.area > AREA_MAX * size * size);
        }
    }
    if e.is_empty() {
        return Err(GeomError::InvalidMesh("no boundary element".into()));
    }
    Ok((e, stats))
}

/// Neumaier's compensated sum.
#[derive(Clone, Copy, Default)]
struct Neumaier {
    sum: f64,
    c: f64,
}

impl Neumaier {
    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.c += (self.sum - t) + x;
        } else {
            self.c += (x - t) + self.sum;
        }
        self.sum = t;
    }
    fn value(self) -> f64 {
        self.sum + self.c
    }
}
