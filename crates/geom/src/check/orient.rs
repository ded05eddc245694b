//! Orientation: consistent winding per component, outward volume, and
//! nested closed components oriented inwards.

use super::OrientReport;
use crate::error::{GeomError, Result};
use crate::mesh::{Aabb, Mesh};
use crate::topology::{EdgeTable, EdgeUse};
use crate::vec3::{cross, dot, solid_angle, sub};
use rayon::prelude::*;

/// Triangles joined through manifold edges, in compressed rows: the
/// neighbours of triangle `t` are `adj[offs[t]..offs[t + 1]]`, each with
/// whether it traverses the shared edge in the same direction.
struct Adjacency {
    offs: Vec<usize>,
    adj: Vec<(u32, bool)>,
    /// Triangles all of whose edges are manifold.
    closed_tri: Vec<bool>,
}

/// Connected components of consistent winding.
struct Components {
    /// Component of each triangle.
    comp: Vec<u32>,
    /// Whether each triangle is flipped to agree with its component.
    flip: Vec<bool>,
    /// Number of components.
    n: usize,
}

/// Bounding box, closedness and signed volume (about the box centre) of
/// each component.
struct Extents {
    bb: Vec<Aabb>,
    closed: Vec<bool>,
    vol: Vec<f64>,
}

impl Mesh {
    /// Make the orientation consistent and outward; returns the number of
    /// triangles flipped. See [`Mesh::orient`] for the rules and the report
    /// (warnings about open components are dropped here).
    pub fn orient_outward(&mut self) -> Result<usize> {
        self.orient().map(|r| r.flipped)
    }

    /// Make the orientation consistent per component and outward.
    ///
    /// Components are sets of triangles joined through edges used by exactly
    /// two triangles (non-manifold edges do not propagate orientation). Each
    /// is made consistent by a breadth-first walk that flips a neighbour when
    /// it traverses the shared edge in the same direction. Then the sign of
    /// each component's volume is fixed:
    /// - a closed component gets positive volume, unless it lies inside
    ///   another closed component (an internal solid), in which case it gets
    ///   negative volume so that its normals point out of the fluid;
    /// - an open component cannot be oriented with certainty: it is given
    ///   positive volume about its bounding-box centre (right for a tank with
    ///   an open lid) and counted in [`OrientReport::open_components`] with a
    ///   warning.
    ///
    /// Errors with [`GeomError::InvalidMesh`] when a component is not
    /// orientable (a Moebius-like strip); the mesh is then left unchanged.
    pub fn orient(&mut self) -> Result<OrientReport> {
        let nt = self.triangles.len();
        let adjacency = self.manifold_adjacency();
        let Components {
            comp,
            mut flip,
            n: nc,
        } = consistent_components(&adjacency)?;
        for t in 0..nt {
            if flip[t] {
                self.triangles[t].swap(1, 2);
            }
        }
        let Extents { bb, closed, vol } = self.component_extents(&comp, nc, &adjacency.closed_tri);
        drop(adjacency);
        let mut report = OrientReport {
            components: nc,
            ..Default::default()
        };
        let depth = self.nesting_depth(&comp, &closed, &bb, &mut report.warnings);
        let mut flip_comp = vec![false; nc];
        for c in 0..nc {
            let want_positive = depth[c].is_multiple_of(2);
            flip_comp[c] = (vol[c] > 0.0) != want_positive;
            if !closed[c] {
                report.open_components += 1;
            } else if !depth[c].is_multiple_of(2) {
                report.nested_components += 1;
            }
        }
        for t in 0..nt {
            if flip_comp[comp[t] as usize] {
                self.triangles[t].swap(1, 2);
                flip[t] = !flip[t];
            }
        }
        report.flipped = flip.iter().filter(|&&f| f).count();
        if report.open_components > 0 {
            report.warnings.push(format!(
                "{} open components: orientation made consistent, outward side guessed from \
                 the signed volume about each component's centre",
                report.open_components
            ));
        }
        if report.nested_components > 0 {
            report.warnings.push(format!(
                "{} closed components lie inside another and were oriented inwards (normals \
                 out of the fluid)",
                report.nested_components
            ));
        }
        Ok(report)
    }

    /// Adjacency through manifold edges (CSR: neighbour, same direction).
    fn manifold_adjacency(&self) -> Adjacency {
        let nt = self.triangles.len();
        let edges = EdgeTable::new(&self.triangles);
        let mut deg = vec![0u32; nt + 1];
        let mut closed_tri = vec![true; nt];
        for run in &edges.runs {
            if run.count == 2 {
                deg[(edges.half[run.start].1 / 3) as usize] += 1;
                deg[(edges.half[run.start + 1].1 / 3) as usize] += 1;
            } else {
                for h in &edges.half[run.start..run.start + run.count] {
                    closed_tri[(h.1 / 3) as usize] = false;
                }
            }
        }
        let mut offs = vec![0usize; nt + 1];
        for t in 0..nt {
            offs[t + 1] = offs[t] + deg[t] as usize;
        }
        let mut fill = offs.clone();
        let mut adj = vec![(0u32, false); offs[nt]];
        for run in &edges.runs {
            if let EdgeUse::Manifold { consistent } = edges.usage(run, &self.triangles) {
                let same = !consistent;
                let h = edges.halves(run);
                let (t0, t1) = ((h[0].1 / 3) as usize, (h[1].1 / 3) as usize);
                adj[fill[t0]] = (t1 as u32, same);
                fill[t0] += 1;
                adj[fill[t1]] = (t0 as u32, same);
                fill[t1] += 1;
            }
        }
        Adjacency {
            offs,
            adj,
            closed_tri,
        }
    }

    /// Bounding box, closedness and volume of each of the `nc` components.
    fn component_extents(&self, comp: &[u32], nc: usize, closed_tri: &[bool]) -> Extents {
        let nt = self.triangles.len();
        let mut bb = vec![Aabb::empty(); nc];
        let mut closed = vec![true; nc];
        for t in 0..nt {
            let c = comp[t] as usize;
            for p in self.corners(t) {
                bb[c].grow(p);
            }
            closed[c] &= closed_tri[t];
        }
        let centre: Vec<[f64; 3]> = bb
            .iter()
            .map(|b| {
                [
                    0.5 * (b.min[0] + b.max[0]),
                    0.5 * (b.min[1] + b.max[1]),
                    0.5 * (b.min[2] + b.max[2]),
                ]
            })
            .collect();
        let mut vol = vec![0.0f64; nc];
        for t in 0..nt {
            let c = comp[t] as usize;
            let o = centre[c];
            let [a, b, cc] = self.corners(t);
            vol[c] += dot(sub(a, o), cross(sub(b, o), sub(cc, o))) / 6.0;
        }
        Extents { bb, closed, vol }
    }

    /// Nesting of closed components: depth = number of other closed
    /// components whose winding number at a point of this one is 1 (all 0,
    /// with a warning, when that would cost too much).
    fn nesting_depth(
        &self,
        comp: &[u32],
        closed: &[bool],
        bb: &[Aabb],
        warnings: &mut Vec<String>,
    ) -> Vec<usize> {
        let (nt, nc) = (self.triangles.len(), closed.len());
        let mut depth = vec![0usize; nc];
        let closed_ids: Vec<usize> = (0..nc).filter(|&c| closed[c]).collect();
        if closed_ids.len() <= 1 {
            return depth;
        }
        let mut probe = vec![usize::MAX; nc];
        for t in 0..nt {
            let c = comp[t] as usize;
            if probe[c] == usize::MAX {
                probe[c] = t;
            }
        }
        let mut tris_of: Vec<Vec<usize>> = vec![Vec::new(); nc];
        for t in 0..nt {
            if closed[comp[t] as usize] {
                tris_of[comp[t] as usize].push(t);
            }
        }
        let mut work = 0usize;
        for &c in &closed_ids {
            let [a, b, cc] = self.corners(probe[c]);
            let p = [
                (a[0] + b[0] + cc[0]) / 3.0,
                (a[1] + b[1] + cc[1]) / 3.0,
                (a[2] + b[2] + cc[2]) / 3.0,
            ];
            for &d in &closed_ids {
                if d == c || !bb[d].contains(p) {
                    continue;
                }
                work += tris_of[d].len();
                if work > 200_000_000 {
                    warnings.push(
                        "too many closed components to test nesting; all were oriented \
                         with positive volume"
                            .to_string(),
                    );
                    depth.iter_mut().for_each(|d| *d = 0);
                    break;
                }
                let w: f64 = tris_of[d]
                    .par_iter()
                    .map(|&t| solid_angle(self.corners(t), p))
                    .sum::<f64>()
                    / (4.0 * std::f64::consts::PI);
                if w.abs() > 0.5 {
                    depth[c] += 1;
                }
            }
            if work > 200_000_000 {
                break;
            }
        }
        depth
    }
}

/// Breadth-first consistency: the components and the flips that make each
/// consistent; an error when a component is not orientable.
fn consistent_components(a: &Adjacency) -> Result<Components> {
    let nt = a.closed_tri.len();
    let (offs, adj) = (&a.offs, &a.adj);
    let mut comp = vec![u32::MAX; nt];
    let mut flip = vec![false; nt];
    let mut n_comp = 0u32;
    let mut queue = std::collections::VecDeque::new();
    for s in 0..nt {
        if comp[s] != u32::MAX {
            continue;
        }
        comp[s] = n_comp;
        queue.push_back(s);
        while let Some(t) = queue.pop_front() {
            for &(m, same) in &adj[offs[t]..offs[t + 1]] {
                let m = m as usize;
                let want = flip[t] ^ same;
                if comp[m] == u32::MAX {
                    comp[m] = n_comp;
                    flip[m] = want;
                    queue.push_back(m);
                } else if flip[m] != want {
                    return Err(GeomError::InvalidMesh(format!(
                        "the surface is not orientable: triangles {t} and {m} cannot be \
                         given consistent winding"
                    )));
                }
            }
        }
        n_comp += 1;
    }
    Ok(Components {
        comp,
        flip,
        n: n_comp as usize,
    })
}
