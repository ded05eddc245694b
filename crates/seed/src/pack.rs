//! The stages' results packed into a [`Case`] (`meta.json`, fluid and
//! boundary arrays) and a [`SeedReport`].

use crate::elements::boundary_arrays;
use crate::lattice::LiquidPoints;
use crate::liquid::FillLevel;
use crate::report::SeedReport;
use crate::spacing::Spacing;
use crate::tank::TankGeometry;
use crate::volumes::ParticleVolumes;
use slosh_case::casefile::{FORMAT_NAME, FORMAT_VERSION};
use slosh_case::{Case, CaseMeta, FluidArrays, Scene};
use slosh_geom::BoundaryElements;
use std::collections::BTreeMap;
use std::time::Instant;

/// What the stages of [`crate::seed`] found.
pub(crate) struct Seeded<'a> {
    /// The scene as given.
    pub scene: &'a Scene,
    /// The tank.
    pub tank: &'a TankGeometry,
    /// Fill level and liquid volume.
    pub fill: FillLevel,
    /// Particle spacing.
    pub spacing: Spacing,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Memory estimate (MiB).
    pub memory_mib: f64,
    /// The lattice and its kept points.
    pub points: LiquidPoints,
    /// The particles' volumes.
    pub volumes: ParticleVolumes,
    /// What the relaxation did (with `resolution.relax`).
    pub relaxation: Option<crate::relax::Relaxation>,
    /// The fluid particles in their initial state.
    pub fluid: FluidArrays,
    /// Boundary elements of walls and obstacles.
    pub elements: BoundaryElements,
    /// SHA-256 of the input files.
    pub input_hashes: BTreeMap<String, String>,
    /// Findings worth showing.
    pub warnings: Vec<String>,
}

impl Seeded<'_> {
    /// A stage of [`crate::seed`]: the case and the report; `t0` is when
    /// seeding started.
    pub fn pack(self, t0: Instant) -> (Case, SeedReport) {
        let meta = self.meta();
        let boundary = boundary_arrays(&self.elements);
        let report = self.report(t0);
        (
            Case {
                meta,
                fluid: self.fluid,
                boundary,
            },
            report,
        )
    }

    /// The scene with everything resolved.
    fn resolved_scene(&self) -> Scene {
        let (dr, level, c0) = (self.spacing.dr, self.fill.level, self.c0);
        let mut resolved = self.scene.clone();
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
            let (crown, knuckle) =
                slosh_geom::Heads::torispherical_radii(*radius, *crown_radius, *knuckle_radius);
            *crown_radius = Some(crown);
            *knuckle_radius = Some(knuckle);
        }
        resolved
    }

    /// Smoothing length (m).
    fn h(&self) -> f64 {
        self.scene.resolution.h_over_dr * self.spacing.dr
    }

    /// `meta.json`.
    fn meta(&self) -> CaseMeta {
        let (tank, el) = (self.tank, &self.elements);
        let liquid_volume = self.fill.volume;
        CaseMeta {
            format: FORMAT_NAME.into(),
            version: FORMAT_VERSION,
            units: "SI".into(),
            tool_version: env!("CARGO_PKG_VERSION").into(),
            scene: self.resolved_scene(),
            input_hashes: self.input_hashes.clone(),
            n_fluid: self.points.filled.points.len(),
            n_boundary: el.len(),
            dr: self.spacing.dr,
            h: self.h(),
            c0: self.c0,
            rho0: self.scene.fluid.rho0,
            fill_level: self.fill.level,
            fill_fraction: liquid_volume / tank.volume,
            liquid_volume,
            lattice_volume: self.volumes.lattice_volume,
            tank_volume: tank.volume,
            tank_min: tank.bbox.min,
            tank_max: tank.bbox.max,
            group_names: el.group_names.clone(),
        }
    }

    /// The report; its wall time runs from `t0`.
    fn report(&self, t0: Instant) -> SeedReport {
        let (dr, h, v) = (self.spacing.dr, self.h(), &self.volumes);
        let (n, rho0, liquid_volume) = (
            self.points.filled.points.len(),
            self.scene.fluid.rho0,
            self.fill.volume,
        );
        SeedReport {
            particles: n,
            elements: self.elements.len(),
            dr,
            h,
            c0: self.c0,
            fill_level: self.fill.level,
            fill_fraction: liquid_volume / self.tank.volume,
            liquid_volume,
            lattice_volume: v.lattice_volume,
            lattice_volume_error: v.lattice_volume_error,
            particle_mass: rho0 * liquid_volume / n as f64,
            volume_range: v.range,
            sampled_cells: v.sampled_cells,
            sampled_volume_error: (v.sampled_volume - liquid_volume) / liquid_volume,
            relaxation: self.relaxation,
            total_mass: rho0 * liquid_volume,
            expected_neighbours: 4.0 / 3.0 * std::f64::consts::PI * (2.0 * h).powi(3) / dr.powi(3),
            lattice_points: self.points.lattice.len(),
            sdf_queries: self.points.filled.sdf_queries + v.sdf_queries,
            memory_estimate_mib: self.memory_mib,
            seconds: t0.elapsed().as_secs_f64(),
            warnings: self.warnings.clone(),
        }
    }
}
