//! What seeding did, for the user: [`SeedReport`] and its text form.

use serde::Serialize;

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
    /// What the particle relaxation did (`resolution.relax`).
    pub relaxation: Option<crate::relax::Relaxation>,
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
         \x20 lattice volume {:.6e} m^3 ({:+.3} % of the liquid), mass {:.6} kg ({:.4e} kg on average)",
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
    );
    match &r.relaxation {
        Some(x) => s.push_str(&format!(
            "\n  relaxed in {} iterations: consistency error rms {:.2e} -> {:.2e} (largest {:.2e}) / dr, particles moved up to {:.3} dr; equal volumes {:.3} dr^3",
            x.iterations,
            x.residual_before,
            x.residual_after,
            x.residual_max,
            x.max_displacement,
            r.volume_range[0]
        )),
        None => s.push_str(&format!(
            "\n  particle volumes {:.3} to {:.3} dr^3 (the liquid split among the lattice cells, {} sampled along walls and surface, {:+.3} % sampling error)",
            r.volume_range[0],
            r.volume_range[1],
            r.sampled_cells,
            100.0 * r.sampled_volume_error
        )),
    }
    for w in &r.warnings {
        s.push_str("\n  warning: ");
        s.push_str(w);
    }
    s
}
