//! Structured elements on planar, cylindrical and spherical regions.
//!
//! Such a region has a chart whose grid lines are planes. The cells lie in
//! bands across a first coordinate (an in-plane coordinate on a plane, the
//! axial coordinate on a cylinder, the polar angle from the axis on a
//! sphere: bands between planes normal to the axis) and are cut along a
//! second coordinate (the other in-plane coordinate, or the angle about the
//! axis: half-planes through it), with as many cells in each band as its
//! width and length hold squares of `size`. Every triangle is clipped
//! exactly against the cells it overlaps (the outermost bands and cells
//! are open, so the cells partition the region), and each cell's fragments
//! are summed into a patch. Cells below `AREA_MIN size^2` (cut by the
//! region's boundary) are merged into a neighbouring cell.

use super::patch::{merge_small, Patch};
use super::regions::Tri;
use crate::vec3::{add, cross, dot, norm, scale, sub};
use rayon::prelude::*;
use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The chart's geometry.
#[derive(Debug, Clone, Copy)]
pub(super) enum Kind {
    /// Bands along `(p - o).eu`, cells along `(p - o).ev`.
    Plane {
        o: [f64; 3],
        eu: [f64; 3],
        ev: [f64; 3],
    },
    /// Bands along `(p - c).a`, cells by the angle of `p - c` in `(e1, e2)`.
    Cylinder(Axis),
    /// Bands by the polar angle of `p - c` from `a`, cells by the angle
    /// about `a` in `(e1, e2)`.
    Sphere(Axis),
}

/// The axis of a cylinder or sphere: a point `c` on it (a sphere's
/// centre), its direction `a`, a frame `(e1, e2)` normal to it, and the
/// radius `r`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Axis {
    pub c: [f64; 3],
    pub a: [f64; 3],
    pub e1: [f64; 3],
    pub e2: [f64; 3],
    pub r: f64,
}

/// A grid on a chart: `nb` bands of width `db` from `b0`; band `k` holds
/// `nw[k]` cells of width `dw[k]` from `w0` (a length on a plane, an angle
/// otherwise) over `arc`; `wrap` when the region closes around the axis.
#[derive(Debug, Clone)]
pub(super) struct Grid {
    pub kind: Kind,
    pub b0: f64,
    pub db: f64,
    pub nb: usize,
    pub nw: Vec<usize>,
    pub dw: Vec<f64>,
    pub w0: f64,
    pub arc: f64,
    pub wrap: bool,
}

/// What a detected chart is, for the statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ChartKind {
    Plane,
    Cylinder,
    Sphere,
}

impl Grid {
    pub fn kind(&self) -> ChartKind {
        match self.kind {
            Kind::Plane { .. } => ChartKind::Plane,
            Kind::Cylinder(_) => ChartKind::Cylinder,
            Kind::Sphere(_) => ChartKind::Sphere,
        }
    }

    fn angular(&self) -> bool {
        !matches!(self.kind, Kind::Plane { .. })
    }

    /// Band coordinate of a point, in bands from `b0`.
    pub fn band(&self, p: [f64; 3]) -> f64 {
        let b = match self.kind {
            Kind::Plane { o, eu, .. } => dot(sub(p, o), eu),
            Kind::Cylinder(Axis { c, a, .. }) => dot(sub(p, c), a),
            Kind::Sphere(Axis { c, a, .. }) => {
                let d = sub(p, c);
                (dot(d, a) / norm(d)).clamp(-1.0, 1.0).acos()
            }
        };
        (b - self.b0) / self.db
    }

    /// The half-space of bands `>= i` as `(normal, offset)`: `normal . x >=
    /// offset`.
    fn band_plane(&self, i: usize) -> ([f64; 3], f64) {
        let b = self.b0 + i as f64 * self.db;
        match self.kind {
            Kind::Plane { o, eu, .. } => (eu, dot(eu, o) + b),
            Kind::Cylinder(Axis { c, a, .. }) => (a, dot(a, c) + b),
            Kind::Sphere(Axis { c, a, r, .. }) => (scale(a, -1.0), -(dot(a, c) + r * b.cos())),
        }
    }

    /// Axial (or first in-plane) coordinate, for the cells' bounding boxes.
    fn u(&self, p: [f64; 3]) -> f64 {
        match self.kind {
            Kind::Plane { o, eu, .. } => dot(sub(p, o), eu),
            Kind::Cylinder(Axis { c, a, .. }) | Kind::Sphere(Axis { c, a, .. }) => {
                dot(sub(p, c), a)
            }
        }
    }

    /// Raw second coordinate: in-plane, or the angle in `(-pi, pi]`.
    pub fn w_raw(&self, p: [f64; 3]) -> f64 {
        match self.kind {
            Kind::Plane { o, ev, .. } => dot(sub(p, o), ev),
            Kind::Cylinder(Axis { c, e1, e2, .. }) | Kind::Sphere(Axis { c, e1, e2, .. }) => {
                let d = sub(p, c);
                dot(d, e2).atan2(dot(d, e1))
            }
        }
    }

    /// Second coordinate less `w0` of the corners of a triangle, angles
    /// unwrapped from the first corner (open arcs are placed in a window
    /// centred on the arc, so their ends never wrap).
    pub fn w_of(&self, v: &[[f64; 3]]) -> Vec<f64> {
        let raw: Vec<f64> = v.iter().map(|&p| self.w_raw(p)).collect();
        if !self.angular() {
            return raw.iter().map(|w| w - self.w0).collect();
        }
        let half = 0.5 * self.arc;
        let first = if self.wrap {
            (raw[0] - self.w0).rem_euclid(TAU)
        } else {
            wrap_pi(raw[0] - self.w0 - half) + half
        };
        raw.iter().map(|w| first + wrap_pi(w - raw[0])).collect()
    }

    /// The half-space of cells `>= j` in band `k` (locally, for an angle).
    fn w_plane(&self, k: usize, j: i64) -> ([f64; 3], f64) {
        let w = self.w0 + j as f64 * self.dw[k];
        match self.kind {
            Kind::Plane { o, ev, .. } => (ev, dot(ev, o) + w),
            Kind::Cylinder(Axis { c, e1, e2, .. }) | Kind::Sphere(Axis { c, e1, e2, .. }) => {
                let m = add(scale(e1, -w.sin()), scale(e2, w.cos()));
                (m, dot(m, c))
            }
        }
    }

    /// The point of cell `(k, j)` at `u` and `w_local` past its first line.
    fn point(&self, u: f64, k: usize, j: i64, w_local: f64) -> [f64; 3] {
        let w = self.w0 + j as f64 * self.dw[k] + w_local;
        let around = |c, a, e1, e2, rho: f64| {
            add(
                c,
                add(
                    scale(a, u),
                    scale(add(scale(e1, w.cos()), scale(e2, w.sin())), rho),
                ),
            )
        };
        match self.kind {
            Kind::Plane { o, eu, ev } => add(o, add(scale(eu, u), scale(ev, w))),
            Kind::Cylinder(Axis { c, a, e1, e2, r }) => around(c, a, e1, e2, r),
            Kind::Sphere(Axis { c, a, e1, e2, r }) => {
                around(c, a, e1, e2, (r * r - u * u).max(0.0).sqrt())
            }
        }
    }

    /// Second coordinate of `p` past the first line of cell `(k, j)`.
    fn w_local(&self, p: [f64; 3], k: usize, j: i64) -> f64 {
        let d = self.w_raw(p) - (self.w0 + j as f64 * self.dw[k]);
        if self.angular() {
            wrap_pi(d)
        } else {
            d
        }
    }

    /// True for a point on the axis of a sphere.
    fn on_axis(&self, p: [f64; 3]) -> bool {
        match self.kind {
            Kind::Sphere(Axis { c, a, r, .. }) => {
                let d = sub(p, c);
                norm(sub(d, scale(a, dot(d, a)))) <= 1e-9 * r
            }
            _ => false,
        }
    }

    /// The elements' tangent: the first in-plane axis, or the axis (along
    /// the meridians of a sphere).
    fn axis(&self) -> [f64; 3] {
        match self.kind {
            Kind::Plane { eu, .. } => eu,
            Kind::Cylinder(Axis { a, .. }) | Kind::Sphere(Axis { a, .. }) => a,
        }
    }

    fn column(&self, k: usize, j: i64) -> usize {
        let n = self.nw[k] as i64;
        if self.wrap {
            j.rem_euclid(n) as usize
        } else {
            j.clamp(0, n - 1) as usize
        }
    }
}

pub(super) fn wrap_pi(x: f64) -> f64 {
    x - TAU * ((x + PI) / TAU).floor()
}

/// A convex polygon of at most 9 corners.
#[derive(Clone, Copy)]
struct Poly {
    v: [[f64; 3]; 9],
    n: usize,
}

impl Poly {
    fn triangle(t: &[[f64; 3]; 3]) -> Poly {
        let mut v = [[0.0; 3]; 9];
        v[..3].copy_from_slice(t);
        Poly { v, n: 3 }
    }

    /// The part with `normal . x >= d` (Sutherland-Hodgman).
    fn clip(&self, normal: [f64; 3], d: f64, upper: bool) -> Poly {
        let s = if upper { -1.0 } else { 1.0 };
        let f = |p: [f64; 3]| s * (dot(normal, p) - d);
        let mut out = Poly {
            v: [[0.0; 3]; 9],
            n: 0,
        };
        for k in 0..self.n {
            let (p, q) = (self.v[k], self.v[(k + 1) % self.n]);
            let (fp, fq) = (f(p), f(q));
            if fp >= 0.0 {
                out.v[out.n] = p;
                out.n += 1;
            }
            if (fp >= 0.0) != (fq >= 0.0) {
                out.v[out.n] = add(p, scale(sub(q, p), fp / (fp - fq)));
                out.n += 1;
            }
        }
        out
    }

    /// Area and centroid, the area signed by the normal `n`.
    fn area_centroid(&self, n: [f64; 3]) -> (f64, [f64; 3]) {
        let (mut a, mut m) = (0.0, [0.0; 3]);
        for k in 1..self.n.saturating_sub(1) {
            let (p, q, r) = (self.v[0], self.v[k], self.v[k + 1]);
            let ak = 0.5 * dot(cross(sub(q, p), sub(r, p)), n);
            a += ak;
            m = add(m, scale(add(p, add(q, r)), ak / 3.0));
        }
        (
            a,
            if a != 0.0 {
                scale(m, 1.0 / a)
            } else {
                self.v[0]
            },
        )
    }
}

/// One clipped piece of a triangle in cell `key`.
struct Fragment {
    key: (usize, usize),
    area: f64,
    centroid: [f64; 3],
    normal: [f64; 3],
    /// `(u, w_local)` bounds of its corners.
    lo: [f64; 2],
    hi: [f64; 2],
    /// Unwrapped cell index, for mapping the bounds back.
    j: i64,
}

/// Floor of the smallest and largest of `x`.
fn floor_range(x: impl Iterator<Item = f64>) -> (i64, i64) {
    let (lo, hi) = x.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    (lo.floor() as i64, hi.floor() as i64)
}

fn fragments(grid: &Grid, t: &Tri) -> Vec<Fragment> {
    let last = grid.nb as i64 - 1;
    let (ilo, ihi) = floor_range(t.v.iter().map(|&p| grid.band(p)));
    // On a sphere a triangle's chord dips below its corners' band: one band
    // more on each side (empty clips cost little).
    let pad = i64::from(matches!(grid.kind, Kind::Sphere(_)));
    let (ilo, ihi) = ((ilo - pad).clamp(0, last), (ihi + pad).clamp(0, last));
    let ws = grid.w_of(&t.v);
    let (wlo, whi) = ws
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &w| {
            (l.min(w), h.max(w))
        });
    // A triangle around the axis (a pole) meets every cell of its bands.
    let all_around = grid.angular() && whi - wlo > FRAC_PI_2;
    let tri = Poly::triangle(&t.v);
    let mut out = Vec::new();
    for i in ilo as usize..=ihi as usize {
        let mut slab = tri;
        if i > 0 {
            let (n, d) = grid.band_plane(i);
            slab = slab.clip(n, d, false);
        }
        if i + 1 < grid.nb {
            let (n, d) = grid.band_plane(i + 1);
            slab = slab.clip(n, d, true);
        }
        if slab.n < 3 {
            continue;
        }
        let nw = grid.nw[i] as i64;
        let (mut jlo, mut jhi) = if all_around {
            (0, nw - 1)
        } else {
            floor_range(ws.iter().map(|w| w / grid.dw[i]))
        };
        if !grid.wrap {
            jlo = jlo.clamp(0, nw - 1);
            jhi = jhi.clamp(0, nw - 1);
        }
        for j in jlo..=jhi {
            let mut cell = slab;
            if grid.wrap || j > 0 {
                let (n, d) = grid.w_plane(i, j);
                cell = cell.clip(n, d, false);
            }
            if grid.wrap || j + 1 < nw {
                let (n, d) = grid.w_plane(i, j + 1);
                cell = cell.clip(n, d, true);
            }
            if cell.n < 3 {
                continue;
            }
            let (area, centroid) = cell.area_centroid(t.n);
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for &p in &cell.v[..cell.n] {
                // A point on the axis (a pole) has no angle.
                let c = [grid.u(p), grid.w_local(p, i, j)];
                let dims = if grid.on_axis(p) { 1 } else { 2 };
                for k in 0..dims {
                    lo[k] = lo[k].min(c[k]);
                    hi[k] = hi[k].max(c[k]);
                }
            }
            out.push(Fragment {
                key: (i, grid.column(i, j)),
                area,
                centroid,
                normal: t.n,
                lo,
                hi,
                j,
            });
        }
    }
    out
}

/// Elements of a region with a chart.
pub(super) fn patches(tris: &[Tri], region: &[u32], grid: &Grid, size: f64) -> Vec<Patch> {
    let mut frags: Vec<Fragment> = region
        .par_iter()
        .flat_map_iter(|&t| fragments(grid, &tris[t as usize]))
        .collect();
    frags.par_sort_by_key(|f| f.key);
    let mut keys: Vec<(usize, usize)> = Vec::new();
    let mut cells: Vec<Patch> = Vec::new();
    let mut boxes: Vec<([f64; 2], [f64; 2], i64)> = Vec::new();
    for f in &frags {
        if keys.last() != Some(&f.key) {
            keys.push(f.key);
            cells.push(Patch {
                tangent: Some(grid.axis()),
                ..Patch::default()
            });
            boxes.push(([f64::INFINITY; 2], [f64::NEG_INFINITY; 2], f.j));
        }
        let p = cells.last_mut().expect("a cell was pushed");
        p.add(f.area, f.centroid, f.normal);
        let b = boxes.last_mut().expect("a box was pushed");
        for k in 0..2 {
            b.0[k] = b.0[k].min(f.lo[k]);
            b.1[k] = b.1[k].max(f.hi[k]);
        }
    }
    // Corners: those of the box in (u, w) around the cell's fragments.
    for ((p, (lo, hi, j)), key) in cells.iter_mut().zip(&boxes).zip(&keys) {
        // A cell whose corners all lie on the axis has no angle range.
        let (wlo, whi) = if lo[1] <= hi[1] {
            (lo[1], hi[1])
        } else {
            (0.0, 0.0)
        };
        p.corners = [(lo[0], wlo), (hi[0], wlo), (hi[0], whi), (lo[0], whi)]
            .map(|(u, w)| grid.point(u, key.0, *j, w))
            .to_vec();
    }
    let index: HashMap<(usize, usize), usize> =
        keys.iter().enumerate().map(|(k, &key)| (key, k)).collect();
    let neighbours = |k: usize| -> Vec<Vec<usize>> {
        let (i, j) = keys[k];
        let mut tiers = vec![Vec::new(), Vec::new()];
        let mut look = |tier: usize, ii: i64, jj: i64| {
            if ii < 0 || ii >= grid.nb as i64 {
                return;
            }
            let n = grid.nw[ii as usize] as i64;
            let jj = if grid.wrap { jj.rem_euclid(n) } else { jj };
            if (0..n).contains(&jj) {
                if let Some(&c) = index.get(&(ii as usize, jj as usize)) {
                    tiers[tier].push(c);
                }
            }
        };
        look(0, i as i64, j as i64 - 1);
        look(0, i as i64, j as i64 + 1);
        for ii in [i as i64 - 1, i as i64 + 1] {
            if ii < 0 || ii >= grid.nb as i64 {
                continue;
            }
            // The cell of band ii across from the middle of (i, j).
            let jj =
                ((j as f64 + 0.5) * grid.nw[ii as usize] as f64 / grid.nw[i] as f64).floor() as i64;
            look(0, ii, jj);
            look(1, ii, jj - 1);
            look(1, ii, jj + 1);
        }
        tiers
    };
    merge_small(cells, size, neighbours)
}

#[cfg(test)]
mod tests {
    use super::wrap_pi;

    #[test]
    fn wrap_pi_maps_into_minus_pi_pi() {
        for x in [-7.0, -3.2, 0.0, 3.1, 3.2, 9.5] {
            let y = wrap_pi(x);
            assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&y));
            let turns = (x - y) / std::f64::consts::TAU;
            assert!((turns - turns.round()).abs() < 1e-12);
        }
    }
}
