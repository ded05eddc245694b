//! Parity of the gradients pass with the CPU backend (see `common/mod.rs`
//! for the norm and the skip rule): the default physics (free-surface
//! flags and normals on) and free-surface detection off (G alone). The
//! flags must match exactly; the particles where they differ are listed.

mod common;
use common::*;
use slosh_case::scene::Switch;
use slosh_case::{Case, Scene};
use slosh_gpu::Gpu;
use slosh_solver::passes::gradients::{LAMBDA_INTERIOR, LAMBDA_SURFACE};
use slosh_solver::plan::{Buffer, PassKind};
use slosh_solver::Simulation;
use std::path::Path;

fn cylinder(free_surface: Switch) -> Case {
    let mut scene = Scene::default_scene();
    scene.physics.free_surface = free_surface;
    slosh_seed::seed(&scene, Path::new("."))
        .expect("default scene seeds")
        .0
}

/// The flags of the GPU pass against the CPU's, particle by particle:
/// prints the counts (surface, candidates, candidates flagged) and each
/// particle whose flag differs with its lambda and candidate normal;
/// returns how many differ.
fn flag_mismatches(gpu: &Gpu, sim: &mut Simulation) -> usize {
    let kind = PassKind::Gradients;
    let store = sim.store().clone();
    let (bufs, reference) = run_pair(
        gpu,
        sim,
        &store,
        kind,
        slosh_gpu::passes::gradients::pass(sim.params()),
    );
    let n = sim.n_particles();
    let got = bufs.read(gpu, Buffer::FreeSurface, n).unwrap();
    let got = match got {
        slosh_solver::store::Data::U32(v) => v,
        other => panic!("flags read back as {other:?}"),
    };
    let want = reference.get::<u32>(Buffer::FreeSurface).unwrap();
    let lambda = store.get::<f32>(Buffer::Lambda).unwrap();
    let cand = store.get::<[f32; 3]>(Buffer::CandidateNormal).unwrap();
    let is_cand = |i: usize| lambda[i] > LAMBDA_SURFACE && lambda[i] <= LAMBDA_INTERIOR;
    let surface = want.iter().filter(|f| **f != 0).count();
    let candidates = (0..n).filter(|i| is_cand(*i)).count();
    let cand_free = (0..n).filter(|i| is_cand(*i) && want[*i] != 0).count();
    eprintln!(
        "{n} particles: {surface} on the free surface, {candidates} candidates, \
         {cand_free} candidates flagged"
    );
    let mut differ = 0;
    for i in 0..n {
        if got[i] != want[i] {
            differ += 1;
            eprintln!(
                "particle {i}: GPU flag {} CPU flag {}, lambda {}, candidate normal {:?}",
                got[i], want[i], lambda[i], cand[i]
            );
        }
    }
    // The test must see both branches of the candidate rule.
    assert!(surface > 0 && cand_free > 0 && cand_free < candidates);
    differ
}

#[test]
fn gradients_match_the_cpu_with_the_free_surface() {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(&cylinder(Switch::Auto));
    let p = sim.params();
    assert!(p.free_surface && p.normals && p.shifting);
    let spec = sim.plan().pass(PassKind::Gradients).unwrap();
    assert!(spec.outputs.contains(&Buffer::FreeSurface) && spec.outputs.contains(&Buffer::Normal));
    let differ = flag_mismatches(&gpu, &mut sim);
    assert_eq!(differ, 0, "{differ} free-surface flags differ");
    let pass = slosh_gpu::passes::gradients::pass(sim.params());
    check_pass(&gpu, &mut sim, PassKind::Gradients, pass);
}

#[test]
fn gradients_match_the_cpu_without_the_free_surface() {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(&cylinder(Switch::Off));
    assert!(!sim.params().free_surface && !sim.params().normals);
    let spec = sim.plan().pass(PassKind::Gradients).unwrap();
    assert_eq!(spec.outputs, [Buffer::DensityGradient]);
    let pass = slosh_gpu::passes::gradients::pass(sim.params());
    assert!(pass.defines.is_empty());
    check_pass(&gpu, &mut sim, PassKind::Gradients, pass);
}
