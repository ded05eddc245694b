//! Mesh checks and repairs: welding, degenerate-triangle removal, the
//! topology report, orientation, unit conversion and affine transforms.
//!
//! All operations work on [`Mesh`] in place; edge topology comes from
//! the `topology` module.

// Index loops over small fixed arrays and parallel arrays read best as such.
#![allow(clippy::needless_range_loop)]

use crate::error::{GeomError, Result};
use crate::mesh::{Aabb, Mesh, Units};
use crate::topology::{EdgeCounts, EdgeTable, EdgeUse, UnionFind};
use crate::vec3::{cross, dot, norm, solid_angle, sub};
use rayon::prelude::*;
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
fn is_degenerate(mesh: &Mesh, t: usize, min_area: f64) -> bool {
    let [a, b, c] = mesh.triangles[t];
    if a == b || b == c || a == c {
        return true;
    }
    let area = mesh.triangle_area(t);
    !area.is_finite() || area <= min_area
}

/// Order-independent key of a triangle's vertex set.
fn sorted_key(tri: [u32; 3]) -> [u32; 3] {
    let mut k = tri;
    k.sort_unstable();
    k
}

/// Canonical bit pattern of a coordinate (`-0.0` and `0.0` are the same point).
fn coord_bits(x: f64) -> u64 {
    if x == 0.0 {
        0
    } else {
        x.to_bits()
    }
}

impl Mesh {
    /// Merge vertices closer than `tol` (absolute, metres), remap the
    /// triangles and drop vertices no triangle uses.
    ///
    /// Exact duplicates (as in STL triangle soups) are merged first by
    /// sorting bit patterns; the remaining distinct points go into a `kiddo`
    /// k-d tree and every pair within `tol` is joined. Merging is transitive:
    /// a chain of points each within `tol` of the next becomes one vertex,
    /// placed at the member with the smallest original index. `tol <= 0` (or
    /// NaN) merges exact duplicates only; points with non-finite coordinates
    /// are merged only with exact copies.
    ///
    /// Triangles that collapse (two corners merged) are kept; remove them
    /// with [`Mesh::remove_degenerate`]. Returns the number of used vertices
    /// removed by merging (unused vertices dropped are not counted).
    pub fn weld(&mut self, tol: f64) -> usize {
        let n = self.vertices.len();
        if n == 0 {
            return 0;
        }
        // Which vertices are used.
        let mut used = vec![false; n];
        for tri in &self.triangles {
            for &v in tri {
                used[v as usize] = true;
            }
        }
        let n_used_before = used.iter().filter(|&&u| u).count();

        // 1. Exact duplicates. Items carry their coordinates so no step
        // reads vertices at random: partition by the top bits of a hash
        // (stable, so indices ascend within a bucket), then sort each small
        // bucket in parallel and scan its runs of equal coordinates.
        let verts = &self.vertices;
        let hash = |p: &[u64; 3]| -> u64 {
            let mut h: u64 = 0x9E37_79B9_7F4A_7C15;
            for &x in p {
                h = (h ^ x).wrapping_mul(0xFF51_AFD7_ED55_8CCD);
                h ^= h >> 29;
            }
            h
        };
        const BITS: u32 = 12;
        // Every vertex gets an item (an indexed collect is much faster than
        // a filtered one); unused vertices are skipped when scanning.
        let items: Vec<(u64, [u64; 3], u32)> = verts
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                let b = p.map(coord_bits);
                (hash(&b), b, i as u32)
            })
            .collect();
        let mut start = vec![0usize; (1 << BITS) + 1];
        for it in &items {
            start[(it.0 >> (64 - BITS)) as usize + 1] += 1;
        }
        for k in 0..1 << BITS {
            start[k + 1] += start[k];
        }
        let mut part = vec![(0u64, [0u64; 3], 0u32); items.len()];
        {
            let mut fill = start.clone();
            for it in items {
                let k = (it.0 >> (64 - BITS)) as usize;
                part[fill[k]] = it;
                fill[k] += 1;
            }
        }
        let mut buckets: Vec<&mut [(u64, [u64; 3], u32)]> = Vec::with_capacity(1 << BITS);
        let mut rest: &mut [(u64, [u64; 3], u32)] = &mut part;
        for k in 0..1 << BITS {
            let (head, tail) = rest.split_at_mut(start[k + 1] - start[k]);
            buckets.push(head);
            rest = tail;
        }
        // Per bucket: (vertex, representative) of duplicates, and distinct
        // vertices.
        type Found = (Vec<(u32, u32)>, Vec<u32>);
        let found: Vec<Found> = buckets
            .into_par_iter()
            .map(|b| {
                b.sort_unstable();
                let mut dups = Vec::new();
                let mut distinct = Vec::new();
                let mut i = 0;
                while i < b.len() {
                    if !used[b[i].2 as usize] {
                        i += 1;
                        continue;
                    }
                    let mut j = i + 1;
                    while j < b.len() && b[j].0 == b[i].0 && b[j].1 == b[i].1 {
                        if used[b[j].2 as usize] {
                            dups.push((b[j].2, b[i].2));
                        }
                        j += 1;
                    }
                    distinct.push(b[i].2);
                    i = j;
                }
                (dups, distinct)
            })
            .collect();
        drop(part);
        // rep[i]: representative (smallest index among exact copies) of i.
        let mut rep: Vec<u32> = (0..n as u32).collect();
        let mut distinct: Vec<u32> = Vec::new();
        for (dups, d) in &found {
            for &(v, r) in dups {
                rep[v as usize] = r;
            }
            distinct.extend_from_slice(d);
        }
        drop(found);
        distinct.par_sort_unstable();

        // 2. Near duplicates among the distinct points.
        if tol > 0.0 && distinct.len() > 1 {
            let finite: Vec<u32> = distinct
                .iter()
                .copied()
                .filter(|&v| verts[v as usize].iter().all(|x| x.is_finite()))
                .collect();
            let pts: Vec<[f64; 3]> = finite.iter().map(|&v| verts[v as usize]).collect();
            if let Ok(tree) = kiddo::ImmutableKdTree::<f64, 3>::new_from_slice_parallel(&pts) {
                let r2 = tol * tol;
                const CHUNK: usize = 8192;
                let pairs: Vec<(u32, u32)> = (0..pts.len().div_ceil(CHUNK))
                    .into_par_iter()
                    .flat_map_iter(|ci| {
                        let mut scratch = tree.create_scratch::<kiddo::SquaredEuclidean<f64>>();
                        let mut acc = Vec::new();
                        for i in ci * CHUNK..((ci + 1) * CHUNK).min(pts.len()) {
                            tree.query(&pts[i])
                                .within::<kiddo::SquaredEuclidean<f64>>(r2)
                                .unsorted()
                                .without_distances()
                                .with_scratch(&mut scratch)
                                .visit(|r| {
                                    let j = r.item as usize;
                                    if j > i {
                                        acc.push((i as u32, j as u32));
                                    }
                                });
                        }
                        acc
                    })
                    .collect();
                if !pairs.is_empty() {
                    // Union over original vertex indices (smallest root wins).
                    let mut uf = UnionFind::new(n);
                    for (i, j) in pairs {
                        uf.union(finite[i as usize], finite[j as usize]);
                    }
                    for &d in &distinct {
                        let r = uf.find(d);
                        rep[d as usize] = r;
                    }
                    for v in 0..n {
                        if used[v] && rep[v] as usize != v {
                            rep[v] = rep[rep[v] as usize];
                        }
                    }
                }
            }
        }

        // 3. Compact: keep representatives in their original order.
        let mut new_index = vec![u32::MAX; n];
        let mut vertices = Vec::new();
        for v in 0..n {
            if used[v] && rep[v] as usize == v {
                new_index[v] = vertices.len() as u32;
                vertices.push(self.vertices[v]);
            }
        }
        let n_after = vertices.len();
        self.triangles.par_iter_mut().for_each(|tri| {
            for v in tri.iter_mut() {
                *v = new_index[rep[*v as usize] as usize];
            }
        });
        self.vertices = vertices;
        n_used_before - n_after
    }

    /// Remove triangles with a repeated vertex index, non-finite corners or
    /// area `<= min_area` (m^2), and all but the first of triangles over the
    /// same three vertices (in any order or orientation). Vertices are kept.
    /// Returns the number of triangles removed.
    pub fn remove_degenerate(&mut self, min_area: f64) -> usize {
        let n = self.triangles.len();
        let mut keep: Vec<bool> = (0..n)
            .into_par_iter()
            .map(|t| !is_degenerate(self, t, min_area))
            .collect();
        let mut keys: Vec<([u32; 3], u32)> = (0..n)
            .filter(|&t| keep[t])
            .map(|t| (sorted_key(self.triangles[t]), t as u32))
            .collect();
        keys.par_sort_unstable();
        for w in keys.windows(2) {
            if w[0].0 == w[1].0 {
                keep[w[1].1 as usize] = false;
            }
        }
        self.retain_triangles(&keep)
    }

    /// Keep triangles with `keep[t]`; returns the number removed.
    fn retain_triangles(&mut self, keep: &[bool]) -> usize {
        let before = self.triangles.len();
        let has_groups = self.group.len() == before;
        let mut w = 0;
        for t in 0..before {
            if keep[t] {
                self.triangles[w] = self.triangles[t];
                if has_groups {
                    self.group[w] = self.group[t];
                }
                w += 1;
            }
        }
        self.triangles.truncate(w);
        if has_groups {
            self.group.truncate(w);
        }
        before - w
    }

    /// Topology and size report: edge usage, closedness, orientation,
    /// volume, element-size statistics and connected components.
    pub fn check(&self) -> MeshReport {
        let nt = self.triangles.len();
        let mut warnings = Vec::new();
        let edges = EdgeTable::new(&self.triangles);
        let EdgeCounts {
            boundary,
            non_manifold,
            inconsistent,
        } = edges.counts(&self.triangles);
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
        let closed = nt > 0 && boundary == 0 && non_manifold == 0;
        let consistently_oriented = inconsistent == 0;
        let volume = self.volume();
        let outward = closed && consistently_oriented && volume > 0.0;
        if nt == 0 {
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
        if closed && consistently_oriented && volume <= 0.0 {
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
        let unused = {
            let mut used = vec![false; self.vertices.len()];
            for tri in &self.triangles {
                for &v in tri {
                    if let Some(u) = used.get_mut(v as usize) {
                        *u = true;
                    }
                }
            }
            used.iter().filter(|&&u| !u).count()
        };
        if unused > 0 {
            warnings.push(format!("{unused} vertices are not used by any triangle"));
        }
        MeshReport {
            n_vertices: self.vertices.len(),
            n_triangles: nt,
            n_groups: self.group_names.len(),
            n_degenerate,
            boundary_edges: boundary,
            non_manifold_edges: non_manifold,
            closed,
            consistently_oriented,
            outward,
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
            warnings,
        }
    }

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
        let edges = EdgeTable::new(&self.triangles);
        // Adjacency through manifold edges, CSR: (neighbour, same direction).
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
        drop(edges);
        // Breadth-first consistency.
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
        drop(adj);
        for t in 0..nt {
            if flip[t] {
                self.triangles[t].swap(1, 2);
            }
        }
        // Per-component volume (about the component's bbox centre) and closedness.
        let nc = n_comp as usize;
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
        // Nesting of closed components: depth = number of other closed
        // components whose winding number at a point of this one is 1.
        let mut depth = vec![0usize; nc];
        let closed_ids: Vec<usize> = (0..nc).filter(|&c| closed[c]).collect();
        let mut report = OrientReport {
            components: nc,
            ..Default::default()
        };
        if closed_ids.len() > 1 {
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
                        report.warnings.push(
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
        }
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

    /// Multiply every coordinate by `s`. A negative `s` mirrors the mesh;
    /// the winding is then reversed so that normals keep pointing outwards.
    pub fn scale(&mut self, s: f64) {
        self.vertices.par_iter_mut().for_each(|p| {
            for x in p.iter_mut() {
                *x *= s;
            }
        });
        if s < 0.0 {
            self.flip_all();
        }
    }

    /// Apply `p -> m p + t` to every vertex (`m` row-major). When `det m < 0`
    /// (a reflection) every triangle's winding is reversed so normals stay
    /// outward.
    pub fn transform(&mut self, m: [[f64; 3]; 3], t: [f64; 3]) {
        self.vertices.par_iter_mut().for_each(|p| {
            let q = *p;
            for (r, x) in p.iter_mut().enumerate() {
                *x = m[r][0] * q[0] + m[r][1] * q[1] + m[r][2] * q[2] + t[r];
            }
        });
        let det = dot(m[0], cross(m[1], m[2]));
        if det < 0.0 {
            self.flip_all();
        }
    }

    /// Convert coordinates given in `units` to metres.
    pub fn convert_units(&mut self, units: Units) {
        let s = units.to_metres();
        if s != 1.0 {
            self.scale(s);
        }
    }

    /// Reverse the winding of every triangle.
    pub fn flip_all(&mut self) {
        self.triangles.par_iter_mut().for_each(|tri| tri.swap(1, 2));
    }
}
