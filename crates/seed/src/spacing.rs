//! The particle spacing `dr`: given, or chosen so that the vertical
//! lattice line through the tank centre holds `particles_across_depth`
//! particles.

use crate::error::{Result, SeedError};
use crate::lattice::{self, Cut, Lattice, WALL_MARGIN};
use crate::liquid::{FillLevel, Liquid};
use crate::obstacles::FluidSdf;
use crate::tank::TankGeometry;
use crate::vec3::centre;
use slosh_case::scene::Resolution;
use slosh_geom::Aabb;

/// `dr` for `resolution.particles_across_depth = n`: the spacing at which
/// the vertical lattice line nearest the tank centre holds `n` particles.
///
/// `depth / n` does so over a flat bottom (layers at `(k + 1/2) dr`, the top
/// one `dr/2` below the surface). Over a curved bottom (a horizontal
/// cylinder) the lattice lines next to the centre plane lose their lowest
/// point to the `dr/2` wall clearance, and only a line on the centre plane
/// keeps it; the lattice, anchored at the bounding box, has one there when
/// the depth holds a half-integer number of spacings, `dr = depth / (n +
/// 1/2)` (for a half-full cylinder, `D / dr = 2 n + 1`). The first of the
/// two that gives `n` is used; if neither does, `depth / n` is kept.
pub fn spacing_for_column(
    n: f64,
    depth: f64,
    tank: &TankGeometry,
    obstacles: &[Aabb],
    level: f64,
    region: Option<Aabb>,
) -> f64 {
    let sdf = FluidSdf {
        tank: tank.sdf(),
        obstacles,
    };
    let [cx, cy, _] = centre(&tank.bbox);
    let want = n.round() as usize;
    for dr in [depth / n, depth / (n + 0.5)] {
        let lat = Lattice::over(&tank.bbox, dr);
        let cut = Cut {
            margin: WALL_MARGIN * dr,
            level,
            region,
        };
        if lattice::column_count(&sdf, &lat, &cut, cx, cy) == want {
            return dr;
        }
    }
    depth / n
}

/// The spacing and the lengths that follow from it.
pub(crate) struct Spacing {
    /// Particle spacing (m).
    pub dr: f64,
    /// Liquid depth below the tank centre (m), from the wall (or the
    /// bottom of the region) to the level.
    pub depth: f64,
    /// Largest boundary-element edge (m), `element_size dr`.
    pub element_size: f64,
}

impl Spacing {
    /// A stage of [`crate::seed`]: `resolution.dr`, or
    /// [`spacing_for_column`] of `resolution.particles_across_depth`.
    pub fn choose(res: &Resolution, liquid: &Liquid, fill: &FillLevel) -> Result<Spacing> {
        let (tank, region, level) = (liquid.tank, liquid.region, fill.level);
        let floor = match region {
            Some(r) => tank.bottom_below_centre().max(r.min[2]),
            None => tank.bottom_below_centre(),
        };
        let depth = level - floor;
        let dr = match (res.dr, res.particles_across_depth) {
            (Some(dr), _) => dr,
            (None, Some(n)) => {
                if depth.is_nan() || depth <= 0.0 {
                    return Err(SeedError::invalid(
                        "resolution.particles_across_depth",
                        format!(
                            "the liquid depth below the tank centre is {depth} m (level {level} m, \
                             bottom {floor} m); give resolution.dr instead"
                        ),
                    ));
                }
                spacing_for_column(n, depth, tank, &liquid.obstacles, level, region)
            }
            (None, None) => {
                return Err(SeedError::invalid(
                    "resolution",
                    "give exactly one of `dr` and `particles_across_depth`",
                ))
            }
        };
        if !(dr.is_finite() && dr > 0.0) {
            return Err(SeedError::invalid(
                "resolution.dr",
                format!("must be positive, got {dr}"),
            ));
        }
        Ok(Spacing {
            dr,
            depth,
            element_size: res.element_size * dr,
        })
    }
}
