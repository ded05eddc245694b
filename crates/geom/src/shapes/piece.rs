//! The pieces of a meridian profile: segments, circular arcs and quarter
//! ellipses in the half-plane `(a, r)`, with their radius, integrals,
//! distances and samples.

use super::distance2d::{ellipse_dist_q1, ellipse_dist_q2, seg_dist};
use std::f64::consts::{FRAC_PI_2, PI};

/// One piece of the meridian profile, in profile order (from the shell
/// towards the pole of the `+a` head).
#[derive(Debug, Clone, Copy)]
pub(super) enum Piece {
    /// Segment from `(a0, r0)` to `(a1, r1)`.
    Line { a0: f64, r0: f64, a1: f64, r1: f64 },
    /// Upper circular arc: centre `(ca, cr)`, radius `rho`, angles
    /// `t0 < t1` in `[0, pi]`; traversed from `t1` to `t0` (increasing `a`),
    /// `r(a) = cr + sqrt(rho^2 - (a - ca)^2)`.
    Arc {
        ca: f64,
        cr: f64,
        rho: f64,
        t0: f64,
        t1: f64,
    },
    /// Quarter ellipse centred at `(ca, 0)` with axial semi-axis `ea` and
    /// radial semi-axis `er >= ea`, for `a` in `[ca, ca + ea]`.
    Ellipse { ca: f64, ea: f64, er: f64 },
}

impl Piece {
    /// Axial range `(min, max)`.
    pub(super) fn a_range(&self) -> (f64, f64) {
        match *self {
            Piece::Line { a0, a1, .. } => (a0.min(a1), a0.max(a1)),
            Piece::Arc {
                ca, rho, t0, t1, ..
            } => (ca + rho * t1.cos(), ca + rho * t0.cos()),
            Piece::Ellipse { ca, ea, .. } => (ca, ca + ea),
        }
    }

    /// True when the piece is a graph `r(a)` of non-zero axial extent.
    pub(super) fn is_graph(&self) -> bool {
        let (lo, hi) = self.a_range();
        hi > lo
    }

    /// Radius `r(a)` of a graph piece (clamped to its range).
    pub(super) fn radius(&self, a: f64) -> f64 {
        match *self {
            Piece::Line { a0, r0, a1, r1 } => {
                if a1 == a0 {
                    r0.max(r1)
                } else {
                    let s = ((a - a0) / (a1 - a0)).clamp(0.0, 1.0);
                    r0 + s * (r1 - r0)
                }
            }
            Piece::Arc { ca, cr, rho, .. } => {
                let u = a - ca;
                cr + (rho * rho - u * u).max(0.0).sqrt()
            }
            Piece::Ellipse { ca, ea, er } => {
                let u = (a - ca) / ea;
                er * (1.0 - u * u).max(0.0).sqrt()
            }
        }
    }

    /// `integral of r(a)^2 da` over `[x0, x1]` (inside the piece's range).
    pub(super) fn int_r2(&self, x0: f64, x1: f64) -> f64 {
        match *self {
            Piece::Line { a0, r0, a1, r1 } => {
                if a1 == a0 {
                    0.0
                } else if r0 == r1 {
                    r0 * r0 * (x1 - x0)
                } else {
                    let k = (r1 - r0) / (a1 - a0);
                    let (ra, rb) = (self.radius(x0), self.radius(x1));
                    (rb.powi(3) - ra.powi(3)) / (3.0 * k)
                }
            }
            Piece::Arc { ca, cr, rho, .. } => {
                let prim = |a: f64| {
                    let u = (a - ca).clamp(-rho, rho);
                    let s = (rho * rho - u * u).max(0.0).sqrt();
                    let circ = 0.5 * (u * s + rho * rho * (u / rho).asin());
                    cr * cr * u + 2.0 * cr * circ + rho * rho * u - u.powi(3) / 3.0
                };
                prim(x1) - prim(x0)
            }
            Piece::Ellipse { ca, ea, er } => {
                let prim = |a: f64| {
                    let u = a - ca;
                    er * er * (u - u.powi(3) / (3.0 * ea * ea))
                };
                prim(x1) - prim(x0)
            }
        }
    }

    /// Area of the surface of revolution of the piece about the axis.
    pub(super) fn area(&self) -> f64 {
        match *self {
            Piece::Line { a0, r0, a1, r1 } => PI * (r0 + r1) * (a1 - a0).hypot(r1 - r0),
            Piece::Arc {
                cr, rho, t0, t1, ..
            } => 2.0 * PI * rho * (cr * (t1 - t0) + rho * (t0.cos() - t1.cos())),
            Piece::Ellipse { ea, er, .. } => {
                // Half an oblate spheroid (equatorial er, polar ea <= er).
                if (er - ea).abs() <= 1e-15 * er {
                    2.0 * PI * er * er
                } else {
                    let e = (1.0 - (ea / er).powi(2)).sqrt();
                    PI * er * er * (1.0 + (1.0 - e * e) / e * e.atanh())
                }
            }
        }
    }

    /// Lower bound of the distance from `(a, r)` to the piece (its box).
    pub(super) fn box_distance(&self, a: f64, r: f64) -> f64 {
        let (alo, ahi) = self.a_range();
        let (rlo, rhi) = match *self {
            Piece::Line { r0, r1, .. } => (r0.min(r1), r0.max(r1)),
            Piece::Arc {
                cr, rho, t0, t1, ..
            } => {
                let lo = cr + rho * t0.sin().min(t1.sin());
                let hi = if t0 <= FRAC_PI_2 && t1 >= FRAC_PI_2 {
                    cr + rho
                } else {
                    cr + rho * t0.sin().max(t1.sin())
                };
                (lo, hi)
            }
            Piece::Ellipse { er, .. } => (0.0, er),
        };
        let da = (alo - a).max(a - ahi).max(0.0);
        let dr = (rlo - r).max(r - rhi).max(0.0);
        da.hypot(dr)
    }

    /// Unsigned distance from `(a, r)` to the piece.
    pub(super) fn distance(&self, a: f64, r: f64) -> f64 {
        match *self {
            Piece::Line { a0, r0, a1, r1 } => seg_dist(a, r, a0, r0, a1, r1),
            Piece::Arc {
                ca,
                cr,
                rho,
                t0,
                t1,
            } => {
                let (u, w) = (a - ca, r - cr);
                let len = u.hypot(w);
                if len == 0.0 {
                    return rho;
                }
                let t = w.atan2(u);
                if t >= t0 && t <= t1 {
                    (len - rho).abs()
                } else {
                    let p0 = (ca + rho * t0.cos() - a).hypot(cr + rho * t0.sin() - r);
                    let p1 = (ca + rho * t1.cos() - a).hypot(cr + rho * t1.sin() - r);
                    p0.min(p1)
                }
            }
            Piece::Ellipse { ca, ea, er } => {
                let u = a - ca;
                let w = r.abs();
                if u >= 0.0 {
                    ellipse_dist_q1(er, ea, w, u)
                } else {
                    ellipse_dist_q2(ea, er, u, w)
                }
            }
        }
    }

    /// Point at parameter `s` in `[0, 1]` (start to end, in profile order).
    fn eval(&self, s: f64) -> (f64, f64) {
        match *self {
            Piece::Line { a0, r0, a1, r1 } => {
                if s >= 1.0 {
                    (a1, r1)
                } else {
                    (a0 + s * (a1 - a0), r0 + s * (r1 - r0))
                }
            }
            Piece::Arc {
                ca,
                cr,
                rho,
                t0,
                t1,
            } => {
                let t = if s >= 1.0 { t0 } else { t1 - (t1 - t0) * s };
                (ca + rho * t.cos(), cr + rho * t.sin())
            }
            Piece::Ellipse { ca, ea, er } => {
                if s <= 0.0 {
                    (ca, er)
                } else if s >= 1.0 {
                    (ca + ea, 0.0)
                } else {
                    let t = FRAC_PI_2 * (1.0 - s);
                    (ca + ea * t.cos(), er * t.sin())
                }
            }
        }
    }

    /// Bound on the speed `|dP/ds|` over the parameter (the length of a
    /// line or arc; `er pi / 2` for the quarter ellipse).
    fn speed_bound(&self) -> f64 {
        match *self {
            Piece::Line { a0, r0, a1, r1 } => (a1 - a0).hypot(r1 - r0),
            Piece::Arc { rho, t0, t1, .. } => rho * (t1 - t0),
            Piece::Ellipse { er, .. } => er * FRAC_PI_2,
        }
    }

    /// Points along the piece, start and end included, spaced by at most
    /// `ds` in arc length; the first step at most `first` (<= ds).
    pub(super) fn sample_first(&self, first: f64, ds: f64) -> Vec<(f64, f64)> {
        let len = self.speed_bound();
        let mut pts = vec![self.eval(0.0)];
        let s1 = if first < ds && len > first {
            let s1 = first / len;
            pts.push(self.eval(s1));
            s1
        } else {
            0.0
        };
        let n = ((1.0 - s1) * len / ds).ceil().max(1.0) as usize;
        for i in 1..=n {
            let s = if i == n {
                1.0
            } else {
                s1 + (1.0 - s1) * i as f64 / n as f64
            };
            pts.push(self.eval(s));
        }
        pts
    }

    /// Points along the piece, start and end included, spaced by at most
    /// `ds` in arc length.
    pub(super) fn sample(&self, ds: f64) -> Vec<(f64, f64)> {
        self.sample_first(ds, ds)
    }
}
