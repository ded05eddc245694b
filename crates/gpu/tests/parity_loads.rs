//! Parity of the element pressures of the loads with the CPU backend
//! (`Simulation::wall_pressure`) on the seeded cylinder after a few tilted
//! steps (see `common/mod.rs` for the norm and the skip rule).

mod common;
use common::*;
use slosh_gpu::passes::loads::{ElementPressure, INPUTS};
use slosh_gpu::pipeline::{env_buffer, EnvUniform};
use slosh_gpu::GpuBuffers;
use slosh_solver::store::Data;

#[test]
fn element_pressures_match_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let sim = stepped(&seeded_cylinder());
    let m = sim.n_elements();
    assert!(m > 0);
    let mut bufs = GpuBuffers::upload(&gpu, &sim.store().subset(&INPUTS)).unwrap();
    ElementPressure::prepare(&gpu, &mut bufs, m).unwrap();
    let env = EnvUniform::new(
        sim.params(),
        sim.grid(),
        &sim.frame_acc(),
        sim.n_particles(),
        m,
    );
    let env = env_buffer(&gpu, &env);
    let pass = ElementPressure::new(&gpu, sim.plan(), m).unwrap();
    let mut enc = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    pass.dispatch(&gpu, &mut enc, &env, &bufs).unwrap();
    gpu.queue.submit([enc.finish()]);
    let got = ElementPressure::read(&gpu, &bufs, m).unwrap();
    // The CPU's pairs are (case-file index, p); the device's array is in
    // the walls' cell-sorted order, which Walls::id maps to the case file.
    let id = &sim.store().walls().unwrap().id;
    let mut want = vec![f32::NAN; m];
    for (e, p) in sim.wall_pressure() {
        want[e as usize] = p;
    }
    let mut dev = vec![f32::NAN; m];
    for (b, p) in got.iter().enumerate() {
        dev[id[b] as usize] = *p;
    }
    assert!(want.iter().chain(&dev).all(|p| p.is_finite()));
    // Not all at p0: the test sees the sums.
    let p0 = sim.params().p0 as f32;
    let wet = want.iter().filter(|p| (**p - p0).abs() > 1.0).count();
    eprintln!("{wet} of {m} elements carry a pressure other than p0 = {p0}");
    assert!(wet > m / 10);
    let err = rel_error(&Data::F32(dev), &Data::F32(want));
    eprintln!("element pressure: relative error {err:.2e}, tolerance 1e-5");
    assert!(
        err < 1e-5,
        "element pressure: GPU differs from CPU by {err:.2e}"
    );
}
