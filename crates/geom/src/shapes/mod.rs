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
//! `0 < rk < R` ([`Heads::validate`]). The knuckle is a torus of tube radius `rk` whose centre
//! circle has radius `R - rk` in the tangent plane; the crown is a sphere of
//! radius `Rc` centred on the axis, `d = sqrt((Rc - rk)^2 - (R - rk)^2)`
//! inside the tangent plane. They meet tangentially at the angle
//! `phi = atan2(R - rk, d)`; the head depth is `Rc - d`.
//!
//! Baffles ([`Baffle`], [`Tank`]) are zero-thickness plates; they do not
//! change volumes. For seeding, the tank-with-baffles SDF is
//! `max(shape_sdf, -distance_to_plate)`, so points near a plate count as
//! outside the fluid.
//!
//! One concern per file: `heads` (head kinds and depths), `piece` and
//! `profile` (the meridian profile), `distance2d` (2D distances),
//! `quadrature`, `volume` (volumes, areas, fill levels),
//! `tessellate` (meshes of shapes), `tank` (tanks with baffles) and
//! `baffles` (meshes of baffle plates).

mod baffles;
mod distance2d;
mod heads;
mod piece;
mod profile;
mod quadrature;
mod tank;
mod tessellate;
mod volume;

pub use self::heads::Heads;
pub use self::tank::{Baffle, Tank};

use self::profile::HalfProfile;
use crate::error::{GeomError, Result};
use crate::mesh::Aabb;
use crate::sdf::Sdf;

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

pub(super) fn positive(name: &str, v: f64) -> Result<()> {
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
                heads.validate(radius)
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
