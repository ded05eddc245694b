//! Parity of the shifting pass with the CPU backend (see `common/mod.rs`
//! for the norm and the skip rule), on the seeded cylinder with the
//! default physics: shifting with the free-surface treatment (flags and
//! normals from the CPU's gradients pass). No velocity reaches the cap
//! there, so a second test pushes some over it through their wall term.

mod common;
use common::*;
use slosh_gpu::Gpu;
use slosh_solver::kernel::Kernel;
use slosh_solver::passes::shifting::Consts;
use slosh_solver::plan::{Buffer, PassKind};
use slosh_solver::store::Store;
use slosh_solver::Simulation;

fn consts(sim: &Simulation) -> Consts {
    let p = sim.params();
    Consts::new(p, &Kernel::new(p.h))
}

/// Velocities of `du` at the cap (to rounding).
fn capped(du: &[[f32; 3]], cap: f32) -> usize {
    du.iter()
        .filter(|v| {
            let m = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            (m - cap).abs() < 1e-5 * cap
        })
        .count()
}

/// The pass on both backends from `store`: (GPU, CPU) shifting velocities.
fn both(gpu: &Gpu, sim: &mut Simulation, store: &Store) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    let kind = PassKind::Shifting;
    let (bufs, reference) = run_pair(
        gpu,
        sim,
        store,
        kind,
        slosh_gpu::passes::shifting::pass(sim.params()),
    );
    let n = sim.n_particles();
    let got = match bufs.read(gpu, Buffer::Shifting, n).unwrap() {
        slosh_solver::store::Data::V3(v) => v,
        other => panic!("shifting read back as {other:?}"),
    };
    let want = reference
        .get::<[f32; 3]>(Buffer::Shifting)
        .unwrap()
        .to_vec();
    (got, want)
}

#[test]
fn shifting_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(&seeded_cylinder());
    let p = sim.params().clone();
    assert!(p.shifting && p.normals);
    let spec = sim.plan().pass(PassKind::Shifting).unwrap().clone();
    assert!(spec.inputs.contains(&Buffer::FreeSurface) && spec.inputs.contains(&Buffer::Normal));
    // What the comparison covers: free-surface particles (zeroed) and the
    // rest (their neighbours with the normal part removed).
    let mut reference = sim.store().clone();
    sim.run_pass_on(PassKind::Shifting, &mut reference).unwrap();
    let du = reference.get::<[f32; 3]>(Buffer::Shifting).unwrap();
    let flags = reference.get::<u32>(Buffer::FreeSurface).unwrap();
    let surface = flags.iter().filter(|f| **f != 0).count();
    let cap = consts(&sim).cap;
    eprintln!(
        "{} particles: {surface} on the free surface, {} capped at {cap}",
        du.len(),
        capped(du, cap)
    );
    assert!(surface > 0);
    let pass = slosh_gpu::passes::shifting::pass(&p);
    assert_eq!(pass.defines, ["SURFACE"]);
    check_pass(&gpu, &mut sim, PassKind::Shifting, pass);
}

#[test]
fn capped_shifting_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(&seeded_cylinder());
    let c = consts(&sim);
    // A wall term of 3 cap / scale on every seventh particle puts its
    // velocity over the cap (unless it is on the free surface).
    let mut store = sim.store().clone();
    let push = 3.0 * c.cap / c.scale;
    for (i, w) in store
        .get_mut::<[f32; 3]>(Buffer::ShiftWall)
        .unwrap()
        .iter_mut()
        .enumerate()
    {
        if i % 7 == 0 {
            w[0] += push;
            w[2] -= push;
        }
    }
    let (got, want) = both(&gpu, &mut sim, &store);
    let n_capped = capped(&want, c.cap);
    eprintln!("{} particles, {n_capped} capped at {}", want.len(), c.cap);
    assert!(n_capped > 100);
    let err = rel_error(
        &slosh_solver::store::Data::V3(got),
        &slosh_solver::store::Data::V3(want),
    );
    eprintln!("Shifting (capped) Shifting: relative error {err:.2e}");
    assert!(err < 1e-5, "capped shifting differs by {err:.2e}");
}
