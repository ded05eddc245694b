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

fn allocated(s: &Simulation, b: Buffer) -> usize {
    s.buffers()
        .iter()
        .find(|x| x.0 == b)
        .map(|x| x.1)
        .unwrap_or(0)
}

#[test]
fn no_surface_tension_no_shifting_no_buffers() {
    // Without shifting, surface tension, detection or an output that
    // needs them, only the walls' image asks for the renormalised density
    // gradient; no surface pass and no surface buffer.
    let s =
        sim("[physics]\nshifting = false\ndiffusion = \"simple\"\nfree_surface = \"off\"").unwrap();
    let plan: &Plan = s.plan();
    plan.validate().unwrap();
    assert!(plan.has_pass(PassKind::Renormalisation));
    assert!(plan.has_buffer(Buffer::DensityGradient) && plan.has_buffer(Buffer::WallImage));
    assert!(!plan.has_pass(PassKind::Shifting));
    for b in [
        Buffer::Normal,
        Buffer::Shifting,
        Buffer::ShiftWall,
        Buffer::Lambda,
        Buffer::FreeSurface,
        Buffer::WallMoment,
        Buffer::Gamma,
    ] {
        assert!(!plan.has_buffer(b), "plan has {b:?}");
        assert_eq!(allocated(&s, b), 0, "simulation allocated {b:?}");
    }
    assert!(!plan.passes.iter().any(|p| p
        .options
        .iter()
        .any(|o| o == "surface_tension" || o == "consistent_shifting")));
    // The plan is serialisable for run reports.
    let json = serde_json::to_string(plan).unwrap();
    assert!(json.contains("momentum"));
}

#[test]
fn default_scheme_plans_every_term() {
    let s = sim("").unwrap();
    let plan = s.plan();
    for b in [
        Buffer::Normal,
        Buffer::Shifting,
        Buffer::ShiftWall,
        Buffer::Renormalisation,
        Buffer::DensityGradient,
        Buffer::FreeSurface,
        Buffer::Gamma,
    ] {
        assert!(plan.has_buffer(b), "missing {b:?}");
        let n = allocated(&s, b);
        assert!(n >= s.n_particles(), "{b:?} allocated {n}");
    }
    // Full diffusion without shifting or outputs: L and G, no detection
    // (with "auto", shifting is what asks for it).
    let s = sim("[physics]\ndiffusion = \"full\"\nshifting = false").unwrap();
    assert!(s.plan().has_buffer(Buffer::Renormalisation));
    assert!(s.plan().has_buffer(Buffer::DensityGradient));
    assert!(!s.plan().has_buffer(Buffer::FreeSurface));
    assert!(!s.plan().has_buffer(Buffer::Normal));
    assert!(!s.plan().has_buffer(Buffer::Gamma));
    // Shifting without detection: no free-surface treatment, so the
    // shifting pass reads neither flags nor normals.
    let s = sim("[physics]\nfree_surface = \"off\"").unwrap();
    let sh = s
        .plan()
        .passes
        .iter()
        .find(|p| p.kind == PassKind::Shifting)
        .unwrap();
    assert!(!sh.inputs.contains(&Buffer::FreeSurface));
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
