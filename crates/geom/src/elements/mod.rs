//! Boundary elements for the boundary-integral walls.
//!
//! Every mesh triangle is split by regular midpoint subdivision into `4^k`
//! congruent sub-triangles, `k` chosen per triangle so that the longest
//! sub-edge is at most the target size. All sub-triangles of a triangle are
//! coplanar with it and have exactly a quarter of the area per level, so
//! the element areas are set to `A / 4^k`: the total area is preserved up to
//! round-off.

// Index loops over small fixed arrays and parallel arrays read best as such.
#![allow(clippy::needless_range_loop)]

use crate::error::{GeomError, Result};
use crate::mesh::Mesh;
use crate::sdf::{add, cross, dot, norm, scale, sub};
use rayon::prelude::*;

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
    /// Longest edge of any element (m); `<= max_size`.
    pub max_edge: f64,
    /// Largest subdivision level `k` used (a triangle gives `4^k` elements).
    pub max_level: u32,
}

/// Most elements one call may create (guards against a tiny `max_size`).
const MAX_ELEMENTS: u64 = 1 << 31;

/// Per-triangle data of the subdivision.
struct Plan {
    t: usize,
    /// Subdivisions per edge, `2^k`.
    n: u32,
    normal: [f64; 3],
    tangent: [f64; 3],
    area: f64,
}

impl BoundaryElements {
    /// Elements of `mesh` with edges no longer than `max_size` (m). See
    /// [`BoundaryElements::from_mesh_with_stats`].
    pub fn from_mesh(mesh: &Mesh, max_size: f64) -> Result<BoundaryElements> {
        Self::from_mesh_with_stats(mesh, max_size).map(|(e, _)| e)
    }

    /// Elements of `mesh` with edges no longer than `max_size` (m), and
    /// statistics. Each triangle `(a, b, c)` gives `n^2` elements, `n = 2^k`
    /// the smallest power of two with `longest edge / n <= max_size`; every
    /// element carries the triangle's unit right-hand normal (outward for an
    /// outward-oriented mesh), the unit tangent along `b - a`, the area
    /// `A / n^2` and the triangle's group. Degenerate triangles are skipped
    /// and counted.
    ///
    /// Errors: [`GeomError::InvalidParameter`] when `max_size` is not a
    /// positive finite number or would create more than 2^31 elements;
    /// [`GeomError::InvalidMesh`] when a triangle refers to a missing vertex
    /// or no element is left.
    pub fn from_mesh_with_stats(
        mesh: &Mesh,
        max_size: f64,
    ) -> Result<(BoundaryElements, ElementStats)> {
        if !(max_size > 0.0 && max_size.is_finite()) {
            return Err(GeomError::param(
                "max_size",
                format!("element size must be a positive number of metres, got {max_size}"),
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
        let has_groups = mesh.group.len() == mesh.triangles.len();
        let plans: Vec<Option<Plan>> = (0..mesh.triangles.len())
            .into_par_iter()
            .map(|t| plan(mesh, t, max_size))
            .collect();
        let skipped = plans.iter().filter(|p| p.is_none()).count();
        let plans: Vec<Plan> = plans.into_iter().flatten().collect();
        let total: u64 = plans.iter().map(|p| (p.n as u64) * (p.n as u64)).sum();
        if total > MAX_ELEMENTS {
            return Err(GeomError::param(
                "max_size",
                format!("element size {max_size} m would create {total} elements (at most {MAX_ELEMENTS})"),
            ));
        }
        if total == 0 {
            return Err(GeomError::InvalidMesh(format!(
                "no boundary element: the mesh has {} triangles, {skipped} of them degenerate",
                mesh.triangles.len()
            )));
        }
        let per = |p: &Plan| (p.n as usize) * (p.n as usize);
        let centroid: Vec<[f64; 3]> = plans
            .par_iter()
            .flat_map_iter(|p| {
                let [a, b, c] = mesh.corners(p.t);
                let ab = sub(b, a);
                let ac = sub(c, a);
                let n = p.n;
                let inv = 1.0 / (3.0 * n as f64);
                (0..n).flat_map(move |i| {
                    (0..n - i).flat_map(move |j| {
                        // Upward (i, j), (i+1, j), (i, j+1); downward
                        // (i+1, j), (i+1, j+1), (i, j+1) when it exists.
                        let up = {
                            let (u, v) = ((3 * i + 1) as f64 * inv, (3 * j + 1) as f64 * inv);
                            add(a, add(scale(ab, u), scale(ac, v)))
                        };
                        let down = (i + j + 1 < n).then(|| {
                            let (u, v) = ((3 * i + 2) as f64 * inv, (3 * j + 2) as f64 * inv);
                            add(a, add(scale(ab, u), scale(ac, v)))
                        });
                        std::iter::once(up).chain(down)
                    })
                })
            })
            .collect();
        let area: Vec<f64> = plans
            .par_iter()
            .flat_map_iter(|p| std::iter::repeat_n(p.area / per(p) as f64, per(p)))
            .collect();
        let normal: Vec<[f64; 3]> = plans
            .par_iter()
            .flat_map_iter(|p| std::iter::repeat_n(p.normal, per(p)))
            .collect();
        let tangent: Vec<[f64; 3]> = plans
            .par_iter()
            .flat_map_iter(|p| std::iter::repeat_n(p.tangent, per(p)))
            .collect();
        let group: Vec<u32> = plans
            .par_iter()
            .flat_map_iter(|p| {
                let g = if has_groups { mesh.group[p.t] } else { 0 };
                std::iter::repeat_n(g, per(p))
            })
            .collect();
        let mut max_edge = 0.0f64;
        let mut max_level = 0;
        for p in &plans {
            let [a, b, c] = mesh.corners(p.t);
            let l = norm(sub(b, a)).max(norm(sub(c, b))).max(norm(sub(a, c)));
            max_edge = max_edge.max(l / p.n as f64);
            max_level = max_level.max(p.n.trailing_zeros());
        }
        let group_names = if mesh.group_names.is_empty() {
            vec!["wall".to_string()]
        } else {
            mesh.group_names.clone()
        };
        Ok((
            BoundaryElements {
                centroid,
                area,
                normal,
                tangent,
                group,
                group_names,
            },
            ElementStats {
                skipped_degenerate: skipped,
                max_edge,
                max_level,
            },
        ))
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

/// Subdivision plan of triangle `t`, or `None` when it is degenerate.
fn plan(mesh: &Mesh, t: usize, max_size: f64) -> Option<Plan> {
    let tri = mesh.triangles[t];
    if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
        return None;
    }
    let [a, b, c] = mesh.corners(t);
    let ab = sub(b, a);
    let nrm = cross(ab, sub(c, a));
    let twice_area = norm(nrm);
    let longest = norm(ab).max(norm(sub(c, b))).max(norm(sub(a, c)));
    if !(twice_area.is_finite() && longest.is_finite())
        || twice_area <= 8.0 * f64::EPSILON * longest * longest
    {
        return None;
    }
    let normal = scale(nrm, 1.0 / twice_area);
    let tan = sub(ab, scale(normal, dot(ab, normal)));
    let tangent = scale(tan, 1.0 / norm(tan));
    let mut n: u32 = 1;
    while longest / n as f64 > max_size && n < (1 << 16) {
        n *= 2;
    }
    Some(Plan {
        t,
        n,
        normal,
        tangent,
        area: 0.5 * twice_area,
    })
}
