//! Analytic tanks: cylinders with heads, boxes, spheres, and flat baffles.
//!
//! Frame (the project's tank frame): every shape is centred on the origin;
//! a horizontal cylinder ([`CylinderAxis::X`]) lies along `x`, a vertical one
//! ([`CylinderAxis::Z`]) along `z`; `z` is up.
//!
//! Cylinders (and the sphere) are bodies of revolution. Everything about them
//! is computed on the 2D meridian profile in the half-plane
//! `(a, r)` = (axial coordinate, distance from the axis), which is symmetric
//! in `a` and made of straight segments, circular arcs and (for 2:1 heads) a
//! quarter ellipse:
//! - signed distance: the exact 2D distance to the profile (the nearest point
//!   of a surface of revolution lies in the meridian plane of the query), with
//!   the sign of the inside test `|a| < A, r < R(|a|)`;
//! - volume and area: closed-form integrals of `pi R(a)^2` and `2 pi r ds`
//!   over each profile piece (Pappus-Guldin);
//! - liquid volume below a horizontal plane: closed forms for the shell,
//!   hemispherical and 2:1 ellipsoidal heads, and an adaptive Gauss-Kronrod
//!   integral over the axial coordinate of the circular-segment area
//!   (with a change of variable at the tangency point) for torispherical
//!   heads; vertical cylinders are closed form throughout.
//!
//! Torispherical heads: crown (dish) radius `Rc >= R`, knuckle radius
//! `0 < rk <= R`. The knuckle is a torus of tube radius `rk` whose centre
//! circle has radius `R - rk` in the tangent plane; the crown is a sphere of
//! radius `Rc` centred on the axis, `d = sqrt((Rc - rk)^2 - (R - rk)^2)`
//! inside the tangent plane. They meet tangentially at the angle
//! `phi = atan2(R - rk, d)`; the head depth is `Rc - d`.
//!
//! Baffles ([`Baffle`], [`Tank`]) are zero-thickness plates; they do not
//! change volumes. For seeding, the tank-with-baffles SDF is
//! `max(shape_sdf, -distance_to_plate)`, so points near a plate count as
//! outside the fluid.

use crate::error::{GeomError, Result};
use crate::mesh::{Aabb, Mesh};
use crate::sdf::Sdf;
use std::f64::consts::{FRAC_PI_2, PI};

/// Heads of a cylindrical tank (both ends carry the same head).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Heads {
    /// Flat plates.
    #[default]
    Flat,
    /// Hemispheres of the cylinder's radius (depth `R`).
    Hemispherical,
    /// 2:1 semi-ellipsoids (depth `R / 2`).
    Ellipsoidal,
    /// Torispherical (dished) heads.
    Torispherical {
        /// Crown (dish) radius `Rc` (m), at least the cylinder radius.
        crown: f64,
        /// Knuckle radius `rk` (m), in `(0, R]` and at most `crown`.
        knuckle: f64,
    },
}

impl Heads {
    /// Torispherical heads with the project's default proportions: crown
    /// radius = the diameter, knuckle radius = 10 % of the diameter.
    pub fn torispherical_default(radius: f64) -> Heads {
        Heads::Torispherical {
            crown: 2.0 * radius,
            knuckle: 0.2 * radius,
        }
    }

    /// Axial depth of one head on a cylinder of radius `radius` (m).
    pub fn depth(&self, radius: f64) -> f64 {
        match *self {
            Heads::Flat => 0.0,
            Heads::Hemispherical => radius,
            Heads::Ellipsoidal => 0.5 * radius,
            Heads::Torispherical { crown, knuckle } => crown - tori_offset(radius, crown, knuckle),
        }
    }
}

/// `d = sqrt((Rc - rk)^2 - (R - rk)^2)`: distance of the crown centre from the
/// tangent plane.
fn tori_offset(radius: f64, crown: f64, knuckle: f64) -> f64 {
    ((crown - knuckle).powi(2) - (radius - knuckle).powi(2))
        .max(0.0)
        .sqrt()
}

/// Axis of a cylindrical tank.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CylinderAxis {
    /// Horizontal, along `x`.
    #[default]
    X,
    /// Vertical, along `z`.
    Z,
}

/// An analytic tank shape, centred on the origin.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A cylinder with a head on each end.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Straight shell, tangent line to tangent line (m); heads add to it.
        length: f64,
        /// Horizontal (`x`) or vertical (`z`).
        axis: CylinderAxis,
        /// Head type (both ends).
        heads: Heads,
    },
    /// A box `size[0] x size[1] x size[2]` (m).
    Box {
        /// Edge lengths along x, y, z (m).
        size: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
}

// ---------------------------------------------------------------------------
// 2D profile pieces
// ---------------------------------------------------------------------------

/// One piece of the meridian profile, in profile order (from the shell
/// towards the pole of the `+a` head).
#[derive(Debug, Clone, Copy)]
enum Piece {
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
    fn a_range(&self) -> (f64, f64) {
        match *self {
            Piece::Line { a0, a1, .. } => (a0.min(a1), a0.max(a1)),
            Piece::Arc {
                ca, rho, t0, t1, ..
            } => (ca + rho * t1.cos(), ca + rho * t0.cos()),
            Piece::Ellipse { ca, ea, .. } => (ca, ca + ea),
        }
    }

    /// True when the piece is a graph `r(a)` of non-zero axial extent.
    fn is_graph(&self) -> bool {
        let (lo, hi) = self.a_range();
        hi > lo
    }

    /// Radius `r(a)` of a graph piece (clamped to its range).
    fn radius(&self, a: f64) -> f64 {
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
    fn int_r2(&self, x0: f64, x1: f64) -> f64 {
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
    fn area(&self) -> f64 {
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
    fn box_distance(&self, a: f64, r: f64) -> f64 {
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
    fn distance(&self, a: f64, r: f64) -> f64 {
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
    fn sample_first(&self, first: f64, ds: f64) -> Vec<(f64, f64)> {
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
    fn sample(&self, ds: f64) -> Vec<(f64, f64)> {
        self.sample_first(ds, ds)
    }
}

/// Distance from `(x, y)` to the segment `(x0, y0)-(x1, y1)`.
fn seg_dist(x: f64, y: f64, x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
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
fn ellipse_dist_q1(e0: f64, e1: f64, y0: f64, y1: f64) -> f64 {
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
fn ellipse_dist_q2(ea: f64, er: f64, u: f64, w: f64) -> f64 {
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

/// Area of the disc of radius `rho` (centred at 0) below the line `z`.
fn segment_area(rho: f64, z: f64) -> f64 {
    if rho <= 0.0 || z <= -rho {
        0.0
    } else if z >= rho {
        PI * rho * rho
    } else {
        rho * rho * (PI - (z / rho).acos()) + z * (rho * rho - z * z).max(0.0).sqrt()
    }
}

/// Volume of the ball of radius `rho` (centred at 0) below the plane `z`.
fn ball_below(rho: f64, z: f64) -> f64 {
    if z <= -rho {
        0.0
    } else if z >= rho {
        4.0 / 3.0 * PI * rho.powi(3)
    } else {
        let h = z + rho;
        PI * h * h * (3.0 * rho - h) / 3.0
    }
}

// ---------------------------------------------------------------------------
// Quadrature
// ---------------------------------------------------------------------------

const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Gauss-Kronrod 7-15 on `[a, b]`: (Kronrod estimate, |K - G|).
fn gk15(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut k = WGK[7] * fc;
    let mut g = WG[3] * fc;
    for j in 0..7 {
        let x = h * XGK[j];
        let s = f(c - x) + f(c + x);
        k += WGK[j] * s;
        if j % 2 == 1 {
            g += WG[j / 2] * s;
        }
    }
    (k * h, ((k - g) * h).abs())
}

/// Adaptive Gauss-Kronrod with absolute tolerance `tol`.
fn integrate(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    fn rec(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64, depth: u32) -> f64 {
        let (k, e) = gk15(f, a, b);
        if e <= tol || depth == 0 || b - a <= 1e-15 * (a.abs() + b.abs()) {
            k
        } else {
            let m = 0.5 * (a + b);
            rec(f, a, m, 0.5 * tol, depth - 1) + rec(f, m, b, 0.5 * tol, depth - 1)
        }
    }
    if b <= a {
        0.0
    } else {
        rec(f, a, b, tol, 40)
    }
}

/// Smallest `x` in `[lo, hi]` with `f(x) >= target` for a non-decreasing
/// `f`, to the last bit (bisection), returned with `f` there.
fn bisect_increasing(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64, target: f64) -> f64 {
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if m <= lo || m >= hi {
            break;
        }
        if f(m) < target {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

// ---------------------------------------------------------------------------
// Half profile of a cylinder (a >= 0)
// ---------------------------------------------------------------------------

/// The `a >= 0` half of a cylinder's meridian profile: the shell half
/// `(0, R)-(L/2, R)` (absent when `L = 0`) and the `+a` head's pieces.
#[derive(Debug, Clone, Copy)]
struct HalfProfile {
    pieces: [Piece; 3],
    n: usize,
    /// Index of the first head piece (0 or 1).
    head_start: usize,
    radius: f64,
    half_len: f64,
    /// Axial half extent `A = L/2 + depth`.
    end: f64,
}

impl HalfProfile {
    fn new(radius: f64, length: f64, heads: Heads) -> HalfProfile {
        let r = radius;
        let hl = 0.5 * length;
        let dummy = Piece::Line {
            a0: 0.0,
            r0: 0.0,
            a1: 0.0,
            r1: 0.0,
        };
        let mut pieces = [dummy; 3];
        let mut n = 0;
        if hl > 0.0 {
            pieces[0] = Piece::Line {
                a0: 0.0,
                r0: r,
                a1: hl,
                r1: r,
            };
            n = 1;
        }
        let head_start = n;
        let mut push = |p: Piece| {
            pieces[n] = p;
            n += 1;
        };
        match heads {
            Heads::Flat => push(Piece::Line {
                a0: hl,
                r0: r,
                a1: hl,
                r1: 0.0,
            }),
            Heads::Hemispherical => push(Piece::Arc {
                ca: hl,
                cr: 0.0,
                rho: r,
                t0: 0.0,
                t1: FRAC_PI_2,
            }),
            Heads::Ellipsoidal => push(Piece::Ellipse {
                ca: hl,
                ea: 0.5 * r,
                er: r,
            }),
            Heads::Torispherical { crown, knuckle } => {
                let d = tori_offset(r, crown, knuckle);
                let phi = (r - knuckle).atan2(d);
                if phi < FRAC_PI_2 {
                    push(Piece::Arc {
                        ca: hl,
                        cr: r - knuckle,
                        rho: knuckle,
                        t0: phi,
                        t1: FRAC_PI_2,
                    });
                }
                if phi > 0.0 {
                    push(Piece::Arc {
                        ca: hl - d,
                        cr: 0.0,
                        rho: crown,
                        t0: 0.0,
                        t1: phi,
                    });
                }
            }
        }
        HalfProfile {
            pieces,
            n,
            head_start,
            radius: r,
            half_len: hl,
            end: hl + heads.depth(r),
        }
    }

    fn pieces(&self) -> &[Piece] {
        &self.pieces[..self.n]
    }

    fn head(&self) -> &[Piece] {
        &self.pieces[self.head_start..self.n]
    }

    /// Wall radius at axial position `a >= 0` (negative beyond the end).
    fn radius_at(&self, a: f64) -> f64 {
        if a <= self.half_len {
            return self.radius;
        }
        if a > self.end {
            return -1.0;
        }
        for p in self.head() {
            if p.is_graph() {
                let (lo, hi) = p.a_range();
                if a >= lo && a <= hi {
                    return p.radius(a);
                }
            }
        }
        0.0
    }

    /// Signed distance of the meridian point `(|a|, r)`.
    fn signed_distance(&self, a: f64, r: f64) -> f64 {
        let a = a.abs();
        let mut best = f64::INFINITY;
        // Cheap pieces first so the box test prunes the ellipse search.
        for p in self.pieces() {
            if !matches!(p, Piece::Ellipse { .. }) {
                best = best.min(p.distance(a, r));
            }
        }
        for p in self.pieces() {
            if matches!(p, Piece::Ellipse { .. }) && p.box_distance(a, r) < best {
                best = best.min(p.distance(a, r));
            }
        }
        let inside = a < self.end && r < self.radius_at(a);
        if inside {
            -best
        } else {
            best
        }
    }

    /// `integral_0^x R(a)^2 da`, `0 <= x <= end`.
    fn int_r2_from0(&self, x: f64) -> f64 {
        let x = x.clamp(0.0, self.end);
        let mut s = 0.0;
        for p in self.pieces() {
            if p.is_graph() {
                let (lo, hi) = p.a_range();
                if x > lo {
                    s += p.int_r2(lo, x.min(hi));
                }
            }
        }
        s
    }

    /// Volume of the whole cylinder.
    fn volume(&self) -> f64 {
        2.0 * PI * self.int_r2_from0(self.end)
    }

    /// Area of the whole cylinder.
    fn area(&self) -> f64 {
        2.0 * self.pieces().iter().map(Piece::area).sum::<f64>()
    }

    /// Volume of one head below the horizontal plane `z` when the axis is
    /// horizontal: `integral of segment_area(R(a), z) da` over the head,
    /// by adaptive Gauss-Kronrod. Where `R(a) <= |z|` the integrand is `0`
    /// or `pi R^2` (closed form); where `R(a) > |z|` it behaves like
    /// `(a_b - a)^(3/2)` at the tangency point `a_b`, removed by the change
    /// of variable `a = a_b - s^2`.
    fn head_below_quadrature(&self, z: f64) -> f64 {
        let az = z.abs();
        let mut total = 0.0;
        let scale = PI * self.radius * self.radius * (self.end - self.half_len).max(1e-300);
        for p in self.head() {
            if !p.is_graph() {
                continue;
            }
            let (lo, hi) = p.a_range();
            // R is non-increasing along the head: find a_b with R(a_b) = |z|.
            let ab = if p.radius(lo) <= az {
                lo
            } else if p.radius(hi) > az {
                hi
            } else {
                bisect_increasing(&|a| -p.radius(a), lo, hi, -az)
            };
            if ab > lo {
                let f = |s: f64| {
                    let a = ab - s * s;
                    2.0 * s * segment_area(p.radius(a), z)
                };
                total += integrate(&f, 0.0, (ab - lo).sqrt(), 1e-15 * scale);
            }
            if z > 0.0 && hi > ab {
                total += PI * p.int_r2(ab, hi);
            }
        }
        total
    }
}

// ---------------------------------------------------------------------------
// Shape
// ---------------------------------------------------------------------------

fn positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(GeomError::param(
            name,
            format!("must be a positive finite length, got {v}"),
        ))
    }
}

impl Shape {
    /// The seed's tank: horizontal cylinder, `R = 0.175 m`, `L = 0.89 m`,
    /// flat heads.
    pub fn default_tank() -> Shape {
        Shape::Cylinder {
            radius: 0.175,
            length: 0.89,
            axis: CylinderAxis::X,
            heads: Heads::Flat,
        }
    }

    /// Check the parameters; the error names the offending field.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Shape::Cylinder {
                radius,
                length,
                heads,
                ..
            } => {
                positive("radius", radius)?;
                if !(length.is_finite() && length >= 0.0) {
                    return Err(GeomError::param(
                        "length",
                        format!("must be a finite length >= 0, got {length}"),
                    ));
                }
                if heads == Heads::Flat && length == 0.0 {
                    return Err(GeomError::param(
                        "length",
                        "must be positive for flat heads (the tank would have no volume)",
                    ));
                }
                if let Heads::Torispherical { crown, knuckle } = heads {
                    positive("heads.crown", crown)?;
                    positive("heads.knuckle", knuckle)?;
                    if knuckle > crown {
                        return Err(GeomError::param(
                            "heads.knuckle",
                            format!(
                                "knuckle radius {knuckle} m exceeds the crown radius {crown} m"
                            ),
                        ));
                    }
                    if knuckle > radius {
                        return Err(GeomError::param(
                            "heads.knuckle",
                            format!(
                                "knuckle radius {knuckle} m exceeds the cylinder radius {radius} m"
                            ),
                        ));
                    }
                    if crown < radius {
                        return Err(GeomError::param(
                            "heads.crown",
                            format!(
                                "crown radius {crown} m is smaller than the cylinder radius {radius} m"
                            ),
                        ));
                    }
                }
                Ok(())
            }
            Shape::Box { size } => {
                for (k, &s) in size.iter().enumerate() {
                    positive(&format!("size[{k}]"), s)?;
                }
                Ok(())
            }
            Shape::Sphere { radius } => positive("radius", radius),
        }
    }

    fn half_profile(&self) -> Option<(HalfProfile, CylinderAxis)> {
        match *self {
            Shape::Cylinder {
                radius,
                length,
                axis,
                heads,
            } => Some((HalfProfile::new(radius, length, heads), axis)),
            _ => None,
        }
    }

    /// Exact signed distance of `p` to the wall (m), negative inside.
    pub fn signed_distance(&self, p: [f64; 3]) -> f64 {
        match *self {
            Shape::Cylinder { .. } => {
                let (hp, axis) = self.half_profile().unwrap();
                let (a, r) = meridian(axis, p);
                hp.signed_distance(a, r)
            }
            Shape::Box { size } => {
                let q = [
                    p[0].abs() - 0.5 * size[0],
                    p[1].abs() - 0.5 * size[1],
                    p[2].abs() - 0.5 * size[2],
                ];
                let out =
                    (q[0].max(0.0).powi(2) + q[1].max(0.0).powi(2) + q[2].max(0.0).powi(2)).sqrt();
                out + q[0].max(q[1]).max(q[2]).min(0.0)
            }
            Shape::Sphere { radius } => (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - radius,
        }
    }

    /// Exact enclosed volume (m^3).
    pub fn volume(&self) -> f64 {
        match *self {
            Shape::Cylinder { .. } => self.half_profile().unwrap().0.volume(),
            Shape::Box { size } => size[0] * size[1] * size[2],
            Shape::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
        }
    }

    /// Exact wall area (m^2).
    pub fn area(&self) -> f64 {
        match *self {
            Shape::Cylinder { .. } => self.half_profile().unwrap().0.area(),
            Shape::Box { size } => {
                2.0 * (size[0] * size[1] + size[1] * size[2] + size[0] * size[2])
            }
            Shape::Sphere { radius } => 4.0 * PI * radius * radius,
        }
    }

    /// Liquid volume below the horizontal plane `z = level` (m^3); 0 below
    /// the tank, the whole volume above it.
    pub fn volume_below(&self, level: f64) -> f64 {
        match *self {
            Shape::Cylinder {
                radius,
                length,
                axis,
                heads,
            } => {
                let hp = HalfProfile::new(radius, length, heads);
                match axis {
                    CylinderAxis::Z => {
                        let z = level;
                        if z <= -hp.end {
                            0.0
                        } else if z >= hp.end {
                            hp.volume()
                        } else if z <= 0.0 {
                            PI * (hp.int_r2_from0(hp.end) - hp.int_r2_from0(-z))
                        } else {
                            PI * (hp.int_r2_from0(hp.end) + hp.int_r2_from0(z))
                        }
                    }
                    CylinderAxis::X => {
                        let z = level;
                        if z <= -radius {
                            return 0.0;
                        }
                        if z >= radius {
                            return hp.volume();
                        }
                        let shell = length * segment_area(radius, z);
                        let heads_v = match heads {
                            Heads::Flat => 0.0,
                            Heads::Hemispherical => ball_below(radius, z),
                            Heads::Ellipsoidal => 0.5 * ball_below(radius, z),
                            Heads::Torispherical { .. } => 2.0 * hp.head_below_quadrature(z),
                        };
                        shell + heads_v
                    }
                }
            }
            Shape::Box { size } => size[0] * size[1] * (level + 0.5 * size[2]).clamp(0.0, size[2]),
            Shape::Sphere { radius } => ball_below(radius, level),
        }
    }

    /// Fill level whose liquid volume is `fraction` of the tank volume.
    /// Bisection on the monotone [`Shape::volume_below`], converged to the
    /// last bit of the level (volume matches to ~1e-13 relative).
    pub fn level_for_fraction(&self, fraction: f64) -> Result<f64> {
        if !(fraction.is_finite() && (0.0..=1.0).contains(&fraction)) {
            return Err(GeomError::param(
                "fraction",
                format!("must lie in [0, 1], got {fraction}"),
            ));
        }
        self.level_for_volume(fraction * self.volume())
    }

    /// Fill level whose liquid volume below it is `volume` (m^3).
    pub fn level_for_volume(&self, volume: f64) -> Result<f64> {
        let total = self.volume();
        if !(volume.is_finite() && volume >= 0.0 && volume <= total * (1.0 + 1e-12)) {
            return Err(GeomError::param(
                "volume",
                format!("must lie in [0, {total}] m^3 (the tank volume), got {volume}"),
            ));
        }
        let bb = self.bbox();
        let (lo, hi) = (bb.min[2], bb.max[2]);
        if volume <= 0.0 {
            return Ok(lo);
        }
        if volume >= total {
            return Ok(hi);
        }
        Ok(bisect_increasing(&|z| self.volume_below(z), lo, hi, volume))
    }

    /// `z` of the wall directly below the tank centre (the bottom from which
    /// the liquid depth is measured).
    pub fn lowest_z_at_centre(&self) -> f64 {
        match *self {
            Shape::Cylinder {
                radius,
                length,
                axis,
                heads,
            } => match axis {
                CylinderAxis::X => -radius,
                CylinderAxis::Z => -(0.5 * length + heads.depth(radius)),
            },
            Shape::Box { size } => -0.5 * size[2],
            Shape::Sphere { radius } => -radius,
        }
    }

    /// Axis-aligned bounding box.
    pub fn bbox(&self) -> Aabb {
        let half = match *self {
            Shape::Cylinder {
                radius,
                length,
                axis,
                heads,
            } => {
                let a = 0.5 * length + heads.depth(radius);
                match axis {
                    CylinderAxis::X => [a, radius, radius],
                    CylinderAxis::Z => [radius, radius, a],
                }
            }
            Shape::Box { size } => [0.5 * size[0], 0.5 * size[1], 0.5 * size[2]],
            Shape::Sphere { radius } => [radius; 3],
        };
        Aabb {
            min: [-half[0], -half[1], -half[2]],
            max: half,
        }
    }

    /// Closed, outward-oriented, watertight triangle mesh with edges no
    /// longer than `target_size` (by construction; the tests measure it).
    ///
    /// Bodies of revolution: rings of vertices on the meridian profile,
    /// joined ring to ring by a shortest-diagonal strip, so shell and heads
    /// share their boundary ring and there are no cracks. On the shell the
    /// profile spacing is `target sqrt(3)/2` and ring chords `target`, with
    /// consecutive rings staggered by half a step (near-equilateral
    /// triangles); on heads and spheres, where ring counts change, spacing
    /// `0.6 target` and chords `0.8 target`. Poles are fans. Groups: `shell`, `head_min`, `head_max` (cylinders), `sphere`.
    /// Boxes: a grid per face with cell sides `<= target / sqrt(2)`, shared
    /// edge vertices, groups `x_min`, `x_max`, `y_min`, ... `z_max`.
    ///
    /// Errors: a target that is not positive, or one so small the mesh would
    /// exceed 50 million triangles (`target_size`).
    pub fn tessellate(&self, target_size: f64) -> Result<Mesh> {
        self.validate()?;
        if !(target_size.is_finite() && target_size > 0.0) {
            return Err(GeomError::param(
                "target_size",
                format!("must be positive, got {target_size}"),
            ));
        }
        let estimate = 4.0 * self.area() / (target_size * target_size);
        if estimate > 5.0e7 {
            return Err(GeomError::param(
                "target_size",
                format!("{target_size} m would give about {estimate:.0} triangles (limit 5e7)"),
            ));
        }
        let mut b = Builder::default();
        match *self {
            Shape::Cylinder {
                radius,
                length,
                axis,
                heads,
            } => {
                let hp = HalfProfile::new(radius, length, heads);
                // Full profile from the -a pole to the +a pole: (a, r, group
                // of the segment ending at the point, chord factor).
                let mut head_pts: Vec<(f64, f64)> = Vec::new();
                for (k, p) in hp.head().iter().enumerate() {
                    // The strip next to the shell joins chords of 1 and 0.8
                    // target (mean offset 0.9): a first step of 0.43 target
                    // keeps its cross edges within the target.
                    let first = if k == 0 { FIRST_DS } else { ZIP_DS };
                    let s = p.sample_first(first * target_size, ZIP_DS * target_size);
                    let skip = usize::from(!head_pts.is_empty());
                    head_pts.extend_from_slice(&s[skip..]);
                }
                let (gmin, gshell, gmax) =
                    (b.group("head_min"), b.group("shell"), b.group("head_max"));
                let mut prof: Vec<(f64, f64, u32, f64)> = Vec::new();
                for &(a, r) in head_pts.iter().rev() {
                    prof.push((-a, r, gmin, ZIP_CHORD));
                }
                if length > 0.0 {
                    // The shell's first ring is the last head_min point.
                    prof.last_mut().unwrap().3 = SHELL_CHORD;
                    let shell = Piece::Line {
                        a0: -hp.half_len,
                        r0: radius,
                        a1: hp.half_len,
                        r1: radius,
                    };
                    for &(a, r) in &shell.sample(SHELL_DS * target_size)[1..] {
                        prof.push((a, r, gshell, SHELL_CHORD));
                    }
                }
                for &(a, r) in &head_pts[1..] {
                    prof.push((a, r, gmax, ZIP_CHORD));
                }
                b.revolve(&prof, axis, target_size);
            }
            Shape::Sphere { radius } => {
                let arc = Piece::Arc {
                    ca: 0.0,
                    cr: 0.0,
                    rho: radius,
                    t0: 0.0,
                    t1: PI,
                };
                let g = b.group("sphere");
                let prof: Vec<(f64, f64, u32, f64)> = arc
                    .sample(ZIP_DS * target_size)
                    .into_iter()
                    .map(|(a, r)| (a, r, g, ZIP_CHORD))
                    .collect();
                b.revolve(&prof, CylinderAxis::Z, target_size);
            }
            Shape::Box { size } => b.box_faces(size, target_size / 2f64.sqrt()),
        }
        Ok(b.mesh)
    }
}

impl Sdf for Shape {
    fn signed_distance(&self, p: [f64; 3]) -> f64 {
        Shape::signed_distance(self, p)
    }
}

/// `(a, r)` of a point for a cylinder along `axis`.
fn meridian(axis: CylinderAxis, p: [f64; 3]) -> (f64, f64) {
    match axis {
        CylinderAxis::X => (p[0], p[1].hypot(p[2])),
        CylinderAxis::Z => (p[2], p[0].hypot(p[1])),
    }
}

/// 3D point of meridian coordinates `(a, r, theta)`; `(a, r, theta)` is a
/// right-handed cylindrical frame for both axes.
fn from_meridian(axis: CylinderAxis, a: f64, r: f64, t: f64) -> [f64; 3] {
    let (s, c) = t.sin_cos();
    match axis {
        CylinderAxis::X => [a, r * c, r * s],
        CylinderAxis::Z => [r * c, r * s, a],
    }
}

// ---------------------------------------------------------------------------
// Mesh building
// ---------------------------------------------------------------------------

#[derive(Default)]
struct Builder {
    mesh: Mesh,
}

/// Meridian spacing and ring chord (times the target) on the shell, where
/// consecutive rings have equal vertex counts and are staggered by half a
/// step: cross edges are at most `sqrt(ds^2 + (chord / 2)^2) = target`.
const SHELL_DS: f64 = 0.866_025_403_784_438_6;
const SHELL_CHORD: f64 = 1.0;
/// Same on heads, spheres and plates, where ring counts change from ring to
/// ring and a cross edge may be offset by a whole step of the finer ring:
/// `sqrt(0.6^2 + 0.8^2) = 1`.
const ZIP_DS: f64 = 0.6;
/// First head step after the shell: `sqrt(0.43^2 + 0.9^2) < 1`.
const FIRST_DS: f64 = 0.43;
const ZIP_CHORD: f64 = 0.8;

/// A ring of vertices: (vertex index, angle in [0, 2 pi)), ascending.
type Ring = Vec<(u32, f64)>;

impl Builder {
    fn group(&mut self, name: &str) -> u32 {
        if let Some(i) = self.mesh.group_names.iter().position(|n| n == name) {
            return i as u32;
        }
        self.mesh.group_names.push(name.to_string());
        (self.mesh.group_names.len() - 1) as u32
    }

    fn vertex(&mut self, p: [f64; 3]) -> u32 {
        self.mesh.vertices.push(p);
        (self.mesh.vertices.len() - 1) as u32
    }

    fn tri(&mut self, a: u32, b: u32, c: u32, g: u32) {
        self.mesh.triangles.push([a, b, c]);
        self.mesh.group.push(g);
    }

    /// Join ring `a` to ring `b` (`b` further along the profile), so that
    /// triangles are counter-clockwise seen from the side the profile's
    /// left normal points to.
    fn zipper(&mut self, a: &Ring, b: &Ring, g: u32) {
        let (na, nb) = (a.len(), b.len());
        if nb == 1 {
            for i in 0..na {
                self.tri(a[i].0, a[(i + 1) % na].0, b[0].0, g);
            }
            return;
        }
        if na == 1 {
            for k in 0..nb {
                self.tri(a[0].0, b[(k + 1) % nb].0, b[k].0, g);
            }
            return;
        }
        // Shortest-diagonal strip: of the two possible next triangles, take
        // the one whose new cross edge is shorter.
        let d2 = |m: &Mesh, p: u32, q: u32| {
            let (x, y) = (m.vertices[p as usize], m.vertices[q as usize]);
            (x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)
        };
        let (mut i, mut k) = (0, 0);
        while i < na || k < nb {
            let adv_a = if i == na {
                false
            } else if k == nb {
                true
            } else {
                let ea = d2(&self.mesh, a[(i + 1) % na].0, b[k].0);
                let eb = d2(&self.mesh, a[i].0, b[(k + 1) % nb].0);
                ea <= eb
            };
            if adv_a {
                self.tri(a[i].0, a[(i + 1) % na].0, b[k % nb].0, g);
                i += 1;
            } else {
                self.tri(a[i % na].0, b[(k + 1) % nb].0, b[k].0, g);
                k += 1;
            }
        }
    }

    /// Surface of revolution of the profile `(a, r, group, chord factor)`
    /// (from a pole at `r = 0` to a pole at `r = 0`, `a` running so that the
    /// outward normal is the profile's left normal). A ring of radius `r`
    /// gets `ceil(2 pi r / (factor target))` vertices (at least 3), so its
    /// chords are at most `factor * target`.
    fn revolve(&mut self, prof: &[(f64, f64, u32, f64)], axis: CylinderAxis, target: f64) {
        let rmax = prof.iter().map(|q| q.1).fold(0.0, f64::max);
        let mut prev: Option<Ring> = None;
        for (k, &(a, r, g, c)) in prof.iter().enumerate() {
            let ring: Ring = if r <= 1e-12 * rmax {
                vec![(self.vertex(from_meridian(axis, a, 0.0, 0.0)), 0.0)]
            } else {
                let n = ((2.0 * PI * r / (c * target)).ceil() as usize).max(3);
                let off = if k % 2 == 1 { 0.5 } else { 0.0 };
                (0..n)
                    .map(|j| {
                        let t = 2.0 * PI * (j as f64 + off) / n as f64;
                        (self.vertex(from_meridian(axis, a, r, t)), t)
                    })
                    .collect()
            };
            if let Some(p) = prev.as_ref() {
                self.zipper(p, &ring, g);
            }
            prev = Some(ring);
        }
    }

    /// Six faces of a centred box, grid cells no larger than `cell`.
    fn box_faces(&mut self, size: [f64; 3], cell: f64) {
        let n: [usize; 3] = [0, 1, 2].map(|k| ((size[k] / cell).ceil() as usize).max(1));
        let mut index = std::collections::HashMap::new();
        let coord = |k: usize, i: usize| -0.5 * size[k] + size[k] * i as f64 / n[k] as f64;
        let names = ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"];
        for k in 0..3 {
            let (u, v) = ((k + 1) % 3, (k + 2) % 3);
            for side in 0..2 {
                let g = self.group(names[2 * k + side]);
                let fixed = side * n[k];
                let mut vid = |b: &mut Builder, iu: usize, iv: usize| {
                    let mut key = [0usize; 3];
                    key[k] = fixed;
                    key[u] = iu;
                    key[v] = iv;
                    *index.entry(key).or_insert_with(|| {
                        b.vertex([coord(0, key[0]), coord(1, key[1]), coord(2, key[2])])
                    })
                };
                for iu in 0..n[u] {
                    for iv in 0..n[v] {
                        let q = [
                            vid(self, iu, iv),
                            vid(self, iu + 1, iv),
                            vid(self, iu + 1, iv + 1),
                            vid(self, iu, iv + 1),
                        ];
                        // e_u x e_v = e_k: counter-clockwise in (u, v) faces +k.
                        if side == 1 {
                            self.tri(q[0], q[1], q[2], g);
                            self.tri(q[0], q[2], q[3], g);
                        } else {
                            self.tri(q[0], q[2], q[1], g);
                            self.tri(q[0], q[3], q[2], g);
                        }
                    }
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Baffles and tanks
// ---------------------------------------------------------------------------

/// A flat, zero-thickness baffle plate perpendicular to the tank's axis
/// (`x` for boxes and horizontal cylinders, `z` for vertical cylinders),
/// filling the tank's cross-section there except for an optional central
/// circular hole.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Baffle {
    /// Axial position of the plate (m).
    pub position: f64,
    /// Radius of the central hole (m); 0 for none.
    pub hole_radius: f64,
}

/// An analytic tank with optional baffles.
#[derive(Debug, Clone, PartialEq)]
pub struct Tank {
    /// The closed wall.
    pub shape: Shape,
    /// Internal plates.
    pub baffles: Vec<Baffle>,
}

/// Outer boundary of a baffle plate in its plane.
enum PlateOutline {
    /// Disc of this radius.
    Circle(f64),
    /// Rectangle with these half sides (in-plane `u`, `v`).
    Rect(f64, f64),
}

impl Tank {
    /// A tank without baffles.
    pub fn new(shape: Shape) -> Tank {
        Tank {
            shape,
            baffles: Vec::new(),
        }
    }

    /// Axis baffles are perpendicular to, and the in-plane axes `(u, v)`
    /// with `e_u x e_v = e_axis`.
    fn baffle_axes(&self) -> (usize, usize, usize) {
        match self.shape {
            Shape::Cylinder {
                axis: CylinderAxis::Z,
                ..
            } => (2, 0, 1),
            _ => (0, 1, 2),
        }
    }

    fn outline(&self, b: &Baffle) -> PlateOutline {
        match self.shape {
            Shape::Cylinder {
                radius,
                length,
                heads,
                ..
            } => PlateOutline::Circle(
                HalfProfile::new(radius, length, heads)
                    .radius_at(b.position.abs())
                    .max(0.0),
            ),
            Shape::Box { size } => PlateOutline::Rect(0.5 * size[1], 0.5 * size[2]),
            Shape::Sphere { radius } => {
                PlateOutline::Circle((radius * radius - b.position * b.position).max(0.0).sqrt())
            }
        }
    }

    /// Check the shape and the baffles (position strictly inside the tank's
    /// axial extent, hole smaller than the plate; no baffles in spheres).
    pub fn validate(&self) -> Result<()> {
        self.shape.validate()?;
        if !self.baffles.is_empty() && matches!(self.shape, Shape::Sphere { .. }) {
            return Err(GeomError::param(
                "baffles",
                "a sphere has no axis; baffles are supported in cylinders and boxes",
            ));
        }
        let bb = self.shape.bbox();
        let (ax, _, _) = self.baffle_axes();
        for (k, b) in self.baffles.iter().enumerate() {
            let (lo, hi) = (bb.min[ax], bb.max[ax]);
            if !(b.position.is_finite() && b.position > lo && b.position < hi) {
                return Err(GeomError::param(
                    format!("baffles[{k}].position"),
                    format!("{} m is outside the tank ({lo} .. {hi} m)", b.position),
                ));
            }
            let limit = match self.outline(b) {
                PlateOutline::Circle(r) => r,
                PlateOutline::Rect(hu, hv) => hu.min(hv),
            };
            if !(b.hole_radius.is_finite() && b.hole_radius >= 0.0 && b.hole_radius < limit) {
                return Err(GeomError::param(
                    format!("baffles[{k}].hole_radius"),
                    format!(
                        "{} m must lie in [0, {limit}) m (the plate's inner half width)",
                        b.hole_radius
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Distance from `p` to baffle `b` (a zero-thickness plate).
    pub fn distance_to_baffle(&self, k: usize, p: [f64; 3]) -> f64 {
        let b = &self.baffles[k];
        let (ax, u, v) = self.baffle_axes();
        let dn = p[ax] - b.position;
        let (pu, pv) = (p[u], p[v]);
        let rho = pu.hypot(pv);
        let inplane = match self.outline(b) {
            PlateOutline::Circle(r) => (b.hole_radius - rho).max(rho - r).max(0.0),
            PlateOutline::Rect(hu, hv) => {
                let du = pu.abs() - hu;
                let dv = pv.abs() - hv;
                if du > 0.0 || dv > 0.0 {
                    du.max(0.0).hypot(dv.max(0.0))
                } else {
                    (b.hole_radius - rho).max(0.0)
                }
            }
        };
        dn.hypot(inplane)
    }

    /// Signed distance for seeding: `max(shape_sdf, -min_k dist_to_plate_k)`.
    /// Plates have no thickness, so near a plate this is the (negated)
    /// distance to it: points within `d` of a plate have `sdf > -d` and are
    /// treated as near a wall.
    pub fn signed_distance(&self, p: [f64; 3]) -> f64 {
        let mut d = self.shape.signed_distance(p);
        for k in 0..self.baffles.len() {
            d = d.max(-self.distance_to_baffle(k, p));
        }
        d
    }

    /// Tank volume (baffles have no thickness).
    pub fn volume(&self) -> f64 {
        self.shape.volume()
    }

    /// Liquid volume below `z = level` (baffles have no thickness).
    pub fn volume_below(&self, level: f64) -> f64 {
        self.shape.volume_below(level)
    }

    /// Exact area of baffle `k` (one side).
    pub fn baffle_area(&self, k: usize) -> f64 {
        let b = &self.baffles[k];
        let hole = PI * b.hole_radius * b.hole_radius;
        match self.outline(b) {
            PlateOutline::Circle(r) => PI * r * r - hole,
            PlateOutline::Rect(hu, hv) => 4.0 * hu * hv - hole,
        }
    }

    /// Mesh of baffle `k`, two-sided: the plate's triangles once with the
    /// normal along `+axis` and once more, on the same vertices, with the
    /// opposite winding, so boundary elements see a wall on both sides.
    /// Group `baffle_k`. The plate is an open surface; its outline lies on
    /// the tank wall but shares no vertex with the wall mesh.
    pub fn baffle_mesh(&self, k: usize, target_size: f64) -> Result<Mesh> {
        self.validate()?;
        if !(target_size.is_finite() && target_size > 0.0) {
            return Err(GeomError::param(
                "target_size",
                format!("must be positive, got {target_size}"),
            ));
        }
        let b = self.baffles[k];
        let (ax, u, v) = self.baffle_axes();
        let mut bl = Builder::default();
        let g = bl.group(&format!("baffle_{k}"));
        let point = |pu: f64, pv: f64| {
            let mut p = [0.0; 3];
            p[ax] = b.position;
            p[u] = pu;
            p[v] = pv;
            p
        };
        let h = b.hole_radius;
        match self.outline(&b) {
            PlateOutline::Circle(r) => {
                // Rings from the outline inwards to the hole (or the centre).
                let m = (((r - h) / (ZIP_DS * target_size)).ceil() as usize).max(1);
                let mut prev: Option<Ring> = None;
                for i in 0..=m {
                    let rr = r - (r - h) * i as f64 / m as f64;
                    let ring: Ring = if rr <= 0.0 {
                        vec![(bl.vertex(point(0.0, 0.0)), 0.0)]
                    } else {
                        let n =
                            ((2.0 * PI * rr / (ZIP_CHORD * target_size)).ceil() as usize).max(3);
                        let off = if i % 2 == 1 { 0.5 } else { 0.0 };
                        (0..n)
                            .map(|j| {
                                let t = 2.0 * PI * (j as f64 + off) / n as f64;
                                (bl.vertex(point(rr * t.cos(), rr * t.sin())), t)
                            })
                            .collect()
                    };
                    if let Some(p) = prev.as_ref() {
                        bl.zipper(p, &ring, g);
                    }
                    prev = Some(ring);
                }
            }
            PlateOutline::Rect(hu, hv) => {
                // Outline samples (corners included) by angle; rings
                // interpolate between the hole circle and the rectangle.
                // Quads of sides <= target / sqrt(2) keep diagonals <= target.
                let cell = target_size / 2f64.sqrt();
                let nside = |len: f64| ((len / cell).ceil() as usize).max(1);
                let corners = [(hu, -hv), (hu, hv), (-hu, hv), (-hu, -hv)];
                let mut outline: Vec<(f64, f64)> = Vec::new();
                for c in 0..4 {
                    let (x0, y0) = corners[c];
                    let (x1, y1) = corners[(c + 1) % 4];
                    let n = nside((x1 - x0).hypot(y1 - y0));
                    for j in 0..n {
                        let s = j as f64 / n as f64;
                        outline.push((x0 + s * (x1 - x0), y0 + s * (y1 - y0)));
                    }
                }
                let mut samples: Vec<(f64, f64, f64)> = outline
                    .into_iter()
                    .map(|(x, y)| (y.atan2(x).rem_euclid(2.0 * PI), x, y))
                    .collect();
                samples.sort_by(|a, b| a.0.total_cmp(&b.0));
                let gap = hu.hypot(hv) - h;
                let m = ((gap / cell).ceil() as usize).max(1);
                let mut prev: Option<Ring> = None;
                for i in 0..=m {
                    let s = 1.0 - i as f64 / m as f64;
                    let ring: Ring = if s == 0.0 && h == 0.0 {
                        vec![(bl.vertex(point(0.0, 0.0)), 0.0)]
                    } else {
                        samples
                            .iter()
                            .map(|&(t, x, y)| {
                                let (hx, hy) = (h * t.cos(), h * t.sin());
                                let q = point(hx + s * (x - hx), hy + s * (y - hy));
                                (bl.vertex(q), t)
                            })
                            .collect()
                    };
                    if let Some(p) = prev.as_ref() {
                        bl.zipper(p, &ring, g);
                    }
                    prev = Some(ring);
                }
            }
        }
        // Orient the first side along +axis, then add the opposite side.
        let mut mesh = bl.mesh;
        let nz: f64 = (0..mesh.len()).map(|t| mesh.area_vector2(t)[ax]).sum();
        if nz < 0.0 {
            for t in &mut mesh.triangles {
                t.swap(1, 2);
            }
        }
        let n = mesh.triangles.len();
        for t in 0..n {
            let [a, b2, c] = mesh.triangles[t];
            mesh.triangles.push([a, c, b2]);
            mesh.group.push(g);
        }
        Ok(mesh)
    }

    /// The wall mesh ([`Shape::tessellate`], closed) followed by every
    /// baffle's two-sided mesh ([`Tank::baffle_mesh`]). With baffles the
    /// result is not a closed surface; the wall part alone is.
    pub fn tessellate(&self, target_size: f64) -> Result<Mesh> {
        self.validate()?;
        let mut mesh = self.shape.tessellate(target_size)?;
        for k in 0..self.baffles.len() {
            let bm = self.baffle_mesh(k, target_size)?;
            let base = mesh.vertices.len() as u32;
            let gbase = mesh.group_names.len() as u32;
            mesh.vertices.extend_from_slice(&bm.vertices);
            mesh.group_names.extend(bm.group_names.iter().cloned());
            for (t, g) in bm.triangles.iter().zip(&bm.group) {
                mesh.triangles.push([t[0] + base, t[1] + base, t[2] + base]);
                mesh.group.push(g + gbase);
            }
        }
        Ok(mesh)
    }

    /// See [`Shape::level_for_fraction`].
    pub fn level_for_fraction(&self, fraction: f64) -> Result<f64> {
        self.shape.level_for_fraction(fraction)
    }

    /// See [`Shape::level_for_volume`].
    pub fn level_for_volume(&self, volume: f64) -> Result<f64> {
        self.shape.level_for_volume(volume)
    }

    /// See [`Shape::lowest_z_at_centre`] (baffles are ignored).
    pub fn lowest_z_at_centre(&self) -> f64 {
        self.shape.lowest_z_at_centre()
    }

    /// See [`Shape::bbox`].
    pub fn bbox(&self) -> Aabb {
        self.shape.bbox()
    }
}

impl Sdf for Tank {
    fn signed_distance(&self, p: [f64; 3]) -> f64 {
        Tank::signed_distance(self, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_kronrod_integrates_polynomials_and_sqrt() {
        // K15 is exact for degree 22 polynomials.
        let (k, _) = gk15(&|x: f64| x.powi(10) + 3.0 * x * x, 0.0, 2.0);
        assert!((k - (2f64.powi(11) / 11.0 + 8.0)).abs() < 1e-11);
        // Quarter-circle area (sqrt endpoint singularity): pi/4.
        let v = integrate(&|x: f64| (1.0 - x * x).max(0.0).sqrt(), 0.0, 1.0, 1e-13);
        assert!((v - PI / 4.0).abs() < 1e-10, "{v}");
    }

    #[test]
    fn quadrature_path_matches_closed_form_heads() {
        // The generic head integral reproduces the ball formulas of
        // hemispherical and 2:1 heads (two heads = ball / half ball).
        for heads in [Heads::Hemispherical, Heads::Ellipsoidal] {
            let hp = HalfProfile::new(0.3, 1.0, heads);
            for &z in &[-0.29, -0.2, -0.05, 0.0, 0.1, 0.25, 0.2999] {
                let q = 2.0 * hp.head_below_quadrature(z);
                let exact = match heads {
                    Heads::Hemispherical => ball_below(0.3, z),
                    _ => 0.5 * ball_below(0.3, z),
                };
                assert!(
                    (q - exact).abs() <= 1e-13 * 0.3f64.powi(3),
                    "{heads:?} z={z}: {q} vs {exact}"
                );
            }
        }
    }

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
