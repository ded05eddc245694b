//! Welding (merging coincident vertices) and the removal of degenerate and
//! repeated triangles.

use super::is_degenerate;
use crate::mesh::Mesh;
use crate::topology::UnionFind;
use rayon::prelude::*;

/// An item of the exact-duplicate search: the hash of a vertex's
/// coordinate bits, the bits, and the vertex.
type Item = (u64, [u64; 3], u32);

/// Hash bits that choose an item's bucket.
const BITS: u32 = 12;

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
        // 1. Exact duplicates.
        let (mut rep, distinct) = exact_duplicates(&self.vertices, &used);
        // 2. Near duplicates among the distinct points.
        if tol > 0.0 && distinct.len() > 1 {
            merge_near(&self.vertices, &used, tol, &distinct, &mut rep);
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

/// Exact duplicates among the used vertices: the representative of every
/// vertex (the smallest index among its exact copies; itself when it has
/// none or is unused) and the distinct used vertices, ascending.
///
/// Items carry their coordinates so no step reads vertices at random:
/// partition by the top bits of a hash (stable, so indices ascend within a
/// bucket), then sort each small bucket in parallel and scan its runs of
/// equal coordinates.
fn exact_duplicates(verts: &[[f64; 3]], used: &[bool]) -> (Vec<u32>, Vec<u32>) {
    let n = verts.len();
    let (mut part, start) = hash_buckets(verts);
    let mut buckets: Vec<&mut [Item]> = Vec::with_capacity(1 << BITS);
    let mut rest: &mut [Item] = &mut part;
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
        .map(|b| scan_bucket(b, used))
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
    (rep, distinct)
}

/// An item per vertex, partitioned by the top [`BITS`] bits of its hash
/// (stable), and the start of each bucket (one more entry at the end).
fn hash_buckets(verts: &[[f64; 3]]) -> (Vec<Item>, Vec<usize>) {
    let hash = |p: &[u64; 3]| -> u64 {
        let mut h: u64 = 0x9E37_79B9_7F4A_7C15;
        for &x in p {
            h = (h ^ x).wrapping_mul(0xFF51_AFD7_ED55_8CCD);
            h ^= h >> 29;
        }
        h
    };
    // Every vertex gets an item (an indexed collect is much faster than
    // a filtered one); unused vertices are skipped when scanning.
    let items: Vec<Item> = verts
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
    let mut fill = start.clone();
    for it in items {
        let k = (it.0 >> (64 - BITS)) as usize;
        part[fill[k]] = it;
        fill[k] += 1;
    }
    (part, start)
}

/// Sort a bucket and scan its runs of equal coordinates: the (vertex,
/// representative) pairs of duplicates and the distinct vertices (unused
/// vertices are passed over).
fn scan_bucket(b: &mut [Item], used: &[bool]) -> (Vec<(u32, u32)>, Vec<u32>) {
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
}

/// Join the `distinct` vertices within `tol` of each other (transitively,
/// through a `kiddo` k-d tree), updating the representatives `rep` of all
/// used vertices; points with non-finite coordinates are left alone.
fn merge_near(verts: &[[f64; 3]], used: &[bool], tol: f64, distinct: &[u32], rep: &mut [u32]) {
    let n = verts.len();
    let finite: Vec<u32> = distinct
        .iter()
        .copied()
        .filter(|&v| verts[v as usize].iter().all(|x| x.is_finite()))
        .collect();
    let pts: Vec<[f64; 3]> = finite.iter().map(|&v| verts[v as usize]).collect();
    let Some(pairs) = pairs_within(&pts, tol * tol) else {
        return;
    };
    if !pairs.is_empty() {
        // Union over original vertex indices (smallest root wins).
        let mut uf = UnionFind::new(n);
        for (i, j) in pairs {
            uf.union(finite[i as usize], finite[j as usize]);
        }
        for &d in distinct {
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

/// Index pairs `(i, j)`, `i < j`, of points within squared distance `r2`;
/// `None` when the k-d tree cannot be built.
fn pairs_within(pts: &[[f64; 3]], r2: f64) -> Option<Vec<(u32, u32)>> {
    let tree = kiddo::ImmutableKdTree::<f64, 3>::new_from_slice_parallel(pts).ok()?;
    const CHUNK: usize = 8192;
    let pairs = (0..pts.len().div_ceil(CHUNK))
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
    Some(pairs)
}
