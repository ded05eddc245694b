//! The time of each evaluation pass on the device, for the benchmark:
//! from the device's clock where the adapter has timestamp queries, else
//! from the host's, each pass submitted on its own and waited for.

use super::GpuSimulation;
use crate::passes::reduce;
use crate::pipeline::PassPipeline;
use crate::GpuError;
use slosh_solver::plan::PassKind;
use slosh_solver::{FrameState, SolverError};
use std::time::Instant;

/// Pass times of one evaluation: `None` for the neighbour list, then the
/// plan's evaluation passes and continuity, in seconds.
pub struct PassTimes {
    /// Each pass and its time.
    pub passes: Vec<(Option<PassKind>, f64)>,
    /// Whether the times come from the device's timestamp queries (else
    /// from the host's clock around a submission each).
    pub device_clock: bool,
}

impl GpuSimulation {
    /// The passes of one evaluation, with the neighbour list first.
    fn timed_passes(&self) -> Vec<(Option<PassKind>, &PassPipeline, bool)> {
        let mut v = Vec::new();
        if let Some(l) = &self.list {
            v.push((None, l.pipeline(), true));
        }
        for (k, p) in &self.evaluation {
            v.push((Some(*k), p, false));
        }
        v.push((Some(PassKind::Continuity), &self.continuity, false));
        v
    }

    /// Time each evaluation pass (and the neighbour list, and continuity)
    /// at the device's current state under `frame`, without advancing.
    pub fn evaluate_timed(&mut self, frame: &FrameState) -> Result<PassTimes, SolverError> {
        self.set_frame(frame);
        self.gpu.wait()?;
        let out = if self.gpu.timestamps {
            self.device_times()?
        } else {
            self.host_times()?
        };
        self.synced.set(false);
        Ok(out)
    }

    fn host_times(&self) -> Result<PassTimes, GpuError> {
        let n = self.n as u32;
        let mut passes = Vec::new();
        for (kind, pipe, list) in self.timed_passes() {
            let t0 = Instant::now();
            let mut enc = self.encoder("timed");
            if list {
                reduce::clear(&mut enc, &self.bufs, reduce::LIST, 1)?;
            }
            pipe.dispatch(&self.gpu, &mut enc, &self.env, &self.bufs, n)?;
            self.gpu.queue.submit([enc.finish()]);
            self.gpu.wait()?;
            passes.push((kind, t0.elapsed().as_secs_f64()));
        }
        Ok(PassTimes {
            passes,
            device_clock: false,
        })
    }

    fn device_times(&self) -> Result<PassTimes, GpuError> {
        let n = self.n as u32;
        let all = self.timed_passes();
        let count = 2 * all.len() as u32;
        let queries = self.gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("pass times"),
            ty: wgpu::QueryType::Timestamp,
            count,
        });
        let bytes = 8 * count as u64;
        let resolved = self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("pass times"),
            size: bytes,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let staging = self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("pass times"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.encoder("timed");
        for (k, (_, pipe, list)) in all.iter().enumerate() {
            if *list {
                reduce::clear(&mut enc, &self.bufs, reduce::LIST, 1)?;
            }
            pipe.dispatch_timed(
                &self.gpu, &mut enc, &self.env, &self.bufs, n, &queries, k as u32,
            )?;
        }
        enc.resolve_query_set(&queries, 0..count, &resolved, 0);
        enc.copy_buffer_to_buffer(&resolved, 0, &staging, 0, bytes);
        self.gpu.queue.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.gpu.wait()?;
        let fail = |e: String| GpuError::Device(format!("timestamp read-back: {e}"));
        rx.recv()
            .map_err(|e| fail(e.to_string()))?
            .map_err(|e| fail(e.to_string()))?;
        let view = staging
            .get_mapped_range(..)
            .map_err(|e| fail(e.to_string()))?;
        let ticks: Vec<u64> = bytemuck::cast_slice::<u8, u64>(&view).to_vec();
        drop(view);
        staging.unmap();
        let period = self.gpu.queue.get_timestamp_period() as f64 * 1e-9;
        let passes = all
            .iter()
            .enumerate()
            .map(|(k, (kind, _, _))| {
                let dt = ticks[2 * k + 1].saturating_sub(ticks[2 * k]);
                (*kind, dt as f64 * period)
            })
            .collect();
        Ok(PassTimes {
            passes,
            device_clock: true,
        })
    }
}
