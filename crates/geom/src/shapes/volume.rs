//! Volume, wall area and liquid volume below a level (closed forms, and
//! quadrature for torispherical heads); the fill level of a volume.

use super::piece::Piece;
use super::profile::HalfProfile;
use super::quadrature::{bisect_increasing, integrate};
use super::{CylinderAxis, Heads, Shape};
use crate::error::{GeomError, Result};
use std::f64::consts::PI;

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

impl HalfProfile {
    /// `integral_0^x R(a)^2 da`, `0 <= x <= end`.
    pub(super) fn int_r2_from0(&self, x: f64) -> f64 {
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
    pub(super) fn volume(&self) -> f64 {
        2.0 * PI * self.int_r2_from0(self.end)
    }

    /// Area of the whole cylinder.
    pub(super) fn area(&self) -> f64 {
        2.0 * self.pieces().iter().map(Piece::area).sum::<f64>()
    }

    /// Volume of one head below the horizontal plane `z` when the axis is
    /// horizontal: `integral of segment_area(R(a), z) da` over the head,
    /// by adaptive Gauss-Kronrod. Where `R(a) <= |z|` the integrand is `0`
    /// or `pi R^2` (closed form); where `R(a) > |z|` it behaves like
    /// `(a_b - a)^(3/2)` at the tangency point `a_b`, removed by the change
    /// of variable `a = a_b - s^2`.
    pub(super) fn head_below_quadrature(&self, z: f64) -> f64 {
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

impl Shape {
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
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
