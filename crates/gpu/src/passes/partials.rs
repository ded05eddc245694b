//! Passes that sum over their workgroups (the time-series row): the
//! `row_partials` array each writes, `words` f32 per workgroup, which the
//! host adds in f64 in workgroup order (`PARTIALS` in `wgsl/common.wgsl`).
//! The sums are the same bits on every run, and within a few f32 ulps of
//! the CPU's f64 sums (each partial adds 64 terms in a fixed tree).

use crate::pipeline::{PassPipeline, WORKGROUP};
use crate::shader::{Binding, Elem};
use crate::{Gpu, GpuBuffers, GpuError};

/// Name of the array in the shaders.
pub const NAME: &str = "row_partials";

/// The array as an extra binding.
pub fn binding() -> Binding {
    Binding {
        name: NAME.into(),
        elem: Elem::F32,
        comps: 1,
        write: true,
    }
}

/// A compiled partial-sum pass over `items` items and its output.
pub struct Partials {
    pipe: PassPipeline,
    items: u32,
    words: usize,
    out: wgpu::Buffer,
}

impl Partials {
    /// `pipe` (compiled with [`binding`] and the `PARTIALS` define) over
    /// `items` items, `words` sums per workgroup.
    pub fn new(gpu: &Gpu, pipe: PassPipeline, items: usize, words: usize) -> Partials {
        let groups = (items as u32).div_ceil(WORKGROUP).max(1) as usize;
        let out = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(NAME),
            size: (4 * words * groups) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        Partials {
            pipe,
            items: items as u32,
            words,
            out,
        }
    }

    /// The compiled pass (to write its constants).
    pub fn pipeline(&self) -> &PassPipeline {
        &self.pipe
    }

    /// Workgroups of the dispatch.
    pub fn groups(&self) -> usize {
        self.items.div_ceil(WORKGROUP).max(1) as usize
    }

    /// Record the pass.
    pub fn record(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        env: &wgpu::Buffer,
        bufs: &GpuBuffers,
    ) -> Result<(), GpuError> {
        self.pipe
            .dispatch_with(gpu, enc, env, bufs, self.items, &[(NAME, &self.out)])
    }

    /// Record a copy of the partials into `staging` at byte `offset`;
    /// returns the bytes copied.
    pub fn record_copy(
        &self,
        enc: &mut wgpu::CommandEncoder,
        staging: &wgpu::Buffer,
        offset: u64,
    ) -> u64 {
        let bytes = (4 * self.words * self.groups()) as u64;
        enc.copy_buffer_to_buffer(&self.out, 0, staging, offset, bytes);
        bytes
    }

    /// The sums of each word over the workgroups, in f64 in workgroup
    /// order, from the copied words.
    pub fn sums(&self, words: &[f32]) -> Vec<f64> {
        let mut s = vec![0.0f64; self.words];
        for g in words.chunks(self.words).take(self.groups()) {
            for (k, v) in g.iter().enumerate() {
                s[k] += *v as f64;
            }
        }
        s
    }

    /// Words copied by [`Self::record_copy`].
    pub fn len(&self) -> usize {
        self.words * self.groups()
    }

    /// Whether it copies nothing (never: one workgroup at least).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
