//! End-to-end tests of the run driver on a tiny box case (a few hundred
//! particles, square wall elements on the faces): a completed run and its
//! files, resume equal to an uninterrupted run, and a forced failure.

mod driver_common;
use driver_common::box_case;
use slosh_run::checkpoint::read_checkpoint;
use slosh_run::output::{read_csv, RunReport, RunStatus};
use slosh_run::progress::ProgressMode;
use slosh_run::{run_case, RunOptions};
use slosh_solver::Simulation;
use std::f64::consts::PI;
use std::path::Path;

/// 10 x 5 x 10 cm box, dr = 1 cm, 5 cm of water (250 particles), rolled
/// 3 deg about y at 2 Hz with a one-period ramp.
fn tiny_case(extra: &str) -> slosh_case::Case {
    box_case(
        [0.1, 0.05, 0.1],
        0.01,
        0.05,
        &format!(
            "[motion.rotation]\naxis = [0.0, 1.0, 0.0]\namplitude_deg = 3.0\nfrequency = 2.0\nramp_periods = 1.0\n\
             [output]\ntimeseries_interval = 0.005\nsnapshot_interval = 0.02\n{extra}"
        ),
    )
}

/// The driver tests need runs that complete: at five particles across the
/// depth the density guard's default (5 %) is a property of the physics'
/// tuning, not of the driver, so these runs allow 20 %.
const LENIENT: &str = "[guards]\nmax_density_deviation = 0.2\n";

fn opts(dir: &Path) -> RunOptions {
    let mut o = RunOptions::new(dir);
    o.progress = ProgressMode::Quiet;
    o
}

/// `timeseries.csv` of the completed run: one row per 5 ms from t = 0,
/// the motion law's angle, world-frame loads, a fluid starting at rest.
/// Returns the times.
fn check_timeseries(dir: &Path) -> Vec<f64> {
    let ts = read_csv(&dir.join("timeseries.csv")).unwrap();
    assert_eq!(ts.header[..3], ["t", "angle_deg", "Fx"]);
    let t = ts.column("t").unwrap();
    assert_eq!(t[0], 0.0);
    assert!(t.len() == 11 || t.len() == 12, "{} rows", t.len());
    for (k, w) in t.windows(2).enumerate() {
        // Each row is written at the first step at or past k * 5 ms, so rows
        // are 5 ms apart within one time step (< 1 ms here).
        assert!(w[1] >= (k + 1) as f64 * 0.005 - 1e-12 && w[1] < (k + 1) as f64 * 0.005 + 1e-3);
    }
    // The angle is the motion law: 3 deg ramp(t / 0.5) sin(4 pi t).
    let angle = ts.column("angle_deg").unwrap();
    for (ti, ai) in t.iter().zip(&angle) {
        let s = ti / 0.5;
        let ramp = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
        assert!(
            (ai - 3.0 * ramp * (4.0 * PI * ti).sin()).abs() < 1e-12,
            "t = {ti}"
        );
    }
    // World-frame loads are R(theta about y) applied to the tank-frame ones.
    let col = |name: &str| ts.column(name).unwrap();
    let (fx, fz, fxw, fzw, my, myw) = (
        col("Fx"),
        col("Fz"),
        col("Fx_world"),
        col("Fz_world"),
        col("My"),
        col("My_world"),
    );
    for i in 0..t.len() {
        let th = angle[i].to_radians();
        let (s, c) = th.sin_cos();
        let tol = 1e-9 * (fx[i].abs() + fz[i].abs());
        assert!((fxw[i] - (c * fx[i] + s * fz[i])).abs() <= tol);
        assert!((fzw[i] - (-s * fx[i] + c * fz[i])).abs() <= tol);
        assert!((myw[i] - my[i]).abs() <= 1e-12 * my[i].abs().max(1e-30));
    }
    // The fluid starts at rest: no kinetic energy, the potential is relative.
    assert_eq!(col("Ekin")[0], 0.0);
    assert!(col("Epot")[0].abs() < 1e-9);
    assert_eq!(col("dt")[0], 0.0);
    assert!(col("dt")[1] > 0.0);
    t
}

/// Snapshots of the completed run at 0, 0.02, 0.04 s with the default
/// fields, the first at the case's positions.
fn check_snapshots(dir: &Path, rep: &RunReport, case: &slosh_case::Case) {
    let n = case.fluid.position.len();
    assert_eq!(rep.outputs.snapshots, 3);
    let pvd = std::fs::read_to_string(dir.join("snapshots.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 3);
    for k in 1..=3 {
        let d = slosh_case::vtu::read_points_vtu(&dir.join(format!("snapshots/snap_{k:05}.vtu")))
            .unwrap();
        assert_eq!(d.points.len(), n);
        let names: Vec<&str> = d.scalars.iter().map(|s| s.0.as_str()).collect();
        assert_eq!(names, ["pressure", "density"]);
        assert_eq!(d.vectors[0].0, "velocity");
    }
    let first = slosh_case::vtu::read_points_vtu(&dir.join("snapshots/snap_00001.vtu")).unwrap();
    assert_eq!(first.points, case.fluid.position);
}

#[test]
fn completed_run_writes_every_file() {
    let case = tiny_case(&format!("[time]\nend = 0.05\n{LENIENT}"));
    let n = case.fluid.position.len();
    assert!(n > 100 && n < 1000, "{n} particles");
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let rep = run_case(&case, tmp.path(), &opts(&dir)).unwrap();
    assert_eq!(rep.status, RunStatus::Completed, "{}", rep.cause);
    assert!(rep.t >= 0.05 && rep.steps > 10);
    assert_eq!(rep.n_particles, n);
    assert_eq!(rep.n_elements, case.boundary.area.len());
    assert!(rep.pair_interactions > 0 && rep.pair_interactions_per_s > 0.0);
    assert!(rep.particle_steps_per_s > 0.0);
    // run.json on disk is the returned report.
    let disk = RunReport::read(&dir.join("run.json")).unwrap();
    assert_eq!(disk.status, RunStatus::Completed);
    assert_eq!(disk.steps, rep.steps);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(v["status"], "completed");
    assert!(v["plan"].is_object() || v["plan"].is_array());
    // Non-dimensional scale: box -> height 0.1 m, m_fluid = sum of masses.
    let ms = rep.moment_scale.as_ref().unwrap();
    assert_eq!(ms.length_is, "height");
    assert!((ms.length - 0.1).abs() < 1e-12);
    let m: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    assert!((ms.scale - m * 0.01 * PI * PI).abs() < 1e-9 * ms.scale);
    // The scene copy reads back as the case's scene.
    let scene = slosh_case::Scene::from_toml_str(
        &std::fs::read_to_string(dir.join("scene.toml")).unwrap(),
        Path::new("scene.toml"),
    )
    .unwrap();
    assert_eq!(scene, case.meta.scene);

    let t = check_timeseries(&dir);

    // Filtered moments: same times, moment and non-dimensional columns.
    let f = read_csv(&dir.join("timeseries_filtered.csv")).unwrap();
    assert_eq!(f.column("t").unwrap(), t);
    let (myf, mynd) = (f.column("My").unwrap(), f.column("My_nd").unwrap());
    for i in 0..t.len() {
        assert!((mynd[i] - myf[i] / ms.scale).abs() <= 1e-12 * myf[i].abs().max(1e-30));
    }
    let fig = rep.moments.as_ref().unwrap();
    assert!((fig.window[1] - t[t.len() - 1]).abs() < 1e-12);
    // Two periods (1 s) reach back past the start: the window starts at 0.
    assert_eq!(fig.window[0], 0.0);
    assert_eq!(fig.samples, t.len());

    check_snapshots(&dir, &rep, &case);
    // The final checkpoint is at the final state.
    let (ck, st) = read_checkpoint(&dir.join("checkpoint.npz")).unwrap();
    assert_eq!(ck.steps, rep.steps);
    assert_eq!(ck.t, rep.t);
    assert_eq!(st.rows as usize, t.len());

    // The folder is not reused without --force; with it, it is.
    let e = run_case(&case, tmp.path(), &opts(&dir))
        .unwrap_err()
        .to_string();
    assert!(e.contains("--force"), "{e}");
    let mut o = opts(&dir);
    o.force = true;
    o.t_end = Some(0.01);
    let rep2 = run_case(&case, tmp.path(), &o).unwrap();
    assert_eq!(rep2.status, RunStatus::Completed);
    assert!(rep2.t < 0.02);
    assert_eq!(rep2.outputs.snapshots, 1);
    assert!(!dir.join("snapshots/snap_00002.vtu").exists());
}

/// The time series of two runs: the same bytes (the sums behind the loads
/// and energies add in a fixed order, so they are bit-identical too).
fn assert_same_timeseries(straight: &Path, split: &Path) {
    let ta = std::fs::read_to_string(straight.join("timeseries.csv")).unwrap();
    let tb = std::fs::read_to_string(split.join("timeseries.csv")).unwrap();
    assert_eq!(ta.lines().count(), tb.lines().count());
    for (k, (a, b)) in ta.lines().zip(tb.lines()).enumerate() {
        assert_eq!(a, b, "timeseries.csv line {}", k + 1);
    }
}

#[test]
fn resume_equals_uninterrupted_run() {
    let case = tiny_case(&format!("[time]\nend = 1.0\n{LENIENT}"));
    let tmp = tempfile::tempdir().unwrap();
    let straight = tmp.path().join("straight");
    let split = tmp.path().join("split");
    let n_steps = 60;

    let mut o = opts(&straight);
    o.max_steps = Some(n_steps);
    // The straight run also writes a wall-clock checkpoint after every
    // step: writing one must not perturb the run.
    o.checkpoint_interval_wall_s = Some(1e-9);
    let a = run_case(&case, tmp.path(), &o).unwrap();
    assert_eq!(a.status, RunStatus::Interrupted);
    assert_eq!(a.steps, n_steps);

    let mut o = opts(&split);
    o.max_steps = Some(n_steps / 2);
    let b1 = run_case(&case, tmp.path(), &o).unwrap();
    assert_eq!(b1.status, RunStatus::Interrupted);
    assert!(b1.cause.contains("max_steps"), "{}", b1.cause);
    assert_eq!(b1.steps, n_steps / 2);
    // Simulate a crash after the checkpoint: rows past it must be dropped.
    let ts_path = split.join("timeseries.csv");
    let mut text = std::fs::read_to_string(&ts_path).unwrap();
    let ncol = text.lines().next().unwrap().split(',').count();
    text.push_str(&vec!["9"; ncol].join(","));
    text.push('\n');
    text.push_str("9,9");
    std::fs::write(&ts_path, text).unwrap();

    let mut o = opts(&split);
    o.resume = true;
    o.max_steps = Some(n_steps);
    let b2 = run_case(&case, tmp.path(), &o).unwrap();
    assert_eq!(b2.status, RunStatus::Interrupted);
    assert_eq!(b2.steps, n_steps);
    assert_eq!(b2.resumed, 1);
    assert_eq!(b2.t, a.t, "same physical time after the same steps");
    assert_eq!(b2.outputs.snapshots, a.outputs.snapshots);
    assert_eq!(b2.counters, a.counters);
    // The highest liquid at the heads goes on from the checkpoint.
    assert!(a.heads.as_ref().is_some_and(|h| h.samples > 1));
    assert_eq!(b2.heads, a.heads);

    // State: bit-identical.
    let (cka, _) = read_checkpoint(&straight.join("checkpoint.npz")).unwrap();
    let (ckb, _) = read_checkpoint(&split.join("checkpoint.npz")).unwrap();
    assert_eq!(cka.position, ckb.position);
    assert_eq!(cka.velocity, ckb.velocity);
    assert_eq!(cka.density_excess, ckb.density_excess);
    assert_eq!(cka.rates, ckb.rates);
    assert_eq!(cka.dt, ckb.dt);
    // Every snapshot: identical arrays.
    for k in 1..=a.outputs.snapshots {
        let name = format!("snapshots/snap_{k:05}.vtu");
        let da = slosh_case::vtu::read_points_vtu(&straight.join(&name)).unwrap();
        let db = slosh_case::vtu::read_points_vtu(&split.join(&name)).unwrap();
        assert_eq!(da, db, "{name}");
    }
    assert_eq!(
        std::fs::read_to_string(straight.join("snapshots.pvd")).unwrap(),
        std::fs::read_to_string(split.join("snapshots.pvd")).unwrap()
    );
    assert_same_timeseries(&straight, &split);
}

#[test]
fn unstable_case_fails_with_its_cause_and_a_loadable_state() {
    // A fixed time step ~20x the stable one.
    let case = tiny_case("[time]\nend = 1.0\nfixed_dt = 0.02\n");
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bad");
    let rep = run_case(&case, tmp.path(), &opts(&dir)).unwrap();
    assert_eq!(rep.status, RunStatus::Failed);
    assert!(!rep.status.is_success());
    let trip = rep.failure.clone().expect("a failed run names its guard");
    eprintln!("forced failure: {}", rep.cause);
    assert!(
        rep.cause.contains(&format!("guard `{}`", trip.guard)),
        "{}",
        rep.cause
    );
    assert!(rep.cause.contains(&trip.cause));
    assert!(!rep.cause.contains('\n'));
    assert!(
        ["non_finite", "density", "leak", "dt_collapse", "neighbours"]
            .contains(&trip.guard.as_str())
    );
    let disk = RunReport::read(&dir.join("run.json")).unwrap();
    assert_eq!(disk.status, RunStatus::Failed);
    assert_eq!(disk.failure, Some(trip.clone()));
    // The last good state: loadable, finite, one step before the trip.
    let (ck, _) = read_checkpoint(&dir.join("checkpoint.npz")).unwrap();
    assert_eq!(ck.steps, rep.steps);
    assert!(
        trip.step >= ck.steps,
        "trip at step {} after {} good steps",
        trip.step,
        ck.steps
    );
    assert!(ck.position.iter().flatten().all(|v| v.is_finite()));
    let sim = Simulation::from_checkpoint(&case, &ck).unwrap();
    assert_eq!(sim.steps(), ck.steps);
    let d = slosh_case::vtu::read_points_vtu(&dir.join("failed_state.vtu")).unwrap();
    assert_eq!(d.points.len(), case.fluid.position.len());
    assert!(d.scalars.iter().any(|s| s.0 == "pressure"));
}

#[test]
fn motion_table_is_found_beside_the_case() {
    // Pitch 2 deg sin(2 pi 3 t) sampled every 5 ms over 0.1 s, and a
    // surge at 2 mm/s (linear, so the spline is exact).
    let tmp = tempfile::tempdir().unwrap();
    let mut csv = String::from("t, roll_deg, pitch_deg, yaw_deg, x, y, z\n");
    for k in 0..=20 {
        let t = k as f64 * 0.005;
        csv.push_str(&format!(
            "{t},0,{},0,{},0,0\n",
            2.0 * (2.0 * PI * 3.0 * t).sin(),
            0.002 * t
        ));
    }
    std::fs::write(tmp.path().join("pitch.csv"), csv).unwrap();
    let case = box_case(
        [0.1, 0.05, 0.1],
        0.01,
        0.05,
        &format!("[motion.table]\npath = \"pitch.csv\"\n[output]\ntimeseries_interval = 0.005\n{LENIENT}"),
    );
    let dir = tmp.path().join("run");
    let mut o = opts(&dir);
    o.max_steps = Some(15);
    let rep = run_case(&case, tmp.path(), &o).unwrap();
    // Default end time: the table's last time.
    assert_eq!(rep.t_end, 0.1);
    assert_eq!(rep.status, RunStatus::Interrupted);
    let ts = read_csv(&dir.join("timeseries.csv")).unwrap();
    let (t, a) = (ts.column("t").unwrap(), ts.column("angle_deg").unwrap());
    assert!(t.len() > 2);
    for (ti, ai) in t.iter().zip(&a) {
        // Spline of a sine sampled at (2 pi 3 Hz)(5 ms) = 0.094 rad per knot:
        // interpolation error ~ (5/384) 0.094^4 2 deg ~ 2e-6 deg, plus the
        // natural end condition near t = 0 (the sine's curvature is 0 there).
        assert!(
            (ai - 2.0 * (2.0 * PI * 3.0 * ti).sin()).abs() < 1e-3,
            "t = {ti}: {ai}"
        );
    }
    // The pivot's displacement, with a table (and only then, or with a
    // harmonic translation).
    let (dx, dy) = (ts.column("dx").unwrap(), ts.column("dy").unwrap());
    for ((ti, x), y) in t.iter().zip(&dx).zip(&dy) {
        assert!(
            (x - 0.002 * ti).abs() < 1e-12 && *y == 0.0,
            "t = {ti}: {x}, {y}"
        );
    }
}
