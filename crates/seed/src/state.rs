//! The initial state of the fluid: sound speed, hydrostatic density and
//! particle masses, at rest.

use crate::error::{Result, SeedError};
use crate::lattice::LiquidPoints;
use crate::liquid::FillLevel;
use crate::spacing::Spacing;
use crate::vec3::to_f32;
use crate::volumes::ParticleVolumes;
use slosh_case::scene::Fluid;
use slosh_case::FluidArrays;

/// A stage of [`crate::seed`]: the sound speed `c0`, `fluid.sound_speed`
/// or `10 max(u_max, sqrt(|g| H))` with `H` the liquid depth below the tank
/// centre; an error when that is not positive.
pub(crate) fn sound_speed(fluid: &Fluid, gmag: f64, spacing: &Spacing) -> Result<f64> {
    let h_liquid = spacing.depth.max(0.0);
    let c0 = match fluid.sound_speed {
        Some(c) => c,
        None => 10.0 * fluid.u_max.unwrap_or(0.0).max((gmag * h_liquid).sqrt()),
    };
    if !(c0.is_finite() && c0 > 0.0) {
        return Err(SeedError::invalid(
            "fluid.sound_speed",
            "is needed when there is no gravity (or no depth) and fluid.u_max is not given",
        ));
    }
    Ok(c0)
}

/// A stage of [`crate::seed`]: the particles at rest (no velocity array)
/// in the hydrostatic state `p = rho0 |g| (level - z)`,
/// `rho = rho0 + p / c0^2`, with masses `rho0 V_i`.
pub(crate) fn hydrostatic(
    fluid: &Fluid,
    gmag: f64,
    c0: f64,
    fill: &FillLevel,
    points: &LiquidPoints,
    volumes: &ParticleVolumes,
) -> FluidArrays {
    let (rho0, level, points) = (fluid.rho0, fill.level, &points.filled.points);
    FluidArrays {
        position: points.iter().map(|p| to_f32(*p)).collect(),
        velocity: Vec::new(),
        density: points
            .iter()
            .map(|p| (rho0 + rho0 * gmag * (level - p[2]) / (c0 * c0)) as f32)
            .collect(),
        mass: volumes.volume.iter().map(|v| (rho0 * v) as f32).collect(),
    }
}
