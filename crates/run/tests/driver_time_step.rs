//! The time step's limits: the capillary limit's value, and `run.json`
//! naming the limit that set the step and how often each did.

mod driver_common;
use driver_common::box_case;
use slosh_run::output::{read_csv, RunReport, RunStatus};
use slosh_run::progress::ProgressMode;
use slosh_run::{run_case, RunOptions};
use slosh_solver::params::Params;
use slosh_solver::passes::time_step::{capillary_limit, time_step_limit};
use slosh_solver::StepLimit;

/// A 5 cm cube, dr = 5 mm (h = 1 cm), 2.5 cm of water (500 particles),
/// surface tension `sigma`, a few steps.
fn cube(sigma: f64, extra: &str) -> slosh_case::Case {
    box_case(
        [0.05, 0.05, 0.05],
        0.005,
        0.025,
        &format!(
            // Appended to the case's [fluid] table.
            "surface_tension = {sigma}\n[output]\ntimeseries_interval = 1e-6\n\
             [guards]\nmax_density_deviation = 0.2\n{extra}"
        ),
    )
}

fn run(case: &slosh_case::Case, steps: u64) -> (RunReport, tempfile::TempDir) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut o = RunOptions::new(&dir);
    o.progress = ProgressMode::Quiet;
    o.max_steps = Some(steps);
    let rep = run_case(case, tmp.path(), &o).unwrap();
    assert_eq!(rep.status, RunStatus::Interrupted, "{}", rep.cause);
    assert_eq!(rep.steps, steps);
    // run.json on disk says the same.
    let disk = RunReport::read(&dir.join("run.json")).unwrap();
    assert_eq!(disk.dt_limits, rep.dt_limits);
    (rep, tmp)
}

#[test]
fn capillary_limit_has_its_analytic_value() {
    let p0 = Params::from_case(&cube(0.0, "")).unwrap();
    assert_eq!(capillary_limit(&p0), None, "no surface tension, no limit");
    let mut p = Params::from_case(&cube(0.0728, "")).unwrap();
    assert_eq!((p.h, p.rho0, p.sigma), (0.01, 1000.0, 0.0728));
    // 0.25 sqrt(1000 kg/m^3 (0.01 m)^3 / (2 pi 0.0728 N/m)), evaluated
    // independently (Python, math.sqrt): 0.01168918911120528 s.
    let dt = capillary_limit(&p).unwrap();
    assert!((dt - 0.011_689_189_111_205_28).abs() < 1e-15, "{dt}");
    // Liquid hydrogen (rho0 = 71, sigma = 1.9e-3 N/m) at h = 4 mm:
    // 0.004877445612640109 s.
    p.rho0 = 71.0;
    p.sigma = 1.9e-3;
    p.h = 0.004;
    let dt = capillary_limit(&p).unwrap();
    assert!((dt - 0.004_877_445_612_640_109).abs() < 1e-15, "{dt}");
    // It enters the step as a bound: at rest, with sigma large enough it
    // is the step and is named.
    p.sigma = 1e3;
    let cap = capillary_limit(&p).unwrap();
    let (dt, limit) = time_step_limit(&p, 0.0, 0.0);
    assert_eq!((dt, limit), (cap, StepLimit::Capillary));
    p.sigma = 1e-9;
    let (_, limit) = time_step_limit(&p, 0.0, 0.0);
    assert_eq!(limit, StepLimit::Cfl);
}

#[test]
fn run_json_counts_the_limit_that_set_each_step() {
    // Water's surface tension: the sound speed sets every step (the
    // capillary limit, 0.0117 s, is far above C h / c0 = 5e-4 s).
    let (rep, _t) = run(&cube(0.0728, ""), 12);
    let l = &rep.dt_limits;
    assert_eq!(l.total(), 12);
    assert_eq!(l.cfl + l.force, 12, "{l:?}");
    assert_eq!(l.capillary, 0);

    // 200 N/m on h = 1 cm: 0.25 sqrt(1000 1e-6 / (2 pi 200)) = 2.2e-4 s,
    // below the CFL step 0.25 0.01 / (c0 + u) with c0 = 10 sqrt(g 0.025)
    // = 4.95 m/s (5.05e-4 s): the capillary limit sets the step.
    let case = cube(200.0, "");
    let p = Params::from_case(&case).unwrap();
    let cap = capillary_limit(&p).unwrap();
    assert!((cap - 2.2302e-4).abs() < 1e-8, "{cap}");
    let tmp_steps = 12;
    let (rep, tmp) = run(&case, tmp_steps);
    let l = &rep.dt_limits;
    eprintln!("sigma = 200 N/m: {l:?}");
    assert_eq!(l.last, Some(StepLimit::Capillary));
    assert_eq!(l.total(), tmp_steps);
    assert_eq!(l.capillary, tmp_steps, "{l:?}");
    // And the step written is the capillary limit (f64 in the CSV).
    let ts = read_csv(&tmp.path().join("run/timeseries.csv")).unwrap();
    let dt = ts.column("dt").unwrap();
    assert_eq!(dt[1], cap);

    // A fixed step is named as such.
    let (rep, _t) = run(&cube(0.0, "[time]\nfixed_dt = 1e-4\n"), 5);
    assert_eq!(rep.dt_limits.fixed, 5);
    assert_eq!(rep.dt_limits.last, Some(StepLimit::Fixed));
}
