//! The device's copy of the plan's buffers: one storage buffer per array
//! (`Cells` and `Elements` are two each, see [`crate::shader::arrays_of`]),
//! uploaded from and read back into the solver's [`Store`].

use crate::shader::{arrays_of, Elem};
use crate::{Gpu, GpuError};
use slosh_solver::plan::{Buffer, Items};
use slosh_solver::store::{Data, Store};
use slosh_solver::walls::Walls;
use std::collections::BTreeMap;

/// 4-byte words per boundary element on the device: centroid (3), normal
/// (3), tangent (3), area, and the cell as the bits of a u32.
pub const ELEMENT_WORDS: u32 = 11;

/// The device buffers, by WGSL array name.
pub struct GpuBuffers {
    arrays: BTreeMap<String, wgpu::Buffer>,
}

fn words_of(d: &Data) -> Result<Vec<u32>, GpuError> {
    fn cast<T: bytemuck::Pod>(v: &[T]) -> Vec<u32> {
        bytemuck::cast_slice::<T, u32>(v).to_vec()
    }
    Ok(match d {
        Data::F32(v) => cast(v),
        Data::U32(v) => v.clone(),
        Data::V3(v) => cast(v),
        Data::Sym(v) => cast(v),
        Data::Image(v) => cast(v),
        Data::F64(v) => v.iter().map(|x| (*x as f32).to_bits()).collect(),
        Data::AccTerms(_) | Data::RateTerms(_) => {
            return Err(GpuError::Unsupported(
                "the energy audit runs on the CPU backend".into(),
            ))
        }
        Data::Cells(_) | Data::Elements(_) => unreachable!("split by the caller"),
    })
}

/// The element words of `w` (in its cell-sorted order).
pub fn element_words(w: &Walls) -> Vec<u32> {
    let mut v = Vec::with_capacity(w.len() * ELEMENT_WORDS as usize);
    for b in 0..w.len() {
        for x in w.centroid[b]
            .iter()
            .chain(&w.normal[b])
            .chain(&w.tangent[b])
        {
            v.push(x.to_bits());
        }
        v.push(w.area[b].to_bits());
        v.push(w.cell[b]);
    }
    v
}

impl GpuBuffers {
    /// Device buffers for every array of `store`'s buffers, with their
    /// contents.
    pub fn upload(gpu: &Gpu, store: &Store) -> Result<GpuBuffers, GpuError> {
        let mut g = GpuBuffers {
            arrays: BTreeMap::new(),
        };
        for b in store.held() {
            g.write(gpu, b, store)?;
        }
        Ok(g)
    }

    /// Write buffer `b` of `store` to the device (creating it if needed).
    pub fn write(&mut self, gpu: &Gpu, b: Buffer, store: &Store) -> Result<(), GpuError> {
        let d = store
            .data(b)
            .map_err(|m| GpuError::Device(format!("{m:?}")))?;
        let parts: Vec<Vec<u32>> = match d {
            Data::Cells(c) => vec![c.cell.clone(), c.start.clone()],
            Data::Elements(w) => vec![element_words(w), w.start.clone()],
            _ => vec![words_of(d)?],
        };
        for ((name, _, _), words) in arrays_of(b).into_iter().zip(parts) {
            self.put_words(gpu, &name, &words)?;
        }
        Ok(())
    }

    /// Write `words` to the array `name`, creating or growing it.
    pub fn put_words(&mut self, gpu: &Gpu, name: &str, words: &[u32]) -> Result<(), GpuError> {
        let bytes = (words.len().max(1) * 4) as u64;
        let limit = gpu.limits.max_storage_buffer_binding_size;
        if bytes > limit {
            return Err(GpuError::TooLarge(format!(
                "buffer {name} needs {} MiB, over the adapter's binding limit of {} MiB",
                bytes >> 20,
                limit >> 20
            )));
        }
        let fits = self.arrays.get(name).is_some_and(|b| b.size() >= bytes);
        if !fits {
            let buf = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(name),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_DST
                    | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            self.arrays.insert(name.to_string(), buf);
        }
        if !words.is_empty() {
            gpu.queue
                .write_buffer(&self.arrays[name], 0, bytemuck::cast_slice(words));
        }
        Ok(())
    }

    /// Put `buf` behind the array `name` and return the buffer it replaces
    /// (the swap of a double buffer: a pass wrote `buf` from the old one).
    pub fn replace(&mut self, name: &str, buf: wgpu::Buffer) -> Option<wgpu::Buffer> {
        self.arrays.insert(name.to_string(), buf)
    }

    /// The device buffer of the array `name`.
    pub fn array(&self, name: &str) -> Result<&wgpu::Buffer, GpuError> {
        self.arrays
            .get(name)
            .ok_or_else(|| GpuError::Device(format!("no device buffer {name}")))
    }

    /// Read back `words` 4-byte words of the array `name`.
    pub fn read_words(&self, gpu: &Gpu, name: &str, words: usize) -> Result<Vec<u32>, GpuError> {
        let src = self.array(name)?;
        let bytes = (words * 4) as u64;
        if words == 0 {
            return Ok(Vec::new());
        }
        let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        enc.copy_buffer_to_buffer(src, 0, &staging, 0, bytes);
        gpu.queue.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        gpu.wait()?;
        rx.recv()
            .map_err(|e| GpuError::Device(format!("readback: {e}")))?
            .map_err(|e| GpuError::Device(format!("readback: {e}")))?;
        let view = staging
            .get_mapped_range(..)
            .map_err(|e| GpuError::Device(format!("readback: {e}")))?;
        let out = bytemuck::cast_slice::<u8, u32>(&view).to_vec();
        drop(view);
        staging.unmap();
        Ok(out)
    }

    /// Read buffer `b` back as the solver's [`Data`] (`n` particles); not
    /// for `Cells` and `Elements`.
    pub fn read(&self, gpu: &Gpu, b: Buffer, n: usize) -> Result<Data, GpuError> {
        let items = match b.items() {
            Items::Particle => n,
            Items::One => 1,
            _ => return Err(GpuError::Device(format!("{b:?} is not read back whole"))),
        };
        let (name, elem, comps) = arrays_of(b).remove(0);
        let w = self.read_words(gpu, &name, items * comps as usize)?;
        let f = |w: &[u32]| -> Vec<f32> { w.iter().map(|x| f32::from_bits(*x)).collect() };
        Ok(match (elem, comps) {
            (Elem::U32, _) => Data::U32(w),
            (Elem::F32, 1) if b == Buffer::StepSize => {
                Data::F64(f(&w).iter().map(|x| *x as f64).collect())
            }
            (Elem::F32, 1) => Data::F32(f(&w)),
            (Elem::F32, 3) => Data::V3(f(&w).chunks(3).map(|c| [c[0], c[1], c[2]]).collect()),
            (Elem::F32, 6) => Data::Sym(
                f(&w)
                    .chunks(6)
                    .map(|c| [c[0], c[1], c[2], c[3], c[4], c[5]])
                    .collect(),
            ),
            (Elem::F32, 15) => Data::Image(
                f(&w)
                    .chunks(15)
                    .map(|c| std::array::from_fn(|k| c[k]))
                    .collect(),
            ),
            _ => return Err(GpuError::Device(format!("{b:?}: no host layout"))),
        })
    }
}
