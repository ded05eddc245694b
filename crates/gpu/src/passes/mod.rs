//! The passes on the device: each a Rust driver (its constants, switches
//! and source) and a WGSL module beside it.

use crate::pipeline::{PassPipeline, PassSource};
use crate::{Gpu, GpuError};
use slosh_solver::plan::{PassKind, Plan};

pub mod continuity;
pub mod energies;
pub mod fluid_load;
pub mod geometry;
pub mod gradients;
pub mod guards;
pub mod integrate;
pub mod kick;
pub mod loads;
pub mod momentum;
pub mod neighbours;
pub mod partials;
pub mod reduce;
pub mod renorm;
pub mod shifting;
pub mod time_step;

/// A pass's source, constants and switches.
pub struct Pass {
    /// Which pass of the plan.
    pub kind: PassKind,
    /// Its WGSL module.
    pub wgsl: &'static str,
    /// The module's file, for errors.
    pub file: &'static str,
    /// WGSL of its `Consts` struct (the solver's `Consts`, field for field).
    pub consts_wgsl: &'static str,
    /// The constants' bytes.
    pub consts: Vec<u8>,
    /// Switches that are on.
    pub defines: Vec<&'static str>,
}

impl Pass {
    /// Compile it with the buffers the plan declares for it.
    pub fn compile(&self, gpu: &Gpu, plan: &Plan) -> Result<PassPipeline, GpuError> {
        let spec = plan.pass(self.kind).ok_or_else(|| {
            GpuError::Unsupported(format!("the plan has no {:?} pass", self.kind))
        })?;
        PassPipeline::new(
            gpu,
            &PassSource {
                label: self.file,
                wgsl: self.wgsl,
                file: self.file,
                consts_wgsl: self.consts_wgsl,
                consts: &self.consts,
                inputs: &spec.inputs,
                outputs: &spec.outputs,
                defines: &self.defines,
            },
        )
    }
}
