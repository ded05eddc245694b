//! The plan: a switched-off term has no pass and no buffer.

mod common;
use common::*;
use slosh_solver::plan::{Buffer, PassKind, Plan};
use slosh_solver::store::Data;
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
    // A plan whose gradients pass is taken out: the momentum pass reads
    // the normals (surface tension) that no earlier pass writes.
    let s = sim("[fluid]\nsurface_tension = 0.07").unwrap();
    let mut plan: Plan = s.plan().clone();
    plan.validate().unwrap();
    plan.passes.retain(|p| p.kind != PassKind::Gradients);
    match plan.validate() {
        Err(SolverError::Plan(msg)) => {
            assert!(msg.contains("which no earlier pass writes"), "{msg}")
        }
        other => panic!("plan with a missing input accepted: {other:?}"),
    }
}

#[test]
fn surface_tension_without_free_surface_detection_is_refused() {
    // Surface tension acts on the free surface: switching its detection
    // off is a contradiction, refused with both keys named.
    match sim("[fluid]\nsurface_tension = 0.07\n[physics]\nfree_surface = \"off\"") {
        Err(SolverError::InvalidCase(msg)) => {
            assert!(
                msg.contains("free_surface") && msg.contains("surface_tension"),
                "{msg}"
            )
        }
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("surface tension without detection accepted"),
    }
}

/// The scenes the plan test runs: each switch of the plan on and off.
const CONFIGS: [&str; 6] = [
    "",
    "[physics]\nshifting = false\ndiffusion = \"simple\"\nfree_surface = \"off\"\npenetration_guard = false",
    "[physics]\nwall = \"no_slip\"\ndiffusion = \"hydrostatic\"\n[fluid]\nsurface_tension = 0.07\n[output]\nenergy_audit = true",
    "[physics]\nfreeze_positions = true\nfree_surface = \"on\"\nshifting = false\n[output]\nenergy_audit = true",
    "[physics]\ndiffusion = \"none\"\n[output]\nfields = [\"normal\"]\n[[probes]]\nname = \"gauge\"\nkind = \"height\"\npoint = [0.0, 0.0, -0.05]\n[[probes]]\nname = \"floor\"\nkind = \"pressure\"\npoint = [0.0, 0.0, -0.05]\nradius = 0.02",
    "[physics]\nshifting = true\nfree_surface = \"off\"\n[output]\nenergy_audit = true",
];

/// Bit-exact equality of two buffers (Rust's float formatting is
/// shortest-round-trip, so equal text is equal bits).
fn same(a: &Data, b: &Data) -> bool {
    match (a, b) {
        (Data::Cells(x), Data::Cells(y)) => x.cell == y.cell && x.start == y.start,
        (Data::Elements(_), Data::Elements(_)) => true,
        _ => format!("{a:?}") == format!("{b:?}"),
    }
}

fn stepped(extra: &str) -> Simulation {
    let mut s = sim(extra).unwrap_or_else(|e| panic!("{extra}: {e}"));
    // A few steps under a tilted frame, so that every buffer holds a
    // non-trivial value (velocities, shifting, bounces, flags).
    let frame = tilted_frame(0.05);
    for _ in 0..3 {
        s.step(&frame).unwrap();
    }
    s
}

#[test]
fn passes_read_only_their_declared_buffers() {
    // Every pass of the plan runs on a store that holds only the buffers
    // it declares and writes there, bit for bit, what it writes on the
    // simulation's full store; a read of anything else fails.
    for extra in CONFIGS {
        let mut s = stepped(extra);
        let full = s.store().clone();
        let passes = s.plan().passes.clone();
        for spec in &passes {
            let mut reference = full.clone();
            s.run_pass_on(spec.kind, &mut reference)
                .unwrap_or_else(|e| panic!("{:?} on the full store ({extra}): {e}", spec.kind));
            let mut only = full.subset(&spec.buffers());
            s.run_pass_on(spec.kind, &mut only).unwrap_or_else(|e| {
                panic!("{:?} read an undeclared buffer ({extra}): {e}", spec.kind)
            });
            for b in &spec.outputs {
                let (x, y) = (only.data(*b).unwrap(), reference.data(*b).unwrap());
                assert!(
                    same(x, y),
                    "{:?} wrote {b:?} differently from its declared inputs ({extra})",
                    spec.kind
                );
            }
            // The held buffers are exactly the declared ones: a pass does
            // not leave an undeclared output behind.
            assert_eq!(only.held(), spec.buffers(), "{:?} ({extra})", spec.kind);
        }
        let loads = s.plan().pass(PassKind::Loads).unwrap().buffers();
        let only = full.subset(&loads);
        // The loads are parallel sums, whose order (and last bits) vary from
        // call to call: equal to 1e-12 of the weight.
        let close = |a: slosh_solver::Loads, b: slosh_solver::Loads, what: &str| {
            let w = 9.81
                * s.store()
                    .get::<f32>(Buffer::Mass)
                    .unwrap()
                    .iter()
                    .map(|&m| m as f64)
                    .sum::<f64>();
            for k in 0..3 {
                assert!(
                    (a.force[k] - b.force[k]).abs() < 1e-12 * w,
                    "{what} force ({extra})"
                );
                assert!(
                    (a.moment[k] - b.moment[k]).abs() < 1e-12 * w,
                    "{what} moment ({extra})"
                );
            }
        };
        close(s.loads_on(&only).unwrap(), s.loads(), "wall loads");
        close(
            s.momentum_loads_on(&only).unwrap(),
            s.momentum_loads(),
            "fluid loads",
        );
        if let Some(p) = s.plan().pass(PassKind::Probes) {
            let only = full.subset(&p.buffers());
            let v = s.probe_values_on(&only).unwrap();
            assert_eq!(v, s.probe_values());
            assert_eq!(v.len(), 2, "{extra}");
        }
    }
}

#[test]
fn a_pass_missing_a_declared_buffer_fails() {
    // The test above would catch an undeclared read: here a pass runs on a
    // store that lacks one buffer it reads, on purpose, and must fail
    // naming it, not read stale or default data.
    let mut s = stepped("");
    let full = s.store().clone();
    for (kind, drop) in [
        (PassKind::Geometry, Buffer::Density),
        (PassKind::Kick, Buffer::Elements),
        (PassKind::Kick, Buffer::Shifting),
        (PassKind::Continuity, Buffer::DensityGradient),
        (PassKind::Momentum, Buffer::WallImage),
        (PassKind::GridSort, Buffer::Normal),
    ] {
        let spec = s.plan().pass(kind).unwrap().clone();
        assert!(spec.buffers().contains(&drop), "{kind:?} declares {drop:?}");
        let keep: Vec<Buffer> = spec.buffers().into_iter().filter(|b| *b != drop).collect();
        let mut only = full.subset(&keep);
        match s.run_pass_on(kind, &mut only) {
            Err(SolverError::Plan(msg)) => {
                assert!(msg.contains(&format!("{drop:?}")), "{kind:?}: {msg}")
            }
            other => panic!("{kind:?} without {drop:?}: {other:?}"),
        }
    }
    let loads = s.plan().pass(PassKind::Loads).unwrap().buffers();
    let keep: Vec<Buffer> = loads
        .into_iter()
        .filter(|b| *b != Buffer::WallImage)
        .collect();
    assert!(s.loads_on(&full.subset(&keep)).is_err());
}

#[test]
fn the_plan_is_the_schedule() {
    // The step runs the plan's passes in its order: the evaluation, the
    // time step, the kick, continuity, the drift and the sort last, which
    // carries what the outputs read after the step.
    let s = sim("").unwrap();
    let kinds: Vec<PassKind> = s.plan().passes.iter().map(|p| p.kind).collect();
    use PassKind as K;
    assert_eq!(
        kinds,
        [
            K::Geometry,
            K::Renormalisation,
            K::Gradients,
            K::Shifting,
            K::Momentum,
            K::TimeStep,
            K::Kick,
            K::Continuity,
            K::Integrate,
            K::GridSort
        ]
    );
    let sort = s.plan().pass(K::GridSort).unwrap();
    for b in [
        Buffer::Acceleration,
        Buffer::WallImage,
        Buffer::DensityGradient,
    ] {
        assert!(sort.outputs.contains(&b), "the sort carries {b:?}");
    }
    assert!(!sort.outputs.contains(&Buffer::Lambda));
    // Allocated buffers are the plan's, nothing more.
    let planned: Vec<Buffer> = s.plan().buffers.iter().map(|b| b.buffer).collect();
    for (b, _, _) in s.buffers() {
        assert!(planned.contains(&b), "{b:?} allocated but not planned");
    }
}
