//! The memory estimate of a case, checked against
//! `resolution.memory_budget_mib` before any heavy work.

use crate::error::{Result, SeedError};
use crate::liquid::{FillLevel, Liquid};
use crate::spacing::Spacing;

/// Bytes per particle assumed by the memory estimate (solver arrays,
/// neighbour structures and scratch).
pub const BYTES_PER_PARTICLE: f64 = 200.0;
/// Bytes per boundary element assumed by the memory estimate.
pub const BYTES_PER_ELEMENT: f64 = 100.0;

/// A stage of [`crate::seed`]: about [`BYTES_PER_PARTICLE`] per particle
/// (liquid volume over `dr^3`) and [`BYTES_PER_ELEMENT`] per boundary
/// element (2.5 per square of the element size on the walls, baffles on
/// both sides, and obstacles); an error above `budget_mib`. Returns the
/// estimate (MiB).
pub(crate) fn check_budget(
    budget_mib: f64,
    liquid: &Liquid,
    fill: &FillLevel,
    spacing: &Spacing,
) -> Result<f64> {
    let (tank, obstacles) = (liquid.tank, &liquid.obstacles);
    let (liquid_volume, dr, element_size) = (fill.volume, spacing.dr, spacing.element_size);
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
    if mib.is_nan() || mib > budget_mib {
        return Err(SeedError::invalid(
            "resolution.dr",
            format!(
                "{dr} m gives about {est_particles:.3e} particles and {est_elements:.3e} boundary \
                 elements, ~{mib:.0} MiB, above resolution.memory_budget_mib = {budget_mib} MiB; use \
                 a larger dr or raise the budget"
            ),
        ));
    }
    Ok(mib)
}
