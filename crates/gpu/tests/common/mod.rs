#![allow(dead_code)]
//! Shared by the parity tests of the GPU passes with the CPU backend: one
//! evaluation's inputs (the CPU's buffers after a few steps, same particle
//! and neighbour order) uploaded, the pass run on the device, every output
//! buffer compared with the CPU pass's.
//!
//! Norm: for each output buffer, max over items of |gpu - cpu| over
//! max(max over items of |cpu|, tiny), component-wise; held to 1e-5.
//! Without any adapter the tests print a note and return, unless
//! SLOSH_REQUIRE_GPU is set (CI sets it, with lavapipe installed), where
//! they fail.

use slosh_case::{Case, Scene};
use slosh_gpu::pipeline::{env_buffer, EnvUniform};
use slosh_gpu::{Gpu, GpuBuffers};
use slosh_solver::plan::PassKind;
use slosh_solver::store::Data;
use slosh_solver::{FrameState, Simulation};
use std::path::Path;

pub fn gpu() -> Option<Gpu> {
    match Gpu::open(None) {
        Ok(g) => {
            eprintln!("adapter: {} ({})", g.adapter.name, g.adapter.backend);
            Some(g)
        }
        Err(e) if std::env::var_os("SLOSH_REQUIRE_GPU").is_none() => {
            eprintln!("note: GPU parity test skipped, no adapter: {e}");
            None
        }
        Err(e) => panic!("SLOSH_REQUIRE_GPU is set but no adapter opens: {e}"),
    }
}

pub fn seeded_cylinder() -> Case {
    let scene = Scene::default_scene();
    slosh_seed::seed(&scene, Path::new("."))
        .expect("default scene seeds")
        .0
}

/// A simulation of `case` after a few steps of a tilted frame, so that
/// velocities, shifting and flags are not trivial.
pub fn stepped(case: &Case) -> Simulation {
    let mut s = Simulation::new(case).unwrap();
    let th: f64 = 0.02;
    let frame = move |t: f64| {
        let mut f = FrameState::at_rest(t);
        let (c, sn) = (th.cos(), th.sin());
        f.rotation = [[c, 0.0, sn], [0.0, 1.0, 0.0], [-sn, 0.0, c]];
        f
    };
    for _ in 0..3 {
        s.step(&frame).unwrap();
    }
    s
}

/// Largest component difference over the largest component magnitude.
pub fn rel_error(gpu: &Data, cpu: &Data) -> f64 {
    let flat = |d: &Data| -> Vec<f64> {
        match d {
            Data::F32(v) => v.iter().map(|x| *x as f64).collect(),
            Data::U32(v) => v.iter().map(|x| *x as f64).collect(),
            Data::V3(v) => v.iter().flatten().map(|x| *x as f64).collect(),
            Data::Sym(v) => v.iter().flatten().map(|x| *x as f64).collect(),
            Data::Image(v) => v.iter().flatten().map(|x| *x as f64).collect(),
            other => panic!("no comparison for {other:?}"),
        }
    };
    let (g, c) = (flat(gpu), flat(cpu));
    assert_eq!(g.len(), c.len());
    let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-30);
    g.iter()
        .zip(&c)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

/// The pass `kind` on the CPU and on the device from the buffers of
/// `store` (the device gets only those its plan entry declares): the
/// device's buffers after the pass, and the CPU's store after it.
pub fn run_pair(
    gpu: &Gpu,
    sim: &mut Simulation,
    store: &slosh_solver::store::Store,
    kind: PassKind,
    pass: slosh_gpu::passes::Pass,
) -> (GpuBuffers, slosh_solver::store::Store) {
    let mut reference = store.clone();
    sim.run_pass_on(kind, &mut reference).unwrap();
    let spec = sim.plan().pass(kind).unwrap().clone();
    let bufs = GpuBuffers::upload(gpu, &store.subset(&spec.buffers())).unwrap();
    let n = sim.n_particles();
    let env = EnvUniform::new(
        sim.params(),
        sim.grid(),
        &sim.frame_acc(),
        n,
        sim.n_elements(),
    );
    let env = env_buffer(gpu, &env);
    let pipe = pass.compile(gpu, sim.plan()).unwrap();
    let mut enc = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    pipe.dispatch(gpu, &mut enc, &env, &bufs, n as u32).unwrap();
    gpu.queue.submit([enc.finish()]);
    (bufs, reference)
}

/// Run `kind` on the device from the CPU's store and compare its outputs
/// with the CPU pass on the same inputs.
pub fn check_pass(gpu: &Gpu, sim: &mut Simulation, kind: PassKind, pass: slosh_gpu::passes::Pass) {
    let store = sim.store().clone();
    let (bufs, reference) = run_pair(gpu, sim, &store, kind, pass);
    let spec = sim.plan().pass(kind).unwrap().clone();
    let n = sim.n_particles();
    for b in &spec.outputs {
        let got = bufs.read(gpu, *b, n).unwrap();
        let want = reference.data(*b).unwrap();
        let err = rel_error(&got, want);
        eprintln!("{kind:?} {b:?}: relative error {err:.2e}");
        assert!(
            err < 1e-5,
            "{kind:?} {b:?}: GPU differs from CPU by {err:.2e}"
        );
    }
}
