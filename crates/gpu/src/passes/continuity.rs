//! Continuity pass on the device (`continuity.wgsl`), the twin of
//! `slosh_solver::passes::continuity`: the density rate of each particle.
//!
//! The δ term's form is a define (`DIFFUSION_NONE`, `DIFFUSION_SIMPLE`,
//! `DIFFUSION_FULL`, `DIFFUSION_HYDROSTATIC`, the solver's codes), so a
//! scene compiles one form and binds `G` only where the full form or
//! shifting reads it. The energy audit (`RateTerms`) stays on the CPU: a
//! plan that asks for it is refused.

use super::Pass;
use crate::GpuError;
use slosh_solver::params::Params;
use slosh_solver::passes::continuity::{
    Consts, DIFFUSION_FULL, DIFFUSION_HYDROSTATIC, DIFFUSION_NONE, DIFFUSION_SIMPLE,
};
use slosh_solver::plan::PassKind;

/// WGSL of [`Consts`], field for field (32 bytes).
const CONSTS_WGSL: &str =
    "struct Consts { delta_h_c0: f32, hydrostatic_scale: f32, diffusion: u32, \
    shifting: u32, audit: u32, pad0: u32, pad1: u32, pad2: u32 }";

/// The define of a `DIFFUSION_*` code.
fn diffusion_define(code: u32) -> Result<&'static str, GpuError> {
    Ok(match code {
        DIFFUSION_NONE => "DIFFUSION_NONE",
        DIFFUSION_SIMPLE => "DIFFUSION_SIMPLE",
        DIFFUSION_FULL => "DIFFUSION_FULL",
        DIFFUSION_HYDROSTATIC => "DIFFUSION_HYDROSTATIC",
        other => {
            return Err(GpuError::Unsupported(format!(
                "continuity: unknown diffusion code {other}"
            )))
        }
    })
}

/// The pass's source and constants for these parameters.
pub fn pass(p: &Params) -> Result<Pass, GpuError> {
    if p.energy_audit {
        return Err(GpuError::Unsupported(
            "the continuity pass's energy audit (RateTerms) runs on the CPU backend only".into(),
        ));
    }
    let c = Consts::new(p);
    let mut defines = vec![diffusion_define(c.diffusion)?];
    if c.shifting != 0 {
        defines.push("SHIFTING");
    }
    Ok(Pass {
        kind: PassKind::Continuity,
        wgsl: include_str!("continuity.wgsl"),
        file: "passes/continuity.wgsl",
        consts_wgsl: CONSTS_WGSL,
        consts: bytemuck::bytes_of(&c).to_vec(),
        defines,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consts_are_32_bytes_and_codes_have_defines() {
        assert_eq!(std::mem::size_of::<Consts>(), 32);
        for code in [
            DIFFUSION_NONE,
            DIFFUSION_SIMPLE,
            DIFFUSION_FULL,
            DIFFUSION_HYDROSTATIC,
        ] {
            assert!(diffusion_define(code).is_ok());
        }
        assert!(diffusion_define(7).is_err());
    }
}
