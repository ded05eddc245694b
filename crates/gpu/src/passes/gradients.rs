//! Gradients pass on the device (`gradients.wgsl`), the twin of
//! `slosh_solver::passes::gradients`: the renormalised density gradient
//! always, the free-surface flags with `FREE_SURFACE`, the unit normals
//! with `NORMALS`.

use super::Pass;
use slosh_solver::params::Params;
use slosh_solver::passes::gradients::Consts;

/// The pass's source and constants for these parameters.
pub fn pass(p: &Params) -> Pass {
    let c = Consts::new(p);
    let mut defines = Vec::new();
    if c.free_surface != 0 {
        defines.push("FREE_SURFACE");
    }
    if c.normals != 0 {
        defines.push("NORMALS");
    }
    Pass {
        kind: slosh_solver::plan::PassKind::Gradients,
        wgsl: include_str!("gradients.wgsl"),
        file: "passes/gradients.wgsl",
        consts_wgsl: "struct Consts { free_surface: u32, normals: u32, pad0: u32, pad1: u32 }",
        consts: bytemuck::bytes_of(&c).to_vec(),
        defines,
    }
}
