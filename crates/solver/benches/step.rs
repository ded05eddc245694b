//! Step throughput on a ~34,000-particle box (15 particles across the
//! depth, h/dr = 2): the full scheme, and a bare Wendland neighbour sum
//! (W and grad W only) over the same cell-sorted particles as the
//! practical ceiling of a fluid pass.

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use criterion::{criterion_group, criterion_main, Criterion};
use slosh_solver::bench::SortedParticles;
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
    let sp = SortedParticles::new(&case).unwrap();
    let mut out = vec![[0f32; 4]; n];
    g.bench_function("bare_wendland_sum", |b| b.iter(|| sp.bare_sum(&mut out)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
