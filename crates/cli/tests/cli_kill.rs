//! Nothing is lost when a run is killed: `slosh run` killed with SIGKILL
//! at several steps (and once in the middle of a checkpoint write), then
//! resumed, ends with the same files as a run never interrupted, bit for
//! bit; at every kill, each file of the run folder is whole (the only
//! partial file is the hidden temporary of the write that was cut, which
//! the resume removes).
#![cfg(unix)]

use slosh_run::checkpoint::{read_checkpoint, FAULT_ENV};
use slosh_run::output::{read_csv, RunReport};
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::slosh;

/// A 10 x 5 x 10 cm box, dr = 1 cm, half full (250 particles), rolled
/// 3 deg at 2 Hz, a row every step: about 150 steps, a few seconds.
const SCENE: &str = r#"
name = "kill"
[tank]
shape = "box"
size = [0.1, 0.05, 0.1]
[fill]
level = 0.0
[resolution]
dr = 0.01
[motion.rotation]
axis = [0.0, 1.0, 0.0]
amplitude_deg = 3.0
frequency = 2.0
ramp_periods = 1.0
[output]
timeseries_interval = 0.0002
snapshot_interval = 0.01
[time]
end = 0.1
[guards]
max_density_deviation = 0.2
"#;

/// Wall seconds between periodic checkpoints: several per run, so kills
/// fall both just after one and long after one.
const CHECKPOINT_S: &str = "0.15";

fn run_cmd(case: &Path, dir: &Path) -> Command {
    run_every(case, dir, CHECKPOINT_S)
}

/// A run with a checkpoint every `interval` wall seconds.
fn run_every(case: &Path, dir: &Path, interval: &str) -> Command {
    let mut c = slosh();
    c.args(["run", case.to_str().unwrap(), "-o", dir.to_str().unwrap()])
        .args(["--backend", "cpu", "--progress", "quiet"])
        .args(["--checkpoint-interval", interval])
        // The plots are drawn after the run and tested in cli_report.rs;
        // this test is about the files a kill can cut.
        .arg("--no-report")
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

fn resume(dir: &Path, extra: &[&str]) {
    let out = slosh()
        .args([
            "run",
            "--resume",
            dir.to_str().unwrap(),
            "--progress",
            "quiet",
            "--no-report",
        ])
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "resume of {dir:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Rows of `timeseries.csv` so far (header excluded).
fn rows(dir: &Path) -> usize {
    std::fs::read(dir.join("timeseries.csv"))
        .map(|t| t.iter().filter(|&&b| b == b'\n').count().saturating_sub(1))
        .unwrap_or(0)
}

/// Every file under `dir`, relative, sorted.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

fn is_temp(p: &Path) -> bool {
    slosh_case::fsutil::is_temp_name(p.file_name().unwrap().to_str().unwrap())
}

/// Each file of a killed run's folder opens whole: the case, the scene,
/// run.json, the checkpoint (CRC-checked members), every snapshot and the
/// collection, and the time series up to a complete last line. Returns
/// the temporary files (left by the write the kill cut).
fn assert_whole(dir: &Path) -> Vec<PathBuf> {
    let mut temps = Vec::new();
    for rel in files(dir) {
        let p = dir.join(&rel);
        let name = rel.to_str().unwrap();
        if is_temp(&rel) {
            temps.push(rel);
            continue;
        }
        match name {
            "case.npz" => {
                slosh_case::Case::read(&p).unwrap();
            }
            "scene.toml" => {
                slosh_case::Scene::from_file(&p).unwrap();
            }
            "run.json" => {
                RunReport::read(&p).unwrap();
            }
            "checkpoint.npz" => {
                read_checkpoint(&p).unwrap();
            }
            "timeseries_filtered.csv" => {
                read_csv(&p).unwrap();
            }
            "timeseries.csv" => {
                let text = std::fs::read_to_string(&p).unwrap();
                assert!(text.ends_with('\n'), "{name}: a partial last line");
                read_csv(&p).unwrap();
            }
            "snapshots.pvd" => {
                let text = std::fs::read_to_string(&p).unwrap();
                assert!(text.trim_end().ends_with("</VTKFile>"), "{name}");
                for k in 1..=text.matches("<DataSet").count() {
                    let snap = dir.join(format!("snapshots/snap_{k:05}.vtu"));
                    slosh_case::vtu::read_points_vtu(&snap).unwrap();
                }
            }
            n if n.starts_with("snapshots/") && n.ends_with(".vtu") => {
                slosh_case::vtu::read_points_vtu(&p).unwrap();
            }
            other => panic!("unexpected file {other} in the run folder"),
        }
    }
    temps
}

/// `run.json` less what depends on the wall clock and on the resumes.
fn figures(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("run.json")).unwrap()).unwrap();
    let m = v.as_object_mut().unwrap();
    for k in [
        "wall_s",
        "pair_interactions_per_s",
        "particle_steps_per_s",
        "resumed",
    ] {
        assert!(m.remove(k).is_some(), "run.json has no `{k}`");
    }
    v
}

/// A resumed folder against the uninterrupted one: the same files, each
/// byte for byte (the checkpoint by its arrays and counters, its
/// state.json holding the wall time), the same figures in run.json.
fn assert_same_as(reference: &Path, dir: &Path) {
    let names = files(reference);
    assert_eq!(files(dir), names, "{dir:?}: other files");
    for rel in &names {
        let name = rel.to_str().unwrap();
        match name {
            "run.json" => assert_eq!(figures(dir), figures(reference), "{dir:?}"),
            "checkpoint.npz" => {
                let (a, _) = read_checkpoint(&reference.join(rel)).unwrap();
                let (b, _) = read_checkpoint(&dir.join(rel)).unwrap();
                assert!(a == b, "{dir:?}: final checkpoint differs");
            }
            _ => assert!(
                std::fs::read(reference.join(rel)).unwrap()
                    == std::fs::read(dir.join(rel)).unwrap(),
                "{dir:?}: {name} differs from the uninterrupted run"
            ),
        }
    }
}

/// Start a run and SIGKILL it once its time series has `at` rows.
/// Returns the rows it had when the signal was sent.
fn kill_at(case: &Path, dir: &Path, at: usize) -> usize {
    let mut child = run_cmd(case, dir).spawn().unwrap();
    let start = Instant::now();
    let mut seen = rows(dir);
    while seen < at {
        if let Some(st) = child.try_wait().unwrap() {
            panic!("the run ended ({st}) at {seen} rows before the kill at {at}");
        }
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(1));
        seen = rows(dir);
    }
    child.kill().unwrap(); // SIGKILL
    let st = child.wait().unwrap();
    assert_eq!(st.signal(), Some(9), "the run was not killed: {st}");
    seen
}

#[test]
fn killed_runs_resume_to_the_uninterrupted_result() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("kill.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let case = tmp.path().join("case.npz");
    let out = slosh()
        .args([
            "seed",
            scene.to_str().unwrap(),
            "-o",
            case.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let reference = tmp.path().join("reference");
    let t0 = Instant::now();
    let out = run_cmd(&case, &reference).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let wall = t0.elapsed().as_secs_f64();
    let total = rows(&reference);
    let rep = RunReport::read(&reference.join("run.json")).unwrap();
    eprintln!(
        "uninterrupted: {} steps, {total} rows, {wall:.2} s",
        rep.steps
    );
    assert!(total > 100, "{total} rows");
    assert!(assert_whole(&reference).is_empty());

    // Kill points: one just after the start (resumed from the initial
    // checkpoint), then pseudo-random rows over the run (a fixed LCG, so a
    // failure can be replayed; the step the signal meets still varies).
    let mut seed: u64 = 0x5105_4c05;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    let mut points = vec![2];
    for _ in 0..5 {
        points.push(total / 10 + next() % (total * 3 / 4));
    }
    for (k, &at) in points.iter().enumerate() {
        let dir = tmp.path().join(format!("kill{k}"));
        let seen = kill_at(&case, &dir, at);
        let temps = assert_whole(&dir);
        let st = RunReport::read(&dir.join("run.json")).unwrap();
        let (ck, _) = read_checkpoint(&dir.join("checkpoint.npz")).unwrap();
        eprintln!(
            "kill {k} at {seen} rows: run.json at step {}, checkpoint at step {}, {} temporary file(s)",
            st.steps,
            ck.steps,
            temps.len()
        );
        resume(&dir, &[]);
        assert_same_as(&reference, &dir);
    }

    // A kill in the middle of a checkpoint write, every time: with a
    // checkpoint after every step, the third (the initial one, the one
    // after step 1, then the one after step 2, whatever the machine's
    // speed). The temporary file holds the part written, the checkpoint
    // in place is the previous one.
    let dir = tmp.path().join("kill_in_checkpoint");
    let st = run_every(&case, &dir, "1e-9")
        .env(FAULT_ENV, "3")
        .status()
        .unwrap();
    assert_eq!(st.signal(), Some(9), "not killed in the write: {st}");
    let temps = assert_whole(&dir);
    let partial: Vec<_> = temps
        .iter()
        .filter(|t| t.to_str().unwrap().starts_with(".checkpoint.npz.tmp-"))
        .collect();
    assert_eq!(partial.len(), 1, "{temps:?}");
    let size = std::fs::metadata(dir.join(partial[0])).unwrap().len();
    // Positions and velocities of 250 particles were written (2 x 3 kB).
    assert!(size > 2 * 250 * 12, "temporary checkpoint of {size} bytes");
    let (ck, _) = read_checkpoint(&dir.join("checkpoint.npz")).unwrap();
    assert_eq!(
        ck.steps, 1,
        "the checkpoint after step 1 is the one in place"
    );
    let rep = RunReport::read(&dir.join("run.json")).unwrap();
    assert_eq!(rep.steps, 1);
    // Resumed with the reference's checkpoint interval (an option given
    // again on resume overrides the recorded one, and is recorded).
    resume(&dir, &["--checkpoint-interval", CHECKPOINT_S]);
    assert!(
        files(&dir).iter().all(|f| !is_temp(f)),
        "the resume left a temporary file"
    );
    assert_same_as(&reference, &dir);
}
