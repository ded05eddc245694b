//! Interruption (the Ctrl-C path) in its own test binary: the interrupt
//! flag is process-wide, so no other run may share the process.

mod driver_common;
use driver_common::box_case;
use slosh_run::output::{read_csv, RunStatus};
use slosh_run::progress::ProgressMode;
use slosh_run::{
    clear_interrupt, install_interrupt_handler, interrupt_requested, request_interrupt, run_case,
    RunOptions,
};

#[test]
fn interrupt_checkpoints_and_resume_completes() {
    let case = box_case(
        [0.1, 0.05, 0.1],
        0.01,
        0.05,
        "[output]\ntimeseries_interval = 0.002\nloads = false\n[time]\nend = 0.02\n[guards]\nmax_density_deviation = 0.2\n",
    );
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut o = RunOptions::new(&dir);
    o.progress = ProgressMode::Log;
    // As if Ctrl-C had been pressed before the first step.
    request_interrupt();
    let rep = run_case(&case, tmp.path(), &o).unwrap();
    assert_eq!(rep.status, RunStatus::Interrupted);
    assert!(rep.cause.starts_with("interrupted"), "{}", rep.cause);
    assert_eq!(rep.steps, 0);
    assert!(dir.join("checkpoint.npz").is_file());
    assert!(interrupt_requested());
    clear_interrupt();
    // Loads off: no force columns, no filtered file, no moment figures.
    let ts = read_csv(&dir.join("timeseries.csv")).unwrap();
    assert!(ts.column_index("Fx").is_none() && ts.column_index("Ekin").is_some());
    assert_eq!(ts.rows.len(), 1);
    o.resume = true;
    let rep = run_case(&case, tmp.path(), &o).unwrap();
    assert_eq!(rep.status, RunStatus::Completed, "{}", rep.cause);
    assert!(rep.t >= 0.02);
    assert_eq!(rep.resumed, 1);
    assert!(rep.moment_scale.is_none() && rep.moments.is_none());
    assert!(!dir.join("timeseries_filtered.csv").exists());
    let ts = read_csv(&dir.join("timeseries.csv")).unwrap();
    assert!(ts.rows.len() >= 11, "{} rows", ts.rows.len());
    // Resuming needs a checkpoint.
    let e = run_case(&case, tmp.path(), &{
        let mut o = RunOptions::new(tmp.path().join("none"));
        o.resume = true;
        o
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("checkpoint.npz"), "{e}");

    // A real SIGTERM (what Slurm sends at the time limit) mid-run: the
    // handler turns it into an orderly stop with a checkpoint. Without the
    // handler the signal would kill this test process.
    #[cfg(unix)]
    {
        assert!(install_interrupt_handler());
        clear_interrupt();
        let dir = tmp.path().join("term");
        let mut o = RunOptions::new(&dir);
        o.progress = ProgressMode::Quiet;
        o.t_end = Some(100.0); // far more than the 0.3 s of wall time it gets
        let pid = std::process::id().to_string();
        let killer = std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(300));
            std::process::Command::new("kill")
                .args(["-TERM", &pid])
                .status()
                .expect("kill runs")
        });
        let rep = run_case(&case, tmp.path(), &o).unwrap();
        assert!(killer.join().unwrap().success());
        assert_eq!(rep.status, RunStatus::Interrupted, "{}", rep.cause);
        assert!(rep.steps > 0 && rep.t < 100.0);
        let (ck, _) = slosh_run::checkpoint::read_checkpoint(&dir.join("checkpoint.npz")).unwrap();
        assert_eq!(ck.steps, rep.steps);
        clear_interrupt();
    }
}
