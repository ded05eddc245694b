//! Clustered elements on curved regions without a chart (spheres, heads,
//! free-form meshes).
//!
//! Triangles are first cut by longest-edge bisection into pieces whose
//! edges are at most `PIECE * size` (each piece keeps its triangle's normal
//! and half its parent's area, so area and first moment are those of the
//! mesh). The pieces of a region are then grouped into `round(A / size^2)`
//! clusters by Lloyd's algorithm (a centroidal Voronoi partition of the
//! surface): each piece goes to the seed that minimises
//! `|c - x|^2 + size^2 |n - n_seed|^2`, each seed moves to its cluster's
//! area-weighted centroid and mean normal. The normal term keeps clusters
//! from folding over a strongly curved part. Clusters beyond the size
//! limits are split in two along their principal axis; clusters below
//! `AREA_MIN size^2` are merged into a nearby cluster.

use super::patch::{merge_small, Patch};
use super::regions::Tri;
use crate::vec3::{add, dot, norm, scale, sub};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rayon::prelude::*;
use std::num::NonZeroUsize;

/// Longest piece edge, in element sizes.
pub(super) const PIECE: f64 = 0.5;
/// Lloyd iterations (it stops earlier when no piece changes cluster);
/// the area spread hardly narrows after 10.
const ITERATIONS: usize = 12;
/// Seeds a piece compares.
const CANDIDATES: usize = 6;

/// A piece of a triangle.
#[derive(Debug, Clone, Copy)]
struct Piece {
    c: [f64; 3],
    n: [f64; 3],
    a: f64,
    v: [[f64; 3]; 3],
}

/// Upper bound on the pieces of a triangle for piece edge `f`.
pub(super) fn piece_estimate(t: &Tri, f: f64) -> f64 {
    1.0 + 8.0 * t.area / (f * f) + 4.0 * t.longest_edge() / f
}

/// Longest-edge bisection of `t` until no edge exceeds `f`.
fn refine(t: &Tri, f: f64, out: &mut Vec<Piece>) {
    let mut stack = vec![(t.v, t.area)];
    while let Some((v, a)) = stack.pop() {
        let len = |k: usize| norm(sub(v[(k + 1) % 3], v[k]));
        let k = (0..3)
            .max_by(|&x, &y| len(x).total_cmp(&len(y)))
            .unwrap_or(0);
        if len(k) <= f {
            let c = [0, 1, 2].map(|i| (v[0][i] + v[1][i] + v[2][i]) / 3.0);
            out.push(Piece { c, n: t.n, a, v });
            continue;
        }
        // Rotate so that the split edge is (p, q): children (p, m, r) and
        // (m, q, r) keep the winding.
        let (p, q, r) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
        let m = scale(add(p, q), 0.5);
        stack.push(([m, q, r], 0.5 * a));
        stack.push(([p, m, r], 0.5 * a));
    }
}

/// Elements of a region without a chart.
pub(super) fn patches(tris: &[Tri], region: &[u32], size: f64) -> Vec<Patch> {
    let pieces: Vec<Piece> = region
        .par_iter()
        .flat_map_iter(|&t| {
            let mut out = Vec::new();
            refine(&tris[t as usize], PIECE * size, &mut out);
            out
        })
        .collect();
    let area: f64 = pieces.iter().map(|p| p.a).sum();
    let k = ((area / (size * size)).round() as usize).clamp(1, pieces.len());
    let mut labels = lloyd(&pieces, initial_labels(&pieces, k), size);
    split_oversized(&pieces, &mut labels, size);
    let patches = build(&pieces, &labels);
    let centres: Vec<[f64; 3]> = patches.iter().map(|p| p.centroid()).collect();
    if centres.len() < 2 {
        return patches;
    }
    let Ok(tree) = ImmutableKdTree::<f64, 3>::new_from_slice(&centres) else {
        return patches;
    };
    let near = NonZeroUsize::new(CANDIDATES.min(centres.len())).expect("at least one");
    let neighbours = |i: usize| -> Vec<Vec<usize>> {
        let found = tree
            .query(&centres[i])
            .nearest_n::<SquaredEuclidean<f64>>(near)
            .execute();
        vec![found
            .iter()
            .map(|r| r.item as usize)
            .filter(|&j| j != i)
            .collect()]
    };
    merge_small(patches, size, neighbours)
}

/// Initial clusters: the pieces in Morton order of their centroids, cut
/// into `k` runs of equal area.
fn initial_labels(pieces: &[Piece], k: usize) -> Vec<u32> {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in pieces {
        for d in 0..3 {
            lo[d] = lo[d].min(p.c[d]);
            hi[d] = hi[d].max(p.c[d]);
        }
    }
    let ext = (0..3).map(|d| hi[d] - lo[d]).fold(0.0, f64::max);
    let q = |x: f64, d: usize| ((x - lo[d]) / ext.max(f64::MIN_POSITIVE) * 2097151.0) as u64;
    let morton = |c: [f64; 3]| {
        let mut code = 0u64;
        let idx = [q(c[0], 0), q(c[1], 1), q(c[2], 2)];
        for bit in 0..21 {
            for (d, &i) in idx.iter().enumerate() {
                code |= ((i >> bit) & 1) << (3 * bit + d);
            }
        }
        code
    };
    let mut order: Vec<(u64, u32)> = pieces
        .iter()
        .enumerate()
        .map(|(i, p)| (morton(p.c), i as u32))
        .collect();
    order.par_sort_unstable();
    let total: f64 = pieces.iter().map(|p| p.a).sum();
    let mut labels = vec![0u32; pieces.len()];
    let mut acc = 0.0;
    for &(_, i) in &order {
        let a = pieces[i as usize].a;
        let at = (acc + 0.5 * a) / total * k as f64;
        labels[i as usize] = (at as usize).min(k - 1) as u32;
        acc += a;
    }
    labels
}

/// Area-weighted centroids and normalised mean normals of the clusters.
fn seeds(pieces: &[Piece], labels: &[u32]) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let k = labels.iter().copied().max().map_or(0, |m| m as usize + 1);
    let mut sum = vec![(0.0, [0.0; 3], [0.0; 3]); k];
    for (p, &l) in pieces.iter().zip(labels) {
        let s = &mut sum[l as usize];
        s.0 += p.a;
        s.1 = add(s.1, scale(p.c, p.a));
        s.2 = add(s.2, scale(p.n, p.a));
    }
    sum.iter()
        .filter(|s| s.0 > 0.0)
        .map(|s| {
            (
                scale(s.1, 1.0 / s.0),
                scale(s.2, 1.0 / norm(s.2).max(1e-300)),
            )
        })
        .unzip()
}

/// Lloyd iterations from `labels`; returns compact labels (no empty
/// cluster).
fn lloyd(pieces: &[Piece], mut labels: Vec<u32>, size: f64) -> Vec<u32> {
    let w = size * size;
    for _ in 0..ITERATIONS {
        let (x, n) = seeds(pieces, &labels);
        if x.len() < 2 {
            return vec![0; pieces.len()];
        }
        let Ok(tree) = ImmutableKdTree::<f64, 3>::new_from_slice(&x) else {
            break;
        };
        let near = NonZeroUsize::new(CANDIDATES.min(x.len())).expect("at least one");
        let next: Vec<u32> = pieces
            .par_iter()
            .map(|p| {
                let found = tree
                    .query(&p.c)
                    .nearest_n::<SquaredEuclidean<f64>>(near)
                    .execute();
                let cost = |j: usize| {
                    let dn = sub(p.n, n[j]);
                    let dx = sub(p.c, x[j]);
                    dot(dx, dx) + w * dot(dn, dn)
                };
                found
                    .iter()
                    .map(|r| r.item as usize)
                    .min_by(|&a, &b| cost(a).total_cmp(&cost(b)).then(a.cmp(&b)))
                    .unwrap_or(0) as u32
            })
            .collect();
        let changed = next != labels;
        labels = next;
        if !changed {
            break;
        }
    }
    compact(&mut labels);
    labels
}

/// Renumber labels `0..k` in order of first appearance.
fn compact(labels: &mut [u32]) {
    let k = labels.iter().copied().max().map_or(0, |m| m as usize + 1);
    let mut map = vec![u32::MAX; k];
    let mut next = 0;
    for l in labels.iter_mut() {
        if map[*l as usize] == u32::MAX {
            map[*l as usize] = next;
            next += 1;
        }
        *l = map[*l as usize];
    }
}

fn build(pieces: &[Piece], labels: &[u32]) -> Vec<Patch> {
    let k = labels.iter().copied().max().map_or(0, |m| m as usize + 1);
    let mut out = vec![Patch::default(); k];
    for (p, &l) in pieces.iter().zip(labels) {
        let patch = &mut out[l as usize];
        patch.add(p.a, p.c, p.n);
        patch.corners.extend_from_slice(&p.v);
    }
    out
}

/// Split clusters beyond the size limits (area, radius, flatness) in two
/// until they fit or are a single piece.
fn split_oversized(pieces: &[Piece], labels: &mut [u32], size: f64) {
    let mut members: Vec<Vec<u32>> = Vec::new();
    for (i, &l) in labels.iter().enumerate() {
        if l as usize >= members.len() {
            members.resize(l as usize + 1, Vec::new());
        }
        members[l as usize].push(i as u32);
    }
    let mut work: Vec<usize> = (0..members.len()).collect();
    while let Some(c) = work.pop() {
        let m = &members[c];
        if m.len() < 2 {
            continue;
        }
        let mut p = Patch::default();
        for &i in m {
            let pc = &pieces[i as usize];
            p.add(pc.a, pc.c, pc.n);
            p.corners.extend_from_slice(&pc.v);
        }
        if p.fits(size) {
            continue;
        }
        let (a, b) = bisect(pieces, m, &p);
        if a.is_empty() || b.is_empty() {
            continue;
        }
        members[c] = a;
        members.push(b);
        work.push(c);
        work.push(members.len() - 1);
    }
    for (l, m) in members.iter().enumerate() {
        for &i in m {
            labels[i as usize] = l as u32;
        }
    }
}

/// Two halves of equal area along the principal axis of the pieces'
/// centroids (normals included, so a fold splits at its crest).
fn bisect(pieces: &[Piece], m: &[u32], p: &Patch) -> (Vec<u32>, Vec<u32>) {
    let c = p.centroid();
    let nbar = scale(p.nsum, 1.0 / p.area);
    let r = p.radius().max(f64::MIN_POSITIVE);
    let mut cov = Matrix3::<f64>::zeros();
    for &i in m {
        let pc = &pieces[i as usize];
        let d = Vector3::from(sub(pc.c, c));
        let dn = Vector3::from(sub(pc.n, nbar)) * r;
        let v = d + dn;
        cov += v * v.transpose() * pc.a;
    }
    let e = SymmetricEigen::new(cov);
    let axis = e.eigenvectors.column(e.eigenvalues.imax()).into_owned();
    let key = |i: u32| {
        let pc = &pieces[i as usize];
        let v = Vector3::from(sub(pc.c, c)) + Vector3::from(sub(pc.n, nbar)) * r;
        v.dot(&axis)
    };
    let mut order: Vec<u32> = m.to_vec();
    order.sort_by(|&x, &y| key(x).total_cmp(&key(y)).then(x.cmp(&y)));
    let mut acc = 0.0;
    let half = 0.5 * p.area;
    let cut = order
        .iter()
        .position(|&i| {
            acc += pieces[i as usize].a;
            acc >= half
        })
        .map_or(order.len() / 2, |k| k.max(1).min(order.len() - 1));
    let b = order.split_off(cut);
    (order, b)
}
