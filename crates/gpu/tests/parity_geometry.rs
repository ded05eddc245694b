//! Parity of the geometry pass with the CPU backend on the seeded cylinder,
//! with the default physics (shifting and free-surface detection on) and
//! with both off (see `common/mod.rs` for the norm and the skip rule).
//!
//! The CPU evaluates the Shepard term in f64, the device in f32. The
//! outputs and parts of outputs that do not use the Shepard term (the wall
//! gradient, the shifting completion, the wall moment and the off-diagonal
//! of the image's `A`) are held to 1e-5 like every pass. `gamma`, the
//! image's diagonal (which adds the wetted volume `-sum wet t`) and its `C`
//! (which carries `-wet t n (x) n`) are held to [`TOL_SHEPARD`] of the
//! CPU's f64, and `gamma` also to [`TOL_F32`] of the same f32 form
//! evaluated on the host (`slosh_solver::walls::shepard_term_fast::<f32>`),
//! which separates the port from the precision.

mod common;
use common::*;
use slosh_solver::params::GAMMA_FLOOR;
use slosh_solver::plan::{Buffer, PassKind};
use slosh_solver::store::{Data, Store};
use slosh_solver::walls::shepard_term_fast;
use slosh_solver::Simulation;

/// f32 Shepard terms against the CPU's f64. gamma is 1 plus the terms of
/// the elements in reach (at most [`MAX_IN_REACH`] here), each within
/// [`TERM_F32`] of its f64 value, summed in f32 next to 1, where each
/// addition rounds by at most 6e-8. If every one of those errors went the
/// same way the sum would be off by 80 x 2.1e-7 = 1.7e-5; 2e-5 covers that
/// bound, so no
/// driver with WGSL's few-ulp arithmetic fails the test by rounding. The
/// errors have random signs: measured on the seeded cylinder, 7e-7 at
/// the worst particle (so 1e-5 holds in practice with a margin of 14). A
/// wrong sign or a dropped term moves gamma by 1e-3 or more. The image's
/// diagonal adds the wetted volume `-sum wet t` and its `C` the terms
/// `-wet t n (x) n`: the same bound.
const TOL_SHEPARD: f64 = 2e-5;

/// The f32 form's error on one element's term (host, all particle-element
/// pairs of the seeded cylinder; measured 1.2e-7; checked).
const TERM_F32: f64 = 1.5e-7;

/// Elements in reach of one particle on the seeded cylinder (the bound of
/// [`TOL_SHEPARD`] assumes no more; checked).
const MAX_IN_REACH: usize = 80;

/// The device's f32 Shepard factor against the host's f32 form, same
/// order of operations: only the device's `atan2` (2 ulp), `sqrt` and
/// division (WGSL allows a few ulps) differ. Measured 6e-7 (5 ulps of 1).
const TOL_F32: f64 = 2e-6;

fn flat(d: &Data) -> Vec<f32> {
    match d {
        Data::F32(v) => v.clone(),
        Data::V3(v) => v.iter().flatten().copied().collect(),
        Data::Sym(v) => v.iter().flatten().copied().collect(),
        Data::Image(v) => v.iter().flatten().copied().collect(),
        other => panic!("no comparison for {other:?}"),
    }
}

/// `rel_error` over the components `comps` (of `width` per item) only.
fn rel_error_of(got: &Data, want: &Data, width: usize, comps: &[usize]) -> (f64, usize) {
    let (g, w) = (flat(got), flat(want));
    assert_eq!(g.len(), w.len());
    let pick = |k: usize| comps.contains(&(k % width));
    let scale = w
        .iter()
        .enumerate()
        .filter(|(k, _)| pick(*k))
        .fold(0.0f64, |m, (_, x)| m.max(x.abs() as f64))
        .max(1e-30);
    let (mut worst, mut at) = (0.0f64, 0);
    for (k, (a, b)) in g.iter().zip(&w).enumerate() {
        let d = (*a as f64 - *b as f64).abs();
        if pick(k) && d > worst {
            (worst, at) = (d, k / width);
        }
    }
    (worst / scale, at)
}

/// The CPU pass's outputs and the device's, from the same inputs.
fn run_both(gpu: &slosh_gpu::Gpu, sim: &mut Simulation) -> (Store, Vec<(Buffer, Data)>) {
    let kind = PassKind::Geometry;
    let store = sim.store().clone();
    let (bufs, reference) = run_pair(
        gpu,
        sim,
        &store,
        kind,
        slosh_gpu::passes::geometry::pass(sim.params()),
    );
    let spec = sim.plan().pass(kind).unwrap().clone();
    let n = sim.n_particles();
    let got = spec
        .outputs
        .iter()
        .map(|b| (*b, bufs.read(gpu, *b, n).unwrap()))
        .collect();
    (reference, got)
}

/// What the host's f32 form says.
struct Host {
    /// gamma of every particle, `shepard_term_fast::<f32>` in the CPU
    /// loop's order.
    gamma: Vec<f32>,
    /// Most elements in reach of one particle.
    max_in_reach: usize,
    /// The largest difference of one element's f32 and f64 term over all
    /// particle-element pairs: (difference, particle, distance / h,
    /// offset from the element's plane / h).
    worst_term: (f64, usize, f64, f64),
    /// The same for the pairs of the particle `worst`.
    worst_term_at: (f64, usize, f64, f64),
}

fn host_f32(sim: &Simulation, worst: usize) -> Host {
    let s = sim.store();
    let w = s.walls().unwrap();
    let cells = s.cells().unwrap();
    let pos = s.get::<[f32; 3]>(Buffer::Position).unwrap();
    let grid = sim.grid();
    let k = slosh_solver::kernel::Kernel::new(sim.params().h);
    let h = k.h;
    let d64 = |v: [f32; 3]| v.map(|x| x as f64);
    let mut host = Host {
        gamma: Vec::with_capacity(pos.len()),
        max_in_reach: 0,
        worst_term: (0.0, 0, 0.0, 0.0),
        worst_term_at: (0.0, worst, 0.0, 0.0),
    };
    for (i, &x) in pos.iter().enumerate() {
        let mut g = 1.0f32;
        let mut count = 0;
        grid.for_ranges(cells.cell[i], &w.start, |a, b| {
            for e in a..b {
                let c = w.centroid[e];
                let r = [c[0] - x[0], c[1] - x[1], c[2] - x[2]];
                let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                if r2 < k.support2 {
                    let (n, t, s) = (w.normal[e], w.tangent[e], w.area[e]);
                    let t32 = shepard_term_fast(x, c, n, t, s, h);
                    g += t32;
                    count += 1;
                    let t64 = shepard_term_fast(d64(x), d64(c), d64(n), d64(t), s as f64, h as f64);
                    let d = (t32 as f64 - t64).abs();
                    let rn = r[0] * n[0] + r[1] * n[1] + r[2] * n[2];
                    let at = (d, i, (r2.sqrt() / h) as f64, (rn / h) as f64);
                    if d > host.worst_term.0 {
                        host.worst_term = at;
                    }
                    if i == worst && d > host.worst_term_at.0 {
                        host.worst_term_at = at;
                    }
                }
            }
        });
        host.max_in_reach = host.max_in_reach.max(count);
        host.gamma.push(g.max(GAMMA_FLOOR));
    }
    host
}

fn check(sim: &mut Simulation, label: &str) {
    let Some(gpu) = gpu() else { return };
    let (reference, got) = run_both(&gpu, sim);
    let p = sim.params().clone();
    let mut seen = Vec::new();
    for (b, d) in &got {
        let want = reference.data(*b).unwrap();
        seen.push(*b);
        match b {
            Buffer::WallImage => {
                let parts: [(&str, &[usize], f64); 3] = [
                    ("A off-diagonal", &[3, 4, 5], 1e-5),
                    ("A diagonal", &[0, 1, 2], TOL_SHEPARD),
                    ("C", &[6, 7, 8, 9, 10, 11, 12, 13, 14], TOL_SHEPARD),
                ];
                for (name, comps, tol) in parts {
                    let (err, at) = rel_error_of(d, want, 15, comps);
                    eprintln!("{label}: WallImage {name}: relative error {err:.2e} (particle {at}), tolerance {tol:.0e}");
                    assert!(err < tol, "{label}: WallImage {name}: {err:.2e}");
                }
            }
            Buffer::Gamma => {
                let (err, at) = rel_error_of(d, want, 1, &[0]);
                let g = flat(d);
                let c = flat(want);
                let x = reference.get::<[f32; 3]>(Buffer::Position).unwrap()[at];
                eprintln!(
                    "{label}: Gamma: relative error {err:.2e}, tolerance {TOL_SHEPARD:.0e}; worst particle {at} at {x:?}: device {} CPU f64 {}",
                    g[at], c[at]
                );
                assert!(err < TOL_SHEPARD, "{label}: Gamma: {err:.2e}");
                let host = host_f32(sim, at);
                let (dt, _, dist, rn) = host.worst_term_at;
                eprintln!(
                    "{label}: Gamma: host f32 form at the worst particle {}; its largest single-term f32 error {dt:.2e} (element at {dist:.3} h, {rn:.3} h off its plane)",
                    host.gamma[at]
                );
                let (dt, pi, dist, rn) = host.worst_term;
                eprintln!(
                    "{label}: Gamma: largest single-term f32 error of all pairs {dt:.2e} (particle {pi}, element at {dist:.3} h, {rn:.3} h off its plane); at most {} elements in reach",
                    host.max_in_reach
                );
                assert!(host.max_in_reach <= MAX_IN_REACH);
                assert!(dt < TERM_F32, "{label}: a term's f32 error {dt:.2e}");
                let hf = Data::F32(host.gamma);
                let e_host = rel_error(d, &hf);
                let e_form = rel_error(&hf, want);
                eprintln!(
                    "{label}: Gamma: device vs host f32 form {e_host:.2e} (tolerance {TOL_F32:.0e}); host f32 form vs CPU f64 {e_form:.2e}"
                );
                assert!(e_host < TOL_F32, "{label}: Gamma vs host f32: {e_host:.2e}");
            }
            _ => {
                let err = rel_error(d, want);
                eprintln!("{label}: {b:?}: relative error {err:.2e}, tolerance 1e-5");
                assert!(err < 1e-5, "{label}: {b:?}: {err:.2e}");
            }
        }
    }
    // Every output the switches call for was compared.
    let mut expect = vec![Buffer::WallGradient, Buffer::WallImage];
    if p.shifting {
        expect.push(Buffer::ShiftWall);
    }
    if p.free_surface {
        expect.extend([Buffer::Gamma, Buffer::WallMoment]);
    }
    for b in expect {
        assert!(seen.contains(&b), "{label}: {b:?} not compared");
    }
}

#[test]
fn geometry_matches_the_cpu_with_shifting_and_free_surface() {
    let mut sim = stepped(&seeded_cylinder());
    assert!(sim.params().shifting && sim.params().free_surface);
    check(&mut sim, "default");
}

#[test]
fn geometry_matches_the_cpu_without_shifting_or_free_surface() {
    let mut scene = slosh_case::Scene::default_scene();
    scene.physics.shifting = false;
    scene.physics.free_surface = slosh_case::scene::Switch::Off;
    let case = slosh_seed::seed(&scene, std::path::Path::new("."))
        .expect("the scene seeds")
        .0;
    let mut sim = stepped(&case);
    assert!(!sim.params().shifting && !sim.params().free_surface);
    assert!(!sim.plan().has_buffer(Buffer::Gamma));
    check(&mut sim, "no shifting, no free surface");
}
