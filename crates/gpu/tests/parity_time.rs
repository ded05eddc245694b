//! Parity over time with the CPU backend, on the solver's own validation
//! boxes (built by `slosh-solver`'s test helpers): the still box over
//! 10 sqrt(H/g), whose wall loads must agree to 0.1 %, and the sloshing
//! box released tilted, whose first-mode frequency (fitted to the
//! horizontal wall force) must agree to 0.5 %. The backends differ by
//! f32 rounding in a few passes (the Shepard factor, the eigenvalue of
//! the free-surface test; see the pass-by-pass tests), which an
//! acoustic or sloshing mode then carries; the tolerances are the ones
//! the GPU must meet, well above that rounding.

mod common;
#[path = "../../solver/tests/common/mod.rs"]
mod solver_common;
use common::gpu;
use slosh_gpu::GpuSimulation;
use slosh_solver::signal::fitted_omega;
use slosh_solver::{Backend, FrameState, Simulation};
use solver_common::*;

/// Run `sim` to `t_end`, sampling (t, wall force) after every step.
fn force_history<B: Backend>(
    sim: &mut B,
    frame: &dyn Fn(f64) -> FrameState,
    t_end: f64,
) -> Vec<(f64, [f64; 3])> {
    let mut v = Vec::new();
    while sim.time() < t_end {
        sim.step(frame).unwrap();
        v.push((sim.time(), sim.loads().force));
    }
    v
}

/// The relative differences of the mean vertical wall force over the
/// second half and of the final one, GPU `b` against CPU `a`, with the
/// two means (GPU, CPU).
fn compare_fz(a: &[(f64, [f64; 3])], b: &[(f64, [f64; 3])], t_end: f64) -> (f64, f64, f64, f64) {
    let (fc, fg) = (mean_after(a, 0.5 * t_end, 2), mean_after(b, 0.5 * t_end, 2));
    let (lc, lg) = (a.last().unwrap().1[2], b.last().unwrap().1[2]);
    (
        (fg - fc).abs() / fc.abs(),
        (lg - lc).abs() / lc.abs(),
        fg,
        fc,
    )
}

/// Mean of component `k` over the samples with `t >= t0`.
fn mean_after(v: &[(f64, [f64; 3])], t0: f64, k: usize) -> f64 {
    let s: Vec<f64> = v.iter().filter(|x| x.0 >= t0).map(|x| x.1[k]).collect();
    s.iter().sum::<f64>() / s.len() as f64
}

#[test]
fn still_box_loads_match_the_cpu_over_ten_free_fall_times() {
    let Some(gpu) = gpu() else { return };
    // 8 across, as the solver's coarse still-box test.
    let h_fill = 0.1;
    let mut spec = BoxSpec::new([0.15, 0.05, 0.2], h_fill / 8.0, h_fill);
    spec.extra_toml = "[physics]\nalpha = 0.05\nshifting = false".into();
    let case = box_case(&spec);
    let t_end = 10.0 * (h_fill / 9.81f64).sqrt();
    let rest = |t: f64| FrameState::at_rest(t);
    let mut cpu = Simulation::new(&case).unwrap();
    let mut dev = GpuSimulation::on(Simulation::new(&case).unwrap(), gpu).unwrap();
    let a = force_history(&mut cpu, &rest, t_end);
    let b = force_history(&mut dev, &rest, t_end);
    let weight = 9.81 * case.fluid.mass.iter().map(|&m| m as f64).sum::<f64>();
    let (mean_err, end_err, fg, fc) = compare_fz(&a, &b, t_end);
    eprintln!(
        "still box, {} particles, {} / {} steps to {t_end:.3} s: mean wall Fz over the second half {fg:.5} N (GPU) against {fc:.5} N (CPU), {:.2e} apart; at the end {:.2e} apart; weight {weight:.5} N",
        case.meta.n_fluid,
        b.len(),
        a.len(),
        mean_err,
        end_err
    );
    assert!(mean_err < 1e-3, "mean wall Fz differs by {mean_err:.2e}");
    assert!(end_err < 1e-3, "final wall Fz differs by {end_err:.2e}");
}

#[test]
fn sloshing_box_frequency_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    // The solver's coarse sloshing case: L = 0.2 m, d = 0.1 m, 8 across,
    // gravity tilted 3 degrees, 2.5 periods of the first mode.
    let (l, d, g) = (0.2, 0.1, 9.81);
    let mut spec = BoxSpec::new([l, 0.05, 0.2], 0.0125, d);
    spec.extra_toml = "[physics]\nalpha = 0.05\nshifting = false".into();
    let case = box_case(&spec);
    let frame = tilted_frame(3f64.to_radians());
    let k = std::f64::consts::PI / l;
    let omega = (g * k * (k * d).tanh()).sqrt();
    let t_end = 2.5 * 2.0 * std::f64::consts::PI / omega;
    let mut cpu = Simulation::new(&case).unwrap();
    let mut dev = GpuSimulation::on(Simulation::new(&case).unwrap(), gpu).unwrap();
    let fit = |v: &[(f64, [f64; 3])]| {
        let t: Vec<f64> = v.iter().map(|x| x.0).collect();
        let fx: Vec<f64> = v.iter().map(|x| x.1[0]).collect();
        fitted_omega(&t, &fx, 0.5 * omega, 1.5 * omega)
    };
    let wc = fit(&force_history(&mut cpu, &frame, t_end));
    let wg = fit(&force_history(&mut dev, &frame, t_end));
    let err = (wg - wc).abs() / wc;
    eprintln!(
        "sloshing box: first mode {wg:.4} rad/s (GPU) against {wc:.4} rad/s (CPU), {:.3} % apart; linear theory {omega:.4}",
        100.0 * err
    );
    assert!(err < 5e-3, "frequencies differ by {:.3} %", 100.0 * err);
}

#[test]
#[ignore = "about 15 minutes on lavapipe (2 cores); figures in docs/gpu.md"]
fn seeded_cylinder_loads_match_the_cpu_over_ten_free_fall_times() {
    let Some(gpu) = gpu() else { return };
    let case = common::seeded_cylinder();
    let depth = 0.5 * 0.35;
    let t_end = 10.0 * (depth / 9.81f64).sqrt();
    let rest = |t: f64| FrameState::at_rest(t);
    let mut cpu = Simulation::new(&case).unwrap();
    let mut dev = GpuSimulation::on(Simulation::new(&case).unwrap(), gpu).unwrap();
    let t0 = std::time::Instant::now();
    let a = force_history(&mut cpu, &rest, t_end);
    let t_cpu = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let b = force_history(&mut dev, &rest, t_end);
    let t_gpu = t0.elapsed().as_secs_f64();
    let (mean_err, end_err, fg, fc) = compare_fz(&a, &b, t_end);
    eprintln!(
        "seeded cylinder, {} particles, {} / {} steps to {t_end:.3} s: mean wall Fz over the second half {fg:.4} N (GPU) against {fc:.4} N (CPU), {mean_err:.2e} apart; at the end {end_err:.2e} apart; CPU {t_cpu:.0} s, GPU {t_gpu:.0} s",
        case.meta.n_fluid,
        b.len(),
        a.len(),
    );
    assert!(mean_err < 1e-3, "mean wall Fz differs by {mean_err:.2e}");
    assert!(end_err < 1e-3, "final wall Fz differs by {end_err:.2e}");
}
