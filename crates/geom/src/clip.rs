//! Volume of a tank below a horizontal plane, and the fill level for a
//! volume.
//!
//! By the divergence theorem with the field `F = (0, 0, z - level)`
//! (`div F = 1`, and `F = 0` on the plane, so the cap on the plane adds
//! nothing), the volume of a closed outward mesh below `z = level` is the sum
//! over the parts of the triangles below the plane of
//! `integral (z - level) n_z dA = A_z * mean(z - level)`, where `A_z` is the
//! vertical component of the part's area vector. The result is exact for the
//! polyhedron.

// Index loops over small fixed arrays and parallel arrays read best as such.
#![allow(clippy::needless_range_loop)]

use crate::error::{GeomError, Result};
use crate::mesh::Mesh;
use rayon::prelude::*;

/// Contribution of triangle `(p, q, r)` given as `(x, y, h)` with
/// `h = z - level`, all `h <= 0`.
#[inline]
fn below_term(p: [f64; 3], q: [f64; 3], r: [f64; 3]) -> f64 {
    let az = 0.5 * ((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]));
    az * (p[2] + q[2] + r[2]) / 3.0
}

/// Volume contribution of one triangle clipped to `h <= 0`.
fn clipped_term(c: [[f64; 3]; 3]) -> f64 {
    let below = c.iter().filter(|p| p[2] <= 0.0).count();
    if below == 3 {
        return below_term(c[0], c[1], c[2]);
    }
    if below == 0 {
        return 0.0;
    }
    // Sutherland-Hodgman against h <= 0; at most 4 vertices.
    let mut poly = [[0.0f64; 3]; 4];
    let mut m = 0;
    for k in 0..3 {
        let (a, b) = (c[k], c[(k + 1) % 3]);
        if a[2] <= 0.0 {
            poly[m] = a;
            m += 1;
        }
        if (a[2] <= 0.0) != (b[2] <= 0.0) {
            let s = a[2] / (a[2] - b[2]);
            poly[m] = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), 0.0];
            m += 1;
        }
    }
    (1..m - 1)
        .map(|k| below_term(poly[0], poly[k], poly[k + 1]))
        .sum()
}

/// Volume (m^3) of the part of a closed, outward-oriented mesh below the
/// plane `z = level`. Exact for the polyhedron up to round-off; 0 below the
/// mesh and the whole volume above it. For an open or inconsistently
/// oriented mesh the number has no meaning.
pub fn volume_below(mesh: &Mesh, level: f64) -> f64 {
    let nt = mesh.triangles.len();
    // Fixed chunks summed in order: the same result for any thread count.
    const CHUNK: usize = 4096;
    let parts: Vec<f64> = (0..nt.div_ceil(CHUNK))
        .into_par_iter()
        .map(|ci| {
            (ci * CHUNK..((ci + 1) * CHUNK).min(nt))
                .map(|t| {
                    let k = mesh.corners(t);
                    let h = |p: [f64; 3]| [p[0], p[1], p[2] - level];
                    clipped_term([h(k[0]), h(k[1]), h(k[2])])
                })
                .sum::<f64>()
        })
        .collect();
    parts.iter().sum()
}

/// Fill level `z` (m) at which [`volume_below`] equals `target_volume`
/// (m^3), to a relative tolerance `tol` in volume (e.g. 1e-9), by Brent's
/// method on the monotone function `volume_below`.
///
/// Errors: [`GeomError::InvalidMesh`] when the mesh has no triangles or no
/// positive volume (open or inward); [`GeomError::InvalidParameter`] when the
/// target is outside `[0, volume]` or `tol` is not positive.
pub fn level_for_volume(mesh: &Mesh, target_volume: f64, tol: f64) -> Result<f64> {
    if mesh.is_empty() {
        return Err(GeomError::InvalidMesh("the mesh has no triangles".into()));
    }
    if !(tol > 0.0 && tol.is_finite()) {
        return Err(GeomError::param(
            "tol",
            format!("must be a positive number, got {tol}"),
        ));
    }
    let bb = mesh.bbox();
    let (zlo, zhi) = (bb.min[2], bb.max[2]);
    let total = volume_below(mesh, zhi);
    if total.is_nan() || total <= 0.0 {
        return Err(GeomError::InvalidMesh(format!(
            "the mesh encloses no positive volume ({total:e} m^3): it must be closed and \
             outward-oriented"
        )));
    }
    if !(target_volume >= 0.0 && target_volume <= total * (1.0 + tol)) {
        return Err(GeomError::param(
            "volume",
            format!("fill volume {target_volume:e} m^3 is outside [0, {total:e}] m^3"),
        ));
    }
    let atol = tol * target_volume.max(f64::MIN_POSITIVE);
    if target_volume <= atol {
        return Ok(zlo);
    }
    if (total - target_volume).abs() <= atol {
        return Ok(zhi);
    }
    let f = |z: f64| volume_below(mesh, z) - target_volume;
    // Brent's method (zeroin).
    let (mut a, mut b) = (zlo, zhi);
    let (mut fa, mut fb) = (-target_volume, total - target_volume);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let xtol = 2.0 * f64::EPSILON * b.abs().max(zhi - zlo);
        let m = 0.5 * (c - b);
        if fb.abs() <= atol || m.abs() <= xtol {
            return Ok(b);
        }
        if e.abs() >= xtol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (xtol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > xtol { d } else { xtol.copysign(m) };
        fb = f(b);
    }
    Ok(b)
}
