//! The adapter and device: which GPU runs the passes, and what it allows.
//!
//! Adapters are enumerated on every native backend; `--adapter NAME` picks
//! the first whose name contains `NAME` (case-insensitive), otherwise the
//! first hardware adapter, otherwise a software one (Mesa's lavapipe),
//! which is a correctness platform, not a fast one.

use crate::GpuError;

/// One adapter as the host sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct AdapterSummary {
    /// Adapter name (`llvmpipe (LLVM 15.0.6, 256 bits)`, `NVIDIA H100 ...`).
    pub name: String,
    /// Backend (`Vulkan`, `Metal`, `Gl`...).
    pub backend: String,
    /// Device type (`DiscreteGpu`, `Cpu`...).
    pub device_type: String,
    /// A software rasteriser (no GPU behind it).
    pub software: bool,
    /// Largest storage-buffer binding (bytes).
    pub max_storage_binding: u64,
}

/// The device the GPU backend runs on.
pub struct Gpu {
    /// Device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What it is.
    pub adapter: AdapterSummary,
    /// The limits the device was created with.
    pub limits: wgpu::Limits,
    /// Whether timestamp queries are available.
    pub timestamps: bool,
}

fn summary(a: &wgpu::Adapter) -> AdapterSummary {
    let info = a.get_info();
    AdapterSummary {
        name: info.name.clone(),
        backend: format!("{:?}", info.backend),
        device_type: format!("{:?}", info.device_type),
        software: info.device_type == wgpu::DeviceType::Cpu,
        max_storage_binding: a.limits().max_storage_buffer_binding_size,
    }
}

fn adapters() -> Vec<wgpu::Adapter> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::PRIMARY,
        ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
    });
    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::PRIMARY))
        .into_iter()
        .filter(|a| {
            let l = a.limits();
            // Compute shaders with storage buffers: not a GL-only adapter.
            l.max_storage_buffers_per_shader_stage >= 8 && l.max_compute_workgroup_size_x >= 64
        })
        .collect()
}

/// Every usable adapter of this machine.
pub fn list_adapters() -> Vec<AdapterSummary> {
    adapters().iter().map(summary).collect()
}

/// The adapter whose name contains `name` (case-insensitive), else the
/// first hardware adapter, else (with `software_ok`) the first one.
fn choose<'a>(
    all: &'a [wgpu::Adapter],
    name: Option<&str>,
    software_ok: bool,
) -> Option<&'a wgpu::Adapter> {
    match name {
        Some(n) => {
            let n = n.to_lowercase();
            all.iter()
                .find(|a| a.get_info().name.to_lowercase().contains(&n))
        }
        None => all
            .iter()
            .find(|a| !summary(a).software)
            .or_else(|| all.first().filter(|_| software_ok)),
    }
}

/// The adapter [`Gpu::open`] would take for `name`, without opening it; a
/// software one only with `software_ok` (the `auto` backend asks for a
/// hardware one).
pub fn find_adapter(name: Option<&str>, software_ok: bool) -> Option<AdapterSummary> {
    choose(&adapters(), name, software_ok).map(summary)
}

/// Whether this machine has a hardware adapter (the `auto` backend's test).
pub fn has_hardware_adapter() -> bool {
    list_adapters().iter().any(|a| !a.software)
}

impl Gpu {
    /// Open the adapter whose name contains `name` (case-insensitive), or
    /// the first hardware adapter, or a software one.
    pub fn open(name: Option<&str>) -> Result<Gpu, GpuError> {
        let all = adapters();
        let names = || {
            all.iter()
                .map(|a| a.get_info().name)
                .collect::<Vec<_>>()
                .join(", ")
        };
        let chosen =
            choose(&all, name, true).ok_or_else(|| {
                match name {
            Some(n) => GpuError::NoAdapter(format!(
                "no adapter's name contains {:?} (adapters: {})",
                n.to_lowercase(),
                if all.is_empty() { "none".into() } else { names() }
            )),
            None => GpuError::NoAdapter(
                "no GPU adapter (and no software one: install mesa-vulkan-drivers for lavapipe)"
                    .into(),
            ),
        }
            })?;
        let adapter_limits = chosen.limits();
        let timestamps = chosen.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let mut limits = wgpu::Limits::downlevel_defaults();
        limits.max_storage_buffers_per_shader_stage =
            adapter_limits.max_storage_buffers_per_shader_stage.min(32);
        limits.max_storage_buffer_binding_size = adapter_limits.max_storage_buffer_binding_size;
        limits.max_buffer_size = adapter_limits.max_buffer_size;
        limits.max_compute_workgroups_per_dimension =
            adapter_limits.max_compute_workgroups_per_dimension;
        limits.max_bindings_per_bind_group = adapter_limits.max_bindings_per_bind_group;
        let features = if timestamps {
            wgpu::Features::TIMESTAMP_QUERY
        } else {
            wgpu::Features::empty()
        };
        let (device, queue) = pollster::block_on(chosen.request_device(&wgpu::DeviceDescriptor {
            label: Some("slosh"),
            required_features: features,
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoAdapter(format!("{}: {e}", chosen.get_info().name)))?;
        Ok(Gpu {
            device,
            queue,
            adapter: summary(chosen),
            limits,
            timestamps,
        })
    }

    /// Wait for the queue to finish.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError::Device(format!("{e}")))
    }
}
