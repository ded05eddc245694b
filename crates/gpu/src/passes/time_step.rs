//! Time-step pass on the device (`time_step.wgsl`), the twin of
//! `slosh_solver::passes::time_step`: max `|u|^2` and `|a|^2` over the
//! particles (a workgroup reduction, then `atomicMax` on the f32 bits of
//! the non-negative maxima into [`reduce::U2`] and [`reduce::A2`]), then
//! one invocation computing the step size as `time_step(p, u_max, a_max)`
//! does, in f32, into the plan buffer `step_size` and [`reduce::DT`].

use super::{reduce, Pass};
use crate::pipeline::PassPipeline;
use crate::{Gpu, GpuBuffers, GpuError};
use slosh_solver::params::Params;
use slosh_solver::passes::time_step::constant_limit;
use slosh_solver::plan::{PassKind, Plan};

/// Constants of the pass: the limits of `time_step`, with the products of
/// parameters formed in f64 on the host.
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Consts {
    /// `cfl h`.
    pub cfl_h: f32,
    /// `c0`.
    pub c0: f32,
    /// `h`.
    pub h: f32,
    /// The constant bound (with `has_visc`): the smaller of the viscous
    /// `0.125 h^2 / nu` and the capillary `0.25 sqrt(rho0 h^3 / (2 pi
    /// sigma))` limits that apply (`time_step::constant_limit`).
    pub visc_dt: f32,
    /// The fixed step (with `has_fixed`).
    pub fixed_dt: f32,
    /// The cap (with `has_max`).
    pub max_dt: f32,
    /// 1: `nu > 0` or `sigma > 0`, the constant bound applies.
    pub has_visc: u32,
    /// Bit 0: a fixed step; bit 1: a cap.
    pub flags: u32,
}

impl Consts {
    /// From the resolved parameters.
    pub fn new(p: &Params) -> Consts {
        Consts {
            cfl_h: (p.cfl * p.h) as f32,
            c0: p.c0 as f32,
            h: p.h as f32,
            visc_dt: constant_limit(p).map_or(0.0, |(dt, _)| dt as f32),
            fixed_dt: p.fixed_dt.unwrap_or(0.0) as f32,
            max_dt: p.max_dt.unwrap_or(0.0) as f32,
            has_visc: constant_limit(p).is_some() as u32,
            flags: p.fixed_dt.is_some() as u32 | (p.max_dt.is_some() as u32) << 1,
        }
    }
}

const CONSTS_WGSL: &str = "struct Consts { cfl_h: f32, c0: f32, h: f32, visc_dt: f32, \
fixed_dt: f32, max_dt: f32, has_visc: u32, flags: u32 }";

/// The pass's source and constants (the reduction; `FINAL` selects the
/// step-size invocation).
pub fn pass(p: &Params) -> Pass {
    Pass {
        kind: PassKind::TimeStep,
        wgsl: include_str!("time_step.wgsl"),
        file: "passes/time_step.wgsl",
        consts_wgsl: CONSTS_WGSL,
        consts: bytemuck::bytes_of(&Consts::new(p)).to_vec(),
        defines: vec![],
    }
}

/// The CPU pass's `dt_collapse` cause when the step `dt` (read back from
/// [`reduce::DT`]) is below the floor or not finite; the device learns it
/// only after the step, so a driver restores the step's backup.
pub fn collapsed(dt: f64, p: &Params) -> Option<String> {
    (!(dt.is_finite() && dt >= p.min_dt))
        .then(|| format!("time step {dt:.3e} s below the floor {:.3e} s", p.min_dt))
}

/// The compiled pass: the reduction and the final invocation.
pub struct TimeStep {
    reduce: PassPipeline,
    fin: PassPipeline,
}

impl TimeStep {
    /// Compile both stages for the plan's `TimeStep` buffers.
    pub fn new(gpu: &Gpu, plan: &Plan, p: &Params) -> Result<TimeStep, GpuError> {
        let pass = pass(p);
        let extra = [reduce::binding()];
        Ok(TimeStep {
            reduce: reduce::compile_with(&pass, gpu, plan, &extra, &[])?,
            fin: reduce::compile_with(&pass, gpu, plan, &extra, &["FINAL"])?,
        })
    }

    /// Record the pass over `n` particles: the reduction words cleared,
    /// the maxima, the step size. `bufs` needs the `reductions` array
    /// ([`reduce::ensure`]).
    pub fn record(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        env: &wgpu::Buffer,
        bufs: &GpuBuffers,
        n: u32,
    ) -> Result<(), GpuError> {
        reduce::clear(enc, bufs, reduce::U2, 3)?;
        self.reduce.dispatch(gpu, enc, env, bufs, n)?;
        self.fin.dispatch(gpu, enc, env, bufs, 1)
    }
}
