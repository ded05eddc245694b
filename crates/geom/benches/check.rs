//! Weld and check of a 1M-triangle STL-like soup (3M raw vertices).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use slosh_geom::Mesh;
use std::hint::black_box;

/// Torus (major radius 1, minor 0.3) on an `nu x nv` grid, as a triangle
/// soup: every triangle has its own three vertices, like a binary STL.
fn torus_soup(nu: usize, nv: usize) -> Mesh {
    let p = |i: usize, j: usize| {
        let u = 2.0 * std::f64::consts::PI * (i % nu) as f64 / nu as f64;
        let v = 2.0 * std::f64::consts::PI * (j % nv) as f64 / nv as f64;
        let r = 1.0 + 0.3 * v.cos();
        [r * u.cos(), r * u.sin(), 0.3 * v.sin()]
    };
    let mut m = Mesh {
        group_names: vec!["torus".into()],
        ..Default::default()
    };
    for i in 0..nu {
        for j in 0..nv {
            for tri in [
                [p(i, j), p(i + 1, j), p(i + 1, j + 1)],
                [p(i, j), p(i + 1, j + 1), p(i, j + 1)],
            ] {
                let b = m.vertices.len() as u32;
                m.vertices.extend_from_slice(&tri);
                m.triangles.push([b, b + 1, b + 2]);
            }
        }
    }
    m.group = vec![0; m.triangles.len()];
    m
}

fn bench(c: &mut Criterion) {
    let soup = torus_soup(1000, 500);
    assert_eq!(soup.len(), 1_000_000);
    let mut g = c.benchmark_group("mesh_1M_soup");
    g.sample_size(10);
    g.throughput(Throughput::Elements(soup.len() as u64));
    g.bench_function("weld", |b| {
        b.iter_batched(
            || soup.clone(),
            |mut m| black_box(m.weld(1e-9)),
            BatchSize::PerIteration,
        )
    });
    let mut welded = soup.clone();
    welded.weld(1e-9);
    assert_eq!(welded.vertices.len(), 500_000);
    g.bench_function("check", |b| b.iter(|| black_box(welded.check())));
    g.bench_function("weld_and_check", |b| {
        b.iter_batched(
            || soup.clone(),
            |mut m| {
                m.weld(1e-9);
                black_box(m.check())
            },
            BatchSize::PerIteration,
        )
    });
    g.bench_function("orient", |b| {
        b.iter_batched(
            || welded.clone(),
            |mut m| black_box(m.orient_outward().unwrap()),
            BatchSize::PerIteration,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
