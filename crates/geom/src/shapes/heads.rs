//! Cylinder heads: the kinds, the depth of each, and the torispherical
//! defaults and validity rule.

use super::positive;
use crate::error::{GeomError, Result};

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
    /// Torispherical (dished) heads; see [`Heads::validate`] for the valid
    /// radii.
    Torispherical {
        /// Crown (dish) radius `Rc` (m), at least the cylinder radius.
        crown: f64,
        /// Knuckle radius `rk` (m), in `(0, R)`.
        knuckle: f64,
    },
}

/// Default crown radius of torispherical heads over the cylinder radius:
/// the crown radius is the diameter.
const DEFAULT_CROWN: f64 = 2.0;
/// Default knuckle radius of torispherical heads over the cylinder radius:
/// 10 % of the diameter.
const DEFAULT_KNUCKLE: f64 = 0.2;

impl Heads {
    /// Crown and knuckle radii `(Rc, rk)` of torispherical heads on a
    /// cylinder of radius `radius`: the given ones, else the project's
    /// defaults, crown = the diameter (`2 R`) and knuckle = 10 % of the
    /// diameter (`0.2 R`).
    ///
    /// The one place of the defaults for the geometry, the seed and the
    /// command line. The scene schema (`slosh-case`, which does not depend
    /// on this crate) repeats them for its own checks; a test of
    /// `slosh-seed` keeps the two, the head depth and the validity rule the
    /// same.
    pub fn torispherical_radii(
        radius: f64,
        crown: Option<f64>,
        knuckle: Option<f64>,
    ) -> (f64, f64) {
        (
            crown.unwrap_or(DEFAULT_CROWN * radius),
            knuckle.unwrap_or(DEFAULT_KNUCKLE * radius),
        )
    }

    /// Torispherical heads with the project's default proportions
    /// ([`Heads::torispherical_radii`] with neither radius given).
    pub fn torispherical_default(radius: f64) -> Heads {
        let (crown, knuckle) = Heads::torispherical_radii(radius, None, None);
        Heads::Torispherical { crown, knuckle }
    }

    /// Axial depth of one head on a cylinder of radius `radius` (m); for
    /// torispherical heads `Rc - d` with `d = sqrt((Rc - rk)^2 - (R - rk)^2)`.
    pub fn depth(&self, radius: f64) -> f64 {
        match *self {
            Heads::Flat => 0.0,
            Heads::Hemispherical => radius,
            Heads::Ellipsoidal => 0.5 * radius,
            Heads::Torispherical { crown, knuckle } => crown - tori_offset(radius, crown, knuckle),
        }
    }

    /// Check the heads of a cylinder of radius `radius` (itself checked);
    /// the error names `heads.crown` or `heads.knuckle`.
    ///
    /// Torispherical heads need `0 < rk < R <= Rc` (which gives `rk < Rc`),
    /// checked in this order: both radii positive, then `Rc >= R`, then
    /// `rk < R`. From the geometry: the knuckle is a torus of tube radius
    /// `rk` about a circle of radius `R - rk` in the tangent plane, and the
    /// crown a sphere of radius `Rc` on the axis that touches it from inside
    /// (`|crown centre - knuckle centre| = Rc - rk`), at
    /// `d = sqrt((Rc - rk)^2 - (R - rk)^2)` behind the tangent plane.
    /// - `rk > 0`: without a knuckle the crown meets the shell at an angle.
    /// - `rk < R`: at `rk = R` the knuckle circle shrinks to the axis, the
    ///   knuckle alone closes the head (a hemisphere) and the crown radius
    ///   is ignored; beyond `R` the torus intersects itself.
    /// - `Rc >= R`: otherwise `d` is not real (the crown cannot touch the
    ///   knuckle); at `Rc = R` the crown is a hemisphere and the knuckle arc
    ///   has no length.
    ///
    /// The scene checks of `slosh-case` apply the same rule.
    pub fn validate(&self, radius: f64) -> Result<()> {
        let Heads::Torispherical { crown, knuckle } = *self else {
            return Ok(());
        };
        positive("heads.crown", crown)?;
        positive("heads.knuckle", knuckle)?;
        if crown < radius {
            return Err(GeomError::param(
                "heads.crown",
                format!("crown radius {crown} m is smaller than the cylinder radius {radius} m"),
            ));
        }
        if knuckle >= radius {
            return Err(GeomError::param(
                "heads.knuckle",
                format!(
                    "knuckle radius {knuckle} m must be smaller than the cylinder radius \
                     {radius} m"
                ),
            ));
        }
        Ok(())
    }
}

/// `d = sqrt((Rc - rk)^2 - (R - rk)^2)`: distance of the crown centre from the
/// tangent plane.
pub(super) fn tori_offset(radius: f64, crown: f64, knuckle: f64) -> f64 {
    ((crown - knuckle).powi(2) - (radius - knuckle).powi(2))
        .max(0.0)
        .sqrt()
}
