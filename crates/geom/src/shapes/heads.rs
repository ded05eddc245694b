//! Cylinder heads: the kinds, and the depth of each.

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
pub(super) fn tori_offset(radius: f64, crown: f64, knuckle: f64) -> f64 {
    ((crown - knuckle).powi(2) - (radius - knuckle).powi(2))
        .max(0.0)
        .sqrt()
}
