//! Two runs of the same case write the same files, bit for bit, whatever
//! the number of threads: every reduction that feeds an output (loads,
//! momentum loads, energies, the energy audit, the wall bounce's force,
//! probes, the time step's maxima) adds in an order fixed by the particle
//! count alone (`slosh_solver::reduce`).

mod driver_common;
use driver_common::box_case;
use slosh_run::output::RunStatus;
use slosh_run::progress::ProgressMode;
use slosh_run::{run_case, RunOptions};
use std::path::Path;

/// The small box at dr = 5 mm (2000 particles, 1600 wall elements: more
/// than one chunk of the ordered reductions each) rolled at 2 Hz, with
/// every reduction-fed output on: loads (with the no-slip shear and the
/// wall image), energies, the audit, a height and a pressure probe.
fn case() -> slosh_case::Case {
    box_case(
        [0.1, 0.05, 0.1],
        0.005,
        0.05,
        "[motion.rotation]\naxis = [0.0, 1.0, 0.0]\namplitude_deg = 4.0\nfrequency = 2.0\nramp_periods = 0.5\n\
         [physics]\nwall = \"no_slip\"\n\
         [output]\ntimeseries_interval = 0.001\nsnapshot_interval = 0.005\nenergy_audit = true\n\
         [time]\nend = 0.012\n\
         [guards]\nmax_density_deviation = 0.2\n\
         [[probes]]\nname = \"h\"\nkind = \"height\"\npoint = [0.03, 0.0, -0.05]\n\
         [[probes]]\nname = \"p\"\nkind = \"pressure\"\npoint = [0.05, 0.0, -0.03]\n",
    )
}

/// Run `case` into `dir` on a pool of `threads` rayon threads.
fn run_on(case: &slosh_case::Case, dir: &Path, threads: usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut o = RunOptions::new(dir);
    o.progress = ProgressMode::Quiet;
    let rep = pool.install(|| run_case(case, dir.parent().unwrap(), &o).unwrap());
    assert_eq!(rep.status, RunStatus::Completed, "{}", rep.cause);
}

/// `run.json` without what depends on the wall clock or the machine.
fn report_figures(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("run.json")).unwrap()).unwrap();
    let m = v.as_object_mut().unwrap();
    for k in [
        "wall_s",
        "pair_interactions_per_s",
        "particle_steps_per_s",
        "device",
    ] {
        assert!(m.remove(k).is_some(), "run.json has no `{k}`");
    }
    v
}

/// Every file of two run folders byte for byte (the checkpoint by its
/// arrays: its state.json holds the wall time), and run.json's figures.
fn assert_same_folders(a: &Path, b: &Path) {
    for name in [
        "timeseries.csv",
        "timeseries_filtered.csv",
        "scene.toml",
        "snapshots.pvd",
        "snapshots/snap_00001.vtu",
        "snapshots/snap_00002.vtu",
        "snapshots/snap_00003.vtu",
    ] {
        let (x, y) = (
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
        );
        assert!(x == y, "{name} differs between {a:?} and {b:?}");
    }
    assert_eq!(report_figures(a), report_figures(b));
    let (ca, _) = slosh_run::checkpoint::read_checkpoint(&a.join("checkpoint.npz")).unwrap();
    let (cb, _) = slosh_run::checkpoint::read_checkpoint(&b.join("checkpoint.npz")).unwrap();
    assert_eq!(ca, cb);
}

#[test]
fn runs_write_identical_files_on_any_number_of_threads() {
    let case = case();
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        tmp.path().join("two_a"),
        tmp.path().join("two_b"),
        tmp.path().join("one"),
    );
    assert!(case.fluid.position.len() > slosh_solver::reduce::CHUNK);
    assert!(case.boundary.area.len() > slosh_solver::reduce::CHUNK);
    run_on(&case, &a, 2);
    run_on(&case, &b, 2);
    run_on(&case, &c, 1);
    // The outputs under test are really there and move: loads from the
    // pressure, the fluid's balance, the audit's work, both probes.
    let ts = slosh_run::output::read_csv(&a.join("timeseries.csv")).unwrap();
    for col in ["My", "Fx_fluid", "Ekin", "W_viscous", "probe_h", "probe_p"] {
        let v = ts.column(col).unwrap_or_else(|| panic!("no column {col}"));
        assert!(
            v.iter().any(|x| *x != v[1]),
            "column {col} is constant: {v:?}"
        );
    }
    assert_same_folders(&a, &b);
    assert_same_folders(&a, &c);
}
