//! Momentum pass on the device (`momentum.wgsl`), the twin of
//! `slosh_solver::passes::momentum`: the acceleration and the fluid
//! neighbour count of each particle.
//!
//! Two things of the CPU pass stay on the CPU, and a plan that asks for
//! them is refused: the energy audit (the per-term accelerations of
//! `AccTerms`) and frozen positions (the CPU backend subtracts the first
//! evaluation's accelerations after the pass, in the schedule).

use super::Pass;
use crate::GpuError;
use slosh_solver::params::Params;
use slosh_solver::passes::momentum::Consts;
use slosh_solver::plan::PassKind;

/// WGSL of [`Consts`], field for field (32 bytes).
const CONSTS_WGSL: &str = "struct Consts { mu_k: f32, mu_wall: f32, sigma: f32, shifting: u32, \
    no_slip: u32, surface_tension: u32, audit: u32, pad: u32 }";

/// The pass's source and constants for these parameters.
pub fn pass(p: &Params) -> Result<Pass, GpuError> {
    if p.energy_audit {
        return Err(GpuError::Unsupported(
            "the momentum pass's energy audit (AccTerms) runs on the CPU backend only".into(),
        ));
    }
    if p.freeze_positions {
        return Err(GpuError::Unsupported(
            "frozen positions (accelerations relative to the first evaluation) run on the CPU backend only"
                .into(),
        ));
    }
    let c = Consts::new(p);
    let mut defines = Vec::new();
    if c.shifting != 0 {
        defines.push("SHIFTING");
    }
    if c.no_slip != 0 {
        defines.push("NO_SLIP");
    }
    if c.surface_tension != 0 {
        defines.push("SURFACE_TENSION");
    }
    Ok(Pass {
        kind: PassKind::Momentum,
        wgsl: include_str!("momentum.wgsl"),
        file: "passes/momentum.wgsl",
        consts_wgsl: CONSTS_WGSL,
        consts: bytemuck::bytes_of(&c).to_vec(),
        defines,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consts_are_32_bytes() {
        assert_eq!(std::mem::size_of::<Consts>(), 32);
    }
}
