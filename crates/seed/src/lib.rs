//! Initial conditions for slosh: a scene into a [`Case`] in memory.
//!
//! [`seed`] follows method.md's initial state as a sequence of stages, each
//! a function in the file of its concern:
//! 1. `input`: validate the scene (its input paths resolved); gravity must
//!    point along `-z` of the tank frame at `t = 0` (the fill plane is
//!    `z = level`), other directions are refused;
//! 2. `tank`: build the tank ([`build_tank`]): an analytic shape (exact
//!    volumes) or a closed mesh (volumes exact for the polyhedron);
//! 3. `liquid`, `obstacles`: the obstacles (`[[obstacles]]`), boxes inside
//!    the tank and disjoint, removed from the fluid (a point must also be
//!    `dr/2` away from them); and the liquid region
//!    (`fill.region_min/max`), a box the fluid is restricted to, which needs
//!    a box tank for its exact volume;
//! 4. `liquid`: the fill level: `fill.level`, or solved from
//!    `fill.fraction` on the exact liquid volume (bisection to the last bit
//!    of the level), or the top of the liquid region;
//! 5. `spacing`: the spacing `dr`: `resolution.dr`, or the spacing that puts
//!    `resolution.particles_across_depth` particles on the vertical lattice
//!    line through the tank centre ([`spacing_for_column`]);
//! 6. `memory`: a memory estimate (about 200 B per particle and 100 B per
//!    boundary element) against `resolution.memory_budget_mib`, before any
//!    heavy work;
//! 7. `state`: the sound speed, `c0 = fluid.sound_speed` or
//!    `10 max(u_max, sqrt(|g| H))`, `H` the liquid depth;
//! 8. `lattice`: a Cartesian lattice over the tank's bounding box, first
//!    point at `min + dr/2`, keeping points with `sdf < -dr/2` (see
//!    [`WALL_MARGIN`]) and `z < level` ([`lattice::fill`], hierarchical so
//!    that only points near the wall query the SDF);
//! 9. `volumes`: the volume `V_i` of liquid a particle stands for
//!    ([`volumes::cell_volumes`]): `dr^3` for a cell wholly in the liquid,
//!    and the liquid in the cells along the walls and below the level split
//!    among the nearest particles, scaled so that the volumes add up to the
//!    exact `V` (the lattice volume `n dr^3` is reported with its error
//!    against `V`);
//! 10. `state`: masses `m_i = rho0 V_i` and the hydrostatic state
//!     `p = rho0 |g| (level - z)`, `rho = rho0 + p / c0^2`; the fluid
//!     starts at rest (no velocity array);
//! 11. `elements`: boundary elements of the wall (the analytic tessellation
//!     at the element size, or the mesh) and of the obstacles (normals into
//!     the box), of about `(element_size dr)^2` area each whatever the size
//!     of the mesh triangles ([`slosh_geom::elements`] states the rule); the
//!     tessellation's own size only sets the faceting, `s^2 / 8R` (0.008 dr
//!     on the seed's shell);
//! 12. `input`: SHA-256 of the input files;
//! 13. `pack`: the case, whose `meta.json` holds the scene with every value
//!     used, and the [`SeedReport`] (`report`).
//!
//! `vec3` holds the few vector helpers these files share; `error` the
//! [`SeedError`].

mod elements;
pub mod error;
mod input;
pub mod lattice;
mod liquid;
mod memory;
mod obstacles;
mod pack;
pub mod relax;
mod report;
mod spacing;
mod state;
pub mod tank;
mod vec3;
pub mod volumes;

pub use error::{Result, SeedError};
pub use lattice::{Cut, Filled, Lattice, Search, WALL_MARGIN};
pub use memory::{BYTES_PER_ELEMENT, BYTES_PER_PARTICLE};
pub use obstacles::FluidSdf;
pub use report::{format_report, SeedReport};
pub use spacing::spacing_for_column;
pub use tank::{analytic_tank, build_tank, TankGeometry};

use liquid::Liquid;
use pack::Seeded;
use slosh_case::{Case, Scene};
use spacing::Spacing;
use std::path::Path;
use std::time::Instant;

/// The liquid of a scene at rest, for computations that need the tank and
/// its fill but no particles (the linear sloshing modes).
pub struct RestLiquid {
    /// The tank, built as [`seed`] builds it.
    pub tank: TankGeometry,
    /// Obstacle boxes (checked inside the tank and disjoint), removed from
    /// the liquid.
    pub obstacles: Vec<slosh_geom::Aabb>,
    /// Height of the flat free surface at rest (m).
    pub level: f64,
    /// Liquid volume below it (m^3), exact for analytic tanks.
    pub volume: f64,
    /// `|g|` (m/s^2); gravity is checked to be along `-z`.
    pub gravity: f64,
}

/// The scene's tank and liquid at rest: the same checks, tank, obstacles
/// and fill level as [`seed`] (stages 1 to 4), with the liquid of a
/// `fill.region` levelled over the whole tank (its volume at rest).
pub fn rest_liquid(scene: &Scene, scene_dir: &Path) -> Result<RestLiquid> {
    let gravity = input::check_scene(scene, scene_dir)?;
    let tank = build_tank(scene, scene_dir)?;
    let (obstacles, fill) = {
        let liquid = Liquid::new(scene, &tank)?;
        let fill = liquid.rest_fill(&scene.fill)?;
        (liquid.obstacles, fill)
    };
    Ok(RestLiquid {
        tank,
        obstacles,
        level: fill.level,
        volume: fill.volume,
        gravity,
    })
}

/// Fewer than [`THIN_LIQUID`] spacings of depth at the liquid's deepest
/// point: the kernel's support spans the whole liquid, the wall and free
/// surface truncations meet, and no part of it is resolved.
pub const THIN_LIQUID: f64 = 1.25;

/// The warning for a liquid nowhere deeper than [`THIN_LIQUID`] spacings
/// (a gap between two walls, a film), else `None`.
fn thin_liquid(deepest: f64, dr: f64, h_over_dr: f64) -> Option<String> {
    (deepest < THIN_LIQUID * dr).then(|| {
        format!(
            "the liquid is thin for the resolution: no particle lies deeper than {:.2} spacings \
             ({deepest:.3e} m, dr = {dr:.3e} m) below a wall or the free surface, so the kernel's \
             support (2h = {:.1} dr) spans the liquid and a run is unlikely to hold; refine \
             resolution.dr (or particles_across_depth) until the liquid is at least three \
             spacings thick",
            deepest / dr,
            2.0 * h_over_dr
        )
    })
}

/// Seed `scene` (relative paths taken from `scene_dir`, see
/// [`tank::resolve_input`]) into a case in memory, with a report.
///
/// The case's scene is self-contained: `resolution.dr`, `fill.level` and
/// `fluid.sound_speed` hold the values used (and `particles_across_depth`,
/// `fill.fraction` are cleared); torispherical crown and knuckle radii are
/// filled in.
pub fn seed(scene: &Scene, scene_dir: &Path) -> Result<(Case, SeedReport)> {
    let t0 = Instant::now();
    let gmag = input::check_scene(scene, scene_dir)?;
    let tank = build_tank(scene, scene_dir)?;
    let liquid = Liquid::new(scene, &tank)?;
    let fill = liquid.fill(&scene.fill)?;
    let spacing = Spacing::choose(&scene.resolution, &liquid, &fill)?;
    let budget = scene.resolution.memory_budget_mib;
    let memory_mib = memory::check_budget(budget, &liquid, &fill, &spacing)?;
    let c0 = state::sound_speed(&scene.fluid, gmag, &spacing)?;
    let relax = scene.resolution.relax;
    let mut points = lattice::fill_liquid(&liquid, &fill, &spacing, relax)?;
    let mut warnings = tank.warnings.clone();
    if let Some(w) = thin_liquid(points.deepest, spacing.dr, scene.resolution.h_over_dr) {
        warnings.push(w);
    }
    let elements =
        elements::boundary_elements(scene, &tank, &liquid.obstacles, spacing.element_size)?;
    let h = scene.resolution.h_over_dr * spacing.dr;
    let (volumes, relaxation) = if relax {
        let (v, r) = relax::relaxed_volumes(&liquid, &fill, h, &elements, &mut points)?;
        (v, Some(r))
    } else {
        let v = volumes::particle_volumes(&liquid, &points, &fill, &mut warnings)?;
        (v, None)
    };
    let fluid = state::hydrostatic(&scene.fluid, gmag, c0, &fill, &points, &volumes);
    let input_hashes = input::input_hashes(scene, scene_dir, &tank)?;
    let seeded = Seeded {
        scene,
        tank: &tank,
        fill,
        spacing,
        c0,
        memory_mib,
        points,
        volumes,
        relaxation,
        fluid,
        elements,
        input_hashes,
        warnings,
    };
    Ok(seeded.pack(t0))
}
