//! The particles' part of the time-series row's loads on the device
//! (`fluid_load.wgsl`): the wall image's support and the no-slip shear of
//! the wall load, and the momentum-balance load, summed per workgroup
//! (the twins of `Simulation::loads` and `Simulation::momentum_loads`).

use crate::passes::partials::{self, Partials};
use crate::pipeline::{PassPipeline, PassSource};
use crate::{Gpu, GpuError};
use slosh_case::scene::WallSlip;
use slosh_solver::params::Params;
use slosh_solver::plan::{PassKind, Plan};

/// Words per workgroup: support and shear (force, moment), momentum
/// balance (force, moment).
pub const WORDS: usize = 12;

#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
struct Consts {
    mu_wall: f32,
    pad: [f32; 3],
}

/// Compile the pass with the plan's `Loads` inputs, for `n` particles.
pub fn new(gpu: &Gpu, plan: &Plan, p: &Params, n: usize) -> Result<Partials, GpuError> {
    let spec = plan
        .pass(PassKind::Loads)
        .ok_or_else(|| GpuError::Unsupported("the plan has no Loads pass".into()))?;
    let c = Consts {
        mu_wall: p.mu as f32,
        pad: [0.0; 3],
    };
    let mut defines = vec!["PARTIALS"];
    if p.wall == WallSlip::NoSlip {
        defines.push("NO_SLIP");
    }
    let pipe = PassPipeline::with_extra(
        gpu,
        &PassSource {
            label: "passes/fluid_load.wgsl",
            wgsl: include_str!("fluid_load.wgsl"),
            file: "passes/fluid_load.wgsl",
            consts_wgsl: "struct Consts { mu_wall: f32, pad0: f32, pad1: f32, pad2: f32 }",
            consts: bytemuck::bytes_of(&c),
            inputs: &spec.inputs,
            outputs: &[],
            defines: &defines,
        },
        &[partials::binding()],
    )?;
    Ok(Partials::new(gpu, pipe, n, WORDS))
}
