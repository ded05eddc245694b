//! `slosh run --resume` as a user meets it: a run started with `--t-end`,
//! stopped with Ctrl-C, resumed without repeating the option, ends at the
//! end time it was started with; a conflicting end time is refused.
#![cfg(unix)]

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{assert_refused, slosh};

/// A 20 x 5 x 5 lattice (500 particles) whose scene asks for 1 s: the
/// command line asks for far less.
const SCENE: &str = r#"
name = "resume"
[tank]
shape = "box"
size = [0.4, 0.1, 0.3]
[fill]
level = -0.05
[resolution]
dr = 0.02
[time]
end = 1.0
[output]
timeseries_interval = 0.001
"#;

/// Rows of `timeseries.csv` so far (header excluded), 0 while absent.
fn rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("timeseries.csv"))
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

fn report(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("run.json")).unwrap()).unwrap()
}

#[test]
fn resumed_run_keeps_its_end_time() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("resume.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let run = tmp.path().join("run");
    let t_end = 0.05;
    let mut child = slosh()
        .args(["run", scene.to_str().unwrap(), "-o", run.to_str().unwrap()])
        .args(["--t-end", &t_end.to_string(), "--backend", "cpu"])
        .args(["--progress", "quiet"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Ctrl-C once a few steps are taken (the handler is installed once the
    // initial row is written, before the first step).
    let start = Instant::now();
    while rows(&run) < 4 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be interrupted"
        );
        assert!(start.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(2));
    }
    let pid = child.id().to_string();
    assert!(Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap()
        .success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "an interrupted run exits non-zero");
    let r = report(&run);
    assert_eq!(r["status"], "interrupted", "{err}");
    let t_stop = r["t"].as_f64().unwrap();
    assert!(t_stop > 0.0 && t_stop < t_end, "stopped at {t_stop}");
    assert_eq!(r["t_end"], t_end);
    assert_eq!(r["options"]["t_end"], t_end);

    // A different end time on resume is refused, naming both.
    let line = assert_refused(
        &[
            "run",
            "--resume",
            run.to_str().unwrap(),
            "--t-end",
            "0.3",
            "--progress",
            "quiet",
        ],
        &["--t-end 0.3 conflicts", "t = 0.05 s", "run.json"],
    );
    assert!(line.contains("--t-end 0.05"), "{line}");
    assert_eq!(report(&run)["status"], "interrupted", "the refusal wrote");

    // Resumed as a user would, with no option repeated: it ends at the
    // end time it was started with, not at the scene's 1 s.
    let out = slosh()
        .args([
            "run",
            "--resume",
            run.to_str().unwrap(),
            "--progress",
            "quiet",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let r = report(&run);
    assert_eq!(r["status"], "completed");
    assert_eq!(r["resumed"], 1);
    assert_eq!(r["backend"], "cpu");
    // The last step is the first to reach t_end: it ends less than the
    // largest step of the run past it.
    let t = r["t"].as_f64().unwrap();
    let csv = std::fs::read_to_string(run.join("timeseries.csv")).unwrap();
    let dt_col = csv
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|h| h == "dt")
        .unwrap();
    let dt_max = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(dt_col).unwrap().parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    assert!(dt_max > 0.0 && dt_max < 0.01, "dt {dt_max}");
    assert!(t >= t_end - 1e-12 && t < t_end + dt_max, "ended at t = {t}");
    assert_eq!(r["t_end"], t_end);
    assert_eq!(r["options"]["t_end"], t_end);
    // The same end time given again is no conflict.
    let out = slosh()
        .args(["run", "--resume", run.to_str().unwrap()])
        .args(["--t-end", "0.05", "--progress", "quiet"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(report(&run)["t"].as_f64().unwrap(), t);
}
