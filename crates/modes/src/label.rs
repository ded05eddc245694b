//! Names for mode shapes, from the free-surface shape alone.
//!
//! A free surface whose outline is a disc is labelled by its dominant
//! azimuthal order `m` (the share of the shape's `M`-norm carried by
//! `cos m theta, sin m theta` on rings around the centre): `m = 0` is
//! axisymmetric, `m >= 1` azimuthal. Any other outline is labelled by the
//! cosine of its bounding rectangle, `cos(m pi x' / Lx) cos(n pi y' / Ly)`
//! with `m, n <= 4`, that correlates best with the shape: half-waves along
//! the tank's axis only (the longer side when the tank has none) are
//! longitudinal, across it only transverse, along both mixed.

use serde::Serialize;
use std::f64::consts::PI;

/// What a mode looks like on the free surface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Label {
    /// `longitudinal`, `transverse`, `mixed`, `axisymmetric` or `azimuthal`.
    pub kind: String,
    /// Half-waves along x (rectangular outlines), or the azimuthal order
    /// (round ones).
    pub m: u32,
    /// Half-waves along y (rectangular outlines; 0 for round ones).
    pub n: u32,
    /// How much of the shape the named pattern explains, 0..1 (a
    /// correlation, or a share of the norm for round outlines).
    pub fit: f64,
    /// One word and the numbers, as the table prints it.
    pub text: String,
}

/// The label of a shape `phi` at surface points `xy` with quadrature
/// weights `w` (lumped surface mass); `axis` is the tank's horizontal axis
/// (0: x, 1: y), if it has one.
pub fn label(xy: &[[f64; 2]], w: &[f64], phi: &[f64], axis: Option<usize>) -> Label {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    let mut area = 0.0;
    for (p, &wi) in xy.iter().zip(w) {
        if wi > 0.0 {
            for a in 0..2 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
            area += wi;
        }
    }
    let size = [hi[0] - lo[0], hi[1] - lo[1]];
    let norm2: f64 = phi.iter().zip(w).map(|(f, w)| w * f * f).sum();
    if let Some((centre, radius)) = disc(xy, w, area) {
        return round(xy, w, phi, centre, radius, norm2);
    }
    let mut best = (0, 0, -1.0);
    for m in 0..=4u32 {
        for n in 0..=4u32 {
            if m == 0 && n == 0 {
                continue;
            }
            let (mut fb, mut bb) = (0.0, 0.0);
            for ((p, &wi), &f) in xy.iter().zip(w).zip(phi) {
                let b = (m as f64 * PI * (p[0] - lo[0]) / size[0]).cos()
                    * (n as f64 * PI * (p[1] - lo[1]) / size[1]).cos();
                fb += wi * f * b;
                bb += wi * b * b;
            }
            let c = fb.abs() / (norm2 * bb).sqrt();
            if c > best.2 {
                best = (m, n, c);
            }
        }
    }
    let (m, n, fit) = best;
    let x_long = match axis {
        Some(a) => a == 0,
        None => size[0] >= size[1],
    };
    let (kind, count) = match (m, n) {
        (m, 0) => (
            if x_long { "longitudinal" } else { "transverse" },
            m.to_string(),
        ),
        (0, n) => (
            if x_long { "transverse" } else { "longitudinal" },
            n.to_string(),
        ),
        (m, n) => ("mixed", format!("{m}-{n}")),
    };
    Label {
        kind: kind.into(),
        m,
        n,
        fit,
        text: format!("{kind} {count}"),
    }
}

/// The centre and radius of the outline when it is a disc, from the
/// surface's second moments about its centroid: isotropic (`Ixx`, `Iyy`
/// equal and `Ixy` zero, to 3 % of the larger) and as compact as a disc,
/// `A^2 / (2 pi J) >= 0.97` with `J = Ixx + Iyy` (1 for a disc, 0.955 for a
/// square, less for anything longer). Moments, not the outline's extent:
/// the grid's nodes at the rim carry slivers of cut cells, so the nodes'
/// bounding box is up to a cell wider than the disc (the full diameter of a
/// sphere for a surface below its equator), while the lumped weights
/// integrate the moments to the discretisation's accuracy. The radius is
/// the disc's of the same polar moment, `sqrt(2 J / A)`.
fn disc(xy: &[[f64; 2]], w: &[f64], area: f64) -> Option<([f64; 2], f64)> {
    if area <= 0.0 {
        return None;
    }
    let mut c = [0.0; 2];
    for (p, &wi) in xy.iter().zip(w) {
        c[0] += wi * p[0] / area;
        c[1] += wi * p[1] / area;
    }
    let (mut ixx, mut iyy, mut ixy) = (0.0, 0.0, 0.0);
    for (p, &wi) in xy.iter().zip(w) {
        let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
        ixx += wi * dx * dx;
        iyy += wi * dy * dy;
        ixy += wi * dx * dy;
    }
    let (big, j) = (ixx.max(iyy), ixx + iyy);
    let isotropic = (ixx - iyy).abs() <= 0.03 * big && ixy.abs() <= 0.03 * big;
    let compact = area * area / (2.0 * PI * j) >= 0.97;
    (j > 0.0 && isotropic && compact).then(|| (c, (2.0 * j / area).sqrt()))
}

/// The azimuthal order that carries most of `phi` on a disc of radius `r`
/// around `c` (8 rings).
fn round(xy: &[[f64; 2]], w: &[f64], phi: &[f64], c: [f64; 2], r: f64, norm2: f64) -> Label {
    const RINGS: usize = 8;
    let mut best = (0u32, -1.0);
    for m in 0..=4u32 {
        // Per ring: the Fourier coefficient of order m and the ring weight.
        let mut re = [0.0; RINGS];
        let mut im = [0.0; RINGS];
        let mut wr = [0.0; RINGS];
        for ((p, &wi), &f) in xy.iter().zip(w).zip(phi) {
            let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
            let ring = ((dx.hypot(dy) / r * RINGS as f64) as usize).min(RINGS - 1);
            let t = m as f64 * dy.atan2(dx);
            re[ring] += wi * f * t.cos();
            im[ring] += wi * f * t.sin();
            wr[ring] += wi;
        }
        // Share of the norm: |a|^2 / (ring weight) per ring, times 2 for
        // m >= 1 (cos and sin each carry half a unit's norm).
        let k = if m == 0 { 1.0 } else { 2.0 };
        let share: f64 = (0..RINGS)
            .filter(|&i| wr[i] > 0.0)
            .map(|i| k * (re[i] * re[i] + im[i] * im[i]) / wr[i])
            .sum::<f64>()
            / norm2;
        if share > best.1 {
            best = (m, share);
        }
    }
    let (m, fit) = best;
    let kind = if m == 0 { "axisymmetric" } else { "azimuthal" };
    Label {
        kind: kind.into(),
        m,
        n: 0,
        fit: fit.min(1.0),
        text: if m == 0 {
            kind.to_string()
        } else {
            format!("{kind} {m}")
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(lx: f64, ly: f64, keep: impl Fn(f64, f64) -> bool) -> (Vec<[f64; 2]>, Vec<f64>) {
        let (mut xy, mut w) = (Vec::new(), Vec::new());
        let n = 40;
        for i in 0..=n {
            for j in 0..=n {
                let (x, y) = (lx * i as f64 / n as f64, ly * j as f64 / n as f64);
                if keep(x, y) {
                    xy.push([x, y]);
                    w.push(lx * ly / (n * n) as f64);
                }
            }
        }
        (xy, w)
    }

    #[test]
    fn rectangular_patterns_are_named_by_the_longer_side() {
        let (xy, w) = grid(2.0, 1.0, |_, _| true);
        let phi: Vec<f64> = xy.iter().map(|p| (PI * p[0] / 2.0).cos()).collect();
        let l = label(&xy, &w, &phi, None);
        assert_eq!((l.kind.as_str(), l.m, l.n), ("longitudinal", 1, 0));
        assert!(l.fit > 0.99);
        let phi: Vec<f64> = xy.iter().map(|p| (PI * p[1]).cos()).collect();
        assert_eq!(label(&xy, &w, &phi, None).text, "transverse 1");
        let phi: Vec<f64> = xy
            .iter()
            .map(|p| (PI * p[0] / 2.0).cos() * (PI * p[1]).cos())
            .collect();
        assert_eq!(label(&xy, &w, &phi, None).text, "mixed 1-1");
    }

    #[test]
    fn disc_patterns_are_named_by_their_azimuthal_order() {
        let (xy, w) = grid(2.0, 2.0, |x, y| (x - 1.0).hypot(y - 1.0) <= 1.0);
        let phi: Vec<f64> = xy.iter().map(|p| p[0] - 1.0).collect();
        let l = label(&xy, &w, &phi, None);
        assert_eq!((l.kind.as_str(), l.m), ("azimuthal", 1), "{l:?}");
        let phi: Vec<f64> = xy
            .iter()
            .map(|p| (p[0] - 1.0).powi(2) + (p[1] - 1.0).powi(2) - 0.5)
            .collect();
        assert_eq!(label(&xy, &w, &phi, None).kind, "axisymmetric");
    }

    #[test]
    fn a_disc_with_slivers_at_its_rim_is_round_and_a_square_is_not() {
        // A disc of radius 0.8 inside a 2 x 2 grid whose nodes outside it
        // keep a sliver of weight (as cut cells at a sphere's rim do): the
        // nodes span the whole square, the moments are the disc's.
        let (xy, mut w) = grid(2.0, 2.0, |_, _| true);
        for (p, wi) in xy.iter().zip(w.iter_mut()) {
            if (p[0] - 1.0).hypot(p[1] - 1.0) > 0.8 {
                *wi *= 1e-6;
            }
        }
        let phi: Vec<f64> = xy.iter().map(|p| p[1] - 1.0).collect();
        let l = label(&xy, &w, &phi, None);
        assert_eq!((l.kind.as_str(), l.m), ("azimuthal", 1), "{l:?}");
        let c = disc(&xy, &w, w.iter().sum()).expect("a disc");
        assert!((c.1 - 0.8).abs() < 0.02, "radius {}", c.1);
        // A square (A^2 / (2 pi J) = 0.955) keeps the rectangular names.
        let (xy, w) = grid(1.0, 1.0, |_, _| true);
        assert!(disc(&xy, &w, w.iter().sum()).is_none());
        let phi: Vec<f64> = xy.iter().map(|p| (PI * p[0]).cos()).collect();
        assert_eq!(label(&xy, &w, &phi, None).text, "longitudinal 1");
    }
}
