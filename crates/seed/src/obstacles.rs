//! Obstacle boxes: checked inside the tank and disjoint, and the fluid
//! region they leave ([`FluidSdf`]).

use crate::error::{Result, SeedError};
use crate::tank::TankGeometry;
use crate::vec3::{centre, norm};
use slosh_case::Scene;
use slosh_geom::{Aabb, Sdf};

/// Exact signed distance of a box (negative inside).
fn box_sdf(b: &Aabb, p: [f64; 3]) -> f64 {
    let c = centre(b);
    let q = [0, 1, 2].map(|k| (p[k] - c[k]).abs() - 0.5 * (b.max[k] - b.min[k]));
    let out = (q[0].max(0.0).powi(2) + q[1].max(0.0).powi(2) + q[2].max(0.0).powi(2)).sqrt();
    out + q[0].max(q[1]).max(q[2]).min(0.0)
}

/// The fluid region: the tank minus the obstacles.
/// `max(tank_sdf, -box_sdf_k)` is 1-Lipschitz and negative exactly where
/// the fluid may be.
pub struct FluidSdf<'a> {
    /// The tank's SDF.
    pub tank: &'a dyn Sdf,
    /// Obstacle boxes.
    pub obstacles: &'a [Aabb],
}

impl Sdf for FluidSdf<'_> {
    fn signed_distance(&self, p: [f64; 3]) -> f64 {
        let mut d = self.tank.signed_distance(p);
        for o in self.obstacles {
            d = d.max(-box_sdf(o, p));
        }
        d
    }
}

/// Obstacles as boxes, checked disjoint and inside the tank (all eight
/// corners inside: exact for the convex analytic tanks, a necessary check
/// only for a non-convex mesh).
pub(crate) fn obstacles(scene: &Scene, tank: &TankGeometry) -> Result<Vec<Aabb>> {
    let boxes: Vec<Aabb> = scene
        .obstacles
        .iter()
        .map(|o| Aabb {
            min: o.min,
            max: o.max,
        })
        .collect();
    for (i, b) in boxes.iter().enumerate() {
        for c in 0..8 {
            let p = [0, 1, 2].map(|k| if c >> k & 1 == 0 { b.min[k] } else { b.max[k] });
            if tank.sdf().signed_distance(p) > 1e-12 * norm(tank.bbox.size()) {
                return Err(SeedError::invalid(
                    format!("obstacles[{i}]"),
                    format!("corner {p:?} lies outside the tank; obstacles must be inside it"),
                ));
            }
        }
        for (j, o) in boxes[..i].iter().enumerate() {
            if (0..3).all(|k| b.min[k] < o.max[k] && o.min[k] < b.max[k]) {
                return Err(SeedError::invalid(
                    format!("obstacles[{i}]"),
                    format!("overlaps obstacles[{j}]; obstacles must not overlap"),
                ));
            }
        }
    }
    Ok(boxes)
}
