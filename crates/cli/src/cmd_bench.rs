//! `slosh bench`: speed of the main kernels on this machine, with the
//! figures the project reports (points/s, particles/s, pair interactions/s,
//! particle-steps/s). Criterion benches in each crate measure the same
//! kernels with statistics; this command is the quick, self-contained view.

use anyhow::{Context, Result};
use clap::Args;
use slosh_geom::{Mesh, Sdf};
use std::time::Instant;

/// Arguments of `slosh bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Which benchmark: mesh, sdf, seed, step or all.
    #[arg(default_value = "all", value_parser = ["all", "mesh", "sdf", "seed", "step"])]
    pub which: String,
    /// Triangles of the generated mesh for `mesh`.
    #[arg(long, default_value_t = 1_000_000)]
    pub triangles: usize,
    /// Steps for `step`.
    #[arg(long, default_value_t = 20)]
    pub steps: u64,
    /// Particles across the depth of the seed's case for `step`.
    #[arg(long, default_value_t = 15.0)]
    pub particles_across_depth: f64,
    /// Backend of `step`: cpu, gpu, or both (the same case on each, one
    /// after the other, for a comparison in one run).
    #[arg(long, default_value = "cpu", value_parser = ["cpu", "gpu", "both"])]
    pub backend: String,
    /// GPU adapter whose name contains NAME, for `--backend gpu|both`.
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: BenchArgs) -> Result<()> {
    let mut figures = serde_json::Map::new();
    figures.insert("threads".into(), rayon::current_num_threads().into());
    let all = a.which == "all";
    if all || a.which == "mesh" {
        figures.insert("mesh".into(), bench_mesh(a.triangles)?);
    }
    if all || a.which == "sdf" {
        figures.insert("sdf".into(), bench_sdf()?);
    }
    if all || a.which == "seed" {
        figures.insert("seed".into(), bench_seed()?);
    }
    if all || a.which == "step" {
        let case = step_case(a.particles_across_depth)?;
        if a.backend != "gpu" {
            figures.insert("step".into(), bench_step(&case, a.steps)?);
        }
        if a.backend != "cpu" {
            figures.insert(
                "step_gpu".into(),
                bench_step_gpu(&case, a.steps, a.adapter.as_deref())?,
            );
        }
    }
    let v = serde_json::Value::Object(figures);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print_flat("", &v);
    }
    Ok(())
}

fn print_flat(prefix: &str, v: &serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                print_flat(&p, x);
            }
        }
        other => println!("{prefix:<40} {other}"),
    }
}

/// A closed, outward sphere of about `n` triangles (UV parametrisation with
/// poles), radius `r`.
fn sphere_mesh(n: usize, r: f64) -> Mesh {
    // Triangles of a UV sphere with `m` rings and `2m` sectors: 4 m (m - 1).
    let m = ((n as f64 / 4.0).sqrt().ceil() as usize).max(3);
    let sectors = 2 * m;
    let mut vertices = vec![[0.0, 0.0, r]];
    for i in 1..m {
        let th = std::f64::consts::PI * i as f64 / m as f64;
        for j in 0..sectors {
            let ph = 2.0 * std::f64::consts::PI * j as f64 / sectors as f64;
            vertices.push([
                r * th.sin() * ph.cos(),
                r * th.sin() * ph.sin(),
                r * th.cos(),
            ]);
        }
    }
    vertices.push([0.0, 0.0, -r]);
    let south = (vertices.len() - 1) as u32;
    let ring = |i: usize, j: usize| (1 + (i - 1) * sectors + j % sectors) as u32;
    let mut triangles = Vec::new();
    for j in 0..sectors {
        triangles.push([0, ring(1, j), ring(1, j + 1)]);
        triangles.push([south, ring(m - 1, j + 1), ring(m - 1, j)]);
    }
    for i in 1..m - 1 {
        for j in 0..sectors {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j),
                ring(i + 1, j + 1),
            );
            triangles.push([a, c, d]);
            triangles.push([a, d, b]);
        }
    }
    let group = vec![0; triangles.len()];
    Mesh {
        vertices,
        triangles,
        group,
        group_names: vec!["sphere".into()],
    }
}

fn secs(t: Instant) -> f64 {
    t.elapsed().as_secs_f64()
}

fn bench_mesh(n: usize) -> Result<serde_json::Value> {
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("sphere.stl");
    let mesh = sphere_mesh(n, 0.5);
    slosh_geom::io::write_stl(&path, &mesh)?;
    let t0 = Instant::now();
    let mut m = slosh_geom::io::read_stl(&path)?;
    let t_read = secs(t0);
    let t1 = Instant::now();
    m.weld(1e-9);
    let t_weld = secs(t1);
    let t2 = Instant::now();
    let report = m.check();
    let t_check = secs(t2);
    eprintln!(
        "mesh: {} triangles read {:.3} s, weld {:.3} s, check {:.3} s (closed {})",
        m.len(),
        t_read,
        t_weld,
        t_check,
        report.closed
    );
    Ok(serde_json::json!({
        "triangles": m.len(),
        "read_s": t_read, "weld_s": t_weld, "check_s": t_check,
        "read_weld_check_s": t_read + t_weld + t_check,
        "closed": report.closed,
    }))
}

/// Deterministic pseudo-random points in a box (xorshift), no extra crate.
fn random_points(n: usize, lo: [f64; 3], hi: [f64; 3], seed: u64) -> Vec<[f64; 3]> {
    let mut s = seed | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| std::array::from_fn(|k| lo[k] + (hi[k] - lo[k]) * next()))
        .collect()
}

fn bench_sdf() -> Result<serde_json::Value> {
    let mesh = sphere_mesh(100_000, 0.5);
    let t0 = Instant::now();
    let sdf = slosh_geom::MeshSdf::new(&mesh)?;
    let t_build = secs(t0);
    let pts = random_points(1_000_000, [-0.55; 3], [0.55; 3], 7);
    let t1 = Instant::now();
    let d = sdf.signed_distance_batch(&pts);
    let t_q = secs(t1);
    // Sign check against the sphere's own distance, away from the facets.
    let wrong = pts
        .iter()
        .zip(&d)
        .filter(|(p, &d)| {
            let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 0.5;
            r.abs() > 1e-3 && (r < 0.0) != (d < 0.0)
        })
        .count();
    let rate = pts.len() as f64 / t_q;
    eprintln!(
        "sdf: {} triangles, build {:.3} s, {} queries {:.3} s = {:.3e} points/s, wrong signs {}",
        mesh.len(),
        t_build,
        pts.len(),
        t_q,
        rate,
        wrong
    );
    Ok(serde_json::json!({
        "triangles": mesh.len(), "build_s": t_build, "points": pts.len(),
        "query_s": t_q, "points_per_s": rate, "wrong_signs": wrong,
    }))
}

fn bench_seed() -> Result<serde_json::Value> {
    use slosh_case::scene::{Fill, Resolution, Tank, Transform};
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("tank.stl");
    let mesh = sphere_mesh(100_000, 0.5);
    slosh_geom::io::write_stl(&path, &mesh)?;
    let mut out = serde_json::Map::new();
    for (label, target) in [("1M", 1.0e6), ("10M", 1.0e7)] {
        let mut scene = slosh_case::Scene::default_scene();
        scene.tank = Tank::Mesh {
            path: path.clone(),
            units: Default::default(),
            transform: Transform::default(),
            orient: true,
            weld_tolerance: 1e-9,
        };
        // Full sphere of volume 4/3 pi r^3 filled to 99 %: dr for `target` particles.
        let vol = 4.0 / 3.0 * std::f64::consts::PI * 0.125 * 0.99;
        let dr = (vol / target).cbrt();
        scene.fill = Fill {
            fraction: Some(0.99),
            ..Default::default()
        };
        scene.resolution = Resolution {
            dr: Some(dr),
            particles_across_depth: None,
            ..Default::default()
        };
        scene.resolution.memory_budget_mib = 16384.0;
        let t0 = Instant::now();
        let (case, _) = slosh_seed::seed(&scene, dir.path()).context("seeding the bench tank")?;
        let t = secs(t0);
        eprintln!(
            "seed {label}: {} particles, {} elements in {:.3} s",
            case.meta.n_fluid, case.meta.n_boundary, t
        );
        out.insert(
            label.into(),
            serde_json::json!({"particles": case.meta.n_fluid, "elements": case.meta.n_boundary, "seconds": t}),
        );
    }
    Ok(serde_json::Value::Object(out))
}

/// The seed's tank (the default scene) at `n_depth` particles across.
fn step_case(n_depth: f64) -> Result<slosh_case::Case> {
    let mut scene = slosh_case::Scene::default_scene();
    scene.resolution.particles_across_depth = Some(n_depth);
    scene.resolution.dr = None;
    Ok(slosh_seed::seed(&scene, std::path::Path::new("."))?.0)
}

/// The step on the GPU backend: particle-steps and pair interactions per
/// second over `steps` steps after one warm-up step (the pass times need
/// timestamp queries, not yet read).
fn bench_step_gpu(
    case: &slosh_case::Case,
    steps: u64,
    adapter: Option<&str>,
) -> Result<serde_json::Value> {
    use slosh_solver::Backend;
    let law = slosh_solver::motion::MotionLaw::from_scene(
        &case.meta.scene.motion,
        std::path::Path::new("."),
    )?;
    let t0 = Instant::now();
    let mut sim = slosh_gpu::GpuSimulation::new(case, adapter)?;
    let setup = secs(t0);
    let frame = |t: f64| law.frame(t);
    let info = sim.step(&frame)?;
    let t0 = Instant::now();
    let mut pairs = 0u64;
    for _ in 0..steps {
        pairs += sim.step(&frame)?.pairs;
    }
    let t = secs(t0);
    // The evaluation alone (geometry to momentum, and continuity), to
    // split the step's time: the rest is the time step, kick, drift, sort,
    // guards and the read-back.
    let frame_now = law.frame(sim.time());
    let t1 = Instant::now();
    for _ in 0..steps {
        sim.evaluate(&frame_now)?;
        sim.gpu().wait()?;
    }
    let t_eval = secs(t1);
    let mut per_pass: std::collections::BTreeMap<String, f64> = Default::default();
    let mut device_clock = false;
    for _ in 0..steps {
        let times = sim.evaluate_timed(&frame_now)?;
        device_clock = times.device_clock;
        for (kind, s) in times.passes {
            let name = kind.map_or("neighbour list".into(), |k| format!("{k:?}").to_lowercase());
            *per_pass.entry(name).or_default() += s / steps as f64;
        }
    }
    eprintln!(
        "step (gpu): pass times from the {} clock, neighbour list of {} entries per particle{}",
        if device_clock { "device's" } else { "host's" },
        sim.list_capacity(),
        if sim.list_capacity() == 0 {
            " (none: the sums walk the cells)"
        } else {
            ""
        }
    );
    for (name, s) in &per_pass {
        eprintln!("  {name:<16} {:8.2} ms per evaluation", 1e3 * s);
    }
    let n = case.meta.n_fluid as f64;
    let ps = n * steps as f64 / t;
    eprintln!(
        "step (gpu): the evaluation passes are {:.0} % of the step ({:.1} of {:.1} ms)",
        100.0 * t_eval / t,
        1e3 * t_eval / steps as f64,
        1e3 * t / steps as f64
    );
    eprintln!(
        "step (gpu, {}): {} particles, {} steps in {:.3} s: {:.3e} particle-steps/s, {:.3e} pair interactions/s (set-up {:.2} s, first dt {:.3e} s)",
        sim.device(),
        n,
        steps,
        t,
        ps,
        pairs as f64 / t,
        setup,
        info.dt
    );
    Ok(serde_json::json!({
        "device": sim.device(), "particles": n, "steps": steps, "seconds": t,
        "particle_steps_per_s": ps, "pair_interactions_per_s": pairs as f64 / t,
        "setup_seconds": setup, "evaluation_seconds": t_eval,
        "pass_seconds": per_pass, "pass_clock": if device_clock { "device" } else { "host" },
        "neighbour_list_capacity": sim.list_capacity(),
    }))
}

fn bench_step(case: &slosh_case::Case, steps: u64) -> Result<serde_json::Value> {
    let case = case.clone();
    let law = slosh_solver::motion::MotionLaw::from_scene(
        &case.meta.scene.motion,
        std::path::Path::new("."),
    )?;
    let mut sim = slosh_solver::sim::Simulation::new(&case)?;
    let frame = |t: f64| law.frame(t);
    // Warm up (first sort, allocation, caches).
    sim.step(&frame)?;
    let p0 = sim.pair_interactions();
    let times0 = sim.pass_times();
    let mut pass_pairs = 0u64;
    let t0 = Instant::now();
    for _ in 0..steps {
        // The neighbour counts of a step's evaluation are those every fluid
        // pass of the step visits (positions move only at the drift).
        sim.step(&frame)?;
        pass_pairs += sim.pairs_per_pass();
    }
    let t = secs(t0);
    let times1 = sim.pass_times();
    let pairs = (sim.pair_interactions() - p0) as f64;
    let n = sim.n_particles() as f64;
    let ps = n * steps as f64 / t;
    let bare = slosh_solver::bench::bare_kernel_pair_rate(&case, 5)?;
    eprintln!(
        "step: {} particles, {} elements, {} steps in {:.3} s: {:.3e} particle-steps/s, {:.3e} pair interactions/s; bare Wendland sum {:.3e} pairs/s",
        n,
        sim.n_elements(),
        steps,
        t,
        ps,
        pairs / t,
        bare
    );
    // Each pass: its share of the step, and for the fluid passes the pair
    // rate as a fraction of the bare Wendland sum.
    let d0 = serde_json::to_value(times0)?;
    let d1 = serde_json::to_value(times1)?;
    let fluid = ["renormalisation", "gradients", "interaction", "continuity"];
    let mut per_pass = serde_json::Map::new();
    if let (Some(a), Some(b)) = (d0.as_object(), d1.as_object()) {
        for (name, v1) in b {
            let dt = v1.as_f64().unwrap_or(0.0) - a[name].as_f64().unwrap_or(0.0);
            if dt <= 0.0 {
                continue;
            }
            let mut e = serde_json::json!({ "seconds": dt, "fraction_of_step": dt / t });
            if fluid.contains(&name.as_str()) {
                let rate = pass_pairs as f64 / dt;
                e["pairs_per_s"] = rate.into();
                e["fraction_of_bare"] = (rate / bare).into();
                eprintln!(
                    "  {name:<16} {:5.1} % of the step, {:.3e} pairs/s = {:.2} of the bare sum",
                    100.0 * dt / t,
                    rate,
                    rate / bare
                );
            } else {
                eprintln!("  {name:<16} {:5.1} % of the step", 100.0 * dt / t);
            }
            per_pass.insert(name.clone(), e);
        }
    }
    Ok(serde_json::json!({
        "particles": n, "elements": sim.n_elements(), "steps": steps, "seconds": t,
        "particle_steps_per_s": ps, "pair_interactions_per_s": pairs / t,
        "bare_kernel_pairs_per_s": bare, "passes": per_pass,
    }))
}
