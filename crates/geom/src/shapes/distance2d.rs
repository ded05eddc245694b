//! Exact 2D distances to a segment and to an ellipse.

use std::f64::consts::FRAC_PI_2;

/// Distance from `(x, y)` to the segment `(x0, y0)-(x1, y1)`.
pub(super) fn seg_dist(x: f64, y: f64, x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
    let (dx, dy) = (x1 - x0, y1 - y0);
    let l2 = dx * dx + dy * dy;
    let s = if l2 > 0.0 {
        (((x - x0) * dx + (y - y0) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (x - x0 - s * dx).hypot(y - y0 - s * dy)
}

/// Distance from `(y0, y1)`, both `>= 0`, to the ellipse
/// `(x0/e0)^2 + (x1/e1)^2 = 1` with `e0 >= e1 > 0` (Eberly's robust
/// bisection on the Lagrange parameter; exact to rounding).
pub(super) fn ellipse_dist_q1(e0: f64, e1: f64, y0: f64, y1: f64) -> f64 {
    if y1 > 0.0 {
        if y0 > 0.0 {
            let z0 = y0 / e0;
            let z1 = y1 / e1;
            let g = z0 * z0 + z1 * z1 - 1.0;
            if g != 0.0 {
                let r0 = (e0 / e1).powi(2);
                let n0 = r0 * z0;
                let mut s0 = z1 - 1.0;
                let mut s1 = if g < 0.0 { 0.0 } else { n0.hypot(z1) - 1.0 };
                let mut s = 0.0;
                for _ in 0..2200 {
                    s = 0.5 * (s0 + s1);
                    if s == s0 || s == s1 {
                        break;
                    }
                    let q0 = n0 / (s + r0);
                    let q1 = z1 / (s + 1.0);
                    let gs = q0 * q0 + q1 * q1 - 1.0;
                    if gs > 0.0 {
                        s0 = s;
                    } else if gs < 0.0 {
                        s1 = s;
                    } else {
                        break;
                    }
                }
                let x0 = r0 * y0 / (s + r0);
                let x1 = y1 / (s + 1.0);
                (x0 - y0).hypot(x1 - y1)
            } else {
                0.0
            }
        } else {
            (y1 - e1).abs()
        }
    } else {
        let numer0 = e0 * y0;
        let denom0 = e0 * e0 - e1 * e1;
        if numer0 < denom0 {
            let xde0 = numer0 / denom0;
            let x0 = e0 * xde0;
            let x1 = e1 * (1.0 - xde0 * xde0).max(0.0).sqrt();
            (x0 - y0).hypot(x1)
        } else {
            (y0 - e0).abs()
        }
    }
}

/// Distance from `(u, w)`, `u < 0 <= w`, to the quarter ellipse
/// `P(t) = (ea cos t, er sin t)`, `t` in `[0, pi/2]`, `er >= ea`.
///
/// `f'(t) / 2 = g(t) = c sin t cos t + u ea sin t - w er cos t` with
/// `c = er^2 - ea^2`; `g(0) <= 0`, `g(pi/2) < 0` and `g` has at most two
/// roots in the quadrant (the point lies on at most four normals, and the
/// global extrema of the full ellipse are in the other quadrants). So the
/// minimum is at `t = pi/2` or at the first root `t1` (a local minimum),
/// which exists when `max g > 0`.
pub(super) fn ellipse_dist_q2(ea: f64, er: f64, u: f64, w: f64) -> f64 {
    let c = er * er - ea * ea;
    let g = |t: f64| {
        let (s, co) = t.sin_cos();
        c * s * co + u * ea * s - w * er * co
    };
    let f = |t: f64| (ea * t.cos() - u).hypot(er * t.sin() - w);
    let mut best = f(FRAC_PI_2).min(f(0.0));
    const N: usize = 64;
    let step = FRAC_PI_2 / N as f64;
    let (mut kmax, mut gmax) = (0usize, f64::NEG_INFINITY);
    for k in 0..=N {
        let gv = g(k as f64 * step);
        if gv > gmax {
            gmax = gv;
            kmax = k;
        }
    }
    // Golden-section refinement of the maximum of g.
    let mut lo = (kmax.saturating_sub(1)) as f64 * step;
    let mut hi = ((kmax + 1).min(N)) as f64 * step;
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = hi - phi * (hi - lo);
    let mut x2 = lo + phi * (hi - lo);
    let (mut g1, mut g2) = (g(x1), g(x2));
    for _ in 0..80 {
        if g1 < g2 {
            lo = x1;
            x1 = x2;
            g1 = g2;
            x2 = lo + phi * (hi - lo);
            g2 = g(x2);
        } else {
            hi = x2;
            x2 = x1;
            g2 = g1;
            x1 = hi - phi * (hi - lo);
            g1 = g(x1);
        }
    }
    let (tm, gm) = if g1 > gmax {
        (x1, g1)
    } else {
        (kmax as f64 * step, gmax)
    };
    if gm > 0.0 {
        let (mut a, mut b) = (0.0, tm);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m == a || m == b {
                break;
            }
            if g(m) > 0.0 {
                b = m;
            } else {
                a = m;
            }
        }
        best = best.min(f(0.5 * (a + b)));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_distance_quadrant_two_against_sampling() {
        // Dense sampling of the quarter ellipse bounds the true distance
        // from above; the search must match it to the sampling error.
        let (ea, er) = (0.5, 1.0);
        for &(u, w) in &[
            (-0.05, 0.02),
            (-0.3, 0.5),
            (-0.01, 0.9),
            (-1.0, 0.0),
            (-0.2, 1.3),
        ] {
            let d = ellipse_dist_q2(ea, er, u, w);
            let n = 200_000;
            let mut best = f64::INFINITY;
            for i in 0..=n {
                let t = FRAC_PI_2 * i as f64 / n as f64;
                best = best.min((ea * t.cos() - u).hypot(er * t.sin() - w));
            }
            assert!(
                d <= best + 1e-12 && d >= best - 1e-9,
                "({u},{w}): {d} vs {best}"
            );
        }
    }
}
