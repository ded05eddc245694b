//! `slosh study convergence` end to end on a tiny still box: one run per
//! level, each level's row of convergence.csv equal to its own run.json's
//! figures, and a second call that runs nothing again.

mod common;
use common::slosh;

const STILL: &str = r#"
name = "still"
[tank]
shape = "box"
size = [0.2, 0.05, 0.2]
[fill]
level = -0.05
[time]
end = 0.05
"#;

fn study(scene: &std::path::Path, out: &std::path::Path) -> std::process::Output {
    slosh()
        .args(["study", "convergence"])
        .arg(scene)
        .args(["--levels", "3,4", "-o"])
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn a_still_box_ladder_reports_each_runs_figures() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("still.toml");
    std::fs::write(&scene, STILL).unwrap();
    let out = dir.path().join("study");
    let o = study(&scene, &out);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let csv = std::fs::read_to_string(out.join("convergence.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2, "{csv}");
    for (row, level) in rows.iter().zip([3, 4]) {
        assert_eq!(row[0], level.to_string());
        let rep: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("level-{level}/run/run.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(rep["status"], "completed");
        assert_eq!(row[2], rep["n_particles"].to_string());
        let errors = rep["errors"].as_array().unwrap();
        assert!(
            errors.iter().any(|f| f["name"] == "rest.wall_load"),
            "{errors:?}"
        );
        for f in errors {
            let k = header
                .iter()
                .position(|h| *h == f["name"].as_str().unwrap())
                .unwrap();
            let v: f64 = row[k].parse().unwrap();
            assert_eq!(v, f["value"].as_f64().unwrap(), "{}", f["name"]);
        }
    }
    let md = std::fs::read_to_string(out.join("convergence.md")).unwrap();
    assert!(md.contains("| rest.wall_load | 4 |"), "{md}");
    // Again: both levels completed, nothing runs.
    let o = study(&scene, &out);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert_eq!(
        stderr.matches("completed before, not run again").count(),
        2,
        "{stderr}"
    );
}

#[test]
fn levels_must_increase() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("still.toml");
    std::fs::write(&scene, STILL).unwrap();
    let o = slosh()
        .args(["study", "convergence"])
        .arg(&scene)
        .args(["--levels", "8,6"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--levels must increase"));
}
