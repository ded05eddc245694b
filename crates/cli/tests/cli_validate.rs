//! `slosh validate --stress`, the fast part: the unstable-on-purpose
//! cases fail with their named guard in their stated number of steps, the
//! extreme fill holds, no output holds a NaN, and the table is written.

mod common;
use common::slosh;

#[test]
fn stress_suite_meets_its_expectations() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("stress");
    let res = slosh()
        .args(["validate", "--stress", "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&res.stdout);
    assert!(
        res.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&res.stderr)
    );
    eprintln!("{stdout}");
    let csv = std::fs::read_to_string(out.join("stress.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 3, "{csv}");
    let find = |name: &str| rows.iter().find(|r| r[0] == name).unwrap().clone();
    for r in &rows {
        assert_eq!(r[3], "true", "{r:?}");
    }
    // The failures are the named guards, each within its stated steps.
    let dt = find("dt_20x_limit");
    assert!(["density", "non_finite", "leak"].contains(&dt[2]), "{dt:?}");
    assert!(dt[4].parse::<u64>().unwrap() <= 10);
    let c0 = find("c0_tenth_of_rule");
    assert_eq!(c0[2], "density");
    assert!(c0[4].parse::<u64>().unwrap() <= 5);
    // The fill holds: completed, density within the 20 % guard.
    let fill = find("fill_95");
    assert_eq!(fill[2], "completed");
    assert!(fill[7].parse::<f64>().unwrap() < 0.2);
    // Each failed case left a loadable last good state and no NaN.
    for name in ["dt_20x_limit", "c0_tenth_of_rule"] {
        let dir = out.join(name);
        assert!(dir.join("failed_state.vtu").is_file());
        let ts = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
        assert!(!ts.to_ascii_lowercase().contains("nan"), "{name}");
    }
}
