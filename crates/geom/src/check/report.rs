//! The topology and size report of a mesh.

use super::{is_degenerate, MeshReport};
use crate::mesh::Mesh;
use crate::topology::{EdgeTable, UnionFind};
use crate::vec3::{norm, sub};
use rayon::prelude::*;

impl Mesh {
    /// Topology and size report: edge usage, closedness, orientation,
    /// volume, element-size statistics and connected components.
    pub fn check(&self) -> MeshReport {
        let nt = self.triangles.len();
        let edges = EdgeTable::new(&self.triangles);
        let counts = edges.counts(&self.triangles);
        let mut uf = UnionFind::new(nt);
        let (mut e_min, mut e_max, mut e_sum) = (f64::INFINITY, 0.0f64, 0.0);
        for run in &edges.runs {
            let t0 = edges.half[run.start].1 / 3;
            for h in &edges.half[run.start + 1..run.start + run.count] {
                uf.union(t0, h.1 / 3);
            }
            let l = norm(sub(
                self.vertices[run.a as usize],
                self.vertices[run.b as usize],
            ));
            e_min = e_min.min(l);
            e_max = e_max.max(l);
            e_sum += l;
        }
        let n_components = (0..nt as u32).filter(|&t| uf.find(t) == t).count();
        let areas: Vec<f64> = (0..nt)
            .into_par_iter()
            .map(|t| self.triangle_area(t))
            .collect();
        let n_degenerate = (0..nt)
            .into_par_iter()
            .filter(|&t| is_degenerate(self, t, 0.0))
            .count();
        let (mut a_min, mut a_max, mut a_sum) = (f64::INFINITY, 0.0f64, 0.0);
        for &a in &areas {
            a_min = a_min.min(a);
            a_max = a_max.max(a);
            a_sum += a;
        }
        let n_edges = edges.runs.len();
        let (edge_min, edge_mean, edge_max) = if n_edges == 0 {
            (0.0, 0.0, 0.0)
        } else {
            (e_min, e_sum / n_edges as f64, e_max)
        };
        let (tri_area_min, tri_area_mean, tri_area_max) = if nt == 0 {
            (0.0, 0.0, 0.0)
        } else {
            (a_min, a_sum / nt as f64, a_max)
        };
        let closed = nt > 0 && counts.boundary == 0 && counts.non_manifold == 0;
        let consistently_oriented = counts.inconsistent == 0;
        let volume = self.volume();
        let mut report = MeshReport {
            n_vertices: self.vertices.len(),
            n_triangles: nt,
            n_groups: self.group_names.len(),
            n_degenerate,
            boundary_edges: counts.boundary,
            non_manifold_edges: counts.non_manifold,
            closed,
            consistently_oriented,
            outward: closed && consistently_oriented && volume > 0.0,
            area: a_sum,
            volume,
            bbox: self.bbox(),
            edge_min,
            edge_mean,
            edge_max,
            tri_area_min,
            tri_area_mean,
            tri_area_max,
            n_components,
            warnings: Vec::new(),
        };
        report.warnings = findings(&report, counts.inconsistent, self.unused_vertices());
        report
    }

    /// Number of vertices no triangle uses.
    fn unused_vertices(&self) -> usize {
        let mut used = vec![false; self.vertices.len()];
        for tri in &self.triangles {
            for &v in tri {
                if let Some(u) = used.get_mut(v as usize) {
                    *u = true;
                }
            }
        }
        used.iter().filter(|&&u| !u).count()
    }
}

/// The warnings of report `r`, whose mesh has `inconsistent` edges
/// traversed in the same direction by both triangles and `unused` unused
/// vertices.
fn findings(r: &MeshReport, inconsistent: usize, unused: usize) -> Vec<String> {
    let mut warnings = Vec::new();
    let (boundary, non_manifold) = (r.boundary_edges, r.non_manifold_edges);
    let (n_degenerate, n_components, volume) = (r.n_degenerate, r.n_components, r.volume);
    if r.n_triangles == 0 {
        warnings.push("mesh has no triangles".to_string());
    }
    if boundary > 0 {
        warnings.push(format!(
            "mesh is open: {boundary} boundary edges (used by one triangle)"
        ));
    }
    if non_manifold > 0 {
        warnings.push(format!(
            "{non_manifold} non-manifold edges (used by more than two triangles)"
        ));
    }
    if inconsistent > 0 {
        warnings.push(format!(
            "inconsistent orientation: {inconsistent} edges traversed in the same direction \
             by both triangles (run orient)"
        ));
    }
    if r.closed && r.consistently_oriented && volume <= 0.0 {
        warnings.push(format!(
            "mesh is oriented inwards (volume {volume:.6e} m^3): normals point into the fluid"
        ));
    }
    if n_degenerate > 0 {
        warnings.push(format!(
            "{n_degenerate} degenerate triangles (repeated vertex or zero area)"
        ));
    }
    if n_components > 1 {
        warnings.push(format!("{n_components} connected components"));
    }
    if unused > 0 {
        warnings.push(format!("{unused} vertices are not used by any triangle"));
    }
    warnings
}
