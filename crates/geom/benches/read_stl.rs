//! Reading a 1,000,000-triangle binary STL (the benchmark target of the
//! readers: read + check well under 2 s on 2 cores).
//!
//! The file is a closed torus (1000 x 500 quads, 2 triangles each), written
//! once to a temporary directory; `read_stl` reads it into memory and
//! decodes the 50-byte records. A second measurement adds the welding and
//! topology check that follow a read in the mesh pipeline.

use std::hint::black_box;
use std::io::Write;
use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use slosh_geom::io::read_stl;

const NU: usize = 1000;
const NV: usize = 500;

fn torus_point(i: usize, j: usize) -> [f32; 3] {
    let (r_major, r_minor) = (1.0f64, 0.3f64);
    let u = (i % NU) as f64 / NU as f64 * std::f64::consts::TAU;
    let v = (j % NV) as f64 / NV as f64 * std::f64::consts::TAU;
    let w = r_major + r_minor * v.cos();
    [
        (w * u.cos()) as f32,
        (w * u.sin()) as f32,
        (r_minor * v.sin()) as f32,
    ]
}

fn write_torus(path: &Path) {
    let n = 2 * NU * NV;
    let mut buf = Vec::with_capacity(84 + 50 * n);
    buf.extend_from_slice(&[b' '; 80]);
    buf.extend_from_slice(&(n as u32).to_le_bytes());
    let mut facet = |a: [f32; 3], b: [f32; 3], c: [f32; 3]| {
        buf.extend_from_slice(&[0u8; 12]);
        for p in [a, b, c] {
            for x in p {
                buf.extend_from_slice(&x.to_le_bytes());
            }
        }
        buf.extend_from_slice(&[0, 0]);
    };
    for i in 0..NU {
        for j in 0..NV {
            let (p00, p10) = (torus_point(i, j), torus_point(i + 1, j));
            let (p01, p11) = (torus_point(i, j + 1), torus_point(i + 1, j + 1));
            facet(p00, p10, p11);
            facet(p00, p11, p01);
        }
    }
    std::fs::File::create(path)
        .unwrap()
        .write_all(&buf)
        .unwrap();
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("torus-1M.stl");
    write_torus(&path);
    let mut g = c.benchmark_group("read_stl");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("binary_1M_triangles", |b| {
        b.iter(|| black_box(read_stl(&path).unwrap()))
    });
    g.bench_function("binary_1M_read_weld_check", |b| {
        b.iter(|| {
            let mut m = read_stl(&path).unwrap();
            m.weld(0.0);
            black_box(m.check())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
