//! Seeding speed: about 1M particles in an analytic tank (the seed's
//! cylinder, half full) and in a 100k-triangle mesh tank (a tessellated
//! sphere read from STL), whole `seed` and the lattice fill alone.
//! `SLOSH_BENCH_10M=1` adds 10M particles in the mesh tank.

use criterion::{criterion_group, criterion_main, Criterion};
use slosh_case::scene::{Fill, Resolution, Tank, Transform};
use slosh_case::Scene;
use slosh_geom::{Mesh, MeshSdf, Shape};
use slosh_seed::{lattice, Cut, Lattice, Search, WALL_MARGIN};
use std::path::Path;
use std::time::Duration;
/// A sphere of radius 0.5 m with about 100k triangles.
fn sphere_100k() -> Mesh {
    let s = Shape::Sphere { radius: 0.5 };
    // 0.24 t^2 per triangle on heads/spheres (0.6 t x 0.8 t cells).
    let t = (s.area() / (0.24 * 1.0e5)).sqrt();
    s.tessellate(t).unwrap()
}

fn still(tank: Tank, fill: Fill, dr: f64) -> Scene {
    let mut s = Scene::default_scene();
    s.tank = tank;
    s.fill = fill;
    s.motion = Default::default();
    s.resolution = Resolution {
        dr: Some(dr),
        particles_across_depth: None,
        memory_budget_mib: 32768.0,
        ..Resolution::default()
    };
    s
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("seed");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_secs(1));

    // Analytic: the seed's cylinder, half full, dr for ~1M particles.
    let analytic = {
        let mut s = Scene::default_scene();
        s.motion = Default::default();
        let v = std::f64::consts::PI * 0.175f64.powi(2) * 0.89 / 2.0;
        s.resolution = Resolution {
            dr: Some((v / 1.0e6).cbrt()),
            particles_across_depth: None,
            ..Resolution::default()
        };
        s
    };
    let (case, report) = slosh_seed::seed(&analytic, Path::new(".")).unwrap();
    eprintln!(
        "analytic: {} particles, {} elements, {} SDF queries",
        case.meta.n_fluid, case.meta.n_boundary, report.sdf_queries
    );
    g.bench_function("analytic_cylinder_1M_seed", |b| {
        b.iter(|| slosh_seed::seed(&analytic, Path::new(".")).unwrap())
    });
    let tank = slosh_seed::analytic_tank(&analytic.tank).unwrap();
    let dr = case.meta.dr;
    let lat = Lattice::over(&tank.bbox(), dr);
    let cut = Cut {
        margin: WALL_MARGIN * dr,
        level: 0.0,
        region: None,
    };
    g.bench_function("analytic_cylinder_1M_lattice", |b| {
        b.iter(|| lattice::fill(&tank, &lat, &cut, Search::Coarse))
    });

    // Mesh: 100k-triangle sphere from STL, filled to 99 %.
    let dir = tempfile::tempdir().unwrap();
    let mesh = sphere_100k();
    let path = dir.path().join("sphere.stl");
    slosh_geom::io::write_stl(&path, &mesh).unwrap();
    let vol = mesh.volume() * 0.99;
    let mesh_scene = |n: f64| {
        still(
            Tank::Mesh {
                path: path.clone(),
                units: Default::default(),
                transform: Transform::default(),
                orient: true,
                weld_tolerance: 1e-9,
            },
            Fill {
                fraction: Some(0.99),
                ..Fill::default()
            },
            (vol / n).cbrt(),
        )
    };
    let m1 = mesh_scene(1.0e6);
    let (case, report) = slosh_seed::seed(&m1, dir.path()).unwrap();
    eprintln!(
        "mesh: {} triangles, {} particles, {} elements, {} SDF queries, {:.2} s",
        mesh.len(),
        case.meta.n_fluid,
        case.meta.n_boundary,
        report.sdf_queries,
        report.seconds
    );
    g.bench_function("mesh_sphere_100k_tri_1M_seed", |b| {
        b.iter(|| slosh_seed::seed(&m1, dir.path()).unwrap())
    });
    let msdf = MeshSdf::new(&mesh).unwrap();
    let dr = case.meta.dr;
    let lat = Lattice::over(&mesh.bbox(), dr);
    let cut = Cut {
        margin: WALL_MARGIN * dr,
        level: case.meta.fill_level,
        region: None,
    };
    g.bench_function("mesh_sphere_100k_tri_1M_lattice", |b| {
        b.iter(|| lattice::fill(&msdf, &lat, &cut, Search::Coarse))
    });
    if std::env::var_os("SLOSH_BENCH_10M").is_some() {
        let m10 = mesh_scene(1.0e7);
        g.sample_size(10).measurement_time(Duration::from_secs(60));
        g.bench_function("mesh_sphere_100k_tri_10M_seed", |b| {
            b.iter(|| slosh_seed::seed(&m10, dir.path()).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
