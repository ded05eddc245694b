//! The whole evaluation on the device, pass after pass with nothing read
//! back in between, against the CPU backend's evaluation of the same state
//! (see `common/mod.rs` for the norm).

mod common;
use common::*;
use slosh_gpu::GpuSimulation;
use slosh_solver::plan::Buffer;
use slosh_solver::FrameState;

#[test]
fn the_device_evaluation_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let case = seeded_cylinder();
    let mut cpu = stepped(&case);
    let host = stepped(&case);
    assert_eq!(cpu.store().held(), host.store().held());
    let mut dev = GpuSimulation::on(host, gpu).unwrap();
    let th: f64 = 0.02;
    let mut frame = FrameState::at_rest(cpu.time());
    let (c, s) = (th.cos(), th.sin());
    frame.rotation = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]];
    frame.omega = [0.0, 0.3, 0.0];
    cpu.density_rate(&frame).unwrap();
    dev.evaluate(&frame).unwrap();
    let mut worst = 0.0f64;
    for b in [
        Buffer::WallGradient,
        Buffer::WallImage,
        Buffer::Gamma,
        Buffer::Renormalisation,
        Buffer::Lambda,
        Buffer::DensityGradient,
        Buffer::FreeSurface,
        Buffer::Normal,
        Buffer::Shifting,
        Buffer::Acceleration,
        Buffer::NeighbourCount,
        Buffer::DensityRate,
    ] {
        let got = dev.read(b).unwrap();
        let err = rel_error(&got, cpu.store().data(b).unwrap());
        eprintln!("{b:?}: relative error {err:.2e}");
        if b == Buffer::Normal {
            // n = <grad lambda> / |.|, formed where |grad lambda| h > 1e-3:
            // the device's lambda (through its f32 Shepard factor) differs
            // by up to ~2.5e-6, so a unit normal there may turn by
            // 2.5e-6 / 1e-3 = 2.5e-3 at most.
            assert!(err < 2.5e-3, "normals: {err:.2e}");
            continue;
        }
        worst = worst.max(err);
    }
    // The Shepard factor is f32 on the device (2e-5 bound of the geometry
    // test); what it feeds (lambda, the image, flags) carries it on.
    assert!(worst < 2e-5, "largest relative error {worst:.2e}");
}
