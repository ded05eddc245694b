//! Shifting pass on the device (`shifting.wgsl`), the twin of
//! `slosh_solver::passes::shifting`: the shifting velocities with the wall
//! completion, the free-surface treatment with `SURFACE`, and the cap.
//!
//! The CPU pass also counts the capped velocities; this pass does not (the
//! plan has no counter buffer yet).

use super::Pass;
use slosh_solver::kernel::Kernel;
use slosh_solver::params::Params;
use slosh_solver::passes::shifting::Consts;

/// The pass's source and constants for these parameters.
pub fn pass(p: &Params) -> Pass {
    let c = Consts::new(p, &Kernel::new(p.h));
    Pass {
        kind: slosh_solver::plan::PassKind::Shifting,
        wgsl: include_str!("shifting.wgsl"),
        file: "passes/shifting.wgsl",
        consts_wgsl: "struct Consts { scale: f32, inv_w_dr: f32, cap: f32, surface: u32 }",
        consts: bytemuck::bytes_of(&c).to_vec(),
        defines: if c.surface != 0 {
            vec!["SURFACE"]
        } else {
            vec![]
        },
    }
}
