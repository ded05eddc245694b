//! Step throughput on a ~34,000-particle box (15 particles across the
//! depth, h/dr = 2): the full scheme, and a bare Wendland neighbour sum
//! (W and grad W only) over the same cell-sorted particles as the
//! practical ceiling of a fluid pass.

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use criterion::{criterion_group, criterion_main, Criterion};
use rayon::prelude::*;
use slosh_solver::kernel::Kernel;
use slosh_solver::neighbours::{permute, CellSort, Grid};
use slosh_solver::{FrameState, Simulation};

fn case() -> slosh_case::Case {
    let depth = 0.175;
    let mut s = BoxSpec::new([0.89, 0.35, 0.35], depth / 15.0, depth);
    // A small fixed step keeps the benchmark away from any guard.
    s.extra_toml = "[time]\nfixed_dt = 1e-5".into();
    box_case(&s)
}

fn bench(c: &mut Criterion) {
    let case = case();
    let n = case.fluid.position.len();
    let frame = |t: f64| FrameState::at_rest(t);
    let mut sim = Simulation::new(&case).unwrap();
    sim.step(&frame).unwrap();
    let pairs0 = sim.pair_interactions();
    sim.step(&frame).unwrap();
    let pairs_per_step = sim.pair_interactions() - pairs0;
    eprintln!(
        "{n} particles, {} elements, {pairs_per_step} fluid pair evaluations per step",
        sim.n_elements()
    );
    let mut g = c.benchmark_group("step");
    g.sample_size(10);
    g.bench_function("full_scheme", |b| b.iter(|| sim.step(&frame).unwrap()));
    let h = case.meta.h;
    let grid = Grid::new(case.meta.tank_min, case.meta.tank_max, h).unwrap();
    let k = Kernel::new(h);
    let mut pos = case.fluid.position.clone();
    let mut cs = CellSort::new(&grid, n);
    cs.sort(&grid, &pos);
    let mut scratch = Vec::new();
    permute(&mut pos, &mut scratch, &cs.perm);
    let mut out = vec![[0f32; 4]; n];
    g.bench_function("bare_wendland_sum", |b| {
        b.iter(|| {
            out.par_iter_mut().enumerate().for_each(|(i, o)| {
                let xi = pos[i];
                let mut acc = [0f32; 4];
                grid.for_ranges(cs.cell[i], &cs.start, |s, e| {
                    for x in &pos[s..e] {
                        let r = [x[0] - xi[0], x[1] - xi[1], x[2] - xi[2]];
                        let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                        if r2 >= k.support2 {
                            continue;
                        }
                        let (w, f) = k.w_f(r2.sqrt());
                        acc[0] += w;
                        acc[1] += f * r[0];
                        acc[2] += f * r[1];
                        acc[3] += f * r[2];
                    }
                });
                *o = acc;
            })
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
