//! Helpers of the sweep tests: a tiny base scene, planning, reading a
//! study's status and run reports.
#![allow(dead_code)]

use crate::common::slosh;
use std::path::{Path, PathBuf};

/// A box of 0.4 x 0.1 x 0.3 m at dr = 0.02 m (a few hundred particles),
/// pitched about y, with height gauges near both ends; a few dozen steps.
pub const TINY_BASE: &str = r#"
name = "tiny"
[tank]
shape = "box"
size = [0.4, 0.1, 0.3]
[fill]
level = -0.05
[resolution]
dr = 0.02
[motion.rotation]
axis = [0.0, 1.0, 0.0]
amplitude_deg = 2.0
frequency = 1.0
[output]
timeseries_interval = 0.005
[time]
end = 0.03
[[probes]]
name = "left"
kind = "height"
point = [-0.17, 0.0, -0.14]
[[probes]]
name = "right"
kind = "height"
point = [0.17, 0.0, -0.14]
"#;

/// Write `base.toml` (the tiny scene, `extra` appended) and `sweep.toml`
/// into `dir`; returns the sweep file.
pub fn write_sweep(dir: &Path, extra_base: &str, sweep: &str) -> PathBuf {
    std::fs::write(dir.join("base.toml"), format!("{TINY_BASE}{extra_base}")).unwrap();
    let p = dir.join("sweep.toml");
    std::fs::write(&p, sweep).unwrap();
    p
}

/// Run `slosh args`, asserting success; returns stdout.
pub fn ok(args: &[&str]) -> String {
    let out = slosh().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// `slosh sweep status --json`.
pub fn status(study: &Path) -> Vec<serde_json::Value> {
    let text = ok(&["sweep", "status", study.to_str().unwrap(), "--json"]);
    serde_json::from_str(&text).unwrap()
}

/// The state of each case, by index.
pub fn states(study: &Path) -> Vec<String> {
    status(study)
        .iter()
        .map(|v| v["state"].as_str().unwrap().to_string())
        .collect()
}

/// A case's `run.json`.
pub fn run_json(study: &Path, id: &str) -> serde_json::Value {
    let p = study.join("runs").join(id).join("run.json");
    serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap()
}

/// A case's status file.
pub fn status_file(study: &Path, id: &str) -> serde_json::Value {
    let p = study.join("status").join(format!("{id}.json"));
    serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap()
}
