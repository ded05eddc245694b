//! The binary bounding volume hierarchy: oriented child boxes in f32,
//! built by binned SAH over triangle centroids (leaves of at most
//! [`LEAF`] triangles).

use crate::mesh::Aabb;
use crate::vec3::{add, cross, dot, norm, scale, sub};
use rayon::prelude::*;

/// Leaf size of the hierarchy.
pub(super) const LEAF: usize = 4;
/// Depth beyond which the builder splits at the median (keeps the
/// traversal stack bounded).
const MEDIAN_DEPTH: usize = 40;
/// Traversal stack size (depth is at most `MEDIAN_DEPTH + log2(n)`).
pub(super) const STACK: usize = 96;

/// A BVH node with the bounding boxes of both children. `count[i] > 0`:
/// child `i` is a leaf of `count[i]` triangles from slot `child[i]`;
/// `count[i] == 0`: child `i` is node `child[i]` (or nothing when
/// `child[i] == u32::MAX`).
///
/// Child bounds are oriented boxes: centre `c`, orthonormal axes `u`, `v`
/// (third axis `u x v`) and half-extents `e`. For a patch of similar
/// normals the third axis is the mean normal, so the box is as thin as the
/// patch is curved: the distance bound is then tight on both sides of a
/// smooth surface, where axis-aligned boxes (loose by their size) made a
/// query visit every leaf within a box size of the closest distance. For
/// patches of mixed normals the axes are the coordinate axes. Stored in f32
/// (half the memory traffic), extents padded so the bounds stay
/// conservative.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Node {
    /// `c[k][i]`: coordinate `k` of child `i`'s centre (pairs of children
    /// side by side, so both bounds are computed in two-wide vector code).
    pub(super) c: [[f32; 2]; 3],
    pub(super) u: [[f32; 2]; 3],
    pub(super) v: [[f32; 2]; 3],
    pub(super) w: [[f32; 2]; 3],
    pub(super) e: [[f32; 2]; 3],
    pub(super) child: [u32; 2],
    pub(super) count: [u32; 2],
}

/// An oriented box in f64 (build side).
#[derive(Clone, Copy)]
pub(super) struct Obb {
    c: [f32; 3],
    u: [f32; 3],
    v: [f32; 3],
    e: [f32; 3],
}

impl Obb {
    /// The empty box (about 1e30 m from every point; finite so that the
    /// bound arithmetic produces no NaN).
    const EMPTY: Obb = Obb {
        c: [1e30; 3],
        u: [1.0, 0.0, 0.0],
        v: [0.0, 1.0, 0.0],
        e: [0.0; 3],
    };
}

/// Smallest f32 not below `x` (for `x >= 0`).
pub(super) fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 >= x {
        f
    } else {
        f32::from_bits(f.to_bits() + 1)
    }
}

#[inline(always)]
fn widen(a: [f32; 3]) -> [f64; 3] {
    [a[0] as f64, a[1] as f64, a[2] as f64]
}

impl Node {
    /// Axis `a` (`[[f32; 2]; 3]`) of child `i` as a vector.
    pub(super) fn col(a: &[[f32; 2]; 3], i: usize) -> [f64; 3] {
        [a[0][i] as f64, a[1][i] as f64, a[2][i] as f64]
    }
    /// Axis-aligned box of child `i` (from its oriented box).
    pub(super) fn aabb(&self, i: usize) -> ([f64; 3], [f64; 3]) {
        let (u, v, w) = (
            Self::col(&self.u, i),
            Self::col(&self.v, i),
            Self::col(&self.w, i),
        );
        let e = Self::col(&self.e, i);
        let m = Self::col(&self.c, i);
        let r = [0, 1, 2].map(|k| u[k].abs() * e[0] + v[k].abs() * e[1] + w[k].abs() * e[2]);
        (sub(m, r), add(m, r))
    }
    /// Store child `i`.
    fn set(&mut self, i: usize, b: Obb, child: u32, count: u32) {
        let w = cross(widen(b.u), widen(b.v)).map(|x| x as f32);
        for k in 0..3 {
            self.c[k][i] = b.c[k];
            self.u[k][i] = b.u[k];
            self.v[k][i] = b.v[k];
            self.w[k][i] = w[k];
            self.e[k][i] = b.e[k];
        }
        self.child[i] = child;
        self.count[i] = count;
    }
}

/// Half-extents of `corners` of triangles `idx` about centre `c` along
/// `axes` (f64 math on the f32 values that will be stored).
fn extents(corners: &[[[f64; 3]; 3]], idx: &[u32], c: [f64; 3], axes: [[f64; 3]; 3]) -> [f64; 3] {
    let mut e = [0.0f64; 3];
    for &i in idx {
        for q in corners[i as usize] {
            let d = sub(q, c);
            for k in 0..3 {
                e[k] = fmax(e[k], dot(d, axes[k]).abs());
            }
        }
    }
    e
}

/// Oriented box of triangles `idx`: the thinner of the mean-normal frame
/// (tangent axes along the principal directions of the corners) and the
/// coordinate frame.
fn obb_of(corners: &[[[f64; 3]; 3]], idx: &[u32]) -> Obb {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut nsum = [0.0; 3];
    for &i in idx {
        let t = corners[i as usize];
        nsum = add(nsum, cross(sub(t[1], t[0]), sub(t[2], t[0])));
        for q in t {
            for k in 0..3 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
    }
    let centre = scale(add(lo, hi), 0.5).map(|x| x as f32);
    let cw = widen(centre);
    let mut frames: Vec<[[f32; 3]; 2]> = vec![[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]];
    let ln = norm(nsum);
    if ln > 0.0 && ln.is_finite() {
        let w = scale(nsum, 1.0 / ln);
        // Any tangent basis, then rotate to the principal directions.
        let t1 = if w[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let t1 = {
            let t = sub(t1, scale(w, dot(t1, w)));
            scale(t, 1.0 / norm(t))
        };
        let t2 = cross(w, t1);
        let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
        for &i in idx {
            for q in corners[i as usize] {
                let d = sub(q, cw);
                let (x, y) = (dot(d, t1), dot(d, t2));
                sxx += x * x;
                syy += y * y;
                sxy += x * y;
            }
        }
        let th = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        let (s, c) = th.sin_cos();
        let u = add(scale(t1, c), scale(t2, s));
        let v = cross(w, u);
        frames.push([u.map(|x| x as f32), v.map(|x| x as f32)]);
    }
    let mut best = Obb::EMPTY;
    let mut best_vol = f64::INFINITY;
    for [u, v] in frames {
        let (uw, vw) = (widen(u), widen(v));
        let axes = [uw, vw, cross(uw, vw)];
        let e = extents(corners, idx, cw, axes);
        // Pad for the f32 rounding of the query-side arithmetic.
        let pad = 1e-6 * (norm(cw) + e[0] + e[1] + e[2]);
        let e = e.map(|x| x + pad);
        let vol = e[0] * e[1] * e[2];
        if vol < best_vol {
            best_vol = vol;
            best = Obb {
                c: centre,
                u,
                v,
                e: e.map(f32_up),
            };
        }
    }
    best
}

struct Builder<'a> {
    corners: &'a [[[f64; 3]; 3]],
    cen: &'a [[f64; 3]],
    lo: &'a [[f64; 3]],
    hi: &'a [[f64; 3]],
    idx: Vec<u32>,
    nodes: Vec<Node>,
}

fn half_area(lo: [f64; 3], hi: [f64; 3]) -> f64 {
    let d = sub(hi, lo);
    if d[0] < 0.0 {
        return 0.0;
    }
    d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
}

impl Builder<'_> {
    /// Split `idx[s..e]` (more than `LEAF` triangles) in two; returns the
    /// split position.
    fn split(&mut self, s: usize, e: usize, depth: usize) -> usize {
        let cen = self.cen;
        let idx = &mut self.idx[s..e];
        let mut clo = [f64::INFINITY; 3];
        let mut chi = [f64::NEG_INFINITY; 3];
        for &i in idx.iter() {
            for k in 0..3 {
                clo[k] = clo[k].min(cen[i as usize][k]);
                chi[k] = chi[k].max(cen[i as usize][k]);
            }
        }
        let ext = sub(chi, clo);
        let axis = if ext[0] >= ext[1] && ext[0] >= ext[2] {
            0
        } else if ext[1] >= ext[2] {
            1
        } else {
            2
        };
        let n = idx.len();
        let median = |idx: &mut [u32]| {
            let m = n / 2;
            idx.select_nth_unstable_by(m, |&a, &b| {
                cen[a as usize][axis].total_cmp(&cen[b as usize][axis])
            });
            m
        };
        if ext[axis].is_nan() || ext[axis] <= 0.0 || depth >= MEDIAN_DEPTH {
            return s + median(idx);
        }
        // Binned SAH.
        const NB: usize = 16;
        let mut bcount = [0usize; NB];
        let mut blo = [[f64::INFINITY; 3]; NB];
        let mut bhi = [[f64::NEG_INFINITY; 3]; NB];
        let k = NB as f64 / ext[axis];
        let bin =
            |i: u32| -> usize { (((cen[i as usize][axis] - clo[axis]) * k) as usize).min(NB - 1) };
        for &i in idx.iter() {
            let b = bin(i);
            bcount[b] += 1;
            for d in 0..3 {
                blo[b][d] = blo[b][d].min(self.lo[i as usize][d]);
                bhi[b][d] = bhi[b][d].max(self.hi[i as usize][d]);
            }
        }
        // Sweep from the right.
        let mut rcost = [0.0f64; NB];
        let mut rl = [f64::INFINITY; 3];
        let mut rh = [f64::NEG_INFINITY; 3];
        let mut rc = 0;
        for b in (1..NB).rev() {
            rc += bcount[b];
            for d in 0..3 {
                rl[d] = rl[d].min(blo[b][d]);
                rh[d] = rh[d].max(bhi[b][d]);
            }
            rcost[b] = rc as f64 * half_area(rl, rh);
        }
        let mut best = (f64::INFINITY, 0usize);
        let mut ll = [f64::INFINITY; 3];
        let mut lh = [f64::NEG_INFINITY; 3];
        let mut lc = 0;
        for b in 0..NB - 1 {
            lc += bcount[b];
            for d in 0..3 {
                ll[d] = ll[d].min(blo[b][d]);
                lh[d] = lh[d].max(bhi[b][d]);
            }
            if lc == 0 || lc == n {
                continue;
            }
            let cost = lc as f64 * half_area(ll, lh) + rcost[b + 1];
            if cost < best.0 {
                best = (cost, b);
            }
        }
        if !best.0.is_finite() {
            return s + median(idx);
        }
        let split_bin = best.1;
        let mut m = 0;
        for j in 0..n {
            if bin(idx[j]) <= split_bin {
                idx.swap(j, m);
                m += 1;
            }
        }
        if m == 0 || m == n {
            return s + median(idx);
        }
        s + m
    }

    /// Build the node over `idx[s..e]` (more than `LEAF` triangles, or the
    /// root); returns its index.
    fn build(&mut self, s: usize, e: usize, depth: usize) -> u32 {
        let me = self.nodes.len();
        let mut node = Node {
            c: [[0.0; 2]; 3],
            u: [[0.0; 2]; 3],
            v: [[0.0; 2]; 3],
            w: [[0.0; 2]; 3],
            e: [[0.0; 2]; 3],
            child: [u32::MAX; 2],
            count: [0; 2],
        };
        node.set(0, Obb::EMPTY, u32::MAX, 0);
        node.set(1, Obb::EMPTY, u32::MAX, 0);
        self.nodes.push(node);
        let ranges = if e - s <= LEAF {
            [(s, e), (e, e)]
        } else {
            let m = self.split(s, e, depth);
            [(s, m), (m, e)]
        };
        for (c, &(a, b)) in ranges.iter().enumerate() {
            if a == b {
                continue;
            }
            let bound = obb_of(self.corners, &self.idx[a..b]);
            let (child, count) = if b - a <= LEAF {
                (a as u32, (b - a) as u32)
            } else {
                (self.build(a, b, depth + 1), 0)
            };
            self.nodes[me].set(c, bound, child, count);
        }
        me as u32
    }
}

/// `max` without NaN handling (a single `maxsd`); the traversal never
/// sees NaN (coordinates are checked finite on build).
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Build the hierarchy over triangles with `corners`: the triangle of each
/// slot (leaves hold ranges of slots) and the nodes, root first.
pub(super) fn build(corners: &[[[f64; 3]; 3]]) -> (Vec<u32>, Vec<Node>) {
    let nt = corners.len();
    let cen: Vec<[f64; 3]> = corners
        .par_iter()
        .map(|c| scale(add(add(c[0], c[1]), c[2]), 1.0 / 3.0))
        .collect();
    let (lo, hi): (Vec<[f64; 3]>, Vec<[f64; 3]>) = corners
        .par_iter()
        .map(|c| {
            let mut b = Aabb::empty();
            c.iter().for_each(|&p| b.grow(p));
            (b.min, b.max)
        })
        .unzip();
    let mut b = Builder {
        corners,
        cen: &cen,
        lo: &lo,
        hi: &hi,
        idx: (0..nt as u32).collect(),
        nodes: Vec::with_capacity(2 * nt / LEAF + 1),
    };
    b.build(0, nt, 0);
    let Builder { idx, nodes, .. } = b;
    (idx, nodes)
}
