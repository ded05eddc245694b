//! Parity of the continuity pass with the CPU backend (see
//! `common/mod.rs` for the norm and the skip rule): the seeded cylinder
//! with the default physics (full δ term, consistent shifting), the same
//! case with no-slip walls, surface tension and the hydrostatic δ term, and
//! the default case with the simple and no δ term.

mod common;
mod variant;
use common::*;
use slosh_case::scene::Diffusion;
use slosh_solver::plan::PassKind;
use variant::seeded_variant;

fn check(case: &slosh_case::Case, define: &str) {
    let Some(gpu) = gpu() else { return };
    let mut sim = stepped(case);
    let pass = slosh_gpu::passes::continuity::pass(sim.params()).unwrap();
    assert_eq!(pass.defines, [define, "SHIFTING"]);
    check_pass(&gpu, &mut sim, PassKind::Continuity, pass);
}

#[test]
fn continuity_matches_the_cpu_with_the_default_physics() {
    check(&seeded_cylinder(), "DIFFUSION_FULL");
}

#[test]
fn continuity_matches_the_cpu_with_the_hydrostatic_term() {
    check(&seeded_variant(), "DIFFUSION_HYDROSTATIC");
}

#[test]
fn continuity_matches_the_cpu_with_the_simple_and_no_term() {
    let mut case = seeded_cylinder();
    for (d, define) in [
        (Diffusion::Simple, "DIFFUSION_SIMPLE"),
        (Diffusion::None, "DIFFUSION_NONE"),
    ] {
        case.meta.scene.physics.diffusion = d;
        check(&case, define);
    }
}

#[test]
fn continuity_refuses_the_energy_audit() {
    let case = seeded_cylinder();
    let mut p = slosh_solver::params::Params::from_case(&case).unwrap();
    p.energy_audit = true;
    assert!(matches!(
        slosh_gpu::passes::continuity::pass(&p),
        Err(slosh_gpu::GpuError::Unsupported(_))
    ));
}
