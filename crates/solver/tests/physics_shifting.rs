//! Shifting's free-surface treatment on the seeded default tank at rest
//! (docs/solver.md, particle shifting): the particles within a kernel's
//! reach of the surface shift along it, not across it.
//!
//! Their shifting sum is dominated by the support the surface truncates,
//! which points along the surface normal; the treatment removes the part
//! along a normal `n`. If `n` is off by an angle `e`, `sin^2 e` of the
//! truncation's push stays along the outward normal, whatever the sign of
//! `e`, and the liquid drifts up. Below the surface layer the true normal
//! is the vertical here (a flat surface at rest), so the mean vertical
//! shifting velocity of those particles is the drift: zero for an exact
//! projection.

use slosh_case::Scene;
use slosh_solver::plan::Buffer;
use slosh_solver::{FrameState, Simulation};
use std::path::Path;

#[test]
fn near_surface_shifting_does_not_lift_the_liquid() {
    let case = slosh_seed::seed(&Scene::default_scene(), Path::new("."))
        .expect("default scene seeds")
        .0;
    let mut sim = Simulation::new(&case).unwrap();
    let p = sim.params().clone();
    assert!(p.shifting && p.free_surface);
    sim.step(&FrameState::at_rest).unwrap();
    let store = sim.store();
    let du = store.get::<[f32; 3]>(Buffer::Shifting).unwrap();
    let fs = store.get::<u32>(Buffer::FreeSurface).unwrap();
    let x = store.get::<[f32; 3]>(Buffer::Position).unwrap();
    let reach2 = (2.0 * p.h) * (2.0 * p.h);
    let surface: Vec<[f32; 3]> = (0..x.len()).filter(|&i| fs[i] != 0).map(|i| x[i]).collect();
    let (mut up, mut speed, mut n) = (0f64, 0f64, 0usize);
    for i in 0..x.len() {
        let near = surface.iter().any(|s| {
            let d = [s[0] - x[i][0], s[1] - x[i][1], s[2] - x[i][2]];
            ((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) as f64) < reach2
        });
        if fs[i] != 0 || !near {
            continue;
        }
        let v = du[i];
        up += v[2] as f64;
        speed += ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64).sqrt();
        n += 1;
    }
    let (up, speed) = (up / n as f64, speed / n as f64);
    let cap = 0.5 * p.u_ref;
    eprintln!(
        "{n} particles below the surface layer: mean vertical shifting velocity {up:.3e} m/s, \
         mean speed {speed:.3e} m/s ({:.3} of the cap {cap:.3} m/s), drift over speed {:.3}",
        speed / cap,
        up / speed
    );
    assert!(n > 500, "{n} particles near the surface");
    assert!(speed > 0.0);
    // The projection keeps what the normal's scatter about the vertical
    // leaves across the surface, second order in its angle. Measured
    // 2026-12-18: with the particles' own `grad lambda` normals (method.md)
    // the drift was +5.4e-3 m/s, 8.2e-3 of the cap and 0.15 of the mean
    // speed (3.5e-2 m/s), upward; with the colour gradient's direction
    // -5.6e-4 m/s, 8.5e-4 of the cap. The bound sits a factor 3 above
    // the latter and 3 below the former.
    assert!(
        up.abs() < 2.5e-3 * cap,
        "drift {up} m/s against the cap {cap} m/s"
    );
}
