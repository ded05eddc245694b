//! `slosh seed` and `slosh run` end to end: refusals before heavy work,
//! the seed's case opened with numpy, a short run and its run folder.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{assert_refused, run_scene, slosh};

fn asset(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name)
}
const SMALL: &str = r#"
name = "small"
[tank]
shape = "box"
size = [0.4, 0.1, 0.3]
[fill]
level = -0.05
[resolution]
dr = 0.02
[time]
end = 0.02
"#;

#[test]
fn bad_scenes_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let out = dir.path().join("case.npz");
    let o = out.to_str().unwrap();
    let s = write(
        "unknown.toml",
        &SMALL.replace("dr = 0.02", "dr = 0.02\nspacing = 3"),
    );
    // file:line:column of the offending key (line 10 of the text above).
    assert_refused(&["seed", &s, "-o", o], &["unknown.toml:10:1", "spacing"]);
    let s = write("neg.toml", &SMALL.replace("dr = 0.02", "dr = -0.02"));
    assert_refused(&["seed", &s, "-o", o], &["neg.toml: resolution.dr"]);
    let s = write("high.toml", &SMALL.replace("level = -0.05", "level = 0.5"));
    assert_refused(&["seed", &s, "-o", o], &["fill.level"]);
    let s = write(
        "mesh.toml",
        &SMALL.replace(
            "shape = \"box\"\nsize = [0.4, 0.1, 0.3]",
            "shape = \"mesh\"\npath = \"nowhere.stl\"",
        ),
    );
    assert_refused(&["seed", &s, "-o", o], &["nowhere.stl"]);
    let s = write("huge.toml", &SMALL.replace("dr = 0.02", "dr = 0.0001"));
    assert_refused(&["seed", &s, "-o", o], &["memory"]);
    assert!(!out.exists(), "a refused scene wrote a case");
}

#[test]
fn seed_case_opens_in_numpy() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f057.npz");
    let res = slosh()
        .args([
            "seed",
            asset("grotle-f057.toml").to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&res.stdout).unwrap();
    let n = v["report"]["particles"].as_u64().unwrap() as usize;
    // The summary agrees with the file it wrote (the count itself is checked
    // against geometry in the seed crate's tests).
    let case = slosh_case::Case::read(&out).unwrap();
    assert_eq!(case.meta.n_fluid, n);
    assert_eq!(case.fluid.position.len(), n);
    let py = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python");
    if !py.exists() {
        eprintln!("note: no .venv with numpy; skipping the numpy check (.ci/run creates it)");
        return;
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/python/check_case.py");
    let r = Command::new(py).arg(script).arg(&out).output().unwrap();
    assert!(
        r.status.success(),
        "check_case.py: {}{}",
        String::from_utf8_lossy(&r.stdout),
        String::from_utf8_lossy(&r.stderr)
    );
}

#[test]
fn short_run_writes_a_complete_run_folder() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("small.toml");
    std::fs::write(&scene, SMALL).unwrap();
    let run_dir = dir.path().join("run");
    let res = slosh()
        .args([
            "run",
            scene.to_str().unwrap(),
            "-o",
            run_dir.to_str().unwrap(),
            "--progress",
            "quiet",
        ])
        .output()
        .unwrap();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run_dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(report["status"], "completed");
    assert!(report["t"].as_f64().unwrap() >= 0.02 - 1e-9);
    let csv = std::fs::read_to_string(run_dir.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert!(
        header.contains(&"t") && header.contains(&"Fz"),
        "{header:?}"
    );
    // Sampled every 0.01 s from t = 0 to 0.02 s: three rows.
    assert_eq!(lines.count(), 3, "{csv}");
    assert!(run_dir.join("case.npz").exists());
    // An occupied folder is refused without --force.
    assert_refused(
        &[
            "run",
            scene.to_str().unwrap(),
            "-o",
            run_dir.to_str().unwrap(),
        ],
        &["--force"],
    );
}

#[test]
fn a_seeding_warning_is_said_and_kept_in_run_json_across_a_resume() {
    // SMALL's box with 2 spacings of water: the liquid is thinner than
    // the kernel (slosh_seed::THIN_LIQUID), which the seeding warns of.
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("film.toml");
    std::fs::write(&scene, SMALL.replace("level = -0.05", "level = -0.11")).unwrap();
    let run_dir = dir.path().join("run");
    let res = run_scene(
        &scene,
        &run_dir,
        &["--progress", "log", "--backend", "cpu", "--max-steps", "2"],
    );
    // Stopped after two steps (status interrupted, exit code 1).
    let err = String::from_utf8_lossy(&res.stderr);
    assert!(err.contains("interrupted"), "{err}");
    assert!(
        err.contains("warning: seeding: the liquid is thin"),
        "{err}"
    );
    let warnings = |dir: &Path| -> Vec<String> {
        let v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("run.json")).unwrap()).unwrap();
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w.as_str().unwrap().to_string())
            .collect()
    };
    let before = warnings(&run_dir);
    assert!(
        before
            .iter()
            .any(|w| w.starts_with("seeding: the liquid is thin")),
        "{before:?}"
    );
    // The resumed run, to the end, seeds nothing and keeps the note.
    let res = slosh()
        .args(["run", "--resume", run_dir.to_str().unwrap()])
        .args(["--progress", "quiet"])
        .output()
        .unwrap();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    assert_eq!(
        warnings(&run_dir)
            .iter()
            .filter(|w| w.starts_with("seeding: "))
            .count(),
        1
    );
}
