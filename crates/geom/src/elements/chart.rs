//! Structured elements on planar and cylindrical regions.
//!
//! Such a region has a chart `(u, w)` whose grid lines are planes: on a
//! plane, `u` and `w` are coordinates along two orthogonal in-plane axes;
//! on a cylinder, `u` runs along the axis and `w` is the angle about it
//! (grid lines: planes normal to the axis and half-planes through it). The
//! grid has `round(extent / size)` cells along each coordinate, so cells
//! are `size x size` to within half a cell over the extent. Every triangle
//! is clipped exactly against the cells it overlaps (the outermost rows
//! and columns are open, so the cells partition the region), and each
//! cell's fragments are summed into a patch. Cells below `AREA_MIN size^2`
//! (cut by the region's boundary) are merged into a neighbouring cell.

use super::patch::{merge_small, orthogonal_unit, Patch};
use super::regions::Tri;
use crate::sdf::{add, cross, dot, scale, sub};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rayon::prelude::*;
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

/// A region is planar when every normal is within this of `1` in cosine
/// of the mean normal (1.4e-4 rad).
const PLANAR_COS_TOL: f64 = 1e-8;
/// Largest eigenvalue of `mean(n n^T)` along the axis of a cylinder (the
/// facets of a meshed cylinder tilt a little off the axis).
const CYLINDER_AXIAL_EIG: f64 = 0.02;
/// Largest distance of a vertex from the fitted cylinder, relative to its
/// radius.
const CYLINDER_TOL: f64 = 1e-5;
/// Largest cell side, in element sizes (full cells stay below `1.44
/// size^2`).
const MAX_CELL: f64 = 1.2;
/// Fewest cells around a closed cylinder for a chart.
const MIN_CELLS_AROUND: usize = 4;

/// The chart's geometry.
#[derive(Debug, Clone, Copy)]
enum Kind {
    /// `u = (p - o).eu`, `w = (p - o).ev`.
    Plane {
        o: [f64; 3],
        eu: [f64; 3],
        ev: [f64; 3],
    },
    /// `u = (p - c).a`, `w` the angle of `p - c` in the frame `(e1, e2)`
    /// less `w0`.
    Cylinder {
        c: [f64; 3],
        a: [f64; 3],
        e1: [f64; 3],
        e2: [f64; 3],
        r: f64,
    },
}

/// A grid on a chart: `nu x nw` cells of `du x dw` from `(u0, w0)`; `wrap`
/// for a closed cylinder (cells `0` and `nw - 1` are neighbours).
#[derive(Debug, Clone, Copy)]
pub(super) struct Grid {
    kind: Kind,
    u0: f64,
    du: f64,
    nu: usize,
    w0: f64,
    dw: f64,
    nw: usize,
    wrap: bool,
}

/// What a detected chart is, for the statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ChartKind {
    Plane,
    Cylinder,
}

impl Grid {
    pub fn kind(&self) -> ChartKind {
        match self.kind {
            Kind::Plane { .. } => ChartKind::Plane,
            Kind::Cylinder { .. } => ChartKind::Cylinder,
        }
    }

    /// `u` of a point.
    fn u(&self, p: [f64; 3]) -> f64 {
        match self.kind {
            Kind::Plane { o, eu, .. } => dot(sub(p, o), eu),
            Kind::Cylinder { c, a, .. } => dot(sub(p, c), a),
        }
    }

    /// Raw `w` of a point: the in-plane coordinate, or the angle in
    /// `(-pi, pi]`.
    fn w_raw(&self, p: [f64; 3]) -> f64 {
        match self.kind {
            Kind::Plane { o, ev, .. } => dot(sub(p, o), ev),
            Kind::Cylinder { c, e1, e2, .. } => {
                let d = sub(p, c);
                dot(d, e2).atan2(dot(d, e1))
            }
        }
    }

    /// `w - w0` of the corners of a triangle, the angles unwrapped from the
    /// first corner (open arcs are placed in a window centred on the arc,
    /// so their ends never wrap).
    fn w_of(&self, v: &[[f64; 3]]) -> Vec<f64> {
        let raw: Vec<f64> = v.iter().map(|&p| self.w_raw(p)).collect();
        match self.kind {
            Kind::Plane { .. } => raw.iter().map(|w| w - self.w0).collect(),
            Kind::Cylinder { .. } => {
                let half = 0.5 * self.dw * self.nw as f64;
                let first = if self.wrap {
                    (raw[0] - self.w0).rem_euclid(TAU)
                } else {
                    wrap_pi(raw[0] - self.w0 - half) + half
                };
                raw.iter().map(|w| first + wrap_pi(w - raw[0])).collect()
            }
        }
    }

    /// The half-space `u >= u0 + i du` as `(normal, offset)`.
    fn u_plane(&self, i: usize) -> ([f64; 3], f64) {
        let val = self.u0 + i as f64 * self.du;
        match self.kind {
            Kind::Plane { o, eu, .. } => (eu, dot(eu, o) + val),
            Kind::Cylinder { c, a, .. } => (a, dot(a, c) + val),
        }
    }

    /// The half-space `w >= j dw` (locally, for an angle) as `(normal,
    /// offset)`.
    fn w_plane(&self, j: i64) -> ([f64; 3], f64) {
        let val = self.w0 + j as f64 * self.dw;
        match self.kind {
            Kind::Plane { o, ev, .. } => (ev, dot(ev, o) + val),
            Kind::Cylinder { c, e1, e2, .. } => {
                let m = add(scale(e1, -val.sin()), scale(e2, val.cos()));
                (m, dot(m, c))
            }
        }
    }

    /// A point of cell `(i, j)` from its `u` and its `w` relative to the
    /// cell's lower `w` line.
    fn point(&self, u: f64, j: i64, w_local: f64) -> [f64; 3] {
        let w = self.w0 + j as f64 * self.dw + w_local;
        match self.kind {
            Kind::Plane { o, eu, ev } => add(o, add(scale(eu, u), scale(ev, w))),
            Kind::Cylinder { c, a, e1, e2, r } => add(
                c,
                add(
                    scale(a, u),
                    scale(add(scale(e1, w.cos()), scale(e2, w.sin())), r),
                ),
            ),
        }
    }

    /// `w` of `p` relative to the lower `w` line of column `j`.
    fn w_local(&self, p: [f64; 3], j: i64) -> f64 {
        let base = self.w0 + j as f64 * self.dw;
        match self.kind {
            Kind::Plane { .. } => self.w_raw(p) - base,
            Kind::Cylinder { .. } => wrap_pi(self.w_raw(p) - base),
        }
    }

    /// The chart's first axis, the elements' tangent.
    fn axis(&self) -> [f64; 3] {
        match self.kind {
            Kind::Plane { eu, .. } => eu,
            Kind::Cylinder { a, .. } => a,
        }
    }

    fn column(&self, j: i64) -> usize {
        if self.wrap {
            j.rem_euclid(self.nw as i64) as usize
        } else {
            j.clamp(0, self.nw as i64 - 1) as usize
        }
    }
}

fn wrap_pi(x: f64) -> f64 {
    x - TAU * ((x + PI) / TAU).floor()
}

/// Cells along an extent `len`: `(count, cell size)`; `round(len / size)`
/// cells, more when that leaves cells over `MAX_CELL size`.
fn cells(len: f64, size: f64) -> (usize, f64) {
    let mut n = ((len / size).round() as usize).max(1);
    while len / n as f64 > MAX_CELL * size {
        n += 1;
    }
    (n, len / n as f64)
}

/// The chart of a region, when the region is planar or cylindrical.
pub(super) fn detect(tris: &[Tri], region: &[u32], open: &[u8], size: f64) -> Option<Grid> {
    let area: f64 = region.iter().map(|&t| tris[t as usize].area).sum();
    let nsum = region.iter().fold([0.0; 3], |s, &t| {
        let t = &tris[t as usize];
        add(s, scale(t.n, t.area))
    });
    let m = scale(nsum, 1.0 / crate::sdf::norm(nsum).max(f64::MIN_POSITIVE));
    if region
        .iter()
        .all(|&t| dot(tris[t as usize].n, m) >= 1.0 - PLANAR_COS_TOL)
    {
        return Some(plane(tris, region, open, m, size));
    }
    cylinder(tris, region, area, size)
}

fn plane(tris: &[Tri], region: &[u32], open: &[u8], n: [f64; 3], size: f64) -> Grid {
    // First axis along the longest boundary edge (a box face's side).
    let mut best = ([1.0, 0.0, 0.0], 0.0);
    for &t in region {
        let tri = &tris[t as usize];
        for k in 0..3 {
            if open[t as usize] & (1 << k) != 0 {
                let e = sub(tri.v[(k + 1) % 3], tri.v[k]);
                let l = dot(e, e);
                if l > best.1 {
                    best = (e, l);
                }
            }
        }
    }
    let eu = orthogonal_unit(best.0, n);
    let ev = cross(n, eu);
    let o = tris[region[0] as usize].v[0];
    let kind = Kind::Plane { o, eu, ev };
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for &t in region {
        for &p in &tris[t as usize].v {
            let d = sub(p, o);
            let c = [dot(d, eu), dot(d, ev)];
            for k in 0..2 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
            }
        }
    }
    let (nu, du) = cells(hi[0] - lo[0], size);
    let (nw, dw) = cells(hi[1] - lo[1], size);
    Grid {
        kind,
        u0: lo[0],
        du,
        nu,
        w0: lo[1],
        dw,
        nw,
        wrap: false,
    }
}

fn cylinder(tris: &[Tri], region: &[u32], area: f64, size: f64) -> Option<Grid> {
    let mut mm = Matrix3::<f64>::zeros();
    for &t in region {
        let t = &tris[t as usize];
        let n = Vector3::from(t.n);
        mm += n * n.transpose() * (t.area / area);
    }
    let e = SymmetricEigen::new(mm);
    let k = e.eigenvalues.imin();
    if e.eigenvalues[k] > CYLINDER_AXIAL_EIG {
        return None;
    }
    let col = e.eigenvectors.column(k);
    let mut a = [col[0], col[1], col[2]];
    let big = (0..3).max_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs()))?;
    if a[big] < 0.0 {
        a = scale(a, -1.0);
    }
    let least = (0..3).min_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs()))?;
    let mut ax = [0.0; 3];
    ax[least] = 1.0;
    let e1 = orthogonal_unit(ax, a);
    let e2 = cross(a, e1);
    let (c, r) = fit_circle(tris, region, e1, e2)?;
    let kind = Kind::Cylinder { c, a, e1, e2, r };
    let probe = Grid {
        kind,
        u0: 0.0,
        du: 1.0,
        nu: 1,
        w0: 0.0,
        dw: TAU,
        nw: 1,
        wrap: true,
    };
    // Every normal radial (all outward or all inward), every vertex on it.
    let mut sign = 0.0;
    let mut thetas = Vec::with_capacity(3 * region.len());
    let mut span = 0.0f64;
    let (mut ulo, mut uhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &t in region {
        let t = &tris[t as usize];
        let d = sub(t.centroid(), c);
        let radial = sub(d, scale(a, dot(d, a)));
        let cosang = dot(radial, t.n) / crate::sdf::norm(radial);
        if cosang.abs() < 0.5 || cosang * sign < 0.0 {
            return None;
        }
        sign = cosang.signum();
        for &p in &t.v {
            let d = sub(p, c);
            let rad = crate::sdf::norm(sub(d, scale(a, dot(d, a))));
            if (rad - r).abs() > CYLINDER_TOL * r {
                return None;
            }
            let u = dot(d, a);
            ulo = ulo.min(u);
            uhi = uhi.max(u);
            thetas.push(probe.w_raw(p));
        }
        let w = probe.w_of(&t.v);
        let (lo, hi) = w
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
        span = span.max(hi - lo);
    }
    let (nu, du) = cells(uhi - ulo, size);
    let (closed, w0, arc) = angular_range(&mut thetas, span);
    let (nw, dw) = cells(arc * r, size);
    if closed && nw < MIN_CELLS_AROUND {
        return None;
    }
    Some(Grid {
        kind,
        u0: ulo,
        du,
        nu,
        w0,
        dw: dw / r,
        nw,
        wrap: closed,
    })
}

/// The angles a region covers: `(closed, start, arc)`. It is closed when
/// no gap between the angles of its vertices is wider than 1.5 times the
/// widest triangle (`span`); otherwise the arc runs from the far side of
/// the widest gap.
fn angular_range(thetas: &mut [f64], span: f64) -> (bool, f64, f64) {
    thetas.sort_by(f64::total_cmp);
    let mut gap = (thetas[0] + TAU - thetas[thetas.len() - 1], thetas[0]);
    for w in thetas.windows(2) {
        if w[1] - w[0] > gap.0 {
            gap = (w[1] - w[0], w[1]);
        }
    }
    if gap.0 <= 1.5 * span + 1e-12 {
        (true, 0.0, TAU)
    } else {
        (false, gap.1, TAU - gap.0)
    }
}

/// Centre (on the axis) and radius of the circle through the vertices of
/// the region seen along `a` (algebraic least squares, Kasa).
fn fit_circle(tris: &[Tri], region: &[u32], e1: [f64; 3], e2: [f64; 3]) -> Option<([f64; 3], f64)> {
    let o = tris[region[0] as usize].v[0];
    let mut m = Matrix3::<f64>::zeros();
    let mut rhs = Vector3::<f64>::zeros();
    for &t in region {
        for &p in &tris[t as usize].v {
            let d = sub(p, o);
            let (x, y) = (dot(d, e1), dot(d, e2));
            let row = Vector3::new(x, y, 1.0);
            m += row * row.transpose();
            rhs -= row * (x * x + y * y);
        }
    }
    let s = m.lu().solve(&rhs)?;
    let (cx, cy) = (-0.5 * s[0], -0.5 * s[1]);
    let r2 = cx * cx + cy * cy - s[2];
    if !(r2 > 0.0 && r2.is_finite()) {
        return None;
    }
    let c = add(o, add(scale(e1, cx), scale(e2, cy)));
    Some((c, r2.sqrt()))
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

/// One clipped piece of a triangle in cell `(i, j)`.
struct Fragment {
    key: (usize, usize),
    area: f64,
    centroid: [f64; 3],
    normal: [f64; 3],
    /// `(u, w_local)` bounds of its corners.
    lo: [f64; 2],
    hi: [f64; 2],
    /// Unwrapped column, for mapping the bounds back.
    j: i64,
}

fn fragments(grid: &Grid, t: &Tri) -> Vec<Fragment> {
    let us: Vec<f64> = t.v.iter().map(|&p| grid.u(p)).collect();
    let ws = grid.w_of(&t.v);
    let range = |x: &[f64], d: f64| {
        let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        ((lo / d).floor() as i64, (hi / d).floor() as i64)
    };
    let (ilo, ihi) = range(&us.iter().map(|u| u - grid.u0).collect::<Vec<_>>(), grid.du);
    let (ilo, ihi) = (
        ilo.clamp(0, grid.nu as i64 - 1) as usize,
        ihi.clamp(0, grid.nu as i64 - 1) as usize,
    );
    let (mut jlo, mut jhi) = range(&ws, grid.dw);
    if !grid.wrap {
        jlo = jlo.clamp(0, grid.nw as i64 - 1);
        jhi = jhi.clamp(0, grid.nw as i64 - 1);
    }
    let tri = Poly::triangle(&t.v);
    let mut out = Vec::new();
    for i in ilo..=ihi {
        let mut slab = tri;
        if i > 0 {
            let (n, d) = grid.u_plane(i);
            slab = slab.clip(n, d, false);
        }
        if i + 1 < grid.nu {
            let (n, d) = grid.u_plane(i + 1);
            slab = slab.clip(n, d, true);
        }
        if slab.n < 3 {
            continue;
        }
        for j in jlo..=jhi {
            let mut cell = slab;
            if grid.wrap || j > 0 {
                let (n, d) = grid.w_plane(j);
                cell = cell.clip(n, d, false);
            }
            if grid.wrap || j + 1 < grid.nw as i64 {
                let (n, d) = grid.w_plane(j + 1);
                cell = cell.clip(n, d, true);
            }
            if cell.n < 3 {
                continue;
            }
            let (area, centroid) = cell.area_centroid(t.n);
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for &p in &cell.v[..cell.n] {
                let c = [grid.u(p), grid.w_local(p, j)];
                for k in 0..2 {
                    lo[k] = lo[k].min(c[k]);
                    hi[k] = hi[k].max(c[k]);
                }
            }
            out.push(Fragment {
                key: (i, grid.column(j)),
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
    for (p, (lo, hi, j)) in cells.iter_mut().zip(&boxes) {
        p.corners = [
            (lo[0], lo[1]),
            (hi[0], lo[1]),
            (hi[0], hi[1]),
            (lo[0], hi[1]),
        ]
        .map(|(u, w)| grid.point(u, *j, w))
        .to_vec();
    }
    let index: HashMap<(usize, usize), usize> =
        keys.iter().enumerate().map(|(k, &key)| (key, k)).collect();
    let nw = grid.nw as i64;
    let neighbours = |k: usize| -> Vec<Vec<usize>> {
        let (i, j) = (keys[k].0 as i64, keys[k].1 as i64);
        let look = |d: &[(i64, i64)]| -> Vec<usize> {
            d.iter()
                .filter_map(|&(di, dj)| {
                    let (ii, mut jj) = (i + di, j + dj);
                    if grid.wrap {
                        jj = jj.rem_euclid(nw);
                    }
                    if ii < 0 || jj < 0 {
                        return None;
                    }
                    index.get(&(ii as usize, jj as usize)).copied()
                })
                .collect()
        };
        vec![
            look(&[(-1, 0), (1, 0), (0, -1), (0, 1)]),
            look(&[(-1, -1), (-1, 1), (1, -1), (1, 1)]),
        ]
    };
    merge_small(cells, size, neighbours)
}
