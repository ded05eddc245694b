//! The liquid: the tank, an optional region box and the obstacles; its
//! exact volume below a level, and the fill level of the scene.

use crate::error::{Result, SeedError};
use crate::obstacles::{obstacles, FluidSdf};
use crate::tank::TankGeometry;
use slosh_case::scene::Fill;
use slosh_case::Scene;
use slosh_geom::{Aabb, Shape};

/// Volume of `a ∩ b ∩ {z < level}` for boxes.
fn box_overlap_below(a: &Aabb, b: &Aabb, level: f64) -> f64 {
    let mut v = 1.0;
    for k in 0..3 {
        let lo = a.min[k].max(b.min[k]);
        let mut hi = a.max[k].min(b.max[k]);
        if k == 2 {
            hi = hi.min(level);
        }
        if hi <= lo {
            return 0.0;
        }
        v *= hi - lo;
    }
    v
}

fn everything() -> Aabb {
    Aabb {
        min: [f64::NEG_INFINITY; 3],
        max: [f64::INFINITY; 3],
    }
}

/// The liquid: tank, optional region box, obstacles.
pub(crate) struct Liquid<'a> {
    /// The tank.
    pub tank: &'a TankGeometry,
    /// The box the liquid is restricted to (`None`: the whole tank).
    pub region: Option<Aabb>,
    /// Obstacle boxes, removed from the liquid.
    pub obstacles: Vec<Aabb>,
}

/// The free surface and the liquid below it.
pub(crate) struct FillLevel {
    /// Height of the free surface (m).
    pub level: f64,
    /// Exact liquid volume below it (m^3).
    pub volume: f64,
}

impl<'a> Liquid<'a> {
    /// A stage of [`crate::seed`]: the scene's obstacles (checked) and
    /// liquid region in `tank`. A region that covers the tank is none; a
    /// smaller one needs a box tank, for its exact volume.
    pub fn new(scene: &Scene, tank: &'a TankGeometry) -> Result<Liquid<'a>> {
        let obstacles = obstacles(scene, tank)?;
        let region = match (scene.fill.region_min, scene.fill.region_max) {
            (Some(min), Some(max)) => {
                let r = Aabb { min, max };
                let covers =
                    (0..3).all(|k| r.min[k] <= tank.bbox.min[k] && r.max[k] >= tank.bbox.max[k]);
                if covers {
                    None
                } else if matches!(
                    tank.analytic().map(|t| (&t.shape, t.baffles.len())),
                    Some((Shape::Box { .. }, _))
                ) {
                    Some(r)
                } else {
                    return Err(SeedError::invalid(
                        "fill.region_min",
                        "a liquid region smaller than the tank needs a box tank (its liquid volume is \
                         then exact)",
                    ));
                }
            }
            _ => None,
        };
        Ok(Liquid {
            tank,
            region,
            obstacles,
        })
    }

    /// The region where fluid may be: the tank minus the obstacles.
    pub fn sdf(&self) -> FluidSdf<'_> {
        FluidSdf {
            tank: self.tank.sdf(),
            obstacles: &self.obstacles,
        }
    }

    /// Exact liquid volume below `level`.
    fn volume_below(&self, level: f64) -> f64 {
        let region = self.region.unwrap_or_else(everything);
        let base = match self.region {
            None => self.tank.volume_below(level),
            // A region needs a box tank (checked): boxes all the way.
            Some(r) => box_overlap_below(&self.tank.bbox, &r, level),
        };
        base - self
            .obstacles
            .iter()
            .map(|o| box_overlap_below(o, &region, level))
            .sum::<f64>()
    }

    /// Level with `volume_below(level) = v`, by bisection to the last bit.
    fn level_for_volume(&self, v: f64) -> f64 {
        let (mut lo, mut hi) = (self.tank.bbox.min[2], self.tank.bbox.max[2]);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if m <= lo || m >= hi {
                break;
            }
            if self.volume_below(m) < v {
                lo = m;
            } else {
                hi = m;
            }
        }
        0.5 * (lo + hi)
    }

    /// The level at rest of the scene's liquid spread over the whole tank
    /// (minus the obstacles): the fill of [`Liquid::fill`], whose volume
    /// is then levelled without the region box (a dam-break column at rest
    /// is a pool). Without a region this is the fill itself.
    pub fn rest_fill(&self, fill: &Fill) -> Result<FillLevel> {
        let seeded = self.fill(fill)?;
        if self.region.is_none() {
            return Ok(seeded);
        }
        let spread = Liquid {
            tank: self.tank,
            region: None,
            obstacles: self.obstacles.clone(),
        };
        let level = spread.level_for_volume(seeded.volume);
        Ok(FillLevel {
            level,
            volume: spread.volume_below(level),
        })
    }

    /// A stage of [`crate::seed`]: the fill level, `fill.level` (cut at the
    /// top of the region), or solved from `fill.fraction`, or the top of the
    /// region or of the tank; and the exact liquid volume below it.
    pub fn fill(&self, fill: &Fill) -> Result<FillLevel> {
        let tank = self.tank;
        let region = self.region;
        let (bottom, top) = (tank.bbox.min[2], tank.bbox.max[2]);
        let level = if let Some(level) = fill.level {
            if level > top {
                return Err(SeedError::invalid(
                    "fill.level",
                    format!("{level} m is above the tank top {top} m"),
                ));
            }
            if level <= bottom {
                return Err(SeedError::invalid(
                    "fill.level",
                    format!("{level} m is at or below the tank bottom {bottom} m"),
                ));
            }
            match region {
                Some(r) => level.min(r.max[2]),
                None => level,
            }
        } else if let Some(f) = fill.fraction {
            self.level_for_volume(f * tank.volume)
        } else if let Some(r) = region {
            r.max[2].min(top)
        } else {
            top
        };
        let liquid_volume = self.volume_below(level);
        if liquid_volume.is_nan() || liquid_volume <= 0.0 {
            return Err(SeedError::invalid(
                "fill",
                format!(
                    "no liquid below the level {level} m (liquid volume {liquid_volume:e} m^3)"
                ),
            ));
        }
        if let Some(f) = fill.fraction {
            let got = liquid_volume / tank.volume;
            if (got - f).abs() > 1e-6 * f {
                return Err(SeedError::invalid(
                    "fill.fraction",
                    format!("cannot reach {f}: the best level {level} m holds a fraction {got}"),
                ));
            }
        }
        Ok(FillLevel {
            level,
            volume: liquid_volume,
        })
    }
}
