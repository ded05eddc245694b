//! Signed-distance queries against ~100k-triangle closed meshes, for points
//! uniform in the bounding box.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use slosh_geom::{Mesh, MeshSdf, Sdf};
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;
use common::torus;

/// Closed UV sphere of radius 1 with `nu` longitudes and `nv` latitudes.
fn uv_sphere(nu: usize, nv: usize) -> Mesh {
    let mut m = Mesh {
        group_names: vec!["sphere".into()],
        ..Default::default()
    };
    m.vertices.push([0.0, 0.0, -1.0]);
    for j in 1..nv {
        let th = std::f64::consts::PI * j as f64 / nv as f64;
        for i in 0..nu {
            let ph = 2.0 * std::f64::consts::PI * i as f64 / nu as f64;
            m.vertices
                .push([th.sin() * ph.cos(), th.sin() * ph.sin(), -th.cos()]);
        }
    }
    m.vertices.push([0.0, 0.0, 1.0]);
    let ring = |j: usize, i: usize| (1 + (j - 1) * nu + i % nu) as u32;
    let top = (m.vertices.len() - 1) as u32;
    for i in 0..nu {
        m.triangles.push([0, ring(1, i + 1), ring(1, i)]);
        m.triangles
            .push([top, ring(nv - 1, i), ring(nv - 1, i + 1)]);
    }
    for j in 1..nv - 1 {
        for i in 0..nu {
            m.triangles
                .push([ring(j, i), ring(j, i + 1), ring(j + 1, i + 1)]);
            m.triangles
                .push([ring(j, i), ring(j + 1, i + 1), ring(j + 1, i)]);
        }
    }
    m.group = vec![0; m.triangles.len()];
    m
}

/// `n` points uniform in the bounding box of `m` (splitmix64).
fn points(m: &Mesh, n: usize) -> Vec<[f64; 3]> {
    let bb = m.bbox();
    let mut s = 42u64;
    let mut next = || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| [0, 1, 2].map(|k| bb.min[k] + (bb.max[k] - bb.min[k]) * next()))
        .collect()
}

fn bench(c: &mut Criterion) {
    let meshes = [
        ("torus_100k", torus(400, 125)),
        ("sphere_100k", uv_sphere(250, 201)),
    ];
    for (name, m) in &meshes {
        assert!(m.check().outward);
        let sdf = MeshSdf::new(m).unwrap();
        let pts = points(m, 200_000);
        let mut g = c.benchmark_group(format!("sdf_{name}_{}tri", m.len()));
        g.sample_size(10);
        g.throughput(Throughput::Elements(pts.len() as u64));
        g.bench_function("signed_distance_batch", |b| {
            b.iter(|| black_box(sdf.signed_distance_batch(&pts)))
        });
        g.finish();
        let mut g = c.benchmark_group(format!("sdf_build_{name}"));
        g.sample_size(10);
        g.bench_function("new", |b| b.iter(|| black_box(MeshSdf::new(m).unwrap())));
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
