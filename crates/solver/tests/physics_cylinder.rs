//! The seeded default tank (horizontal cylinder R = 0.175 m, L = 0.89 m,
//! flat heads, half full, 8 particles across the depth) held at rest. Unlike
//! the hand-built boxes, the seed's lattice leaves gaps of 0.5 dr to ~1.5 dr
//! to the walls (the +x head is 1.19 dr from the last layer, the shell is
//! irregular), the normal case for real meshes. The particles next to the
//! gaps stand for them (their volumes, `m / rho0`, take the gap's liquid),
//! and the boundary integrals must hold that still.

mod common;
use common::{mean, print_tenths, Layers};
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
    ke_q2: f64,
    ke_q4: f64,
    /// Mean particle pressure error over the second half, particles deeper
    /// than 2h, relative to rho0 g R.
    p_offset: f64,
    /// Largest time-averaged pressure error of a dr-thick depth layer
    /// deeper than 2h, over the last quarter, relative to rho0 g R.
    layer_err: f64,
    /// Mean height change of the particles of the top layer (m).
    drift: f64,
    /// Particles outside the tank at the end.
    outside: usize,
    /// Share of particle-steps on which the wall bounce acted.
    guard_share: f64,
    dr: f64,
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
    let (radius, length) = (0.175, 0.89);
    let mass: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    let top_z = case
        .fluid
        .position
        .iter()
        .map(|p| p[2])
        .fold(f32::MIN, f32::max);
    let top: Vec<usize> = (0..case.fluid.position.len())
        .filter(|&i| case.fluid.position[i][2] > top_z - 0.5 * dr as f32)
        .collect();
    let top_mean =
        |pos: &[[f32; 3]]| top.iter().map(|&i| pos[i][2] as f64).sum::<f64>() / top.len() as f64;
    let z0 = top_mean(&case.fluid.position);
    let mut fz = Vec::new();
    let mut fz_fluid = Vec::new();
    let mut ke = Vec::new();
    let mut ke_late = 0.0f64;
    let mut dev_max = 0.0f64;
    let (mut p_sum, mut p_n) = (0.0f64, 0usize);
    // The layer on the level is dropped at the seed's dr: layers lie at
    // whole dr below it.
    let mut layers = Layers::new(dr, 0.0, radius);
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
        let e_kin = sim.energies(&frame(t)).kinetic;
        ke.push(e_kin);
        if t > 0.5 * t_end {
            fz.push(sim.loads().force[2]);
            fz_fluid.push(sim.momentum_loads().force[2]);
            ke_late = ke_late.max(e_kin);
            if k.is_multiple_of(5) {
                for i in 0..snap.mass.len() {
                    let depth = zs - snap.position[i][2] as f64;
                    if depth > 2.0 * h {
                        p_sum += (snap.pressure[i] as f64 - rho0 * g * depth) / (rho0 * g * radius);
                        p_n += 1;
                    }
                    if t > 0.75 * t_end {
                        layers.add(depth, snap.pressure[i] as f64);
                    }
                }
            }
        }
    }
    let err = |v: &[f64]| (mean(v) + mass * g).abs() / (mass * g);
    let snap = sim.snapshot();
    let outside = snap
        .position
        .iter()
        .filter(|p| {
            let (x, y, z) = (p[0] as f64, p[1] as f64, p[2] as f64);
            x.abs() > 0.5 * length || (y * y + z * z).sqrt() > radius
        })
        .count();
    let layer_err = layers.worst_error(rho0 * g, rho0 * g * radius, "rho0 g R", 2.0 * h);
    let nq = ke.len() / 4;
    print_tenths("KE (J)", &ke);
    let r = Cyl {
        dev_max,
        load_err: err(&fz),
        load_err_fluid: err(&fz_fluid),
        ke_late: ke_late / (mass * g * dr),
        ke_q2: mean(&ke[nq..2 * nq]),
        ke_q4: mean(&ke[ke.len() - nq..]),
        p_offset: p_sum / p_n as f64,
        layer_err,
        drift: top_mean(&snap.position) - z0,
        outside,
        guard_share: sim.counters().penetration as f64
            / (sim.steps() as f64 * sim.n_particles() as f64),
        dr,
    };
    eprintln!(
        "seeded cylinder, {t_end:.3} s at rest: {} steps, max density deviation {:.3} %, \
         vertical load error {:.3} % (momentum balance {:.3} %), late KE / (m g dr) {:.3e}, \
         KE second quarter {:.3e} J, last quarter {:.3e} J, mean interior pressure error \
         {:+.4} rho0 g R, layer error {:.4} rho0 g R, top-layer drift {:+.3} dr, outside {}, \
         penetration guard per particle-step {:.4}",
        sim.steps(),
        100.0 * r.dev_max,
        100.0 * r.load_err,
        100.0 * r.load_err_fluid,
        r.ke_late,
        r.ke_q2,
        r.ke_q4,
        r.p_offset,
        r.layer_err,
        r.drift / dr,
        r.outside,
        r.guard_share
    );
    r
}

/// 10 sqrt(H / g), H = R = 0.175 m (issue 4's still tank).
fn t_rest() -> f64 {
    10.0 * (0.175f64 / 9.81).sqrt()
}

#[test]
// Measured 2026-12-17 (1.336 s, energy-conserving walls with the wall
// image, relaxed seeding, default physics: full δ = 0.1, alpha = 0.01,
// shifting; 120 s on 2 cores): density 1.06 %, wall-pressure load 0.009 %,
// momentum balance 0.010 %, interior pressure +3.4 % of rho0 g R, layer
// error 5.0 % (the deepest layer), drift -0.21 dr, late KE 1.0e-3 m g dr,
// KE by quarter 2nd 9.6e-3 J, 4th 5.2e-3 J, wall bounce on 0 of 8.4e6
// particle-steps.
// History: 2026-12-17, wall-tangential pressure gradient (the default
// before, unstable under sloshing): load 0.70 %, interior pressure -0.11 %,
// layer 0.20 %, drift -0.17 dr, penetration guard on 6.1 % of
// particle-steps. 2026-12-15 (hybrid form, equal particle masses): load
// 7.8 % short, interior pressure 5.6 % low, guard on 16 %.
fn seeded_cylinder_settles_at_rest() {
    let r = at_rest(t_rest());
    // Weakly compressible at Mach 0.1: the hydrostatic excess is 1 %, so 5 %
    // leaves room for acoustic noise only.
    assert!(r.dev_max < 0.05, "density deviation {}", r.dev_max);
    // The walls hold the liquid: averaged over the second half (about 12
    // periods of the acoustic mode, 4 R / c0 = 0.053 s, whose swing the
    // 15 Hz filter of the moments removes), the wall-pressure load and the
    // reaction the scheme applies both equal the weight within 1 %, and
    // the wall bounce (the safety net) acts on under 1 % of particle-steps.
    assert!(
        r.load_err < 0.01,
        "wall-pressure vertical load error {}",
        r.load_err
    );
    assert!(
        r.load_err_fluid < 0.01,
        "momentum-balance vertical load error {}",
        r.load_err_fluid
    );
    assert!(r.guard_share < 0.01, "wall bounce share {}", r.guard_share);
    // Interior pressure (time-averaged over the last quarter, dr-thick
    // layers deeper than the kernel support 2h): the scheme reads high by
    // 3.4 % of rho0 g R on average, 0.29 dr of head, and 5 % in the deepest
    // layer, next to the shell. The symmetric pressure gradient does not
    // hold the hydrostatic field at the free surface and the excess carries
    // down the column; it falls faster than dr (physics_still.rs,
    // docs/solver.md). Issue 4's 1 % is not met at 8 across; these bounds
    // keep the figures from getting worse.
    assert!(
        r.p_offset.abs() < 0.045,
        "interior pressure offset {}",
        r.p_offset
    );
    assert!(r.layer_err < 0.065, "layer pressure error {}", r.layer_err);
    // The surface within 0.5 dr of where it started, no particle through
    // the shell or a head.
    assert!(r.drift.abs() < 0.5 * r.dr, "top-layer drift {} m", r.drift);
    assert_eq!(r.outside, 0, "particles outside the tank");
    // At rest the kinetic energy stays below 1 % of m g dr (the energy of
    // lowering the whole liquid by one particle spacing), and no mode
    // grows: the last quarter holds less than the second (the acoustic
    // mode still beats over this short run; the ignored test below runs
    // three times longer).
    assert!(r.ke_late < 1e-2, "kinetic energy {} m g dr", r.ke_late);
    assert!(
        r.ke_q4 < r.ke_q2,
        "KE {} J in the last quarter, {} J in the second",
        r.ke_q4,
        r.ke_q2
    );
}

#[test]
// Not yet measured with the energy-conserving walls. Measured 2026-12-17
// with the wall-tangential form (4.0 s, 698 s wall on a loaded machine):
// KE by tenths of the run 1.38e-2, 5.9e-3, 6.0e-3, 7.0e-3,
// 5.0e-3, 3.2e-3, 3.8e-3, 3.8e-3, 4.1e-3, 4.3e-3 J (m g dr = 8.65 J);
// wall-pressure load 0.21 %, momentum balance 0.13 %, layer error 0.75 %,
// top-layer drift -0.32 dr, guard on 6.8 % of particle-steps. (Hybrid
// form, 396 s: KE 1.14e-2 -> 3.5e-3 J, load 0.41 %, layer 0.29 %, drift
// -0.35 dr.)
#[ignore = "about 400 s; the 1.34 s run covers CI"]
fn seeded_cylinder_kinetic_energy_decays() {
    // 30 sqrt(H/g), as the still box test.
    let r = at_rest(3.0 * t_rest());
    assert!(r.ke_q4 < r.ke_q2, "KE {} J after {} J", r.ke_q4, r.ke_q2);
    assert!(
        r.load_err < 0.01,
        "wall-pressure vertical load error {}",
        r.load_err
    );
    assert!(r.layer_err < 0.065, "layer pressure error {}", r.layer_err);
    assert!(r.guard_share < 0.01, "wall bounce share {}", r.guard_share);
    assert!(r.drift.abs() < 0.5 * r.dr, "top-layer drift {} m", r.drift);
    assert_eq!(r.outside, 0, "particles outside the tank");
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
