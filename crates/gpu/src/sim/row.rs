//! The time-series row on the device: the wall load, the momentum-balance
//! load and the energies reduced per workgroup by their passes
//! (`passes/{loads,fluid_load,energies}`), then added on the host in f64.
//! A row reads back a few kilobytes (the workgroups' sums), never the
//! particles; the host mirror is read only for snapshots, checkpoints and
//! probes.

use super::GpuSimulation;
use crate::passes::loads::ElementPressure;
use crate::passes::partials::Partials;
use crate::passes::{energies, fluid_load};
use crate::{Gpu, GpuBuffers, GpuError};
use slosh_solver::plan::Plan;
use slosh_solver::{Energies, FrameState, Loads};

/// The row's passes and their read-back buffer.
pub struct RowPasses {
    walls: ElementPressure,
    fluid: Partials,
    energies: Partials,
    staging: wgpu::Buffer,
    /// Sums at a step: (steps, wall load less the bounce, momentum load).
    cache: std::cell::Cell<Option<(u64, Loads, Loads)>>,
}

impl RowPasses {
    /// Compile them for `n` particles and `n_elements` elements.
    pub fn new(
        gpu: &Gpu,
        plan: &Plan,
        p: &slosh_solver::params::Params,
        bufs: &mut GpuBuffers,
        n: usize,
        n_elements: usize,
    ) -> Result<RowPasses, GpuError> {
        let walls = ElementPressure::new(gpu, plan, n_elements)?;
        ElementPressure::prepare(gpu, bufs, n_elements)?;
        let fluid = fluid_load::new(gpu, plan, p, n)?;
        let energies = energies::new(gpu, plan, p, n)?;
        let words = (walls.sums().len() + fluid.len()).max(energies.len());
        let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("row"),
            size: 4 * words as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(RowPasses {
            walls,
            fluid,
            energies,
            staging,
            cache: std::cell::Cell::new(None),
        })
    }
}

/// Read `words` f32 of `staging` after the submission.
fn read_staging(gpu: &Gpu, staging: &wgpu::Buffer, words: usize) -> Result<Vec<f32>, GpuError> {
    let bytes = 4 * words as u64;
    let (tx, rx) = std::sync::mpsc::channel();
    staging.map_async(wgpu::MapMode::Read, 0..bytes, move |r| {
        let _ = tx.send(r);
    });
    gpu.wait()?;
    let fail = |e: String| GpuError::Device(format!("row read-back: {e}"));
    rx.recv()
        .map_err(|e| fail(e.to_string()))?
        .map_err(|e| fail(e.to_string()))?;
    let view = staging
        .get_mapped_range(0..bytes)
        .map_err(|e| fail(e.to_string()))?;
    let out = bytemuck::cast_slice::<u8, f32>(&view).to_vec();
    drop(view);
    staging.unmap();
    Ok(out)
}

fn loads_of(s: &[f64]) -> Loads {
    Loads {
        force: [s[0], s[1], s[2]],
        moment: [s[3], s[4], s[5]],
    }
}

fn add(a: Loads, b: Loads) -> Loads {
    Loads {
        force: std::array::from_fn(|k| a.force[k] + b.force[k]),
        moment: std::array::from_fn(|k| a.moment[k] + b.moment[k]),
    }
}

impl GpuSimulation {
    pub(super) fn encoder(&self, label: &str) -> wgpu::CommandEncoder {
        self.gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) })
    }

    /// The wall load (element pressures, the wall image's support, the
    /// no-slip shear, the bounce's impulse) and the momentum-balance load
    /// at the current step, reduced on the device.
    pub fn device_loads(&self) -> Result<(Loads, Loads), GpuError> {
        let row = &self.row;
        let (wall, fluid) = match row.cache.get() {
            Some((s, w, f)) if s == self.steps => (w, f),
            _ => {
                let mut enc = self.encoder("row loads");
                row.walls
                    .dispatch(&self.gpu, &mut enc, &self.env, &self.bufs)?;
                row.fluid
                    .record(&self.gpu, &mut enc, &self.env, &self.bufs)?;
                let off = row.walls.sums().record_copy(&mut enc, &row.staging, 0);
                row.fluid.record_copy(&mut enc, &row.staging, off);
                self.gpu.queue.submit([enc.finish()]);
                let n_walls = row.walls.sums().len();
                let words = read_staging(&self.gpu, &row.staging, n_walls + row.fluid.len())?;
                let pressure = row.walls.sums().sums(&words[..n_walls]);
                let particles = row.fluid.sums(&words[n_walls..]);
                let wall = add(loads_of(&pressure), loads_of(&particles[..6]));
                let fluid = loads_of(&particles[6..]);
                row.cache.set(Some((self.steps, wall, fluid)));
                (wall, fluid)
            }
        };
        Ok((add(wall, self.bounce), fluid))
    }

    /// Kinetic energy relative to the tank and potential energy in the
    /// world frame `frame`, relative to the start, reduced on the device.
    pub fn device_energies(&self, frame: &FrameState) -> Result<Energies, GpuError> {
        let row = &self.row;
        let c = energies::Consts::new(&self.params, frame);
        row.energies
            .pipeline()
            .write_consts(&self.gpu, bytemuck::bytes_of(&c));
        let mut enc = self.encoder("row energies");
        row.energies
            .record(&self.gpu, &mut enc, &self.env, &self.bufs)?;
        row.energies.record_copy(&mut enc, &row.staging, 0);
        self.gpu.queue.submit([enc.finish()]);
        let words = read_staging(&self.gpu, &row.staging, row.energies.len())?;
        let s = row.energies.sums(&words);
        Ok(Energies {
            kinetic: s[0],
            potential: s[1] - self.potential_ref,
        })
    }
}
