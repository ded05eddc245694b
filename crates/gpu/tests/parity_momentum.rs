//! Parity of the momentum pass with the CPU backend (see `common/mod.rs`
//! for the norm and the skip rule): the seeded cylinder with the default
//! physics (consistent shifting, free-slip walls), and the same case with
//! no-slip walls and surface tension (every switch of the shader on).

mod common;
mod variant;
use common::*;
use slosh_solver::plan::{Buffer, PassKind};
use variant::seeded_variant;

#[test]
fn momentum_matches_the_cpu_with_the_default_physics() {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(&seeded_cylinder());
    let p = sim.params().clone();
    assert!(p.shifting && p.sigma == 0.0);
    let pass = slosh_gpu::passes::momentum::pass(&p).unwrap();
    assert_eq!(pass.defines, ["SHIFTING"]);
    check_pass(&gpu, &mut sim, PassKind::Momentum, pass);
}

#[test]
fn momentum_matches_the_cpu_with_no_slip_and_surface_tension() {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(&seeded_variant());
    let p = sim.params().clone();
    assert!(p.sigma > 0.0 && p.normals);
    let spec = sim.plan().pass(PassKind::Momentum).unwrap();
    assert!(spec.inputs.contains(&Buffer::Elements) && spec.inputs.contains(&Buffer::Normal));
    let pass = slosh_gpu::passes::momentum::pass(&p).unwrap();
    assert_eq!(pass.defines, ["SHIFTING", "NO_SLIP", "SURFACE_TENSION"]);
    check_pass(&gpu, &mut sim, PassKind::Momentum, pass);
}

#[test]
fn momentum_refuses_the_energy_audit() {
    let case = seeded_cylinder();
    let mut p = slosh_solver::params::Params::from_case(&case).unwrap();
    p.energy_audit = true;
    assert!(matches!(
        slosh_gpu::passes::momentum::pass(&p),
        Err(slosh_gpu::GpuError::Unsupported(_))
    ));
}
