//! Parity of the grid sort on the device with the CPU's stable counting
//! sort and the GridSort pass's reorder, bit for bit: on the seeded
//! cylinder after a drift (before the CPU's sort), on the same state
//! scrambled (with a NaN and a far-away particle), and on a fine grid
//! (three levels of the scan). See `common/mod.rs` for the skip rule.

mod common;
use common::*;
use slosh_gpu::pipeline::{env_buffer, EnvUniform};
use slosh_gpu::sort::{GridSort, PERM};
use slosh_gpu::{Gpu, GpuBuffers};
use slosh_solver::neighbours::{permute, CellSort, Grid};
use slosh_solver::plan::{Buffer, PassKind};
use slosh_solver::store::{Data, Store};
use slosh_solver::Simulation;

fn submit(gpu: &Gpu, f: impl FnOnce(&mut wgpu::CommandEncoder)) {
    let mut enc = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    f(&mut enc);
    gpu.queue.submit([enc.finish()]);
}

/// The 4-byte words of a buffer, for bitwise comparison.
fn words(d: &Data) -> Vec<u32> {
    match d {
        Data::F32(v) => v.iter().map(|x| x.to_bits()).collect(),
        Data::U32(v) => v.clone(),
        Data::V3(v) => v.iter().flatten().map(|x| x.to_bits()).collect(),
        Data::Sym(v) => v.iter().flatten().map(|x| x.to_bits()).collect(),
        Data::Image(v) => v.iter().flatten().map(|x| x.to_bits()).collect(),
        other => panic!("no words for {other:?}"),
    }
}

/// Reorder every carried buffer of `store` by `perm`.
fn shuffle(sim: &Simulation, store: &mut Store, perm: &[u32]) {
    for &b in &sim.plan().pass(PassKind::GridSort).unwrap().outputs {
        match store.get_mut_data(b).unwrap() {
            Data::F32(v) => permute(v, &mut Vec::new(), perm),
            Data::U32(v) => permute(v, &mut Vec::new(), perm),
            Data::V3(v) => permute(v, &mut Vec::new(), perm),
            Data::Sym(v) => permute(v, &mut Vec::new(), perm),
            Data::Image(v) => permute(v, &mut Vec::new(), perm),
            Data::Cells(_) => {}
            other => panic!("{other:?}"),
        }
    }
}

/// The device sort of `store` on `grid` against `CellSort`, bit for bit.
fn check_sort(gpu: &Gpu, sim: &mut Simulation, store: &Store, grid: &Grid, reorder: bool) {
    let n = sim.n_particles();
    let mut cs = CellSort::new(grid, n);
    cs.sort(grid, store.get(Buffer::Position).unwrap());
    let moved = cs
        .perm
        .iter()
        .enumerate()
        .filter(|(k, &i)| *k != i as usize)
        .count();
    let mut sort = GridSort::new(gpu, sim.plan(), grid, n).unwrap();
    let spec = sim.plan().pass(PassKind::GridSort).unwrap();
    let mut bufs = GpuBuffers::upload(gpu, &store.subset(&spec.buffers())).unwrap();
    sort.prepare(gpu, &mut bufs).unwrap();
    let e = EnvUniform::new(sim.params(), grid, &sim.frame_acc(), n, sim.n_elements());
    let env = env_buffer(gpu, &e);
    submit(gpu, |enc| sort.record(gpu, enc, &env, &mut bufs).unwrap());
    let read = |name: &str, len: usize| bufs.read_words(gpu, name, len).unwrap();
    assert_eq!(read("cell", n), cs.cell, "cell");
    assert_eq!(
        read("cell_start", grid.n_cells() + 1),
        cs.start,
        "cell_start"
    );
    assert_eq!(read(PERM, n), cs.perm, "permutation");
    eprintln!(
        "sort on {} cells: cell, cell_start, permutation equal ({moved} of {n} particles move)",
        grid.n_cells()
    );
    assert!(moved > 0, "a sort that moves nothing tests little");
    if !reorder {
        return;
    }
    let mut reference = store.clone();
    sim.run_pass_on(PassKind::GridSort, &mut reference).unwrap();
    assert_eq!(reference.cells().unwrap().perm, cs.perm);
    let outputs = sim.plan().pass(PassKind::GridSort).unwrap().outputs.clone();
    for b in outputs.into_iter().filter(|&b| b != Buffer::Cells) {
        let got = bufs.read(gpu, b, n).unwrap();
        assert_eq!(words(&got), words(reference.data(b).unwrap()), "{b:?}");
        eprintln!("sort {b:?}: reordered bit for bit");
    }
}

#[test]
fn grid_sort_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(&seeded_cylinder());
    // One more step on a copy, up to the sort: the drifted, unsorted state.
    let mut store = sim.store().clone();
    for kind in sim.plan().passes.iter().map(|s| s.kind).collect::<Vec<_>>() {
        if kind == PassKind::GridSort {
            break;
        }
        sim.run_pass_on(kind, &mut store).unwrap();
    }
    let grid = *sim.grid();
    check_sort(&gpu, &mut sim, &store, &grid, true);
    // Scrambled order (stability within well-filled cells), a NaN and a
    // particle far outside (the clamping of cell_of).
    let n = sim.n_particles();
    let mut perm: Vec<u32> = (0..n as u32).collect();
    let mut s = 12345u64;
    for k in (1..n).rev() {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        perm.swap(k, (s >> 33) as usize % (k + 1));
    }
    shuffle(&sim, &mut store, &perm);
    let pos = store.get_mut::<[f32; 3]>(Buffer::Position).unwrap();
    pos[5] = [f32::NAN, 0.1, 0.1];
    pos[7] = [1e6, -1e6, f32::INFINITY];
    check_sort(&gpu, &mut sim, &store, &grid, true);
    // A fine grid: three levels of the scan.
    let p = sim.params().clone();
    let mut h = p.h;
    let fine = loop {
        h *= 0.8;
        let g = Grid::new(p.tank_min, p.tank_max, h).unwrap();
        if g.n_cells() > 300_000 {
            break g;
        }
    };
    check_sort(&gpu, &mut sim, &store, &fine, false);
}
