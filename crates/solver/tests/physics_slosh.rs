//! Sloshing frequency (validation.md, solver): a thin rectangular tank of
//! length L and depth d released with its free surface tilted (gravity
//! tilted by 3 degrees in the tank frame, the fluid seeded level), against
//! `omega_1^2 = g k tanh(k d)`, `k = pi / L`.

#![allow(clippy::needless_range_loop)]

mod common;
use common::*;
use slosh_solver::signal::fitted_omega;
use slosh_solver::Simulation;

fn run_case(l: f64, dr: f64) -> f64 {
    let d = 0.1;
    let g = 9.81;
    let theta = 3f64.to_radians();
    let mut spec = BoxSpec::new([l, 0.05, 0.2], dr, d);
    // alpha = 0.05 (upper end of method.md's range) and no shifting, as in
    // the still-tank test (shifting near walls lifts the column).
    spec.extra_toml = std::env::var("EXTRA")
        .unwrap_or_else(|_| "[physics]\nalpha = 0.05\nshifting = false".into())
        .replace("\\n", "\n");
    let case = box_case(&spec);
    let mut sim = Simulation::new(&case).unwrap();
    let frame = tilted_frame(theta);
    let k = std::f64::consts::PI / l;
    let omega = (g * k * (k * d).tanh()).sqrt();
    let t_end = 2.5 * 2.0 * std::f64::consts::PI / omega;
    let mut ts = Vec::new();
    let mut fx = Vec::new();
    let r = run_until(&mut sim, &frame, t_end, |s, _| {
        ts.push(s.time());
        fx.push(s.loads().force[0]);
    });
    eprintln!(
        "ran to t = {:.3} of {t_end:.3}: {r:?}, counters {:?}",
        sim.time(),
        sim.counters()
    );
    r.unwrap();
    let w = fitted_omega(&ts, &fx, 0.5 * omega, 1.5 * omega);
    let err = (w - omega).abs() / omega;
    eprintln!(
        "slosh L {l} dr {dr}: omega fitted {w:.4} rad/s, analytic {omega:.4}, error {:.2} %",
        100.0 * err
    );
    err
}

#[test]
// Measured 2026-12-17, wall-tangential pressure gradient: 0.70 % (fitted
// 11.805 vs 11.888 rad/s), 19 s on a loaded machine. (2026-12-15, hybrid
// form: 0.77 %; with the symmetric form and the former wall projector:
// 6.55 %.)
fn first_mode_frequency_coarse() {
    // 8 particles across the depth, a shorter tank (L = 0.2 m, 16 particles
    // long); 3 % (validation.md).
    let err = run_case(0.2, 0.0125);
    assert!(err < 0.03, "{err}");
}

#[test]
// Measured 2026-12-17, wall-tangential pressure gradient: 1.93 % (fitted
// 9.128 vs 8.956 rad/s), 60 s on a loaded machine. (2026-12-15, hybrid
// form: 1.67 %, 21 s; symmetric form before: 1.97 %, 40 s.)
#[ignore = "about 21 s; the L = 0.2 m case covers CI"]
fn first_mode_frequency() {
    // 8 particles across the depth, L = 0.3 m.
    let err = run_case(0.3, 0.0125);
    assert!(err < 0.03, "{err}");
}
