//! The seeded default tank (horizontal cylinder R = 0.175 m, L = 0.89 m,
//! flat heads, half full, 8 particles across the depth) held at rest. Unlike
//! the hand-built boxes, the seed's lattice leaves gaps of 0.5 dr to ~1.5 dr
//! to the walls (the +x head is 1.19 dr from the last layer, the shell is
//! irregular), the normal case for real meshes: the boundary integrals must
//! hold that still.

use slosh_case::Scene;
use slosh_solver::{FrameState, Simulation};
use std::path::Path;

#[test]
// FAILS at present (measured 2026-12-15 on the default scene, alpha 0.05,
// hybrid pressure gradient, shifting on): no guard trips over the 0.3 s,
// max density deviation 2.66 % (limit 5 %), late KE 6.5e-3 m g dr (limit
// 1e-2), but the mean vertical load from the wall pressure over the second
// half is 6.6 % off the weight (limit 3 %); the momentum-balance load
// (`momentum_loads`) is 2.5 % off. Over 1.4 s the wall-pressure load
// swings by +-27 % with a period of 0.47 s and a mean 9 % high, while the
// fluid's own vertical acceleration swings by only +-3 % of g: the wall
// pressure extrapolated to the curved shell is biased, not the motion.
// The penetration guard acts on 12.5 % of particle-steps.
// History: 2026-12-12 (symmetric form, wall projector): load 12.6 %, KE
// 8.1e-2; 2026-12-15 before the wall-facing rule of the free-surface
// detection (which had flagged the whole bottom row of the shell, so
// the symmetric form ran there): density 4.7 %, load 6.2 %, KE 2.0e-2.
#[ignore = "fails: seeded cylinder does not yet stay at rest (see comment)"]
fn seeded_cylinder_stays_at_rest() {
    let scene = Scene::default_scene();
    let (case, _) = slosh_seed::seed(&scene, Path::new(".")).expect("default scene seeds");
    let mut sim = Simulation::new(&case).unwrap();
    let frame = |t: f64| FrameState::at_rest(t);
    let g = 9.81;
    let rho0 = case.meta.rho0;
    let dr = case.meta.dr;
    let mass: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    // About 20 sqrt(H / g) with H = 0.175 m: the settling of the gaps and a
    // few acoustic and gravity-wave periods.
    let t_end: f64 = std::env::var("CYL_T")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.3);
    let mut fz = Vec::new();
    let mut fz_m = Vec::new();
    let mut ke_late = 0.0f64;
    let mut dev_max = 0.0f64;
    while sim.time() < t_end {
        if let Err(e) = sim.step(&frame) {
            panic!("step {} t = {:.4}: {e:?}", sim.steps(), sim.time());
        }
        let dev = sim
            .snapshot()
            .density
            .iter()
            .map(|&r| ((r as f64) - rho0).abs() / rho0)
            .fold(0.0f64, f64::max);
        dev_max = dev_max.max(dev);
        let t = sim.time();
        if t > 0.5 * t_end {
            fz.push(sim.loads().force[2]);
            fz_m.push(sim.momentum_loads().force[2]);
            ke_late = ke_late.max(sim.energies(&frame(t)).kinetic);
        }
    }
    let fz_mean = fz.iter().sum::<f64>() / fz.len() as f64;
    let load_err = (fz_mean + mass * g).abs() / (mass * g);
    let fzm_mean = fz_m.iter().sum::<f64>() / fz_m.len() as f64;
    let load_err_m = (fzm_mean + mass * g).abs() / (mass * g);
    eprintln!(
        "seeded cylinder: momentum-balance vertical load error {:.3} %",
        100.0 * load_err_m
    );
    let ke_ref = mass * g * dr;
    let pen = sim.counters().penetration as f64 / (sim.steps() as f64 * sim.n_particles() as f64);
    eprintln!(
        "seeded cylinder: steps {} max density deviation {:.3} % load error {:.3} % \
         late KE / (m g dr) {:.3e}, penetration guard per particle-step {:.4}",
        sim.steps(),
        100.0 * dev_max,
        100.0 * load_err,
        ke_late / ke_ref,
        pen
    );
    // Weakly compressible at Mach 0.1: the hydrostatic excess is 1 %, so 5 %
    // (the guard's limit) leaves room for acoustic noise only.
    assert!(dev_max < 0.05, "density deviation {dev_max}");
    // Over the second half the tank carries the liquid's weight within 3 %
    // (the box test asks 1 % after a longer settling).
    assert!(load_err < 0.03, "vertical load error {load_err}");
    // At rest the kinetic energy stays below 1 % of m g dr (the energy of
    // lowering the whole liquid by one particle spacing).
    assert!(
        ke_late < 1e-2 * ke_ref,
        "kinetic energy {ke_late} J vs m g dr {ke_ref} J"
    );
}
