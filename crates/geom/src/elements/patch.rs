//! A patch: the surface fragments that become one element, as running
//! sums, and the merging of undersized patches into their neighbours.

use super::{AREA_MAX, AREA_MIN, MAX_RADIUS, MIN_FLATNESS};
use crate::vec3::{add, cross, dot, norm, scale, sub};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Patches below this fraction of `size^2` are merged into a neighbour even
/// when the result breaks the size limits (they are round-off slivers).
const SLIVER: f64 = 1e-6;

/// Running sums over the fragments of one element.
#[derive(Debug, Clone, Default)]
pub(super) struct Patch {
    /// `sum a` (m^2).
    pub area: f64,
    /// `sum a c`, the first moment (m^3).
    pub moment: [f64; 3],
    /// `sum a n` (m^2).
    pub nsum: [f64; 3],
    /// `sum a c c^T` (upper triangle xx, xy, xz, yy, yz, zz), for the
    /// principal direction when no tangent is prescribed.
    pub second: [f64; 6],
    /// Points bounding the patch (fragment corners, or the corners of a
    /// box around them), for its radius.
    pub corners: Vec<[f64; 3]>,
    /// Prescribed tangent direction (the chart's first axis), if any.
    pub tangent: Option<[f64; 3]>,
}

impl Patch {
    /// Add a fragment of area `a`, centroid `c` and unit normal `n`.
    pub fn add(&mut self, a: f64, c: [f64; 3], n: [f64; 3]) {
        self.area += a;
        self.moment = add(self.moment, scale(c, a));
        self.nsum = add(self.nsum, scale(n, a));
        let s = &mut self.second;
        s[0] += a * c[0] * c[0];
        s[1] += a * c[0] * c[1];
        s[2] += a * c[0] * c[2];
        s[3] += a * c[1] * c[1];
        s[4] += a * c[1] * c[2];
        s[5] += a * c[2] * c[2];
    }

    /// Take in every fragment of `other`.
    pub fn absorb(&mut self, other: &Patch) {
        self.area += other.area;
        self.moment = add(self.moment, other.moment);
        self.nsum = add(self.nsum, other.nsum);
        for k in 0..6 {
            self.second[k] += other.second[k];
        }
        self.corners.extend_from_slice(&other.corners);
        if self.tangent.is_none() {
            self.tangent = other.tangent;
        }
    }

    /// Area-weighted centroid.
    pub fn centroid(&self) -> [f64; 3] {
        scale(self.moment, 1.0 / self.area)
    }

    /// `|sum a n| / sum a`: 1 for a flat patch, smaller as it bends.
    pub fn flatness(&self) -> f64 {
        norm(self.nsum) / self.area
    }

    /// Largest distance from the centroid to a corner (m).
    pub fn radius(&self) -> f64 {
        let c = self.centroid();
        self.corners
            .iter()
            .map(|&p| norm(sub(p, c)))
            .fold(0.0, f64::max)
    }

    /// True when the patch meets the size limits for element size `size`.
    pub fn fits(&self, size: f64) -> bool {
        self.area <= AREA_MAX * size * size
            && self.radius() <= MAX_RADIUS * size
            && self.flatness() >= MIN_FLATNESS
    }

    /// Unit normal, unit tangent orthogonal to it: the prescribed direction
    /// or else the principal in-plane direction of the fragment centroids,
    /// projected on the element plane.
    pub fn frame(&self) -> ([f64; 3], [f64; 3]) {
        let n = scale(self.nsum, 1.0 / norm(self.nsum));
        let hint = self.tangent.unwrap_or_else(|| self.principal(n));
        (n, orthogonal_unit(hint, n))
    }

    fn principal(&self, n: [f64; 3]) -> [f64; 3] {
        let c = self.centroid();
        let s = scale_6(self.second, 1.0 / self.area);
        let cov = Matrix3::new(
            s[0] - c[0] * c[0],
            s[1] - c[0] * c[1],
            s[2] - c[0] * c[2],
            s[1] - c[0] * c[1],
            s[3] - c[1] * c[1],
            s[4] - c[1] * c[2],
            s[2] - c[0] * c[2],
            s[4] - c[1] * c[2],
            s[5] - c[2] * c[2],
        );
        let nv = Vector3::from(n);
        let p = Matrix3::identity() - nv * nv.transpose();
        let e = SymmetricEigen::new(p * cov * p);
        let k = e.eigenvalues.imax();
        let v = e.eigenvectors.column(k);
        [v[0], v[1], v[2]]
    }
}

fn scale_6(s: [f64; 6], f: f64) -> [f64; 6] {
    s.map(|x| x * f)
}

/// `t` made orthogonal to the unit vector `n` and normalised; any unit
/// vector orthogonal to `n` when `t` is (nearly) parallel to it.
pub(super) fn orthogonal_unit(t: [f64; 3], n: [f64; 3]) -> [f64; 3] {
    let p = sub(t, scale(n, dot(t, n)));
    let l = norm(p);
    if l > 1e-6 * norm(t) && l.is_finite() {
        return scale(p, 1.0 / l);
    }
    any_orthogonal(n)
}

/// A unit vector orthogonal to the unit vector `n`, fixed by `n` alone:
/// `n x e` for the world axis `e` least aligned with `n`.
pub(super) fn any_orthogonal(n: [f64; 3]) -> [f64; 3] {
    let k = (0..3)
        .min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let q = cross(n, e);
    scale(q, 1.0 / norm(q))
}

/// Merge every patch below `AREA_MIN size^2` into a neighbour.
///
/// Patches are visited from the smallest; `neighbours(i)` lists the
/// candidates of patch `i` in tiers (nearer tiers are preferred). A merge
/// must keep the result within the size limits; among the admissible
/// candidates of the first tier that has one, the merged area closest to
/// `size^2` wins. A patch below `1e-6 size^2` (a round-off sliver) goes
/// into its smallest neighbour regardless. Returns the surviving patches
/// in the order of their first member.
pub(super) fn merge_small<F>(patches: Vec<Patch>, size: f64, neighbours: F) -> Vec<Patch>
where
    F: Fn(usize) -> Vec<Vec<usize>>,
{
    let target = size * size;
    let mut parent: Vec<usize> = (0..patches.len()).collect();
    let mut merged: Vec<Option<Patch>> = patches.into_iter().map(Some).collect();
    let area = |m: &[Option<Patch>], i: usize| m[i].as_ref().map_or(0.0, |p| p.area);
    let mut small: Vec<usize> = (0..merged.len())
        .filter(|&i| area(&merged, i) < AREA_MIN * target)
        .collect();
    small.sort_by(|&a, &b| {
        area(&merged, a)
            .total_cmp(&area(&merged, b))
            .then(a.cmp(&b))
    });
    for i in small {
        let root = find(&mut parent, i);
        let own = merged[root].clone().unwrap_or_default();
        if own.area >= AREA_MIN * target {
            continue;
        }
        let mut best: Option<(f64, usize)> = None;
        let mut nearest: Option<(f64, usize)> = None;
        for tier in neighbours(i) {
            for j in tier {
                let r = find(&mut parent, j);
                let Some(other) = merged[r].as_ref().filter(|_| r != root) else {
                    continue;
                };
                if nearest.is_none_or(|(a, _)| other.area < a) {
                    nearest = Some((other.area, r));
                }
                let mut m = own.clone();
                m.absorb(other);
                if m.fits(size) {
                    let score = (m.area - target).abs();
                    if best.is_none_or(|(s, _)| score < s) {
                        best = Some((score, r));
                    }
                }
            }
            if best.is_some() {
                break;
            }
        }
        let pick = best.map(|(_, r)| r).or_else(|| {
            nearest
                .filter(|_| own.area < SLIVER * target)
                .map(|(_, r)| r)
        });
        if let Some(r) = pick {
            let (keep, gone) = if r < root { (r, root) } else { (root, r) };
            let g = merged[gone].take().unwrap_or_default();
            if let Some(k) = merged[keep].as_mut() {
                k.absorb(&g);
            }
            parent[gone] = keep;
        }
    }
    merged.into_iter().flatten().collect()
}

/// Root of `i` (path halving).
pub(super) fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}
