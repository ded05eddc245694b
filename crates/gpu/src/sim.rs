//! The GPU simulation: the plan's passes on the device, with a host mirror
//! (the CPU backend's [`Simulation`] of the same case) that validates the
//! case, sorts the initial state and resolves the probes, and through
//! which every output is reported after the device's state is read back
//! into it.

use crate::passes::{self, Pass};
use crate::pipeline::{env_buffer, EnvUniform, PassPipeline};
use crate::{Gpu, GpuBuffers, GpuError};
use slosh_case::Case;
use slosh_solver::passes::FrameAcc;
use slosh_solver::plan::{Buffer, PassKind};
use slosh_solver::store::Data;
use slosh_solver::{FrameState, Simulation, SolverError};

impl From<GpuError> for SolverError {
    fn from(e: GpuError) -> SolverError {
        SolverError::Backend(e.to_string())
    }
}

/// The device's pass of a plan entry, or why the GPU backend cannot run it.
fn device_pass(kind: PassKind, p: &slosh_solver::params::Params) -> Result<Pass, GpuError> {
    Ok(match kind {
        PassKind::Geometry => passes::geometry::pass(p),
        PassKind::Renormalisation => passes::renorm::pass(p),
        PassKind::Gradients => passes::gradients::pass(p),
        PassKind::Shifting => passes::shifting::pass(p),
        PassKind::Momentum => passes::momentum::pass(p)?,
        PassKind::Continuity => passes::continuity::pass(p)?,
        other => {
            return Err(GpuError::Unsupported(format!(
                "{other:?} is not an evaluation pass"
            )))
        }
    })
}

/// A simulation of one case on the device.
pub struct GpuSimulation {
    host: Simulation,
    gpu: Gpu,
    bufs: GpuBuffers,
    env: wgpu::Buffer,
    env_u: EnvUniform,
    /// The evaluation passes of the plan, in its order.
    evaluation: Vec<(PassKind, PassPipeline)>,
    continuity: PassPipeline,
}

impl GpuSimulation {
    /// The case on the adapter `adapter` (see [`Gpu::open`]): the host
    /// mirror is built and checked first, then every pass is compiled and
    /// the state uploaded.
    pub fn new(case: &Case, adapter: Option<&str>) -> Result<GpuSimulation, SolverError> {
        let host = Simulation::new(case)?;
        let gpu = Gpu::open(adapter)?;
        Self::on(host, gpu)
    }

    /// The host mirror's state on `gpu`.
    pub fn on(host: Simulation, gpu: Gpu) -> Result<GpuSimulation, SolverError> {
        let plan = host.plan().clone();
        let p = host.params().clone();
        let mut evaluation = Vec::new();
        let mut continuity = None;
        for spec in &plan.passes {
            use PassKind as K;
            match spec.kind {
                K::Geometry | K::Renormalisation | K::Gradients | K::Shifting | K::Momentum => {
                    let pipe = device_pass(spec.kind, &p)?.compile(&gpu, &plan)?;
                    evaluation.push((spec.kind, pipe));
                }
                K::Continuity => {
                    continuity = Some(device_pass(spec.kind, &p)?.compile(&gpu, &plan)?);
                }
                _ => {}
            }
        }
        let continuity = continuity
            .ok_or_else(|| SolverError::Plan("the plan has no continuity pass".into()))?;
        let bufs = GpuBuffers::upload(&gpu, host.store())?;
        let env_u = EnvUniform::new(
            &p,
            host.grid(),
            &host.frame_acc(),
            host.n_particles(),
            host.n_elements(),
        );
        let env = env_buffer(&gpu, &env_u);
        Ok(GpuSimulation {
            host,
            gpu,
            bufs,
            env,
            env_u,
            evaluation,
            continuity,
        })
    }

    /// The device.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// The host mirror (its state is the device's as of the last
    /// read-back).
    pub fn host(&self) -> &Simulation {
        &self.host
    }

    /// Set the frame of the next evaluation.
    fn set_frame(&mut self, frame: &FrameState) {
        let p = self.host.params();
        let fr = FrameAcc::new(frame, p.gravity, p.pivot);
        let v4 = |v: [f32; 3]| [v[0], v[1], v[2], 0.0];
        self.env_u.g = v4(fr.g);
        self.env_u.a0 = v4(fr.a0);
        self.env_u.alpha = v4(fr.alpha);
        self.env_u.omega = v4(fr.omega);
        self.env_u.pivot = v4(fr.pivot);
        self.gpu
            .queue
            .write_buffer(&self.env, 0, bytemuck::bytes_of(&self.env_u));
    }

    /// Record the evaluation passes (and continuity with `continuity`)
    /// into `enc`.
    fn record_evaluation(
        &self,
        enc: &mut wgpu::CommandEncoder,
        continuity: bool,
    ) -> Result<(), GpuError> {
        let n = self.host.n_particles() as u32;
        for (_, pipe) in &self.evaluation {
            pipe.dispatch(&self.gpu, enc, &self.env, &self.bufs, n)?;
        }
        if continuity {
            self.continuity
                .dispatch(&self.gpu, enc, &self.env, &self.bufs, n)?;
        }
        Ok(())
    }

    /// Evaluate the rates at the device's current state under `frame`
    /// (every evaluation pass and continuity, on the device), without
    /// advancing.
    pub fn evaluate(&mut self, frame: &FrameState) -> Result<(), SolverError> {
        self.set_frame(frame);
        let mut enc = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("evaluation"),
            });
        self.record_evaluation(&mut enc, true)?;
        self.gpu.queue.submit([enc.finish()]);
        Ok(())
    }

    /// Read a per-particle buffer back from the device.
    pub fn read(&self, b: Buffer) -> Result<Data, SolverError> {
        Ok(self.bufs.read(&self.gpu, b, self.host.n_particles())?)
    }
}
