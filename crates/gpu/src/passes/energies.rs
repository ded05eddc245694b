//! The energies of the time-series row on the device (`energies.wgsl`):
//! kinetic energy relative to the tank and potential energy in the world
//! frame, summed per workgroup (the twin of `Simulation::energies`, less
//! its reference, which the host subtracts).

use crate::passes::partials::{self, Partials};
use crate::pipeline::{PassPipeline, PassSource};
use crate::{Gpu, GpuError};
use slosh_solver::params::Params;
use slosh_solver::plan::{Buffer, Plan};
use slosh_solver::FrameState;

/// Words per workgroup: kinetic, potential.
pub const WORDS: usize = 2;

/// The frame of the potential energy: rows of `R`, `O + d`, world gravity.
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Consts {
    r: [[f32; 4]; 3],
    shift: [f32; 4],
    gravity: [f32; 4],
}

impl Consts {
    /// For the world frame `frame` and the scene's parameters.
    pub fn new(p: &Params, frame: &FrameState) -> Consts {
        let r = frame.rotation;
        let row = |k: usize| [r[k][0] as f32, r[k][1] as f32, r[k][2] as f32, 0.0];
        let o = p.pivot;
        let d = frame.displacement;
        let g = p.gravity;
        Consts {
            r: [row(0), row(1), row(2)],
            shift: [
                (o[0] + d[0]) as f32,
                (o[1] + d[1]) as f32,
                (o[2] + d[2]) as f32,
                0.0,
            ],
            gravity: [g[0] as f32, g[1] as f32, g[2] as f32, 0.0],
        }
    }
}

const CONSTS_WGSL: &str =
    "struct Consts { r0: vec4<f32>, r1: vec4<f32>, r2: vec4<f32>, shift: vec4<f32>, gravity: vec4<f32> }";

/// Compile the pass for `n` particles.
pub fn new(gpu: &Gpu, _plan: &Plan, p: &Params, n: usize) -> Result<Partials, GpuError> {
    let c = Consts::new(p, &FrameState::at_rest(0.0));
    let pipe = PassPipeline::with_extra(
        gpu,
        &PassSource {
            label: "passes/energies.wgsl",
            wgsl: include_str!("energies.wgsl"),
            file: "passes/energies.wgsl",
            consts_wgsl: CONSTS_WGSL,
            consts: bytemuck::bytes_of(&c),
            inputs: &[Buffer::Position, Buffer::Velocity, Buffer::Mass],
            outputs: &[],
            defines: &["PARTIALS"],
        },
        &[partials::binding()],
    )?;
    Ok(Partials::new(gpu, pipe, n, WORDS))
}
