//! Writing and reading a case file and a snapshot of 1,000,000 particles
//! (about 28 MB of NPZ, 41 MB of VTU), to and from a temporary directory.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use slosh_case::npz::{NpzReader, NpzWriter};
use slosh_case::vtu::{write_points_vtu, VtuField};
use std::hint::black_box;

const N: usize = 1_000_000;

fn points() -> Vec<[f32; 3]> {
    (0..N)
        .map(|i| {
            [
                (i % 100) as f32 * 0.01,
                ((i / 100) % 100) as f32 * 0.01,
                (i / 10_000) as f32 * 0.01,
            ]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let pos = points();
    let vel: Vec<[f32; 3]> = pos.iter().map(|p| [p[1], -p[0], 0.0]).collect();
    let rho: Vec<f32> = (0..N).map(|i| 1000.0 + (i % 7) as f32).collect();
    let mass = vec![1e-3f32; N];

    let npz = dir.path().join("case.npz");
    let bytes = (N * (12 + 12 + 4 + 4)) as u64;
    let mut g = c.benchmark_group("npz");
    g.sample_size(10);
    g.throughput(Throughput::Bytes(bytes));
    g.bench_function("write 1M particles", |b| {
        b.iter(|| {
            let mut w = NpzWriter::create(&npz).unwrap();
            w.add_vec3_f32("fluid_position", &pos).unwrap();
            w.add_vec3_f32("fluid_velocity", &vel).unwrap();
            w.add_f32("fluid_density", &[N], &rho).unwrap();
            w.add_f32("fluid_mass", &[N], &mass).unwrap();
            w.finish().unwrap();
        })
    });
    g.bench_function("read 1M particles (CRC checked)", |b| {
        b.iter(|| {
            let r = NpzReader::open(&npz).unwrap();
            black_box(r.read_vec3_f32("fluid_position", Some(N)).unwrap());
            black_box(r.read_vec3_f32("fluid_velocity", Some(N)).unwrap());
            black_box(r.read_1d::<f32>("fluid_density", Some(N)).unwrap());
            black_box(r.read_1d::<f32>("fluid_mass", Some(N)).unwrap());
        })
    });
    g.finish();

    let vtu = dir.path().join("snap.vtu");
    let mut g = c.benchmark_group("vtu");
    g.sample_size(10);
    g.throughput(Throughput::Bytes(bytes + (N * 17) as u64));
    g.bench_function("write 1M points, velocity + density + mass", |b| {
        b.iter(|| {
            write_points_vtu(
                &vtu,
                &pos,
                &[
                    VtuField::Vector("velocity", &vel),
                    VtuField::Scalar("density", &rho),
                    VtuField::Scalar("mass", &mass),
                ],
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
