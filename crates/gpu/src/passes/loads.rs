//! The element pressures of the loads pass on the device (`loads.wgsl`),
//! the twin of `slosh_solver::passes::loads::element_pressure`: one
//! invocation per boundary element,
//! `p_b = p0 + 2 sum_i (p_i - p0) W_bi V_i`, into the per-element f32
//! array [`ELEMENT_PRESSURE`] (in the cell-sorted order of the walls;
//! `Walls::id` maps it to the case file's).
//!
//! The same pass sums the pressure load `s_b p_b n_b` and its moment
//! about the pivot per workgroup ([`crate::passes::partials`]), for the
//! time-series row.
//!
//! Neither array is a plan buffer (the CPU backend keeps the pressures in a
//! local of its loads), so they are bound by hand
//! ([`PassPipeline::with_extra`]), and the pass binds only the inputs of
//! the plan's `Loads` entry that the pressures read.

use crate::passes::partials::{self, Partials};
use crate::pipeline::{PassPipeline, PassSource};
use crate::shader::{Binding, Elem};
use crate::{Gpu, GpuBuffers, GpuError};
use slosh_solver::plan::{Buffer, PassKind, Plan};

/// Name of the device array of the element pressures.
pub const ELEMENT_PRESSURE: &str = "element_pressure";

/// The plan buffers the element pressures read.
pub const INPUTS: [Buffer; 5] = [
    Buffer::Position,
    Buffer::Density,
    Buffer::Mass,
    Buffer::Cells,
    Buffer::Elements,
];

const FILE: &str = "passes/loads.wgsl";

/// The compiled element-pressure pass, over `n_elements` elements.
pub struct ElementPressure {
    sums: Partials,
    n_elements: usize,
}

/// Words per workgroup of the pressure load: force, moment.
pub const WORDS: usize = 6;

impl ElementPressure {
    /// Compile it for `n_elements` elements; its inputs must be declared
    /// by the plan's `Loads` pass.
    pub fn new(gpu: &Gpu, plan: &Plan, n_elements: usize) -> Result<ElementPressure, GpuError> {
        let spec = plan
            .pass(PassKind::Loads)
            .ok_or_else(|| GpuError::Unsupported("the plan has no Loads pass".into()))?;
        if let Some(b) = INPUTS.iter().find(|b| !spec.inputs.contains(b)) {
            return Err(GpuError::Unsupported(format!(
                "the plan's Loads pass does not declare {b:?}"
            )));
        }
        let extra = [
            Binding {
                name: ELEMENT_PRESSURE.into(),
                elem: Elem::F32,
                comps: 1,
                write: true,
            },
            partials::binding(),
        ];
        let pipe = PassPipeline::with_extra(
            gpu,
            &PassSource {
                label: FILE,
                wgsl: include_str!("loads.wgsl"),
                file: FILE,
                consts_wgsl: "struct Consts { pad0: u32, pad1: u32, pad2: u32, pad3: u32 }",
                consts: &[0; 16],
                inputs: &INPUTS,
                outputs: &[],
                defines: &["PARTIALS"],
            },
            &extra,
        )?;
        Ok(ElementPressure {
            sums: Partials::new(gpu, pipe, n_elements, WORDS),
            n_elements,
        })
    }

    /// The per-workgroup sums of the pressure load.
    pub fn sums(&self) -> &Partials {
        &self.sums
    }

    /// Make sure `bufs` holds the output array for `n_elements` elements.
    pub fn prepare(gpu: &Gpu, bufs: &mut GpuBuffers, n_elements: usize) -> Result<(), GpuError> {
        let fits = bufs
            .array(ELEMENT_PRESSURE)
            .is_ok_and(|b| b.size() >= (n_elements.max(1) * 4) as u64);
        if !fits {
            bufs.put_words(gpu, ELEMENT_PRESSURE, &vec![0; n_elements])?;
        }
        Ok(())
    }

    /// Record the pass into `enc` (the pressures' array must exist:
    /// [`ElementPressure::prepare`]).
    pub fn dispatch(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        env: &wgpu::Buffer,
        bufs: &GpuBuffers,
    ) -> Result<(), GpuError> {
        debug_assert!(bufs
            .array(ELEMENT_PRESSURE)
            .is_ok_and(|b| b.size() >= 4 * self.n_elements as u64));
        self.sums.record(gpu, enc, env, bufs)
    }

    /// Read the pressures back (cell-sorted element order).
    pub fn read(gpu: &Gpu, bufs: &GpuBuffers, n_elements: usize) -> Result<Vec<f32>, GpuError> {
        Ok(bufs
            .read_words(gpu, ELEMENT_PRESSURE, n_elements)?
            .into_iter()
            .map(f32::from_bits)
            .collect())
    }
}
