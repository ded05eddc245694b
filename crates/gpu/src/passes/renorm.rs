//! Renormalisation pass on the device (`renorm.wgsl`), the twin of
//! `slosh_solver::passes::renorm`.

use super::Pass;
use slosh_solver::params::Params;
use slosh_solver::passes::renorm::Consts;

/// The pass's source and constants for these parameters.
pub fn pass(p: &Params) -> Pass {
    let c = Consts::new(p);
    Pass {
        kind: slosh_solver::plan::PassKind::Renormalisation,
        wgsl: include_str!("renorm.wgsl"),
        file: "passes/renorm.wgsl",
        consts_wgsl: "struct Consts { free_surface: u32, pad0: u32, pad1: u32, pad2: u32 }",
        consts: bytemuck::bytes_of(&c).to_vec(),
        defines: if c.free_surface != 0 {
            vec!["FREE_SURFACE"]
        } else {
            vec![]
        },
    }
}
