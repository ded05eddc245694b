//! Initial conditions for slosh: a scene into a [`Case`] in memory.
//!
//! [`seed`] follows method.md's initial state:
//! 1. validate the scene; build the tank ([`build_tank`]): an analytic
//!    shape (exact volumes) or a closed mesh (volumes exact for the
//!    polyhedron);
//! 2. the fill level: `fill.level`, or solved from `fill.fraction` on the
//!    exact liquid volume (bisection to the last bit of the level), or the
//!    top of the liquid region;
//! 3. the spacing `dr`: `resolution.dr`, or the spacing that puts
//!    `resolution.particles_across_depth` particles on the vertical lattice
//!    line through the tank centre ([`spacing_for_column`]);
//! 4. a memory estimate (about 200 B per particle and 100 B per boundary
//!    element) against `resolution.memory_budget_mib`, before any heavy work;
//! 5. a Cartesian lattice over the tank's bounding box, first point at
//!    `min + dr/2`, keeping points with `sdf < -dr/2` (see [`WALL_MARGIN`])
//!    and `z < level`
//!    ([`lattice::fill`], hierarchical so that only points near the wall
//!    query the SDF);
//! 6. masses `m_i = rho0 V_i`, `V_i` the liquid a particle stands for
//!    ([`volumes::cell_volumes`]): `dr^3` for a cell wholly in the liquid,
//!    and the liquid in the cells along the walls and below the level
//!    split among the nearest particles, scaled so that the masses add up
//!    to `rho0 V_exact` (the lattice volume `n dr^3` is reported with its
//!    error against `V_exact`); and the hydrostatic
//!    state `p = rho0 |g| (level - z)`, `rho = rho0 + p / c0^2`, with
//!    `c0 = fluid.sound_speed` or `10 max(u_max, sqrt(|g| H))`, `H` the
//!    liquid depth; the fluid starts at rest (no velocity array);
//! 7. boundary elements of the wall (the analytic tessellation at the
//!    element size, or the mesh) and of the obstacles, of about
//!    `(element_size dr)^2` area each whatever the size of the mesh
//!    triangles ([`slosh_geom::elements`] states the rule). The
//!    tessellation's own size only sets the faceting: at `element_size dr`
//!    it is `s^2 / 8R`, 0.008 dr on the seed's shell.
//!
//! Gravity must point along `-z` of the tank frame at `t = 0` (the fill
//! plane is `z = level`); other directions are refused. Obstacles
//! (`[[obstacles]]`) are boxes removed from the fluid (a point must also be
//! `dr/2` away from them) whose faces become walls with normals into the
//! box; a liquid region (`fill.region_min/max`) restricts the fluid to a
//! box, which needs a box tank for its exact volume.

pub mod error;
pub mod lattice;
pub mod tank;
pub mod volumes;

pub use error::{Result, SeedError};
pub use lattice::{Cut, Filled, Lattice, Search};
pub use tank::{analytic_tank, build_tank, TankGeometry};

use serde::Serialize;
use slosh_case::casefile::{FORMAT_NAME, FORMAT_VERSION};
use slosh_case::{BoundaryArrays, Case, CaseMeta, FluidArrays, Scene};
use slosh_geom::{Aabb, BoundaryElements, Mesh, Sdf, Shape};
use std::path::Path;
use std::time::Instant;

/// Lattice points are kept when `sdf < -WALL_MARGIN dr`: half a spacing,
/// less 1e-9 dr so that points exactly `dr/2` from a flat wall (the first
/// layer along every wall aligned with the bounding box, where the lattice
/// starts) are kept whatever the rounding of the SDF.
pub const WALL_MARGIN: f64 = 0.5 * (1.0 - 1e-9);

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
    let cx = 0.5 * (tank.bbox.min[0] + tank.bbox.max[0]);
    let cy = 0.5 * (tank.bbox.min[1] + tank.bbox.max[1]);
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

/// Bytes per particle assumed by the memory estimate (solver arrays,
/// neighbour structures and scratch).
pub const BYTES_PER_PARTICLE: f64 = 200.0;
/// Bytes per boundary element assumed by the memory estimate.
pub const BYTES_PER_ELEMENT: f64 = 100.0;

/// What seeding did, for the user (serialised as JSON by the CLI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedReport {
    /// Number of fluid particles.
    pub particles: usize,
    /// Number of boundary elements.
    pub elements: usize,
    /// Particle spacing (m).
    pub dr: f64,
    /// Smoothing length (m).
    pub h: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Free-surface height (m).
    pub fill_level: f64,
    /// Liquid volume over tank volume.
    pub fill_fraction: f64,
    /// Exact liquid volume (m^3).
    pub liquid_volume: f64,
    /// `n dr^3` (m^3).
    pub lattice_volume: f64,
    /// `(n dr^3 - V) / V`: the part of the liquid the kept cells miss.
    pub lattice_volume_error: f64,
    /// Mean mass of a particle (kg), `rho0 V / n`.
    pub particle_mass: f64,
    /// Smallest and largest particle volume over `dr^3`: 1 for a particle
    /// whose cell lies wholly in the liquid, more for one next to a gap
    /// that the lattice leaves at a wall or below the level, less for one
    /// whose cell the wall cuts.
    pub volume_range: [f64; 2],
    /// Cells along the walls and the surface whose liquid was sampled.
    pub sampled_cells: usize,
    /// `(sampled - V) / V`: the sampling error of the split, before the
    /// volumes are scaled to the exact `V`.
    pub sampled_volume_error: f64,
    /// Total fluid mass (kg), `rho0 V`.
    pub total_mass: f64,
    /// Expected neighbours of an interior particle, `4/3 pi (2h)^3 / dr^3`.
    pub expected_neighbours: f64,
    /// Lattice points over the bounding box.
    pub lattice_points: u64,
    /// SDF evaluations of the lattice fill.
    pub sdf_queries: u64,
    /// Estimated memory of the run (MiB).
    pub memory_estimate_mib: f64,
    /// Wall time of seeding (s).
    pub seconds: f64,
    /// Findings worth showing.
    pub warnings: Vec<String>,
}

/// A multi-line human summary of a report.
pub fn format_report(r: &SeedReport) -> String {
    let mut s = format!(
        "seeded {} particles, {} boundary elements in {:.2} s\n\
         \x20 dr = {:.6} m, h = {:.6} m, c0 = {:.3} m/s, ~{:.0} neighbours\n\
         \x20 fill level {:.6} m, fraction {:.6}, liquid volume {:.6e} m^3\n\
         \x20 lattice volume {:.6e} m^3 ({:+.3} % of the liquid), mass {:.6} kg ({:.4e} kg on average)\n\
         \x20 particle volumes {:.3} to {:.3} dr^3 (the liquid split among the lattice cells, {} sampled along walls and surface, {:+.3} % sampling error)",
        r.particles,
        r.elements,
        r.seconds,
        r.dr,
        r.h,
        r.c0,
        r.expected_neighbours,
        r.fill_level,
        r.fill_fraction,
        r.liquid_volume,
        r.lattice_volume,
        100.0 * r.lattice_volume_error,
        r.total_mass,
        r.particle_mass,
        r.volume_range[0],
        r.volume_range[1],
        r.sampled_cells,
        100.0 * r.sampled_volume_error
    );
    for w in &r.warnings {
        s.push_str("\n  warning: ");
        s.push_str(w);
    }
    s
}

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

/// Exact signed distance of a box (negative inside).
fn box_sdf(b: &Aabb, p: [f64; 3]) -> f64 {
    let q = [0, 1, 2].map(|k| {
        let c = 0.5 * (b.min[k] + b.max[k]);
        (p[k] - c).abs() - 0.5 * (b.max[k] - b.min[k])
    });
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

/// The liquid: tank, optional region box, obstacles.
struct Liquid<'a> {
    tank: &'a TankGeometry,
    region: Option<Aabb>,
    obstacles: Vec<Aabb>,
}

impl Liquid<'_> {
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
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Obstacles as boxes, checked disjoint and inside the tank (all eight
/// corners inside: exact for the convex analytic tanks, a necessary check
/// only for a non-convex mesh).
fn obstacles(scene: &Scene, tank: &TankGeometry) -> Result<Vec<Aabb>> {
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

/// Tessellated obstacle boxes, normals into the box (out of the fluid),
/// one group per obstacle.
fn obstacle_mesh(scene: &Scene, boxes: &[Aabb], size: f64) -> Result<Mesh> {
    let mut mesh = Mesh::default();
    for (i, b) in boxes.iter().enumerate() {
        let s = b.size();
        let m = Shape::Box { size: s }
            .tessellate(size)
            .map_err(|e| SeedError::Geometry {
                field: format!("obstacles[{i}]"),
                source: e,
            })?;
        let name = scene.obstacles[i]
            .name
            .clone()
            .unwrap_or_else(|| format!("obstacle{i}"));
        let g = mesh.group_names.len() as u32;
        mesh.group_names.push(name);
        let base = mesh.vertices.len() as u32;
        let c = [0, 1, 2].map(|k| 0.5 * (b.min[k] + b.max[k]));
        mesh.vertices.extend(
            m.vertices
                .iter()
                .map(|v| [v[0] + c[0], v[1] + c[1], v[2] + c[2]]),
        );
        for t in &m.triangles {
            // Reversed winding: the normal points into the solid box.
            mesh.triangles.push([t[0] + base, t[2] + base, t[1] + base]);
            mesh.group.push(g);
        }
    }
    Ok(mesh)
}

fn append(mesh: &mut Mesh, other: &Mesh) {
    let base = mesh.vertices.len() as u32;
    let gbase = mesh.group_names.len() as u32;
    mesh.vertices.extend_from_slice(&other.vertices);
    mesh.group_names.extend(other.group_names.iter().cloned());
    let has_groups = other.group.len() == other.triangles.len();
    for (t, tri) in other.triangles.iter().enumerate() {
        mesh.triangles
            .push([tri[0] + base, tri[1] + base, tri[2] + base]);
        mesh.group
            .push(gbase + if has_groups { other.group[t] } else { 0 });
    }
    if other.group_names.is_empty() && !other.triangles.is_empty() {
        mesh.group_names.push("wall".into());
    }
}

/// The scene with relative input paths resolved the way [`build_tank`]
/// does, for `Scene::validate`.
fn resolved_for_validation(scene: &Scene, scene_dir: &Path) -> Scene {
    let mut s = scene.clone();
    if let slosh_case::scene::Tank::Mesh { path, .. } = &mut s.tank {
        *path = tank::resolve_input(path, scene_dir);
    }
    if let Some(t) = &mut s.motion.table {
        t.path = tank::resolve_input(&t.path, scene_dir);
    }
    s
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
    let checked = resolved_for_validation(scene, scene_dir);
    checked.validate()?;
    let g = scene.gravity;
    let gn = norm(g);
    if gn > 0.0 && (g[0].abs() > 1e-12 * gn || g[1].abs() > 1e-12 * gn || g[2] >= 0.0) {
        return Err(SeedError::invalid(
            "gravity",
            format!(
                "{g:?} is not along -z: the tank frame at t = 0 must have gravity along -z \
                 (the fill plane is z = level); rotate the tank instead"
            ),
        ));
    }

    let tank = build_tank(scene, scene_dir)?;
    let mut warnings = tank.warnings.clone();
    let obstacles = obstacles(scene, &tank)?;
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
    let liquid = Liquid {
        tank: &tank,
        region,
        obstacles: obstacles.clone(),
    };
    let (bottom, top) = (tank.bbox.min[2], tank.bbox.max[2]);

    // Fill level.
    let level = if let Some(level) = scene.fill.level {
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
    } else if let Some(f) = scene.fill.fraction {
        liquid.level_for_volume(f * tank.volume)
    } else if let Some(r) = region {
        r.max[2].min(top)
    } else {
        top
    };
    let liquid_volume = liquid.volume_below(level);
    if liquid_volume.is_nan() || liquid_volume <= 0.0 {
        return Err(SeedError::invalid(
            "fill",
            format!("no liquid below the level {level} m (liquid volume {liquid_volume:e} m^3)"),
        ));
    }
    if let Some(f) = scene.fill.fraction {
        let got = liquid_volume / tank.volume;
        if (got - f).abs() > 1e-6 * f {
            return Err(SeedError::invalid(
                "fill.fraction",
                format!("cannot reach {f}: the best level {level} m holds a fraction {got}"),
            ));
        }
    }

    // Spacing.
    let floor = match region {
        Some(r) => tank.bottom_below_centre().max(r.min[2]),
        None => tank.bottom_below_centre(),
    };
    let depth = level - floor;
    let res = &scene.resolution;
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
            spacing_for_column(n, depth, &tank, &obstacles, level, region)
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

    // Memory budget, before any heavy work.
    let element_size = res.element_size * dr;
    let wall_area = match (tank.analytic(), &tank.mesh_report) {
        (Some(t), _) => {
            t.shape.area() + 2.0 * (0..t.baffles.len()).map(|k| t.baffle_area(k)).sum::<f64>()
        }
        (None, Some(r)) => r.area,
        (None, None) => 0.0,
    } + obstacles
        .iter()
        .map(|o| {
            let s = o.size();
            2.0 * (s[0] * s[1] + s[1] * s[2] + s[0] * s[2])
        })
        .sum::<f64>();
    let est_particles = liquid_volume / dr.powi(3);
    // Elements of about element_size^2 each (the rule allows 0.5 to 1.5).
    let est_elements = 1.2 * wall_area / (element_size * element_size);
    let mib = (est_particles * BYTES_PER_PARTICLE + est_elements * BYTES_PER_ELEMENT) / 1048576.0;
    if mib.is_nan() || mib > res.memory_budget_mib {
        return Err(SeedError::invalid(
            "resolution.dr",
            format!(
                "{dr} m gives about {est_particles:.3e} particles and {est_elements:.3e} boundary \
                 elements, ~{mib:.0} MiB, above resolution.memory_budget_mib = {} MiB; use a \
                 larger dr or raise the budget",
                res.memory_budget_mib
            ),
        ));
    }

    // Sound speed.
    let gmag = gn;
    let h_liquid = depth.max(0.0);
    let c0 = match scene.fluid.sound_speed {
        Some(c) => c,
        None => {
            10.0 * scene
                .fluid
                .u_max
                .unwrap_or(0.0)
                .max((gmag * h_liquid).sqrt())
        }
    };
    if !(c0.is_finite() && c0 > 0.0) {
        return Err(SeedError::invalid(
            "fluid.sound_speed",
            "is needed when there is no gravity (or no depth) and fluid.u_max is not given",
        ));
    }

    // Lattice fill.
    let lattice = Lattice::over(&tank.bbox, dr);
    let fluid_sdf = FluidSdf {
        tank: tank.sdf(),
        obstacles: &obstacles,
    };
    let cut = Cut {
        margin: WALL_MARGIN * dr,
        level,
        region,
    };
    let filled = lattice::fill(&fluid_sdf, &lattice, &cut, Search::Coarse);
    let n = filled.points.len();
    if n == 0 {
        return Err(SeedError::invalid(
            "resolution.dr",
            format!("{dr} m is too coarse: no lattice point lies dr/2 inside the liquid"),
        ));
    }
    let lattice_volume = n as f64 * dr.powi(3);
    let lattice_volume_error = (lattice_volume - liquid_volume) / liquid_volume;
    if lattice_volume_error.abs() > 0.1 {
        warnings.push(format!(
            "the lattice volume differs from the liquid volume by {:+.1} %: the resolution is \
             coarse for this tank (the particles next to the gaps take their volume)",
            100.0 * lattice_volume_error
        ));
    }
    let rho0 = scene.fluid.rho0;
    let cells = volumes::cell_volumes(&fluid_sdf, &lattice, &cut, &filled.points)
        .map_err(|e| SeedError::invalid("resolution.dr", e))?;
    let sampled_volume: f64 = cells.volume.iter().sum();
    // The samples miss the exact volume by about a sample per wall cell;
    // the exact volume decides the mass.
    let scale = liquid_volume / sampled_volume;
    let volume: Vec<f64> = cells.volume.iter().map(|v| v * scale).collect();
    let cell = dr.powi(3);
    let (vmin, vmax) = volume
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    let mass = rho0 * liquid_volume / n as f64;
    let fluid = FluidArrays {
        position: filled
            .points
            .iter()
            .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32])
            .collect(),
        velocity: Vec::new(),
        density: filled
            .points
            .iter()
            .map(|p| (rho0 + rho0 * gmag * (level - p[2]) / (c0 * c0)) as f32)
            .collect(),
        mass: volume.iter().map(|v| (rho0 * v) as f32).collect(),
    };

    // Boundary elements: walls, then obstacles.
    let mut wall = tank.wall_mesh(element_size)?;
    if wall.group_names.is_empty() {
        wall.group_names.push("wall".into());
        wall.group = vec![0; wall.triangles.len()];
    }
    if !obstacles.is_empty() {
        append(&mut wall, &obstacle_mesh(scene, &obstacles, element_size)?);
    }
    let el: BoundaryElements =
        BoundaryElements::from_mesh(&wall, element_size).map_err(|e| SeedError::Geometry {
            field: "resolution.element_size".into(),
            source: e,
        })?;
    let f32v = |v: &[[f64; 3]]| -> Vec<[f32; 3]> {
        v.iter()
            .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32])
            .collect()
    };
    let boundary = BoundaryArrays {
        centroid: f32v(&el.centroid),
        normal: f32v(&el.normal),
        tangent: f32v(&el.tangent),
        area: el.area.iter().map(|&a| a as f32).collect(),
        group: el.group.clone(),
    };

    // The scene with everything resolved.
    let mut resolved = scene.clone();
    resolved.resolution.dr = Some(dr);
    resolved.resolution.particles_across_depth = None;
    resolved.fill.level = Some(level);
    resolved.fill.fraction = None;
    resolved.fluid.sound_speed = Some(c0);
    if let slosh_case::scene::Tank::Cylinder {
        radius,
        heads: slosh_case::scene::Heads::Torispherical,
        crown_radius,
        knuckle_radius,
        ..
    } = &mut resolved.tank
    {
        crown_radius.get_or_insert(2.0 * *radius);
        knuckle_radius.get_or_insert(0.2 * *radius);
    }
    let mut input_hashes = tank.input_hashes.clone();
    if let Some(t) = &scene.motion.table {
        let file = tank::resolve_input(&t.path, scene_dir);
        let hash = slosh_case::fsutil::sha256_file(&file).map_err(|e| {
            SeedError::invalid(
                "motion.table.path",
                format!("cannot hash {}: {e}", file.display()),
            )
        })?;
        input_hashes.insert(t.path.display().to_string(), hash);
    }

    let h = res.h_over_dr * dr;
    let fill_fraction = liquid_volume / tank.volume;
    let meta = CaseMeta {
        format: FORMAT_NAME.into(),
        version: FORMAT_VERSION,
        units: "SI".into(),
        tool_version: env!("CARGO_PKG_VERSION").into(),
        scene: resolved,
        input_hashes,
        n_fluid: n,
        n_boundary: el.len(),
        dr,
        h,
        c0,
        rho0,
        fill_level: level,
        fill_fraction,
        liquid_volume,
        lattice_volume,
        tank_volume: tank.volume,
        tank_min: tank.bbox.min,
        tank_max: tank.bbox.max,
        group_names: el.group_names.clone(),
    };
    let report = SeedReport {
        particles: n,
        elements: el.len(),
        dr,
        h,
        c0,
        fill_level: level,
        fill_fraction,
        liquid_volume,
        lattice_volume,
        lattice_volume_error,
        particle_mass: mass,
        volume_range: [vmin / cell, vmax / cell],
        sampled_cells: cells.sampled_cells,
        sampled_volume_error: (sampled_volume - liquid_volume) / liquid_volume,
        total_mass: rho0 * liquid_volume,
        expected_neighbours: 4.0 / 3.0 * std::f64::consts::PI * (2.0 * h).powi(3) / dr.powi(3),
        lattice_points: lattice.len(),
        sdf_queries: filled.sdf_queries + cells.sdf_queries,
        memory_estimate_mib: mib,
        seconds: t0.elapsed().as_secs_f64(),
        warnings,
    };
    Ok((
        Case {
            meta,
            fluid,
            boundary,
        },
        report,
    ))
}
