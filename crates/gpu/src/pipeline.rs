//! A pass on the device: its composed shader, bind-group layout and
//! constants, and its dispatch over the particles.

use crate::shader::{bindings, compose, Binding};
use crate::{Gpu, GpuBuffers, GpuError};
use slosh_solver::kernel::Kernel;
use slosh_solver::neighbours::Grid;
use slosh_solver::params::Params;
use slosh_solver::passes::FrameAcc;
use slosh_solver::plan::Buffer;

/// Threads per workgroup of every pass.
pub const WORKGROUP: u32 = 64;

/// The `Env` uniform of `wgsl/common.wgsl`, field for field.
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct EnvUniform {
    /// Particles, cells, elements, neighbour-list capacity (0: none).
    pub counts: [u32; 4],
    /// Cells per axis.
    pub dims: [u32; 4],
    /// Grid origin and `1 / cell`.
    pub origin: [f32; 4],
    /// `h, 1/h, a/h^3, 5a/h^5`.
    pub kernel: [f32; 4],
    /// `(2h)^2, rho0, c0^2, p0`.
    pub fluid: [f32; 4],
    /// `dr`.
    pub dr: f32,
    /// Strides of the neighbour list per particle and per entry, padding.
    pub list_strides: [u32; 3],
    /// `R^T g`.
    pub g: [f32; 4],
    /// Pivot acceleration.
    pub a0: [f32; 4],
    /// Angular acceleration.
    pub alpha: [f32; 4],
    /// Angular velocity.
    pub omega: [f32; 4],
    /// Pivot.
    pub pivot: [f32; 4],
}

impl EnvUniform {
    /// From the solver's parameters, grid and frame, for `n` particles and
    /// `n_elements` elements.
    pub fn new(p: &Params, grid: &Grid, fr: &FrameAcc, n: usize, n_elements: usize) -> Self {
        let k = Kernel::new(p.h);
        let v4 = |v: [f32; 3]| [v[0], v[1], v[2], 0.0];
        EnvUniform {
            counts: [n as u32, grid.n_cells() as u32, n_elements as u32, 0],
            dims: [grid.dims[0], grid.dims[1], grid.dims[2], 0],
            origin: [
                grid.origin[0],
                grid.origin[1],
                grid.origin[2],
                grid.inv_cell,
            ],
            kernel: [k.h, k.inv_h, k.w_scale, k.f_scale],
            fluid: [k.support2, p.rho0 as f32, (p.c0 * p.c0) as f32, p.p0 as f32],
            dr: p.dr as f32,
            list_strides: [0; 3],
            g: v4(fr.g),
            a0: v4(fr.a0),
            alpha: v4(fr.alpha),
            omega: v4(fr.omega),
            pivot: v4(fr.pivot),
        }
    }
}

/// One compiled pass.
pub struct PassPipeline {
    label: String,
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    bindings: Vec<Binding>,
    consts: wgpu::Buffer,
}

/// What a pass is made of.
pub struct PassSource<'a> {
    /// Name for labels and errors.
    pub label: &'a str,
    /// The pass's WGSL module.
    pub wgsl: &'a str,
    /// Its file, for error messages.
    pub file: &'a str,
    /// WGSL of its `Consts` struct.
    pub consts_wgsl: &'a str,
    /// The bytes of its constants.
    pub consts: &'a [u8],
    /// Buffers read.
    pub inputs: &'a [Buffer],
    /// Buffers written.
    pub outputs: &'a [Buffer],
    /// Switches that are on.
    pub defines: &'a [&'a str],
}

impl PassPipeline {
    /// Compose, compile and lay out a pass.
    pub fn new(gpu: &Gpu, src: &PassSource) -> Result<PassPipeline, GpuError> {
        Self::with_extra(gpu, src, &[])
    }

    /// A pass that also binds `extra` arrays, which are not plan buffers
    /// (a reduction's accumulators, a sort's scratch): declared after the
    /// plan's bindings, in this order, with the element type each names
    /// ([`crate::shader::Elem::Atomic`] for `array<atomic<u32>>`, which
    /// must be `write`). [`Self::dispatch`] finds them by name in the
    /// [`GpuBuffers`] like the plan's; [`Self::dispatch_buffers`] takes
    /// every binding's buffer explicitly. The `CELLS` / `ELEMENTS` defines
    /// follow the plan's bindings only, so an extra `cell_start` (e.g.
    /// atomic) does not switch on the neighbour ranges.
    pub fn with_extra(
        gpu: &Gpu,
        src: &PassSource,
        extra: &[Binding],
    ) -> Result<PassPipeline, GpuError> {
        let mut bindings = bindings(src.inputs, src.outputs);
        let mut defines: Vec<&str> = src.defines.to_vec();
        if bindings.iter().any(|b| b.name == "cell_start") {
            defines.push("CELLS");
        }
        if bindings.iter().any(|b| b.name == "element_start") {
            defines.push("ELEMENTS");
        }
        for e in extra {
            if bindings.iter().any(|b| b.name == e.name) {
                return Err(GpuError::Shader(format!(
                    "pass {}: extra array {} is also a plan binding",
                    src.label, e.name
                )));
            }
            bindings.push(e.clone());
        }
        let code = compose(src.wgsl, src.file, src.consts_wgsl, &bindings, &defines)?;
        naga_check(&code, src.file)?;
        let shader = gpu
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(src.label),
                source: wgpu::ShaderSource::Wgsl(std::borrow::Cow::Owned(code)),
            });
        let uniform = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let mut entries = vec![uniform(0), uniform(1)];
        for (k, b) in bindings.iter().enumerate() {
            entries.push(wgpu::BindGroupLayoutEntry {
                binding: k as u32 + 2,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage {
                        read_only: !b.write,
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            });
        }
        let limit = gpu.limits.max_storage_buffers_per_shader_stage as usize;
        if bindings.len() > limit {
            return Err(GpuError::TooLarge(format!(
                "pass {} binds {} storage buffers, over the adapter's {limit}",
                src.label,
                bindings.len()
            )));
        }
        let layout = gpu
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(src.label),
                entries: &entries,
            });
        let pl = gpu
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(src.label),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
        let pipeline = gpu
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(src.label),
                layout: Some(&pl),
                module: &shader,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
        let consts = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("consts"),
            size: (src.consts.len().max(16)) as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        gpu.queue.write_buffer(&consts, 0, src.consts);
        Ok(PassPipeline {
            label: src.label.into(),
            pipeline,
            layout,
            bindings,
            consts,
        })
    }

    /// Replace the pass's constants (their size is fixed at creation).
    pub fn write_consts(&self, gpu: &Gpu, bytes: &[u8]) {
        gpu.queue.write_buffer(&self.consts, 0, bytes);
    }

    /// The storage bindings, in binding order (plan buffers, then extras).
    pub fn bindings(&self) -> &[Binding] {
        &self.bindings
    }

    /// Record the pass over `items` items into `enc`, each binding's
    /// buffer found by its name in `bufs`.
    pub fn dispatch(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        env: &wgpu::Buffer,
        bufs: &GpuBuffers,
        items: u32,
    ) -> Result<(), GpuError> {
        self.dispatch_with(gpu, enc, env, bufs, items, &[])
    }

    /// The buffer behind each binding: from `own` by name, else from
    /// `bufs`.
    fn buffers_of<'b>(
        &self,
        bufs: &'b GpuBuffers,
        own: &[(&str, &'b wgpu::Buffer)],
    ) -> Result<Vec<&'b wgpu::Buffer>, GpuError> {
        self.bindings
            .iter()
            .map(|b| match own.iter().find(|(name, _)| *name == b.name) {
                Some((_, buf)) => Ok(*buf),
                None => bufs.array(&b.name),
            })
            .collect()
    }

    /// [`Self::dispatch`] with the arrays named in `own` bound to the
    /// given buffers instead of those of `bufs` (a pass's private output,
    /// such as its partial sums).
    pub fn dispatch_with(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        env: &wgpu::Buffer,
        bufs: &GpuBuffers,
        items: u32,
        own: &[(&str, &wgpu::Buffer)],
    ) -> Result<(), GpuError> {
        let buffers = self.buffers_of(bufs, own)?;
        self.dispatch_buffers(gpu, enc, env, &buffers, items)
    }

    /// Record the pass over `items` items with `buffers[k]` behind the
    /// k-th of [`Self::bindings`] (one kernel over several arrays, as the
    /// sort's gather).
    pub fn dispatch_buffers(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        env: &wgpu::Buffer,
        buffers: &[&wgpu::Buffer],
        items: u32,
    ) -> Result<(), GpuError> {
        self.record(gpu, enc, env, buffers, items, None)
    }

    /// [`Self::dispatch`] with the device's clock written to queries
    /// `2 k` and `2 k + 1` of `queries` at the pass's start and end (an
    /// adapter with timestamp queries, [`Gpu::timestamps`]).
    #[allow(clippy::too_many_arguments)]
    pub fn dispatch_timed(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        env: &wgpu::Buffer,
        bufs: &GpuBuffers,
        items: u32,
        queries: &wgpu::QuerySet,
        k: u32,
    ) -> Result<(), GpuError> {
        let buffers = self.buffers_of(bufs, &[])?;
        let ts = wgpu::ComputePassTimestampWrites {
            query_set: queries,
            beginning_of_pass_write_index: Some(2 * k),
            end_of_pass_write_index: Some(2 * k + 1),
        };
        self.record(gpu, enc, env, &buffers, items, Some(ts))
    }

    fn record(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        env: &wgpu::Buffer,
        buffers: &[&wgpu::Buffer],
        items: u32,
        timestamp_writes: Option<wgpu::ComputePassTimestampWrites>,
    ) -> Result<(), GpuError> {
        if buffers.len() != self.bindings.len() {
            return Err(GpuError::Device(format!(
                "pass {}: {} buffers for {} bindings",
                self.label,
                buffers.len(),
                self.bindings.len()
            )));
        }
        let mut entries = vec![
            wgpu::BindGroupEntry {
                binding: 0,
                resource: env.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: self.consts.as_entire_binding(),
            },
        ];
        for (k, buf) in buffers.iter().enumerate() {
            entries.push(wgpu::BindGroupEntry {
                binding: k as u32 + 2,
                resource: buf.as_entire_binding(),
            });
        }
        let group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&self.label),
            layout: &self.layout,
            entries: &entries,
        });
        let groups = items.div_ceil(WORKGROUP).max(1);
        let max = gpu.limits.max_compute_workgroups_per_dimension;
        let (x, y) = (groups.min(max), groups.div_ceil(max));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(&self.label),
            timestamp_writes,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups(x, y, 1);
        Ok(())
    }
}

/// Parse and validate the composed WGSL with naga, so that an error names
/// the pass's file and line rather than failing inside the driver.
pub fn naga_check(code: &str, file: &str) -> Result<(), GpuError> {
    let module = wgpu::naga::front::wgsl::parse_str(code)
        .map_err(|e| GpuError::Shader(format!("{file}: {}", e.emit_to_string(code))))?;
    wgpu::naga::valid::Validator::new(
        wgpu::naga::valid::ValidationFlags::all(),
        wgpu::naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| GpuError::Shader(format!("{file}: {}", e.emit_to_string(code))))?;
    Ok(())
}

/// Upload the environment uniform.
pub fn env_buffer(gpu: &Gpu, env: &EnvUniform) -> wgpu::Buffer {
    let buf = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("env"),
        size: std::mem::size_of::<EnvUniform>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    gpu.queue.write_buffer(&buf, 0, bytemuck::bytes_of(env));
    buf
}
