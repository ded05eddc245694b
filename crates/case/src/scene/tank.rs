//! `[tank]`: an analytic shape or a mesh file, and what the scene alone
//! says about its extent (head depth, bounding box).

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The tank: an analytic shape or a mesh file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Tank {
    /// A cylinder with heads. `length` is the straight shell (tangent line
    /// to tangent line); heads add to it.
    Cylinder {
        /// Radius of the shell (m).
        radius: f64,
        /// Length of the straight shell (m).
        length: f64,
        /// `x` (horizontal, the default) or `z` (vertical).
        #[serde(default)]
        axis: Axis,
        #[serde(default)]
        /// Head shape at both ends.
        heads: Heads,
        /// Crown radius of torispherical heads (default: the diameter).
        #[serde(default)]
        crown_radius: Option<f64>,
        /// Knuckle radius of torispherical heads (default: 10 % of the diameter).
        #[serde(default)]
        knuckle_radius: Option<f64>,
        /// Internal baffles.
        #[serde(default)]
        baffles: Vec<Baffle>,
    },
    /// A box `size[0] x size[1] x size[2]` centred on the origin.
    Box {
        /// Edge lengths along x, y, z (m).
        size: [f64; 3],
        #[serde(default)]
        /// Internal baffles (plates perpendicular to x).
        baffles: Vec<Baffle>,
    },
    /// A sphere centred on the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A closed triangle mesh from a file (STL, OBJ, gmsh MSH).
    Mesh {
        /// Mesh file (relative paths are taken from the scene file's directory).
        path: PathBuf,
        #[serde(default)]
        /// Length unit of the file's coordinates.
        units: LengthUnit,
        /// Applied after unit conversion: scale, then rotate (degrees about
        /// x, then y, then z), then translate (m).
        #[serde(default)]
        transform: Transform,
        /// Re-orient triangles so normals point out of the fluid.
        #[serde(default = "yes")]
        orient: bool,
        /// Vertex welding tolerance, relative to the bounding-box diagonal.
        #[serde(default = "default_weld")]
        weld_tolerance: f64,
    },
}

fn yes() -> bool {
    true
}
fn default_weld() -> f64 {
    1e-9
}

/// Cylinder axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    #[default]
    /// Horizontal, along x.
    X,
    /// Vertical, along z.
    Z,
}

/// Cylinder heads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Heads {
    #[default]
    /// Flat end plates.
    Flat,
    /// Half spheres.
    Hemispherical,
    /// 2:1 semi-ellipsoidal (depth = radius / 2).
    Ellipsoidal,
    /// Crown and knuckle radii from the tank's fields.
    Torispherical,
}

/// A flat baffle plate perpendicular to the tank's axis (`x` for boxes and
/// horizontal cylinders), optionally with a central circular hole.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Baffle {
    /// Axial position of the plate (m).
    pub position: f64,
    /// Radius of the central hole (m); 0 for none.
    #[serde(default)]
    pub hole_radius: f64,
}

/// Length unit of a mesh file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    #[default]
    /// Metres.
    M,
    /// Centimetres.
    Cm,
    /// Millimetres.
    Mm,
    /// Inches.
    In,
}

/// An affine transform of a mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Transform {
    /// Uniform scale factor.
    pub scale: f64,
    /// Rotation angles about x, y, z (degrees), applied in that order.
    pub rotate_deg: [f64; 3],
    /// Translation (m).
    pub translate: [f64; 3],
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            scale: 1.0,
            rotate_deg: [0.0; 3],
            translate: [0.0; 3],
        }
    }
}

impl Tank {
    /// Axial depth of one head of a cylinder of radius `radius` (m): 0 for
    /// flat heads, `radius` for hemispheres, `radius / 2` for 2:1
    /// ellipsoids, and `Rc - sqrt((Rc - rk)^2 - (R - rk)^2)` for
    /// torispherical heads (crown `Rc`, knuckle `rk`, with the defaults
    /// `2 R` and `0.2 R`). `None` for other shapes.
    pub fn head_depth(&self) -> Option<f64> {
        let Tank::Cylinder {
            radius,
            heads,
            crown_radius,
            knuckle_radius,
            ..
        } = self
        else {
            return None;
        };
        let r = *radius;
        Some(match heads {
            Heads::Flat => 0.0,
            Heads::Hemispherical => r,
            Heads::Ellipsoidal => 0.5 * r,
            Heads::Torispherical => {
                let (rc, rk) = torispherical_radii(r, *crown_radius, *knuckle_radius);
                rc - ((rc - rk).powi(2) - (r - rk).powi(2)).max(0.0).sqrt()
            }
        })
    }

    /// Bounding box `(min, max)` of an analytic tank in the tank frame (m);
    /// `None` for a mesh, whose extent is known only once it is read.
    pub fn analytic_bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        match self {
            Tank::Cylinder {
                radius,
                length,
                axis,
                ..
            } => {
                let half = 0.5 * length + self.head_depth().unwrap_or(0.0);
                let r = *radius;
                Some(match axis {
                    Axis::X => ([-half, -r, -r], [half, r, r]),
                    Axis::Z => ([-r, -r, -half], [r, r, half]),
                })
            }
            Tank::Box { size, .. } => Some((size.map(|x| -0.5 * x), size.map(|x| 0.5 * x))),
            Tank::Sphere { radius } => Some(([-radius; 3], [*radius; 3])),
            Tank::Mesh { .. } => None,
        }
    }
}

/// Crown and knuckle radii of torispherical heads: the given ones, else the
/// defaults `2 radius` and `0.2 radius`. The same as
/// `slosh_geom::Heads::torispherical_radii`, which this crate cannot call (it
/// does not depend on the geometry); a test of `slosh-seed` keeps the
/// defaults, the head depth and the validity rule of the two equal.
pub(crate) fn torispherical_radii(
    radius: f64,
    crown: Option<f64>,
    knuckle: Option<f64>,
) -> (f64, f64) {
    (
        crown.unwrap_or(2.0 * radius),
        knuckle.unwrap_or(0.2 * radius),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_depths_and_bounds_of_analytic_tanks() {
        let cyl = |heads, crown: Option<f64>, knuckle: Option<f64>, axis| Tank::Cylinder {
            radius: 0.5,
            length: 2.0,
            axis,
            heads,
            crown_radius: crown,
            knuckle_radius: knuckle,
            baffles: vec![],
        };
        assert_eq!(
            cyl(Heads::Flat, None, None, Axis::X).head_depth(),
            Some(0.0)
        );
        assert_eq!(
            cyl(Heads::Hemispherical, None, None, Axis::X).head_depth(),
            Some(0.5)
        );
        assert_eq!(
            cyl(Heads::Ellipsoidal, None, None, Axis::X).head_depth(),
            Some(0.25)
        );
        // The standard 10 % torispherical (Kloepper) head, crown = D and
        // knuckle = 0.1 D, is quoted as 0.1935 D deep (handbook figure,
        // rounded); the zero-thickness geometry gives (2 - sqrt(2.6)) R.
        let d = cyl(Heads::Torispherical, None, None, Axis::X)
            .head_depth()
            .unwrap();
        assert!((d / 1.0 - 0.1935).abs() < 5e-4, "{d}");
        assert!((d - (2.0 - 2.6f64.sqrt()) * 0.5).abs() < 1e-12, "{d}");
        // A crown equal to the radius makes a hemisphere whatever the knuckle.
        let d = cyl(Heads::Torispherical, Some(0.5), Some(0.1), Axis::X)
            .head_depth()
            .unwrap();
        assert!((d - 0.5).abs() < 1e-12, "{d}");
        assert_eq!(
            cyl(Heads::Hemispherical, None, None, Axis::Z).analytic_bounds(),
            Some(([-0.5, -0.5, -1.5], [0.5, 0.5, 1.5]))
        );
        assert_eq!(
            cyl(Heads::Flat, None, None, Axis::X).analytic_bounds(),
            Some(([-1.0, -0.5, -0.5], [1.0, 0.5, 0.5]))
        );
        assert_eq!(
            Tank::Box {
                size: [1.0, 2.0, 4.0],
                baffles: vec![]
            }
            .analytic_bounds(),
            Some(([-0.5, -1.0, -2.0], [0.5, 1.0, 2.0]))
        );
        assert_eq!(
            Tank::Sphere { radius: 2.0 }.analytic_bounds(),
            Some(([-2.0; 3], [2.0; 3]))
        );
    }
}
