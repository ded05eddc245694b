//! Guards: a time step far above the stability limit stops the run with a
//! guard naming the cause, and the state left is the last good step.

mod common;
use common::*;
use slosh_solver::{FrameState, Simulation, SolverError};

#[test]
fn oversized_fixed_dt_trips_a_guard_and_keeps_the_last_good_state() {
    let mut s = BoxSpec::new([0.1, 0.05, 0.1], 0.0125, 0.05);
    // Acoustic limit 0.25 h / c0 = 0.25 * 0.025 / 7.0 ~ 9e-4 s; 20x above.
    s.extra_toml = "[time]\nfixed_dt = 0.018".into();
    let case = box_case(&s);
    let mut sim = Simulation::new(&case).unwrap();
    let frame = |t: f64| FrameState::at_rest(t);
    let mut err = None;
    let mut good_steps = 0;
    for _ in 0..200 {
        match sim.step(&frame) {
            Ok(_) => good_steps += 1,
            Err(e) => {
                err = Some(e);
                break;
            }
        }
    }
    let e = err.expect("no guard tripped in 200 oversized steps");
    match &e {
        SolverError::Guard(g) => {
            assert!(
                ["density", "leak", "non_finite", "neighbours"].contains(&g.guard.as_str()),
                "{g:?}"
            );
            assert!(!g.cause.is_empty());
            assert_eq!(g.step, good_steps + 1);
            let (id, _) = g.particle.expect("worst particle named");
            assert!(id < sim.n_particles());
        }
        other => panic!("not a guard: {other}"),
    }
    assert_eq!(sim.steps(), good_steps);
    let snap = sim.snapshot();
    assert!(snap
        .position
        .iter()
        .all(|p| p.iter().all(|c| c.is_finite())));
    assert!(snap
        .velocity
        .iter()
        .all(|p| p.iter().all(|c| c.is_finite())));
    assert!(snap.density.iter().all(|d| d.is_finite()));
    // The last good state passes the density guard (its default, 20 %).
    let limit = slosh_case::scene::Guards::default().max_density_deviation as f32;
    assert!(snap
        .density
        .iter()
        .all(|d| ((d - 1000.0) / 1000.0).abs() <= limit));
}

#[test]
fn checkpoint_continues_exactly() {
    let s = BoxSpec::new([0.1, 0.05, 0.1], 0.0125, 0.05);
    let case = box_case(&s);
    let frame = |t: f64| FrameState::at_rest(t);
    let mut a = Simulation::new(&case).unwrap();
    for _ in 0..5 {
        a.step(&frame).unwrap();
    }
    let ck = a.checkpoint();
    let mut b = Simulation::from_checkpoint(&case, &ck).unwrap();
    for _ in 0..5 {
        a.step(&frame).unwrap();
        b.step(&frame).unwrap();
    }
    assert_eq!(a.time(), b.time());
    assert_eq!(a.snapshot(), b.snapshot());
}
