//! Signed distance of a tank (negative inside).
//!
//! [`MeshSdf`] answers distance, closest-point, inside/outside, winding
//! number and vertical ray queries against a triangle mesh through a
//! bounding volume hierarchy (binned SAH, leaves of at most 4 triangles,
//! flattened nodes that hold the boxes of both children; closest-point
//! queries walk a copy collapsed to four-wide nodes with f32 bounds).
//!
//! The sign comes from angle-weighted pseudo-normals (Baerentzen & Aanaes
//! 2005) when the mesh is closed and consistently oriented, which is exact
//! for any point; otherwise from the generalised winding number (Jacobson
//! et al. 2013), evaluated hierarchically with a second-order far-field
//! expansion per BVH node (Barill et al. 2018; accurate to a few 1e-2,
//! ample to tell 1 from 0).

// Index loops over small fixed arrays and parallel arrays read best as such.
#![allow(clippy::needless_range_loop)]

use crate::error::{GeomError, Result};
use crate::mesh::{Aabb, Mesh};
use crate::topology::{EdgeCounts, EdgeTable};
use crate::vec3::{add, cross, dot, norm, scale, solid_angle, sub};
use rayon::prelude::*;

/// A signed distance field: negative inside the tank (the fluid region).
pub trait Sdf: Sync {
    /// Signed distance of `p` (m).
    fn signed_distance(&self, p: [f64; 3]) -> f64;

    /// Signed distances of many points, evaluated in parallel (rayon).
    fn signed_distance_batch(&self, pts: &[[f64; 3]]) -> Vec<f64> {
        pts.par_iter().map(|&p| self.signed_distance(p)).collect()
    }
}

/// Closest point on segment `a + s d`, `s` in [0, 1], to `p`.
#[inline]
fn closest_on_segment(p: [f64; 3], a: [f64; 3], d: [f64; 3]) -> [f64; 3] {
    let dd = dot(d, d);
    let s = if dd > 0.0 {
        (dot(sub(p, a), d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    add(a, scale(d, s))
}

/// Feature of a triangle on which a closest point lies.
const FACE: u8 = 0;
const VERT_A: u8 = 1;
const VERT_B: u8 = 2;
const VERT_C: u8 = 3;
const EDGE_AB: u8 = 4;
const EDGE_BC: u8 = 5;
const EDGE_CA: u8 = 6;

/// Closest point on triangle `(a, a + ab, a + ac)` to `p` (Ericson,
/// Real-Time Collision Detection, 5.1.5), with the feature it lies on.
/// Degenerate triangles fall back to their edges.
#[inline(always)]
fn closest_on_triangle(p: [f64; 3], a: [f64; 3], ab: [f64; 3], ac: [f64; 3]) -> ([f64; 3], u8) {
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, VERT_A);
    }
    let bp = sub(ap, ab);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (add(a, ab), VERT_B);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let den = d1 - d3;
        let v = if den > 0.0 { d1 / den } else { 0.0 };
        return (add(a, scale(ab, v)), EDGE_AB);
    }
    let cp = sub(ap, ac);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (add(a, ac), VERT_C);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let den = d2 - d6;
        let w = if den > 0.0 { d2 / den } else { 0.0 };
        return (add(a, scale(ac, w)), EDGE_CA);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let den = (d4 - d3) + (d5 - d6);
        let w = if den > 0.0 { (d4 - d3) / den } else { 0.0 };
        let b = add(a, ab);
        return (add(b, scale(sub(ac, ab), w)), EDGE_BC);
    }
    let sum = va + vb + vc;
    if sum > 0.0 && sum.is_finite() {
        let inv = 1.0 / sum;
        let v = vb * inv;
        let w = vc * inv;
        return (add(a, add(scale(ab, v), scale(ac, w))), FACE);
    }
    degenerate_closest(p, a, ab, ac)
}

/// Closest point on a degenerate (zero-area) triangle: the best of its edges.
#[cold]
fn degenerate_closest(p: [f64; 3], a: [f64; 3], ab: [f64; 3], ac: [f64; 3]) -> ([f64; 3], u8) {
    let b = add(a, ab);
    let cands = [
        (closest_on_segment(p, a, ab), EDGE_AB),
        (closest_on_segment(p, b, sub(ac, ab)), EDGE_BC),
        (closest_on_segment(p, a, ac), EDGE_CA),
    ];
    let mut best = cands[0];
    let mut bd = dot(sub(p, best.0), sub(p, best.0));
    for c in &cands[1..] {
        let d = dot(sub(p, c.0), sub(p, c.0));
        if d < bd {
            bd = d;
            best = *c;
        }
    }
    best
}

/// Leaf size of the hierarchy.
const LEAF: usize = 4;
/// Depth beyond which the builder splits at the median (keeps the
/// traversal stack bounded).
const MEDIAN_DEPTH: usize = 40;
/// Traversal stack size (depth is at most `MEDIAN_DEPTH + log2(n)`).
const STACK: usize = 96;
/// Stack of the four-wide traversal (three entries per level of at most
/// `STACK / 2 + 1` levels).
const STACK4: usize = 3 * (STACK / 2 + 1);
/// Far-field acceptance of the hierarchical winding number: a subtree is
/// expanded when the point is farther than `BETA` times its radius.
const BETA: f64 = 3.0;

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
struct Node {
    /// `c[k][i]`: coordinate `k` of child `i`'s centre (pairs of children
    /// side by side, so both bounds are computed in two-wide vector code).
    c: [[f32; 2]; 3],
    u: [[f32; 2]; 3],
    v: [[f32; 2]; 3],
    w: [[f32; 2]; 3],
    e: [[f32; 2]; 3],
    child: [u32; 2],
    count: [u32; 2],
}

/// A four-wide node of the closest-point hierarchy, collapsed from two
/// levels of the binary one: the oriented boxes of up to four children in
/// f32 lanes (`c[k][i]`: coordinate `k` of child `i`), so that all four
/// bounds are computed in one pass of four-wide vector code. `count[i] > 0`:
/// child `i` is a leaf of `count[i]` triangles from slot `child[i]`;
/// `count[i] == 0`: node `child[i]` (or nothing when `u32::MAX`).
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Node4 {
    c: [[f32; 4]; 3],
    u: [[f32; 4]; 3],
    v: [[f32; 4]; 3],
    w: [[f32; 4]; 3],
    e: [[f32; 4]; 3],
    /// `|c|_1` of each child's centre (for the rounding margin).
    cn: [f32; 4],
    child: [u32; 4],
    count: [u32; 4],
}

impl Node4 {
    /// Lower bounds of the squared distance from `p` (in f32, `p32`) to the
    /// four children (infinite for an empty child). The f32 arithmetic
    /// errs by a few 1e-7 of `|p| + |p - c|`; each bound is lowered by 1e-6
    /// of `2 |p| + |c|`, at least that, so it stays a lower bound.
    #[inline(always)]
    fn bound2(&self, p32: [f32; 3], pn: f32) -> [f32; 4] {
        let mut d = [[0.0f32; 4]; 3];
        for k in 0..3 {
            for i in 0..4 {
                d[k][i] = p32[k] - self.c[k][i];
            }
        }
        // `|p - c|_1 <= |p|_1 + |c|_1`.
        let m = [0, 1, 2, 3].map(|i| 2.0 * pn + self.cn[i]);
        let mut r = [0.0f32; 4];
        for (a, e) in [(&self.u, 0), (&self.v, 1), (&self.w, 2)] {
            for i in 0..4 {
                let t = d[0][i] * a[0][i] + d[1][i] * a[1][i] + d[2][i] * a[2][i];
                let o = t.abs() - self.e[e][i] - 1e-6 * m[i];
                let o = if o > 0.0 { o } else { 0.0 };
                r[i] += o * o;
            }
        }
        r
    }
}

/// Collapse the binary hierarchy into four-wide nodes (root first).
fn collapse(nodes: &[Node]) -> Vec<Node4> {
    let mut out: Vec<Node4> = Vec::with_capacity(nodes.len() / 2 + 1);
    fn go(nodes: &[Node], n: usize, out: &mut Vec<Node4>) -> u32 {
        let me = out.len();
        out.push(Node4 {
            c: [[1e30; 4]; 3],
            u: [[1.0; 4], [0.0; 4], [0.0; 4]],
            v: [[0.0; 4], [1.0; 4], [0.0; 4]],
            w: [[0.0; 4], [0.0; 4], [1.0; 4]],
            e: [[0.0; 4]; 3],
            cn: [0.0; 4],
            child: [u32::MAX; 4],
            count: [0; 4],
        });
        // Entries: (binary node, child slot) whose box becomes a lane.
        let mut lanes: Vec<(usize, usize)> = Vec::with_capacity(4);
        for c in 0..2 {
            let b = &nodes[n];
            if b.child[c] == u32::MAX {
                continue;
            }
            if b.count[c] > 0 {
                lanes.push((n, c));
            } else {
                let k = b.child[c] as usize;
                for j in 0..2 {
                    if nodes[k].child[j] != u32::MAX {
                        lanes.push((k, j));
                    }
                }
            }
        }
        for (i, &(bn, bc)) in lanes.iter().enumerate() {
            let b = &nodes[bn];
            let w = cross(Node::col(&b.u, bc), Node::col(&b.v, bc));
            for k in 0..3 {
                out[me].c[k][i] = b.c[k][bc];
                out[me].u[k][i] = b.u[k][bc];
                out[me].v[k][i] = b.v[k][bc];
                out[me].w[k][i] = w[k] as f32;
                out[me].e[k][i] = b.e[k][bc];
            }
            let c = Node::col(&b.c, bc);
            out[me].cn[i] = f32_up(c[0].abs() + c[1].abs() + c[2].abs());
            let (child, count) = if b.count[bc] > 0 {
                (b.child[bc], b.count[bc])
            } else {
                (go(nodes, b.child[bc] as usize, out), 0)
            };
            out[me].child[i] = child;
            out[me].count[i] = count;
        }
        me as u32
    }
    go(nodes, 0, &mut out);
    out
}

/// An oriented box in f64 (build side).
#[derive(Clone, Copy)]
struct Obb {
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
fn f32_up(x: f64) -> f32 {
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
    fn col(a: &[[f32; 2]; 3], i: usize) -> [f64; 3] {
        [a[0][i] as f64, a[1][i] as f64, a[2][i] as f64]
    }
    /// Axis-aligned box of child `i` (from its oriented box).
    fn aabb(&self, i: usize) -> ([f64; 3], [f64; 3]) {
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

/// Far-field data of a subtree for the winding number.
#[derive(Clone, Copy, Default)]
struct Far {
    /// Area-weighted centroid.
    c: [f64; 3],
    /// Sum of area vectors.
    n: [f64; 3],
    /// Second moment `sum N_t (x) (centroid_t - c)`, row i = N_i.
    m: [[f64; 3]; 3],
    /// Total area.
    w: f64,
    /// Radius of a ball around `c` containing the subtree.
    r: f64,
}

/// How a [`MeshSdf`] decides inside from outside.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum SignMethod {
    /// Angle-weighted pseudo-normals (closed, consistently oriented mesh).
    PseudoNormal,
    /// Generalised winding number > 1/2 (open or inconsistent mesh).
    WindingNumber,
}

/// Signed distance of a triangle mesh, with closest-point, inside/outside,
/// winding-number and vertical ray queries.
pub struct MeshSdf {
    nodes: Vec<Node>,
    /// The hierarchy collapsed to four-wide nodes (closest-point queries).
    nodes4: Vec<Node4>,
    /// Per BVH slot: corner a, b - a, c - a and the unit face normal (zero
    /// for a degenerate triangle; its plane distance is a cheap lower bound
    /// of the distance to the triangle).
    slot_tri: Vec<[[f64; 3]; 4]>,
    /// Per BVH slot: the mesh triangle.
    slot_index: Vec<u32>,
    /// Mesh triangles (vertex indices) and their corners.
    triangles: Vec<[u32; 3]>,
    vertices: Vec<[f64; 3]>,
    /// Per BVH slot: unit face normal (zero for a degenerate triangle).
    slot_normal: Vec<[f64; 3]>,
    /// Angle-weighted vertex pseudo-normals.
    vertex_normal: Vec<[f64; 3]>,
    /// Per BVH slot: the three vertex indices, then the three edge indices
    /// (into `edge_normal`) of the triangle; kept in slot order so the sign
    /// of a query reads one nearby record.
    slot_feat: Vec<[u32; 6]>,
    /// Edge pseudo-normals (sum of the adjacent unit face normals).
    edge_normal: Vec<[f64; 3]>,
    /// Far-field data per `2 * node + child` (winding-number sign only).
    far: Vec<Far>,
    method: SignMethod,
    /// +1, or -1 for a closed consistent mesh oriented inwards.
    sign_flip: f64,
    bbox: Aabb,
    warnings: Vec<String>,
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

/// Interior angle at corner `a` of triangle `(a, b, c)`.
fn corner_angle(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let u = sub(b, a);
    let v = sub(c, a);
    norm(cross(u, v)).atan2(dot(u, v))
}

impl MeshSdf {
    /// Build the hierarchy and the sign data for `mesh`.
    ///
    /// Errors with [`GeomError::InvalidMesh`] when the mesh has no triangles,
    /// a triangle refers to a missing vertex, or a used vertex has a
    /// non-finite coordinate.
    pub fn new(mesh: &Mesh) -> Result<MeshSdf> {
        let nt = mesh.triangles.len();
        if nt == 0 {
            return Err(GeomError::InvalidMesh(
                "the signed distance needs at least one triangle".into(),
            ));
        }
        if nt >= u32::MAX as usize / 3 {
            return Err(GeomError::InvalidMesh(format!("too many triangles ({nt})")));
        }
        let nv = mesh.vertices.len();
        for (t, tri) in mesh.triangles.iter().enumerate() {
            for &v in tri {
                let Some(p) = mesh.vertices.get(v as usize) else {
                    return Err(GeomError::InvalidMesh(format!(
                        "triangle {t} refers to vertex {v}, but there are {nv} vertices"
                    )));
                };
                if !p.iter().all(|x| x.is_finite()) {
                    return Err(GeomError::InvalidMesh(format!(
                        "vertex {v} (of triangle {t}) has a non-finite coordinate {p:?}"
                    )));
                }
            }
        }
        let mut warnings = Vec::new();
        let corners: Vec<[[f64; 3]; 3]> =
            (0..nt).into_par_iter().map(|t| mesh.corners(t)).collect();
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
            corners: &corners,
            cen: &cen,
            lo: &lo,
            hi: &hi,
            idx: (0..nt as u32).collect(),
            nodes: Vec::with_capacity(2 * nt / LEAF + 1),
        };
        b.build(0, nt, 0);
        let Builder { idx, nodes, .. } = b;

        // Topology and pseudo-normals.
        let face_normal: Vec<[f64; 3]> = corners
            .par_iter()
            .map(|c| {
                let n = cross(sub(c[1], c[0]), sub(c[2], c[0]));
                let l = norm(n);
                if l > 0.0 && l.is_finite() {
                    scale(n, 1.0 / l)
                } else {
                    [0.0; 3]
                }
            })
            .collect();
        let edges = EdgeTable::new(&mesh.triangles);
        let mut edge_of = vec![[u32::MAX; 3]; nt];
        let mut edge_normal = vec![[0.0; 3]; edges.runs.len()];
        let EdgeCounts {
            boundary,
            non_manifold,
            inconsistent,
        } = edges.counts(&mesh.triangles);
        for (e, run) in edges.runs.iter().enumerate() {
            for h in edges.halves(run) {
                let (t, k) = ((h.1 / 3) as usize, (h.1 % 3) as usize);
                edge_of[t][k] = e as u32;
                edge_normal[e] = add(edge_normal[e], face_normal[t]);
            }
        }
        drop(edges);
        let mut vertex_normal = vec![[0.0; 3]; nv];
        for (t, c) in corners.iter().enumerate() {
            let tri = mesh.triangles[t];
            for k in 0..3 {
                let ang = corner_angle(c[k], c[(k + 1) % 3], c[(k + 2) % 3]);
                let v = tri[k] as usize;
                vertex_normal[v] = add(vertex_normal[v], scale(face_normal[t], ang));
            }
        }
        let bbox = mesh.bbox();
        let closed = boundary == 0 && non_manifold == 0;
        let mut sign_flip = 1.0;
        let method = if closed && inconsistent == 0 {
            let vol = mesh.volume();
            if vol < 0.0 {
                sign_flip = -1.0;
                warnings.push(format!(
                    "mesh is oriented inwards (volume {vol:.6e} m^3); the sign was reversed"
                ));
            }
            SignMethod::PseudoNormal
        } else {
            let mut why = Vec::new();
            if boundary > 0 {
                why.push(format!("{boundary} boundary edges"));
            }
            if non_manifold > 0 {
                why.push(format!("{non_manifold} non-manifold edges"));
            }
            if inconsistent > 0 {
                why.push(format!("{inconsistent} inconsistently oriented edges"));
            }
            warnings.push(format!(
                "mesh is not closed and consistently oriented ({}); inside/outside is decided \
                 by the generalised winding number{}",
                why.join(", "),
                if inconsistent > 0 {
                    ", which is unreliable until the mesh is oriented"
                } else {
                    ""
                }
            ));
            SignMethod::WindingNumber
        };
        let slot_normal: Vec<[f64; 3]> = idx.iter().map(|&t| face_normal[t as usize]).collect();
        let slot_tri: Vec<[[f64; 3]; 4]> = idx
            .par_iter()
            .map(|&t| {
                let c = corners[t as usize];
                [
                    c[0],
                    sub(c[1], c[0]),
                    sub(c[2], c[0]),
                    face_normal[t as usize],
                ]
            })
            .collect();
        let slot_feat: Vec<[u32; 6]> = idx
            .iter()
            .map(|&t| {
                let (v, e) = (mesh.triangles[t as usize], edge_of[t as usize]);
                [v[0], v[1], v[2], e[0], e[1], e[2]]
            })
            .collect();
        let nodes4 = collapse(&nodes);
        let mut sdf = MeshSdf {
            nodes,
            nodes4,
            slot_tri,
            slot_index: idx,
            triangles: mesh.triangles.clone(),
            vertices: mesh.vertices.clone(),
            slot_normal,
            vertex_normal,
            slot_feat,
            edge_normal,
            far: Vec::new(),
            method,
            sign_flip,
            bbox,
            warnings,
        };
        if method == SignMethod::WindingNumber {
            sdf.build_far();
        }
        Ok(sdf)
    }

    /// Far-field data of every child subtree (post-order over the nodes).
    fn build_far(&mut self) {
        let mut far = vec![Far::default(); 2 * self.nodes.len()];
        // Children have larger indices than their parent (pre-order build).
        for ni in (0..self.nodes.len()).rev() {
            let node = self.nodes[ni];
            for c in 0..2 {
                if node.child[c] == u32::MAX {
                    continue;
                }
                let f = if node.count[c] > 0 {
                    let s = node.child[c] as usize;
                    let e = s + node.count[c] as usize;
                    let parts: Vec<([f64; 3], [f64; 3])> = (s..e)
                        .map(|i| {
                            let [a, ab, ac, _] = self.slot_tri[i];
                            let n = scale(cross(ab, ac), 0.5);
                            let cen = add(a, scale(add(ab, ac), 1.0 / 3.0));
                            (cen, n)
                        })
                        .collect();
                    combine(&parts, &[])
                } else {
                    let k = node.child[c] as usize;
                    let parts: Vec<Far> = (0..2)
                        .filter(|&j| self.nodes[k].child[j] != u32::MAX)
                        .map(|j| far[2 * k + j])
                        .collect();
                    combine(&[], &parts)
                };
                // Radius: farthest box corner from the centre.
                let (lo, hi) = node.aabb(c);
                let mut r2 = 0.0f64;
                for corner in 0..8 {
                    let q = [
                        if corner & 1 == 0 { lo[0] } else { hi[0] },
                        if corner & 2 == 0 { lo[1] } else { hi[1] },
                        if corner & 4 == 0 { lo[2] } else { hi[2] },
                    ];
                    let d = sub(q, f.c);
                    r2 = r2.max(dot(d, d));
                }
                far[2 * ni + c] = Far { r: r2.sqrt(), ..f };
            }
        }
        self.far = far;
    }

    /// How inside is told from outside.
    pub fn sign_method(&self) -> SignMethod {
        self.method
    }

    /// Findings made while building (open or inconsistent mesh, inward
    /// orientation).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Bounding box of the mesh.
    pub fn bbox(&self) -> Aabb {
        self.bbox
    }

    /// Nearest triangle slot, closest point, feature and squared distance.
    #[inline]
    fn nearest(&self, p: [f64; 3]) -> (usize, [f64; 3], u8, f64) {
        self.nearest_hint(p, usize::MAX)
    }

    /// [`MeshSdf::nearest`] starting from the distance to triangle slot
    /// `hint` (e.g. the answer for a nearby point), which prunes the
    /// traversal from the start; `usize::MAX` for no hint.
    #[inline]
    fn nearest_hint(&self, p: [f64; 3], hint: usize) -> (usize, [f64; 3], u8, f64) {
        self.nearest_impl::<false>(p, hint, &mut [0; 2])
    }

    /// Nodes and triangles visited by the closest-point search for `p`
    /// started from the answer for `hint` (a triangle index of the mesh, or
    /// `None`): a diagnostic of the hierarchy's quality.
    pub fn traversal_cost(&self, p: [f64; 3], hint: Option<usize>) -> (usize, usize) {
        let slot = hint
            .and_then(|t| self.slot_index.iter().position(|&s| s as usize == t))
            .unwrap_or(usize::MAX);
        let mut c = [0; 2];
        self.nearest_impl::<true>(p, slot, &mut c);
        (c[0], c[1])
    }

    #[inline(always)]
    fn nearest_impl<const COUNT: bool>(
        &self,
        p: [f64; 3],
        hint: usize,
        cost: &mut [usize; 2],
    ) -> (usize, [f64; 3], u8, f64) {
        let mut best = f64::INFINITY;
        let mut best_slot = 0usize;
        let mut best_q = p;
        let mut best_f = FACE;
        if let Some(&[a, ab, ac, _]) = self.slot_tri.get(hint) {
            let (q, f) = closest_on_triangle(p, a, ab, ac);
            let dq = sub(p, q);
            // Slightly above, so that the traversal still finds a tie.
            best = dot(dq, dq) * (1.0 + 1e-12) + f64::MIN_POSITIVE;
            best_slot = hint;
            best_q = q;
            best_f = f;
        }
        let p32 = p.map(|x| x as f32);
        let pn = p32[0].abs() + p32[1].abs() + p32[2].abs();
        let mut stack = [(0u32, 0.0f64); STACK4];
        let mut sp = 0usize;
        let mut cur = 0u32;
        loop {
            let n = &self.nodes4[cur as usize];
            if COUNT {
                cost[0] += 1;
            }
            let b = n.bound2(p32, pn);
            // Lanes by increasing bound (insertion sort of four).
            let mut ord = [
                (0usize, b[0] as f64),
                (1, b[1] as f64),
                (2, b[2] as f64),
                (3, b[3] as f64),
            ];
            for a in 1..4 {
                let mut k = a;
                while k > 0 && ord[k].1 < ord[k - 1].1 {
                    ord.swap(k, k - 1);
                    k -= 1;
                }
            }
            let mut inner = [(0u32, 0.0f64); 4];
            let mut ni = 0usize;
            for (c, d) in ord {
                if d >= best {
                    break;
                }
                let cnt = n.count[c] as usize;
                if cnt > 0 {
                    let s = n.child[c] as usize;
                    if COUNT {
                        cost[1] += cnt;
                    }
                    for i in s..s + cnt {
                        let [a, ab, ac, nrm] = self.slot_tri[i];
                        let h = dot(sub(p, a), nrm);
                        if h * h >= best {
                            continue;
                        }
                        let (q, f) = closest_on_triangle(p, a, ab, ac);
                        let dq = sub(p, q);
                        let d2 = dot(dq, dq);
                        if d2 < best {
                            best = d2;
                            best_slot = i;
                            best_q = q;
                            best_f = f;
                        }
                    }
                } else {
                    inner[ni] = (n.child[c], d);
                    ni += 1;
                }
            }
            // Push the farther inner children (farthest first), descend
            // into the nearest.
            let mut next = u32::MAX;
            let mut next_d = 0.0;
            for k in (0..ni).rev() {
                if inner[k].1 >= best {
                    continue;
                }
                if next != u32::MAX {
                    stack[sp] = (next, next_d);
                    sp += 1;
                }
                (next, next_d) = inner[k];
            }
            if next != u32::MAX {
                cur = next;
                continue;
            }
            loop {
                if sp == 0 {
                    let dq = sub(p, best_q);
                    return (best_slot, best_q, best_f, dot(dq, dq));
                }
                sp -= 1;
                if stack[sp].1 < best {
                    cur = stack[sp].0;
                    break;
                }
            }
        }
    }

    /// Distance from `p` to the mesh (m).
    pub fn unsigned_distance(&self, p: [f64; 3]) -> f64 {
        self.nearest(p).3.sqrt()
    }

    /// Closest point of the mesh to `p` and the index of the triangle it
    /// lies on.
    pub fn closest_point(&self, p: [f64; 3]) -> ([f64; 3], usize) {
        let (slot, q, _, _) = self.nearest(p);
        (q, self.slot_index[slot] as usize)
    }

    /// Pseudo-normal of the feature `f` of the triangle in `slot`.
    fn pseudo_normal(&self, slot: usize, f: u8) -> [f64; 3] {
        match f {
            FACE => self.slot_tri[slot][3],
            VERT_A | VERT_B | VERT_C => {
                self.vertex_normal[self.slot_feat[slot][(f - VERT_A) as usize] as usize]
            }
            _ => {
                let e = self.slot_feat[slot][3 + (f - EDGE_AB) as usize];
                if e == u32::MAX {
                    self.slot_normal[slot]
                } else {
                    self.edge_normal[e as usize]
                }
            }
        }
    }

    /// True when `p` is inside the tank (in the fluid region).
    pub fn is_inside(&self, p: [f64; 3]) -> bool {
        match self.method {
            SignMethod::PseudoNormal => {
                let (slot, q, f, _) = self.nearest(p);
                self.sign_flip * dot(sub(p, q), self.pseudo_normal(slot, f)) < 0.0
            }
            SignMethod::WindingNumber => self.winding_number_fast(p) > 0.5,
        }
    }

    /// Exact generalised winding number of the mesh at `p` (sum of the
    /// triangles' solid angles over `4 pi`; brute force, O(triangles)):
    /// 1 inside and 0 outside a closed outward mesh.
    pub fn winding_number(&self, p: [f64; 3]) -> f64 {
        let s: f64 = self
            .triangles
            .iter()
            .map(|tri| {
                solid_angle(
                    [
                        self.vertices[tri[0] as usize],
                        self.vertices[tri[1] as usize],
                        self.vertices[tri[2] as usize],
                    ],
                    p,
                )
            })
            .sum();
        s / (4.0 * std::f64::consts::PI)
    }

    /// Hierarchical winding number: subtrees farther than `BETA` times their
    /// radius use their second-order far-field expansion; near leaves are
    /// summed exactly. Used for the sign of open meshes.
    pub fn winding_number_fast(&self, p: [f64; 3]) -> f64 {
        if self.far.is_empty() {
            return self.winding_number(p);
        }
        let mut sum = 0.0;
        let mut stack = [0u32; STACK];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let ni = stack[sp] as usize;
            let n = &self.nodes[ni];
            for c in 0..2 {
                if n.child[c] == u32::MAX {
                    continue;
                }
                let f = &self.far[2 * ni + c];
                let d = sub(f.c, p);
                let r2 = dot(d, d);
                if r2 > (BETA * f.r) * (BETA * f.r) {
                    sum += far_solid_angle(f, d, r2);
                } else if n.count[c] > 0 {
                    let s = n.child[c] as usize;
                    for i in s..s + n.count[c] as usize {
                        let [a, ab, ac, _] = self.slot_tri[i];
                        sum += solid_angle([a, add(a, ab), add(a, ac)], p);
                    }
                } else {
                    stack[sp] = n.child[c];
                    sp += 1;
                }
            }
        }
        sum / (4.0 * std::f64::consts::PI)
    }

    /// All heights `z` where the vertical line through `(x, y)` meets the
    /// mesh, ascending; hits closer than 1e-9 of the box size (a shared edge
    /// or vertex) are reported once.
    pub fn ray_z_hits(&self, x: f64, y: f64) -> Vec<f64> {
        let mut hits = Vec::new();
        let mut stack = [0u32; STACK];
        let mut sp = 1usize;
        let size = self.bbox.size();
        let tol = 1e-9 * (size[0] + size[1] + size[2]).max(f64::MIN_POSITIVE);
        while sp > 0 {
            sp -= 1;
            let n = &self.nodes[stack[sp] as usize];
            for c in 0..2 {
                let (lo, hi) = n.aabb(c);
                if n.child[c] == u32::MAX
                    || x < lo[0] - tol
                    || x > hi[0] + tol
                    || y < lo[1] - tol
                    || y > hi[1] + tol
                {
                    continue;
                }
                if n.count[c] == 0 {
                    stack[sp] = n.child[c];
                    sp += 1;
                    continue;
                }
                let s = n.child[c] as usize;
                for i in s..s + n.count[c] as usize {
                    let [a, ab, ac, _] = self.slot_tri[i];
                    let det = ab[0] * ac[1] - ab[1] * ac[0];
                    if det == 0.0 {
                        continue;
                    }
                    let (px, py) = (x - a[0], y - a[1]);
                    let u = (px * ac[1] - py * ac[0]) / det;
                    let v = (ab[0] * py - ab[1] * px) / det;
                    const EPS: f64 = 1e-12;
                    if u >= -EPS && v >= -EPS && u + v <= 1.0 + EPS {
                        hits.push(a[2] + u * ab[2] + v * ac[2]);
                    }
                }
            }
        }
        hits.sort_by(f64::total_cmp);
        hits.dedup_by(|a, b| (*a - *b).abs() <= tol);
        hits
    }

    /// Height of the lowest mesh point on the vertical line through
    /// `(x, y)` (e.g. the tank bottom under the centre), or `None` when the
    /// line misses the mesh.
    pub fn lowest_z(&self, x: f64, y: f64) -> Option<f64> {
        self.ray_z_hits(x, y).first().copied()
    }
}

/// Combine triangles `(centroid, area vector)` and child subtrees into one
/// far-field record (radius left at 0).
fn combine(tris: &[([f64; 3], [f64; 3])], kids: &[Far]) -> Far {
    let mut wsum = 0.0;
    let mut c = [0.0; 3];
    let mut n = [0.0; 3];
    for &(x, a) in tris {
        let w = norm(a);
        wsum += w;
        c = add(c, scale(x, w));
        n = add(n, a);
    }
    for k in kids {
        wsum += k.w;
        c = add(c, scale(k.c, k.w));
        n = add(n, k.n);
    }
    if wsum > 0.0 {
        c = scale(c, 1.0 / wsum);
    } else if let Some(&(x, _)) = tris.first() {
        c = x;
    } else if let Some(k) = kids.first() {
        c = k.c;
    }
    let mut m = [[0.0; 3]; 3];
    for &(x, a) in tris {
        let d = sub(x, c);
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += a[i] * d[j];
            }
        }
    }
    // Shift each child's moment from its centre to `c`.
    for k in kids {
        let d = sub(k.c, c);
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += k.m[i][j] + k.n[i] * d[j];
            }
        }
    }
    Far {
        c,
        n,
        m,
        w: wsum,
        r: 0.0,
    }
}

/// Far-field solid angle of a subtree seen from `p`, with `d = c - p` and
/// `r2 = |d|^2`: `N . g(c) + sum_ij M_ij dg_i/dx_j` with `g(x) = (x - p) / |x - p|^3`.
#[inline]
fn far_solid_angle(f: &Far, d: [f64; 3], r2: f64) -> f64 {
    let r = r2.sqrt();
    let inv3 = 1.0 / (r2 * r);
    let inv5 = inv3 / r2;
    let mut s = dot(f.n, d) * inv3;
    let mut tr = 0.0;
    let mut q = 0.0;
    for i in 0..3 {
        tr += f.m[i][i];
        for j in 0..3 {
            q += f.m[i][j] * d[i] * d[j];
        }
    }
    s += tr * inv3 - 3.0 * q * inv5;
    s
}

/// Spread the low 21 bits of `x` to every third bit.
fn spread3(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | x << 32) & 0x1f_0000_0000_ffff;
    x = (x | x << 16) & 0x1f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

impl MeshSdf {
    /// Signed distance of `p`, starting the search from triangle slot `hint`.
    #[inline]
    fn signed_distance_hint(&self, p: [f64; 3], hint: usize) -> (f64, usize) {
        let (slot, q, f, d2) = self.nearest_hint(p, hint);
        let d = d2.sqrt();
        let inside = match self.method {
            SignMethod::PseudoNormal => {
                self.sign_flip * dot(sub(p, q), self.pseudo_normal(slot, f)) < 0.0
            }
            SignMethod::WindingNumber => self.winding_number_fast(p) > 0.5,
        };
        (if inside { -d } else { d }, slot)
    }
}

impl Sdf for MeshSdf {
    /// Batches are processed in Morton (Z-curve) order of the points, in
    /// parallel chunks; each query starts from the previous answer of its
    /// chunk, and neighbouring queries share cached parts of the hierarchy.
    /// The results are those of [`Sdf::signed_distance`] (the distance is
    /// the same; on an exact tie the closest triangle may differ, which
    /// does not change the sign).
    fn signed_distance_batch(&self, pts: &[[f64; 3]]) -> Vec<f64> {
        let n = pts.len();
        if n < 256 {
            return pts.iter().map(|&p| self.signed_distance(p)).collect();
        }
        let mut bb = Aabb::empty();
        pts.iter().for_each(|&p| bb.grow(p));
        let size = bb.size();
        let inv = size.map(|s| {
            if s > 0.0 && s.is_finite() {
                2097151.0 / s
            } else {
                0.0
            }
        });
        let mut keys: Vec<(u64, u32)> = pts
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                let q = |k: usize| {
                    let x = (p[k] - bb.min[k]) * inv[k];
                    if x.is_finite() {
                        x.clamp(0.0, 2097151.0) as u64
                    } else {
                        0
                    }
                };
                (
                    spread3(q(0)) | spread3(q(1)) << 1 | spread3(q(2)) << 2,
                    i as u32,
                )
            })
            .collect();
        keys.par_sort_unstable();
        // Gather the points in curve order first: a pass of independent
        // loads overlaps its cache misses, where the queries would stall on
        // each one.
        let sorted: Vec<[f64; 3]> = keys.par_iter().map(|&(_, i)| pts[i as usize]).collect();
        let vals: Vec<f64> = sorted
            .par_chunks(256)
            .flat_map_iter(|chunk| {
                let mut hint = usize::MAX;
                chunk.iter().map(move |&p| {
                    let (d, slot) = self.signed_distance_hint(p, hint);
                    hint = slot;
                    d
                })
            })
            .collect();
        let mut out = vec![0.0; n];
        for (k, &(_, i)) in keys.iter().enumerate() {
            out[i as usize] = vals[k];
        }
        out
    }

    fn signed_distance(&self, p: [f64; 3]) -> f64 {
        let (slot, q, f, d2) = self.nearest(p);
        let d = d2.sqrt();
        let inside = match self.method {
            SignMethod::PseudoNormal => {
                self.sign_flip * dot(sub(p, q), self.pseudo_normal(slot, f)) < 0.0
            }
            SignMethod::WindingNumber => self.winding_number_fast(p) > 0.5,
        };
        if inside {
            -d
        } else {
            d
        }
    }
}
