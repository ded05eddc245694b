//! Analytic tanks with baffles: zero-thickness plates across the axis.

use super::profile::HalfProfile;
use super::{CylinderAxis, Shape};
use crate::error::{GeomError, Result};
use crate::mesh::{Aabb, Mesh};
use crate::sdf::Sdf;
use std::f64::consts::PI;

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
pub(super) enum PlateOutline {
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
    pub(super) fn baffle_axes(&self) -> (usize, usize, usize) {
        match self.shape {
            Shape::Cylinder {
                axis: CylinderAxis::Z,
                ..
            } => (2, 0, 1),
            _ => (0, 1, 2),
        }
    }

    pub(super) fn outline(&self, b: &Baffle) -> PlateOutline {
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
