//! The time-series row reduced on the device (wall load, momentum-balance
//! load, energies: `sim/row.rs`) against the host's formulas
//! (`Simulation::loads`, `momentum_loads`, `energies`) on the same state,
//! the device's read back into the host mirror, after a few steps of a
//! tilted frame; on the seeded cylinder and on its no-slip variant (the
//! wall shear's part of the load). The device adds f32 terms in 64-term
//! trees, the host f64 terms: the loads must agree to 1e-5 of the weight
//! (a few f32 ulps of a load of the weight's size), the kinetic energy to
//! 1e-5 relative and the potential energy to 1e-6 of M g D (its change
//! under this motion is ~1e-4 of it).

mod common;
mod variant;
use common::*;
use slosh_case::Case;
use slosh_gpu::GpuSimulation;
use slosh_solver::{Backend, FrameState, Loads, Simulation};

fn tilted(t: f64) -> FrameState {
    let th: f64 = 0.03 * (t / 0.01).min(1.0);
    let mut f = FrameState::at_rest(t);
    let (c, s) = (th.cos(), th.sin());
    f.rotation = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]];
    f.angle = th;
    f
}

fn worst(a: &Loads, b: &Loads, scale_f: f64, scale_m: f64) -> f64 {
    let f = (0..3).map(|k| (a.force[k] - b.force[k]).abs() / scale_f);
    let m = (0..3).map(|k| (a.moment[k] - b.moment[k]).abs() / scale_m);
    f.chain(m).fold(0.0, f64::max)
}

fn check(case: &Case, what: &str) {
    let Some(gpu) = gpu() else { return };
    let mut dev = GpuSimulation::on(Simulation::new(case).unwrap(), gpu).unwrap();
    for _ in 0..6 {
        dev.step(&tilted).unwrap();
    }
    let weight = 9.81 * case.fluid.mass.iter().map(|&m| m as f64).sum::<f64>();
    let size = 0.35;
    let frame = tilted(Backend::time(&dev));
    let (wall, fluid) = dev.device_loads().unwrap();
    let energies = dev.device_energies(&frame).unwrap();
    let again = dev.device_energies(&frame).unwrap();
    assert_eq!(
        energies.kinetic.to_bits(),
        again.kinetic.to_bits(),
        "the same bits twice"
    );
    let host = dev.host().unwrap();
    let (hw, hf, he) = (host.loads(), host.momentum_loads(), host.energies(&frame));
    let ew = worst(&wall, &hw, weight, weight * size);
    let ef = worst(&fluid, &hf, weight, weight * size);
    let ek = (energies.kinetic - he.kinetic).abs() / he.kinetic;
    let ep = (energies.potential - he.potential).abs() / (weight * size);
    eprintln!(
        "{what}: wall load {ew:.2e}, momentum load {ef:.2e} of the weight (moments of weight x D); kinetic {:.4e} J against {:.4e} J ({ek:.2e}); potential {:.4e} J against {:.4e} J ({ep:.2e} of M g D)",
        energies.kinetic, he.kinetic, energies.potential, he.potential
    );
    assert!(ew < 1e-5, "{what}: wall load differs by {ew:.2e}");
    assert!(ef < 1e-5, "{what}: momentum load differs by {ef:.2e}");
    assert!(ek < 1e-5, "{what}: kinetic energy differs by {ek:.2e}");
    assert!(ep < 1e-6, "{what}: potential energy differs by {ep:.2e}");
}

#[test]
fn the_row_matches_the_hosts_formulas() {
    check(&seeded_cylinder(), "seeded cylinder");
}

#[test]
fn the_row_matches_with_no_slip_walls() {
    check(&variant::seeded_variant(), "no-slip variant");
}
