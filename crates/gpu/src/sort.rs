//! The grid sort on the device (`sort.wgsl`), the twin of
//! `slosh_solver::neighbours::CellSort::sort` and the reorder of the
//! GridSort pass's carried buffers, with the same resulting order.
//!
//! Stages, each a dispatch:
//! 1. `KEYS`: the cell of each particle (`Grid::cell_of`, same clamping,
//!    NaN to cell 0) and its count per cell, `atomicAdd` on the counts,
//!    whose returned value is a provisional slot within the cell;
//! 2. `UP` / `DOWN`: the exclusive prefix sum of the counts into
//!    `cell_start` (`n_cells + 1` entries): blocks of 512 in workgroups of
//!    64 (8 serial items each, a Hillis-Steele scan of the 64 partial
//!    sums), the blocks' totals scanned the same way a level up until one
//!    block remains, then added back down;
//! 3. `PLACE`: each particle written at its provisional slot of its cell
//!    (an order the atomics chose);
//! 4. `RANK`: each particle's rank in its cell is the number of that
//!    cell's particles with a lower index, so the permutation keeps the
//!    previous relative order within a cell, as the CPU's stable counting
//!    sort does: `sort_perm[k]` is the old index of the particle now at
//!    `k`, and `cell[k]` its cell. The rank costs the cell's occupancy per
//!    particle (tens in a fluid at rest; a box that piles every particle
//!    into one border cell would make it quadratic, and the leak guard
//!    stops such a run);
//! 5. `GATHER`: every carried array reordered through the permutation
//!    into its spare twin, which then takes the array's name (a double
//!    buffer: the old one becomes the spare).

use crate::pipeline::{PassPipeline, PassSource};
use crate::shader::{arrays_of, Binding, Elem};
use crate::{Gpu, GpuBuffers, GpuError};
use slosh_solver::neighbours::Grid;
use slosh_solver::plan::{Buffer, PassKind, Plan};
use std::collections::BTreeMap;

/// Items per block of the scan (64 threads of 8).
pub const BLOCK: usize = 512;
/// The permutation's array: `sort_perm[k]` = index before the sort of the
/// particle now at `k`.
pub const PERM: &str = "sort_perm";

/// Constants of every stage (each pipeline its own values).
#[derive(Debug, Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
struct Consts {
    len: u32,
    off: u32,
    soff: u32,
    top: u32,
    to_cells: u32,
    comps: u32,
    items: u32,
    pad: u32,
}

const CONSTS_WGSL: &str = "struct Consts { len: u32, off: u32, soff: u32, top: u32, \
to_cells: u32, comps: u32, items: u32, pad: u32 }";

/// One level of the scan: `len` items at word `off` of `sort_scan`, their
/// blocks' totals at `soff`.
#[derive(Debug, Clone, Copy)]
struct Level {
    len: usize,
    off: usize,
    soff: usize,
}

/// The scan's levels over `n` items, and the words of `sort_scan`.
fn levels(n: usize) -> (Vec<Level>, usize) {
    let mut v = Vec::new();
    let (mut len, mut off) = (n, 0);
    loop {
        let blocks = len.div_ceil(BLOCK);
        v.push(Level {
            len,
            off,
            soff: off + len,
        });
        off += len;
        if blocks <= 1 {
            return (v, off + 1);
        }
        len = blocks;
    }
}

fn arr(name: &str, elem: Elem, write: bool) -> Binding {
    Binding {
        name: name.into(),
        elem,
        comps: 1,
        write,
    }
}

/// The compiled sort for `n` particles on a grid.
pub struct GridSort {
    n: usize,
    n_cells: usize,
    scan_words: usize,
    keys: PassPipeline,
    up: Vec<(PassPipeline, usize)>,
    down: Vec<(PassPipeline, usize)>,
    place: PassPipeline,
    rank: PassPipeline,
    gather: BTreeMap<u32, PassPipeline>,
    carried: Vec<(String, u32)>,
    spare: BTreeMap<String, wgpu::Buffer>,
}

impl GridSort {
    /// Compile the stages for `n` particles on `grid`, reordering the
    /// buffers the plan's GridSort pass carries.
    pub fn new(gpu: &Gpu, plan: &Plan, grid: &Grid, n: usize) -> Result<GridSort, GpuError> {
        let spec = plan
            .pass(PassKind::GridSort)
            .ok_or_else(|| GpuError::Unsupported("the plan has no GridSort pass".into()))?;
        let n_cells = grid.n_cells();
        let (lv, scan_words) = levels(n_cells + 1);
        if scan_words > u32::MAX as usize || n > (u32::MAX / 16) as usize {
            return Err(GpuError::TooLarge(
                "grid sort: too many cells or particles".into(),
            ));
        }
        let make = |stage: &str, inputs: &[Buffer], extra: &[Binding], c: Consts| {
            PassPipeline::with_extra(
                gpu,
                &PassSource {
                    label: stage,
                    wgsl: include_str!("sort.wgsl"),
                    file: "sort.wgsl",
                    consts_wgsl: CONSTS_WGSL,
                    consts: bytemuck::bytes_of(&c),
                    inputs,
                    outputs: &[],
                    defines: &[stage],
                },
                extra,
            )
        };
        use Elem::{Atomic, U32};
        let keys = make(
            "KEYS",
            &[Buffer::Position],
            &[
                arr("sort_key", U32, true),
                arr("sort_slot", U32, true),
                arr("sort_scan", Atomic, true),
            ],
            Consts::default(),
        )?;
        let scan = [arr("sort_scan", U32, true), arr("cell_start", U32, true)];
        let top = lv.len() - 1;
        let mut up = Vec::new();
        let mut down = Vec::new();
        for (l, v) in lv.iter().enumerate() {
            let c = Consts {
                len: v.len as u32,
                off: v.off as u32,
                soff: v.soff as u32,
                top: (l == top) as u32,
                to_cells: (l == 0) as u32,
                ..Consts::default()
            };
            up.push((make("UP", &[], &scan[..1], c)?, v.len.div_ceil(BLOCK) * 64));
            // The top level is scanned whole by its UP; it needs a DOWN
            // only to land in cell_start.
            if l != top || l == 0 {
                down.push((make("DOWN", &[], &scan, c)?, v.len));
            }
        }
        down.reverse();
        let place = make(
            "PLACE",
            &[],
            &[
                arr("sort_key", U32, false),
                arr("sort_slot", U32, false),
                arr("cell_start", U32, false),
                arr("sort_tmp", U32, true),
            ],
            Consts::default(),
        )?;
        let rank = make(
            "RANK",
            &[],
            &[
                arr("sort_key", U32, false),
                arr("cell_start", U32, false),
                arr("sort_tmp", U32, false),
                arr(PERM, U32, true),
                arr("cell", U32, true),
            ],
            Consts::default(),
        )?;
        let mut carried = Vec::new();
        let mut gather = BTreeMap::new();
        for &b in spec.outputs.iter().filter(|&&b| b != Buffer::Cells) {
            for (name, _, comps) in arrays_of(b) {
                if let std::collections::btree_map::Entry::Vacant(e) = gather.entry(comps) {
                    let c = Consts {
                        comps,
                        items: (n as u32) * comps,
                        ..Consts::default()
                    };
                    let extra = [
                        arr(PERM, U32, false),
                        arr("gather_src", U32, false),
                        arr("gather_dst", U32, true),
                    ];
                    e.insert(make("GATHER", &[], &extra, c)?);
                }
                carried.push((name, comps));
            }
        }
        Ok(GridSort {
            n,
            n_cells,
            scan_words,
            keys,
            up,
            down,
            place,
            rank,
            gather,
            carried,
            spare: BTreeMap::new(),
        })
    }

    /// The arrays the sort reorders, with their words per particle.
    pub fn carried(&self) -> &[(String, u32)] {
        &self.carried
    }

    /// Create the sort's scratch arrays in `bufs` and size the cells.
    pub fn prepare(&self, gpu: &Gpu, bufs: &mut GpuBuffers) -> Result<(), GpuError> {
        let n = self.n;
        for (name, words) in [
            ("sort_key", n),
            ("sort_slot", n),
            ("sort_tmp", n),
            (PERM, n),
            ("cell", n),
            ("cell_start", self.n_cells + 1),
            ("sort_scan", self.scan_words),
        ] {
            let fits = bufs
                .array(name)
                .is_ok_and(|b| b.size() >= 4 * words.max(1) as u64);
            if !fits {
                bufs.put_words(gpu, name, &vec![0; words])?;
            }
        }
        Ok(())
    }

    /// Record the sort and the reorder (after [`Self::prepare`]); the
    /// carried arrays of `bufs` are swapped with their spares.
    pub fn record(
        &mut self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        env: &wgpu::Buffer,
        bufs: &mut GpuBuffers,
    ) -> Result<(), GpuError> {
        let n = self.n as u32;
        enc.clear_buffer(
            bufs.array("sort_scan")?,
            0,
            Some(4 * (self.n_cells as u64 + 1)),
        );
        self.keys.dispatch(gpu, enc, env, bufs, n)?;
        for (p, items) in &self.up {
            p.dispatch(gpu, enc, env, bufs, *items as u32)?;
        }
        for (p, items) in &self.down {
            p.dispatch(gpu, enc, env, bufs, *items as u32)?;
        }
        self.place.dispatch(gpu, enc, env, bufs, n)?;
        self.rank.dispatch(gpu, enc, env, bufs, n)?;
        for (name, comps) in &self.carried {
            let src = bufs.array(name)?;
            let fits = self.spare.get(name).is_some_and(|b| b.size() == src.size());
            if !fits {
                let b = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(name),
                    size: src.size(),
                    usage: src.usage(),
                    mapped_at_creation: false,
                });
                self.spare.insert(name.clone(), b);
            }
            let dst = self.spare.remove(name).expect("made above");
            let perm = bufs.array(PERM)?;
            self.gather[comps].dispatch_buffers(gpu, enc, env, &[perm, src, &dst], n * comps)?;
            if let Some(old) = bufs.replace(name, dst) {
                self.spare.insert(name.clone(), old);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scan_levels_cover_the_largest_grid() {
        let (lv, words) = levels(10);
        assert_eq!(lv.len(), 1);
        assert_eq!(words, 11);
        let (lv, _) = levels(BLOCK + 1);
        assert_eq!(lv.iter().map(|l| l.len).collect::<Vec<_>>(), [BLOCK + 1, 2]);
        let (lv, words) = levels(slosh_solver::neighbours::MAX_CELLS + 1);
        assert_eq!(lv.len(), 4);
        for w in lv.windows(2) {
            assert_eq!(w[1].off, w[0].soff);
            assert_eq!(w[1].len, w[0].len.div_ceil(BLOCK));
        }
        assert!(lv.last().unwrap().len <= BLOCK);
        assert_eq!(words, lv.last().unwrap().soff + 1);
    }
}
