//! The plan: a switched-off term has no pass and no buffer.

mod common;
use common::*;
use slosh_solver::plan::{Buffer, PassKind, Plan};
use slosh_solver::{Simulation, SolverError};

fn sim(extra: &str) -> Result<Simulation, SolverError> {
    let mut s = BoxSpec::new([0.1, 0.05, 0.1], 0.0125, 0.05);
    s.extra_toml = extra.into();
    Simulation::new(&box_case(&s))
}

#[test]
fn no_surface_tension_no_shifting_no_buffers() {
    // The symmetric pressure gradient does not need free-surface detection,
    // so nothing asks for the renormalisation or the surface passes.
    let s = sim(
        "[physics]\nshifting = false\ndiffusion = \"simple\"\npressure_gradient = \"symmetric\"",
    )
    .unwrap();
    let plan: &Plan = s.plan();
    plan.validate().unwrap();
    assert!(!plan.has_pass(PassKind::Renormalisation));
    assert!(!plan.has_pass(PassKind::Gradients));
    for b in [
        Buffer::Normal,
        Buffer::Shifting,
        Buffer::Renormalisation,
        Buffer::Lambda,
        Buffer::FreeSurface,
        Buffer::DensityGradient,
        Buffer::WallMoment,
    ] {
        assert!(!plan.has_buffer(b), "plan has {b:?}");
        assert!(
            !s.buffers().iter().any(|x| x.0 == b),
            "simulation allocated {b:?}"
        );
    }
    assert!(!plan.passes.iter().any(|p| p
        .options
        .iter()
        .any(|o| o == "surface_tension" || o == "shifting")));
    // The plan is serialisable for run reports.
    let json = serde_json::to_string(plan).unwrap();
    assert!(json.contains("interaction"));
}

#[test]
fn default_scheme_plans_every_term() {
    let s = sim("").unwrap();
    let plan = s.plan();
    for b in [
        Buffer::Normal,
        Buffer::Shifting,
        Buffer::Renormalisation,
        Buffer::DensityGradient,
        Buffer::FreeSurface,
    ] {
        assert!(plan.has_buffer(b), "missing {b:?}");
        let n = s
            .buffers()
            .iter()
            .find(|x| x.0 == b)
            .map(|x| x.1)
            .unwrap_or(0);
        assert!(n >= s.n_particles(), "{b:?} allocated {n}");
    }
    // Full diffusion without shifting or outputs, symmetric pressure
    // gradient: L and G, no detection; the hydrostatic form needs no G.
    let s =
        sim("[physics]\ndiffusion = \"full\"\nshifting = false\npressure_gradient = \"symmetric\"")
            .unwrap();
    assert!(s.plan().has_buffer(Buffer::Renormalisation));
    assert!(s.plan().has_buffer(Buffer::DensityGradient));
    assert!(!s.plan().has_buffer(Buffer::FreeSurface));
    assert!(!s.plan().has_buffer(Buffer::Normal));
    let s = sim(
        "[physics]\ndiffusion = \"hydrostatic\"\nshifting = false\npressure_gradient = \"symmetric\"",
    )
    .unwrap();
    assert!(!s.plan().has_buffer(Buffer::DensityGradient));
    assert!(!s.plan().has_pass(PassKind::Gradients));
    // The default (wall-tangential) and the hybrid pressure gradients need
    // the free-surface flags, but not the normals (only shifting, surface
    // tension or an output use them), and the interaction pass says which
    // form it runs.
    for (extra, option) in [
        ("", "wall_tangential_pressure"),
        ("\npressure_gradient = \"hybrid\"", "difference_pressure"),
    ] {
        let s = sim(&format!("[physics]\nshifting = false{extra}")).unwrap();
        assert!(s.plan().has_buffer(Buffer::FreeSurface));
        assert!(!s.plan().has_buffer(Buffer::Normal));
        assert!(!s.plan().has_buffer(Buffer::Shifting));
        let inter = s
            .plan()
            .passes
            .iter()
            .find(|p| p.kind == PassKind::Interaction)
            .unwrap();
        assert_eq!(inter.options, vec![option.to_string()], "{extra}");
    }
    // Without detection both fall back to the symmetric form.
    let s = sim("[physics]\nshifting = false\nfree_surface = \"off\"").unwrap();
    assert!(!s.plan().has_buffer(Buffer::FreeSurface));
}

#[test]
fn missing_input_is_a_plan_error() {
    // Surface tension needs normals, which need free-surface detection.
    match sim("[fluid]\nsurface_tension = 0.07\n[physics]\nfree_surface = \"off\"") {
        Err(SolverError::Plan(msg)) => assert!(msg.contains("Normal"), "{msg}"),
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("plan with a missing input accepted"),
    }
}
