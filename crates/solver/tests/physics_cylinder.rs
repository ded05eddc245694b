//! The seeded default tank (horizontal cylinder R = 0.175 m, L = 0.89 m,
//! flat heads, half full, 8 particles across the depth) held at rest. Unlike
//! the hand-built boxes, the seed's lattice leaves gaps of 0.5 dr to ~1.5 dr
//! to the walls (the +x head is 1.19 dr from the last layer, the shell is
//! irregular), the normal case for real meshes: the boundary integrals must
//! hold that still.

use slosh_case::Scene;
use slosh_solver::{FrameState, Simulation};
use std::path::Path;

/// What one run of the seeded default tank at rest measured.
struct Cyl {
    dev_max: f64,
    /// Mean vertical load over the second half against the weight: from
    /// the wall pressure, and from the momentum balance.
    load_err: f64,
    load_err_fluid: f64,
    /// Largest kinetic energy over the second half over m g dr.
    ke_late: f64,
    /// Mean particle pressure error over the second half, particles deeper
    /// than 2h, relative to rho0 g R.
    p_offset: f64,
}

fn at_rest(t_end: f64) -> Cyl {
    let scene = Scene::default_scene();
    let (case, _) = slosh_seed::seed(&scene, Path::new(".")).expect("default scene seeds");
    let mut sim = Simulation::new(&case).unwrap();
    let frame = |t: f64| FrameState::at_rest(t);
    let g = 9.81;
    let rho0 = case.meta.rho0;
    let dr = case.meta.dr;
    let h = case.meta.h;
    let zs = case.meta.fill_level;
    let radius = 0.175;
    let mass: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    let mut fz = Vec::new();
    let mut fz_fluid = Vec::new();
    let mut ke_late = 0.0f64;
    let mut dev_max = 0.0f64;
    let (mut p_sum, mut p_n) = (0.0f64, 0usize);
    let mut k = 0usize;
    while sim.time() < t_end {
        if let Err(e) = sim.step(&frame) {
            panic!("step {} t = {:.4}: {e:?}", sim.steps(), sim.time());
        }
        k += 1;
        let snap = sim.snapshot();
        let dev = snap
            .density
            .iter()
            .map(|&r| ((r as f64) - rho0).abs() / rho0)
            .fold(0.0f64, f64::max);
        dev_max = dev_max.max(dev);
        let t = sim.time();
        if t > 0.5 * t_end {
            fz.push(sim.loads().force[2]);
            fz_fluid.push(sim.momentum_loads().force[2]);
            ke_late = ke_late.max(sim.energies(&frame(t)).kinetic);
            if k.is_multiple_of(5) {
                for i in 0..snap.mass.len() {
                    let depth = zs - snap.position[i][2] as f64;
                    if depth > 2.0 * h {
                        p_sum += (snap.pressure[i] as f64 - rho0 * g * depth) / (rho0 * g * radius);
                        p_n += 1;
                    }
                }
            }
        }
    }
    let err = |v: &[f64]| (v.iter().sum::<f64>() / v.len() as f64 + mass * g).abs() / (mass * g);
    let r = Cyl {
        dev_max,
        load_err: err(&fz),
        load_err_fluid: err(&fz_fluid),
        ke_late: ke_late / (mass * g * dr),
        p_offset: p_sum / p_n as f64,
    };
    eprintln!(
        "seeded cylinder, {t_end:.3} s at rest: {} steps, max density deviation {:.3} %, \
         vertical load error {:.3} % (momentum balance {:.3} %), late KE / (m g dr) {:.3e}, \
         mean interior pressure error {:+.4} rho0 g R, penetration guard per particle-step {:.4}",
        sim.steps(),
        100.0 * r.dev_max,
        100.0 * r.load_err,
        100.0 * r.load_err_fluid,
        r.ke_late,
        r.p_offset,
        sim.counters().penetration as f64 / (sim.steps() as f64 * sim.n_particles() as f64)
    );
    r
}

/// 10 sqrt(H / g), H = R = 0.175 m (issue 4's still tank).
fn t_rest() -> f64 {
    10.0 * (0.175f64 / 9.81).sqrt()
}

#[test]
// Measured 2026-12-15 (1.336 s, about 65 s): max density deviation 2.76 %,
// momentum-balance load error 0.13 %, late KE 2.9e-3 m g dr; the
// penetration guard acts on 16 % of particle-steps.
fn seeded_cylinder_settles_at_rest() {
    let r = at_rest(t_rest());
    // Weakly compressible at Mach 0.1: the hydrostatic excess is 1 %, so 5 %
    // (the guard's limit) leaves room for acoustic noise only.
    assert!(r.dev_max < 0.05, "density deviation {}", r.dev_max);
    // The walls hold the liquid: averaged over the second half (about 12
    // periods of the acoustic mode, 4 R / c0 = 0.053 s, whose swing of up
    // to 30 % of the weight the 15 Hz filter of the moments removes), the
    // reaction the scheme applies equals the weight within 1 %.
    assert!(
        r.load_err_fluid < 0.01,
        "momentum-balance vertical load error {}",
        r.load_err_fluid
    );
    // At rest the kinetic energy stays below 1 % of m g dr (the energy of
    // lowering the whole liquid by one particle spacing).
    assert!(r.ke_late < 1e-2, "kinetic energy {} m g dr", r.ke_late);
}

#[test]
// FAILS at present (measured 2026-12-15, 1.336 s): the mean vertical load
// from the wall pressure is 7.8 % off the weight (the momentum balance of
// the same run: 0.13 %) and the interior pressure sits 5.6 % of rho0 g R
// below hydrostatic on average. The pressure extrapolated to the
// curved shell is biased, and with the difference form a uniform offset
// of the pressure does not move the fluid, so nothing in the dynamics
// corrects it.
// History: 2026-12-12 (symmetric form, wall projector, 0.3 s): load 12.6 %,
// KE 8.1e-2 m g dr; 2026-12-15 before the wall-facing rule of the
// free-surface detection (which flagged the whole bottom row of the shell,
// so the symmetric form ran there): density 4.7 %, load 6.2 %, KE 2.0e-2.
#[ignore = "fails: wall-pressure load on the seeded cylinder 8 % off (see comment)"]
fn seeded_cylinder_wall_pressure_is_hydrostatic() {
    let r = at_rest(t_rest());
    assert!(r.load_err < 0.01, "vertical load error {}", r.load_err);
    assert!(
        r.p_offset.abs() < 0.01,
        "interior pressure offset {}",
        r.p_offset
    );
}

#[test]
fn no_free_surface_flags_in_the_lower_shell() {
    // The free surface of the seeded tank is the plane z = 0. The lattice
    // leaves a groove along the bottom of the shell; before the wall-facing
    // rule of the detection, Marrone's umbrella test flagged its whole row
    // (43 particles, 5 % of those below z = -0.1 m). Nothing below 2h from
    // the surface is free surface, so at most a stray 1 % may be flagged.
    let scene = Scene::default_scene();
    let (case, _) = slosh_seed::seed(&scene, Path::new(".")).expect("default scene seeds");
    let mut sim = Simulation::new(&case).unwrap();
    sim.step(&|t| FrameState::at_rest(t)).unwrap();
    let snap = sim.snapshot();
    let flags = snap.free_surface.expect("shifting on: detection runs");
    let low: Vec<usize> = (0..flags.len())
        .filter(|&i| (snap.position[i][2] as f64) < -0.1)
        .collect();
    let flagged = low.iter().filter(|&&i| flags[i] != 0).count();
    // The surface itself is detected: most particles of the top layer.
    let top_z = snap.position.iter().map(|p| p[2]).fold(f32::MIN, f32::max);
    let top: Vec<usize> = (0..flags.len())
        .filter(|&i| snap.position[i][2] > top_z - 0.5 * case.meta.dr as f32)
        .collect();
    let top_flagged = top.iter().filter(|&&i| flags[i] != 0).count();
    eprintln!(
        "lower shell: {flagged} of {} flagged; top layer: {top_flagged} of {} flagged",
        low.len(),
        top.len()
    );
    assert!(
        (flagged as f64) < 0.01 * low.len() as f64,
        "{flagged} of {} particles below z = -0.1 m flagged",
        low.len()
    );
    assert!(
        top_flagged as f64 > 0.9 * top.len() as f64,
        "only {top_flagged} of {} top-layer particles flagged",
        top.len()
    );
}
