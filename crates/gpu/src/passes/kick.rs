//! Kick pass on the device (`kick.wgsl`), the twin of
//! `slosh_solver::passes::kick`: `u += dt a`, and with `BOUNCE` the wall
//! bounce over the elements around each particle, in the CPU's element
//! order.
//!
//! The bounce's count is an `atomicAdd` on [`reduce::FIRED`]; each
//! particle it turns also takes a slot of the `bounce_list` array
//! ([`BOUNCE_WORDS`] words: index, position, mass, velocity after the
//! bounce, velocity after the kick), from which the host forms the force,
//! moment and work in f64 exactly as the CPU pass does ([`bounce_out`]),
//! reading the list only when it reports loads. Past the list's capacity
//! particles are still counted and turned, and `bounce_out` says the loads
//! are incomplete.

use super::{reduce, Pass};
use crate::pipeline::PassPipeline;
use crate::shader::{Binding, Elem};
use crate::{Gpu, GpuBuffers, GpuError};
use slosh_solver::params::Params;
use slosh_solver::passes::kick::{BounceOut, Consts};
use slosh_solver::passes::loads::{add_pair, moment_of};
use slosh_solver::plan::{PassKind, Plan};

/// Name of the bounce list on the device.
pub const LIST: &str = "bounce_list";
/// Words per entry of the list.
pub const BOUNCE_WORDS: usize = 11;

/// The pass's source and constants for these parameters.
pub fn pass(p: &Params) -> Pass {
    let c = Consts::new(p);
    let mut defines = vec![];
    if c.bounce != 0 {
        defines.push("BOUNCE");
    }
    if c.shifting != 0 {
        defines.push("SHIFTING");
    }
    Pass {
        kind: PassKind::Kick,
        wgsl: include_str!("kick.wgsl"),
        file: "passes/kick.wgsl",
        consts_wgsl: "struct Consts { pivot0: f32, pivot1: f32, pivot2: f32, bounce: u32, \
shifting: u32, pad0: u32, pad1: u32, pad2: u32 }",
        consts: bytemuck::bytes_of(&c).to_vec(),
        defines,
    }
}

/// The compiled kick.
pub struct Kick {
    pipe: PassPipeline,
    capacity: usize,
}

impl Kick {
    /// Compile the kick for the plan's `Kick` buffers, with room for
    /// `capacity` bounced particles per step in the list.
    pub fn new(gpu: &Gpu, plan: &Plan, p: &Params, capacity: usize) -> Result<Kick, GpuError> {
        if p.energy_audit {
            return Err(GpuError::Unsupported(
                "the energy audit runs on the CPU backend".into(),
            ));
        }
        let extra = [
            reduce::binding(),
            Binding {
                name: LIST.into(),
                elem: Elem::U32,
                comps: 1,
                write: true,
            },
        ];
        Ok(Kick {
            pipe: reduce::compile_with(&pass(p), gpu, plan, &extra, &[])?,
            capacity: capacity.max(1),
        })
    }

    /// Create the reductions array and the list in `bufs` if absent.
    pub fn prepare(&self, gpu: &Gpu, bufs: &mut GpuBuffers) -> Result<(), GpuError> {
        reduce::ensure(gpu, bufs)?;
        let words = self.capacity * BOUNCE_WORDS;
        let fits = bufs.array(LIST).is_ok_and(|b| b.size() >= 4 * words as u64);
        if !fits {
            bufs.put_words(gpu, LIST, &vec![0; words])?;
        }
        Ok(())
    }

    /// Record the kick over `n` particles (the count cleared first).
    pub fn record(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        env: &wgpu::Buffer,
        bufs: &GpuBuffers,
        n: u32,
    ) -> Result<(), GpuError> {
        reduce::clear(enc, bufs, reduce::FIRED, 1)?;
        self.pipe.dispatch(gpu, enc, env, bufs, n)
    }
}

/// The bounce of the last kick from the device: count, force, moment and
/// work as `slosh_solver::passes::kick::run` returns them (`dt` the step,
/// `pivot` the moments' pivot), summed in the order of the particles; the
/// flag is false when more particles fired than the list holds (the
/// loads then cover the listed ones only).
pub fn bounce_out(
    gpu: &Gpu,
    bufs: &GpuBuffers,
    dt: f64,
    pivot: [f64; 3],
) -> Result<(BounceOut, bool), GpuError> {
    let fired = reduce::read(gpu, bufs)?[reduce::FIRED] as usize;
    let cap = bufs.array(LIST)?.size() as usize / (4 * BOUNCE_WORDS);
    let listed = fired.min(cap);
    let words = bufs.read_words(gpu, LIST, listed * BOUNCE_WORDS)?;
    let mut entries: Vec<&[u32]> = words.chunks(BOUNCE_WORDS).collect();
    entries.sort_by_key(|e| e[0]);
    let f = |w: &[u32]| -> [f32; 3] { std::array::from_fn(|k| f32::from_bits(w[k])) };
    let mut out = BounceOut {
        fired: fired as u64,
        ..BounceOut::default()
    };
    for e in entries {
        let (x, mass, u, kicked) = (f(&e[1..4]), f32::from_bits(e[4]), f(&e[5..8]), f(&e[8..11]));
        let du: [f32; 3] = std::array::from_fn(|k| u[k] - kicked[k]);
        let m = mass as f64 / dt;
        let force = [-m * du[0] as f64, -m * du[1] as f64, -m * du[2] as f64];
        let k2 =
            |v: [f32; 3]| ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64) * 0.5 * mass as f64;
        (out.force, out.moment) =
            add_pair((out.force, out.moment), (force, moment_of(x, pivot, force)));
        out.work += k2(u) - k2(kicked);
    }
    Ok((out, listed == fired))
}
