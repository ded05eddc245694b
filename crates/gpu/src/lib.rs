//! The GPU backend of slosh: the plan's passes as WGSL compute shaders on
//! a wgpu device (Vulkan, Metal or DX12; Mesa's lavapipe without a GPU).
//!
//! One pass is one Rust driver and one WGSL module beside it
//! (`passes/renorm.rs` + `passes/renorm.wgsl`), the way dimforge/wgmath pairs
//! its kernels; the shared WGSL (kernel, small matrices, neighbour ranges,
//! the environment uniform) is `wgsl/common.wgsl`. A pass binds exactly the
//! buffers its plan entry declares ([`shader`]), and its switches are
//! defines, so a scene pays only for what it uses.
//!
//! Status: the device, the buffers, the shader composition and the passes
//! in [`passes`] run and agree with the CPU backend pass by pass
//! (`tests/parity_*.rs`); the step on the device, and with it
//! `slosh run --backend gpu`, come with the remaining passes.

pub mod buffers;
pub mod device;
pub mod passes;
pub mod pipeline;
pub mod shader;
pub mod sim;
pub mod sort;

pub use buffers::GpuBuffers;
pub use device::{list_adapters, AdapterSummary, Gpu};
pub use pipeline::{EnvUniform, PassPipeline};
pub use sim::timing::PassTimes;
pub use sim::GpuSimulation;

/// What can go wrong on the GPU side.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter, or not the one asked for.
    #[error("GPU: {0}")]
    NoAdapter(String),
    /// A buffer over the adapter's limits.
    #[error("GPU: {0}")]
    TooLarge(String),
    /// A shader that does not compose or compile.
    #[error("GPU shader: {0}")]
    Shader(String),
    /// Something the backend does not do.
    #[error("GPU backend: {0}")]
    Unsupported(String),
    /// A device or readback failure.
    #[error("GPU device: {0}")]
    Device(String),
}
