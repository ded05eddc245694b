//! Recognising the regions that get a chart: planes, cylinders (about any
//! axis, closed or an arc) and spheres (whole, or a cap such as a
//! hemispherical head, its axis normal to the rim).
//!
//! A region qualifies only when every vertex lies on the fitted surface to
//! `FIT_TOL` of its radius and every normal is radial, so meshes of other
//! shapes fall through to clustering.

use super::chart::{Axis, Grid, Kind};
use super::patch::{any_orthogonal, orthogonal_unit};
use super::regions::Tri;
use crate::vec3::{add, cross, dot, norm, scale, sub};
use nalgebra::{DMatrix, DVector, Matrix3, SymmetricEigen, Vector3};
use std::f64::consts::TAU;

/// A region is planar when every normal is within this of `1` in cosine
/// of the mean normal (1.4e-4 rad).
const PLANAR_COS_TOL: f64 = 1e-8;
/// Largest eigenvalue of `mean(n n^T)` along the axis of a cylinder (the
/// facets of a meshed cylinder tilt a little off the axis).
const CYLINDER_AXIAL_EIG: f64 = 0.02;
/// Largest distance of a vertex from the fitted cylinder or sphere,
/// relative to its radius.
const FIT_TOL: f64 = 1e-5;
/// Largest cell side, in element sizes (full cells stay below `1.44
/// size^2`).
const MAX_CELL: f64 = 1.2;
/// Fewest cells around a closed cylinder for a chart.
const MIN_CELLS_AROUND: usize = 4;

/// Cells along an extent `len`: `(count, cell size)`; `round(len / size)`
/// cells, more when that leaves cells over `MAX_CELL size`.
fn cells(len: f64, size: f64) -> (usize, f64) {
    let mut n = ((len / size).round() as usize).max(1);
    while len / n as f64 > MAX_CELL * size {
        n += 1;
    }
    (n, len / n as f64)
}

/// The chart of a region, when the region is a plane, a cylinder or a
/// sphere.
pub(super) fn detect(tris: &[Tri], region: &[u32], open: &[u8], size: f64) -> Option<Grid> {
    let area: f64 = region.iter().map(|&t| tris[t as usize].area).sum();
    let nsum = region.iter().fold([0.0; 3], |s, &t| {
        let t = &tris[t as usize];
        add(s, scale(t.n, t.area))
    });
    let m = scale(nsum, 1.0 / norm(nsum).max(f64::MIN_POSITIVE));
    if region
        .iter()
        .all(|&t| dot(tris[t as usize].n, m) >= 1.0 - PLANAR_COS_TOL)
    {
        return Some(plane(tris, region, open, m, size));
    }
    cylinder(tris, region, area, size).or_else(|| sphere(tris, region, open, size))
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
    let (nb, db) = cells(hi[0] - lo[0], size);
    let (nw, dw) = cells(hi[1] - lo[1], size);
    Grid {
        kind: Kind::Plane { o, eu, ev },
        b0: lo[0],
        db,
        nb,
        nw: vec![nw; nb],
        dw: vec![dw; nb],
        w0: lo[1],
        arc: hi[1] - lo[1],
        wrap: false,
    }
}

/// A frame `(e1, e2)` normal to the unit axis `a`, fixed by `a` alone.
fn frame(a: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let e1 = any_orthogonal(a);
    (e1, cross(a, e1))
}

/// `a` with its largest component positive.
fn canonical(a: [f64; 3]) -> [f64; 3] {
    let big = (0..3)
        .max_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs()))
        .unwrap_or(0);
    if a[big] < 0.0 {
        scale(a, -1.0)
    } else {
        a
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
    let a = canonical([col[0], col[1], col[2]]);
    let (e1, e2) = frame(a);
    let (c, r) = fit_circle(tris, region, e1, e2)?;
    let kind = Kind::Cylinder(Axis { c, a, e1, e2, r });
    let on = |p: [f64; 3]| {
        let d = sub(p, c);
        (norm(sub(d, scale(a, dot(d, a)))) - r).abs() <= FIT_TOL * r
    };
    let radial = |t: &Tri| {
        let d = sub(t.centroid(), c);
        let rad = sub(d, scale(a, dot(d, a)));
        dot(rad, t.n) / norm(rad)
    };
    if !on_and_radial(tris, region, on, radial) {
        return None;
    }
    let (ulo, uhi) = region
        .iter()
        .flat_map(|&t| tris[t as usize].v)
        .map(|p| dot(sub(p, c), a))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), u| {
            (l.min(u), h.max(u))
        });
    let (closed, w0, arc) = angles(tris, region, kind);
    let (nb, db) = cells(uhi - ulo, size);
    let (nw, dw) = cells(arc * r, size);
    if closed && nw < MIN_CELLS_AROUND {
        return None;
    }
    Some(Grid {
        kind,
        b0: ulo,
        db,
        nb,
        nw: vec![nw; nb],
        dw: vec![dw / r; nb],
        w0,
        arc,
        wrap: closed,
    })
}

fn sphere(tris: &[Tri], region: &[u32], open: &[u8], size: f64) -> Option<Grid> {
    let (c, r) = fit_sphere(tris, region)?;
    let on = |p: [f64; 3]| (norm(sub(p, c)) - r).abs() <= FIT_TOL * r;
    let radial = |t: &Tri| {
        let d = sub(t.centroid(), c);
        dot(d, t.n) / norm(d)
    };
    if !on_and_radial(tris, region, on, radial) {
        return None;
    }
    let a = sphere_axis(tris, region, open, c)?;
    let (e1, e2) = frame(a);
    let kind = Kind::Sphere(Axis { c, a, e1, e2, r });
    let polar = |p: [f64; 3]| {
        let d = sub(p, c);
        (dot(d, a) / norm(d)).clamp(-1.0, 1.0).acos()
    };
    let (plo, phi) = region
        .iter()
        .flat_map(|&t| tris[t as usize].v)
        .map(polar)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
            (l.min(x), h.max(x))
        });
    let (closed, w0, arc) = angles(tris, region, kind);
    let (nb, db) = cells(r * (phi - plo), size);
    let db = db / r;
    let mut nw = Vec::with_capacity(nb);
    let mut dw = Vec::with_capacity(nb);
    for k in 0..nb {
        let ring = r * (plo + (k as f64 + 0.5) * db).sin();
        let (n, _) = cells(arc * ring, size);
        nw.push(n);
        dw.push(arc / n as f64);
    }
    Some(Grid {
        kind,
        b0: plo,
        db,
        nb,
        nw,
        dw,
        w0,
        arc,
        wrap: closed,
    })
}

/// Every vertex on the surface (`on`) and every normal radial, all out of
/// or all into it (`radial`: the cosine to the radial direction).
fn on_and_radial(
    tris: &[Tri],
    region: &[u32],
    on: impl Fn([f64; 3]) -> bool,
    radial: impl Fn(&Tri) -> f64,
) -> bool {
    let mut sign = 0.0;
    for &t in region {
        let t = &tris[t as usize];
        let cosang = radial(t);
        if !(cosang.abs() >= 0.5 && cosang * sign >= 0.0 && t.v.iter().all(|&p| on(p))) {
            return false;
        }
        sign = cosang.signum();
    }
    true
}

/// Axis of a spherical region: normal to the plane of its rim (open edges),
/// pointing into the cap; `z` for a closed sphere.
fn sphere_axis(tris: &[Tri], region: &[u32], open: &[u8], c: [f64; 3]) -> Option<[f64; 3]> {
    let rim: Vec<[f64; 3]> = region
        .iter()
        .flat_map(|&t| (0..3).map(move |k| (t, k)))
        .filter(|&(t, k)| open[t as usize] & (1 << k) != 0)
        .map(|(t, k)| tris[t as usize].v[k])
        .collect();
    if rim.len() < 3 {
        return Some([0.0, 0.0, 1.0]);
    }
    let mean = scale(
        rim.iter().fold([0.0; 3], |s, &p| add(s, p)),
        1.0 / rim.len() as f64,
    );
    let mut cov = Matrix3::<f64>::zeros();
    for &p in &rim {
        let d = Vector3::from(sub(p, mean));
        cov += d * d.transpose();
    }
    let e = SymmetricEigen::new(cov);
    let col = e.eigenvectors.column(e.eigenvalues.imin());
    let mut a = [col[0], col[1], col[2]];
    // A plane rim only (a cap, a hemisphere).
    let r = norm(sub(rim[0], c));
    if rim
        .iter()
        .any(|&p| dot(sub(p, mean), a).abs() > FIT_TOL * r)
    {
        return None;
    }
    let centroid = region.iter().fold([0.0; 3], |s, &t| {
        let t = &tris[t as usize];
        add(s, scale(t.centroid(), t.area))
    });
    let area: f64 = region.iter().map(|&t| tris[t as usize].area).sum();
    if dot(sub(scale(centroid, 1.0 / area), mean), a) < 0.0 {
        a = scale(a, -1.0);
    }
    Some(a)
}

/// The angles about the chart's axis a region covers: `(closed, start,
/// arc)`. It is closed when no gap between the angles of its vertices is
/// wider than 1.5 times the widest triangle; otherwise the arc runs from
/// the far side of the widest gap. Vertices on the axis have no angle.
fn angles(tris: &[Tri], region: &[u32], kind: Kind) -> (bool, f64, f64) {
    let probe = Grid {
        kind,
        b0: 0.0,
        db: 1.0,
        nb: 1,
        nw: vec![1],
        dw: vec![TAU],
        w0: 0.0,
        arc: TAU,
        wrap: true,
    };
    let (c, a, r) = match kind {
        Kind::Cylinder(x) | Kind::Sphere(x) => (x.c, x.a, x.r),
        Kind::Plane { .. } => return (false, 0.0, 0.0),
    };
    let off_axis = |p: &[f64; 3]| {
        let d = sub(*p, c);
        norm(sub(d, scale(a, dot(d, a)))) > 1e-6 * r
    };
    let mut thetas = Vec::with_capacity(3 * region.len());
    let mut span = 0.0f64;
    for &t in region {
        let v: Vec<[f64; 3]> = tris[t as usize].v.into_iter().filter(off_axis).collect();
        thetas.extend(v.iter().map(|&p| probe.w_raw(p)));
        let w = probe.w_of(&v);
        let (lo, hi) = w
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
        span = span.max(hi - lo);
    }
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

/// Centre and radius of the circle (`K = 2`) or sphere (`K = 3`) through
/// `points` by algebraic least squares (Kasa): `|x|^2 + D . x + F = 0`.
fn fit_round<const K: usize>(points: impl Iterator<Item = [f64; K]>) -> Option<([f64; K], f64)> {
    let mut m = DMatrix::<f64>::zeros(K + 1, K + 1);
    let mut rhs = DVector::<f64>::zeros(K + 1);
    for p in points {
        let row = DVector::from_iterator(K + 1, p.iter().copied().chain([1.0]));
        m += &row * row.transpose();
        rhs -= &row * p.iter().map(|x| x * x).sum::<f64>();
    }
    let s = m.lu().solve(&rhs)?;
    let c: [f64; K] = std::array::from_fn(|k| -0.5 * s[k]);
    let r2 = c.iter().map(|x| x * x).sum::<f64>() - s[K];
    (r2 > 0.0 && r2.is_finite()).then(|| (c, r2.sqrt()))
}

/// Centre (on the axis) and radius of the circle through the vertices of
/// the region seen along the axis normal to `(e1, e2)`.
fn fit_circle(tris: &[Tri], region: &[u32], e1: [f64; 3], e2: [f64; 3]) -> Option<([f64; 3], f64)> {
    let o = tris[region[0] as usize].v[0];
    let pts = region.iter().flat_map(|&t| tris[t as usize].v).map(|p| {
        let d = sub(p, o);
        [dot(d, e1), dot(d, e2)]
    });
    let ([cx, cy], r) = fit_round(pts)?;
    Some((add(o, add(scale(e1, cx), scale(e2, cy))), r))
}

/// Centre and radius of the sphere through the vertices of the region.
fn fit_sphere(tris: &[Tri], region: &[u32]) -> Option<([f64; 3], f64)> {
    let o = tris[region[0] as usize].v[0];
    let pts = region
        .iter()
        .flat_map(|&t| tris[t as usize].v)
        .map(|p| sub(p, o));
    let (c, r) = fit_round(pts)?;
    Some((add(o, c), r))
}
