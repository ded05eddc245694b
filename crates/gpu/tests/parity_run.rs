//! The step on the device over time against the CPU backend: the seeded
//! cylinder at rest, both backends from the same state, step for step.

mod common;
use common::*;
use slosh_gpu::GpuSimulation;
use slosh_solver::{Backend, FrameState, Simulation};
use std::time::Instant;

#[test]
fn the_device_steps_as_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let case = seeded_cylinder();
    let mut cpu = Simulation::new(&case).unwrap();
    let mut dev = GpuSimulation::on(Simulation::new(&case).unwrap(), gpu).unwrap();
    let rest = |t: f64| FrameState::at_rest(t);
    let steps = 200;
    let (mut t_cpu, mut t_dev) = (0.0, 0.0);
    for k in 0..steps {
        let s = Instant::now();
        let a = cpu.step(&rest).unwrap();
        t_cpu += s.elapsed().as_secs_f64();
        let s = Instant::now();
        let b = dev.step(&rest).unwrap();
        t_dev += s.elapsed().as_secs_f64();
        assert!(
            ((a.dt - b.dt) / a.dt).abs() < 1e-5,
            "step {k}: dt {} against {}",
            b.dt,
            a.dt
        );
    }
    let (lc, ld) = (Backend::loads(&cpu), Backend::loads(&dev));
    let weight = 9.81 * case.fluid.mass.iter().map(|&m| m as f64).sum::<f64>();
    let fz = (ld.force[2] - lc.force[2]).abs() / weight;
    let (mc, md) = (Backend::momentum_loads(&cpu), Backend::momentum_loads(&dev));
    let fzm = (md.force[2] - mc.force[2]).abs() / weight;
    let (sc, sd) = (Backend::snapshot(&cpu), Backend::snapshot(&dev));
    let dx = sc
        .position
        .iter()
        .zip(&sd.position)
        .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0f32, f32::max))
        .fold(0.0f32, f32::max) as f64
        / case.meta.dr;
    eprintln!(
        "{steps} steps to t = {:.4} s: wall Fz {:.4e} against {:.4e} ({:.2e} of the weight), fluid Fz {:.2e}, largest position difference {dx:.2e} dr; step time CPU {:.1} ms, GPU {:.1} ms",
        Backend::time(&dev),
        ld.force[2],
        lc.force[2],
        fz,
        fzm,
        1e3 * t_cpu / steps as f64,
        1e3 * t_dev / steps as f64,
    );
    assert!((Backend::time(&dev) - Backend::time(&cpu)).abs() < 1e-6);
    assert!(
        fz < 1e-3 && fzm < 1e-3,
        "loads differ by {fz:.2e} / {fzm:.2e} of the weight"
    );
    assert!(dx < 1e-3, "positions differ by {dx:.2e} dr");
    assert_eq!(
        Backend::counters(&dev).penetration,
        Backend::counters(&cpu).penetration
    );
}
