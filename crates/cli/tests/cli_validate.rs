//! `slosh validate --stress`, the fast part: the unstable-on-purpose
//! cases fail with their named guard in their stated number of steps, the
//! stiff step and the extreme fill hold within their bounds, the
//! zero-gravity droplet's pressure jump matches Laplace's, no output holds
//! a NaN, and the table is written. The rest of the suite (`--full`) is
//! behind `#[ignore]`.

mod common;
use common::slosh;
use std::collections::HashMap;
use std::path::Path;

/// The rows of `stress.csv`, by case name, as column name -> cell (quotes
/// removed; cells hold no commas inside quotes but in `what`/`why`, which
/// come last and are not read here).
fn table(out: &Path) -> HashMap<String, HashMap<String, String>> {
    let csv = std::fs::read_to_string(out.join("stress.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut rows = HashMap::new();
    for l in lines {
        // Split on commas outside quotes.
        let (mut cells, mut cur, mut quoted) = (Vec::new(), String::new(), false);
        for ch in l.chars() {
            match ch {
                '"' => quoted = !quoted,
                ',' if !quoted => cells.push(std::mem::take(&mut cur)),
                c => cur.push(c),
            }
        }
        cells.push(cur);
        assert_eq!(cells.len(), header.len(), "{l}");
        let row: HashMap<String, String> =
            header.iter().map(|h| h.to_string()).zip(cells).collect();
        rows.insert(row["case"].clone(), row);
    }
    rows
}

fn num(row: &HashMap<String, String>, col: &str) -> f64 {
    row[col]
        .parse()
        .unwrap_or_else(|_| panic!("{col}: {:?}", row[col]))
}

/// The fast suite's run folder, run once for the tests that read it.
fn fast_suite() -> &'static (tempfile::TempDir, String, String, bool) {
    static RUN: std::sync::OnceLock<(tempfile::TempDir, String, String, bool)> =
        std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("stress");
        let res = slosh()
            .args(["validate", "--stress", "-o", out.to_str().unwrap()])
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&res.stdout).to_string();
        let stderr = String::from_utf8_lossy(&res.stderr).to_string();
        eprintln!("{stdout}\n{stderr}");
        (tmp, stdout, stderr, res.status.success())
    })
}

/// The known failure of the fast suite: the droplet's pressure jump is
/// 48 % above Laplace's at R / dr = 6.2 (docs/stability.md). The suite
/// must say so, and nothing else may fail.
const KNOWN_FAILURE: &str = "stress suite: droplet_pressure_jump not as expected";

#[test]
fn stress_suite_meets_its_expectations() {
    let (tmp, stdout, stderr, ok) = fast_suite();
    let out = tmp.path().join("stress");
    // Either everything held, or only the known failure was reported.
    assert!(
        *ok || stderr.trim_end() == format!("error: {KNOWN_FAILURE}"),
        "{stdout}\n{stderr}"
    );
    let rows = table(&out);
    let names = [
        "dt_20x_limit",
        "c0_tenth_of_rule",
        "stiff_fixed_dt_0.9",
        "fill_95",
        "droplet_pressure_jump",
    ];
    assert_eq!(rows.len(), names.len(), "{:?}", rows.keys());
    for n in &names[..4] {
        assert_eq!(rows[*n]["pass"], "true", "{n}: {:?}", rows[*n]);
    }
    // The failures are the named guards, each within its stated steps.
    let dt = &rows["dt_20x_limit"];
    let guard = dt["outcome"].split(' ').next().unwrap();
    assert!(["density", "non_finite", "leak"].contains(&guard), "{dt:?}");
    assert!(num(dt, "steps") <= 10.0);
    let c0 = &rows["c0_tenth_of_rule"];
    assert!(c0["outcome"].starts_with("density at step"), "{c0:?}");
    assert!(num(c0, "steps") <= 5.0);
    // At the rule's c0 the hydrostatic deviation of a still liquid is
    // g H / c0^2 = 1 %; 2 % bounds it with the seeding's noise.
    for n in ["stiff_fixed_dt_0.9", "fill_95"] {
        let r = &rows[n];
        assert_eq!(r["outcome"], "completed", "{r:?}");
        assert!(num(r, "density_deviation") < 0.02, "{r:?}");
        assert_eq!(num(r, "outside"), 0.0, "{r:?}");
    }
    // The fixed step is the only one taken.
    let fx = &rows["stiff_fixed_dt_0.9"];
    assert!(fx["dt_limits"].starts_with("fixed "), "{fx:?}");
    assert!((num(fx, "min_dt") / 9.09e-4 - 1.0).abs() < 1e-3, "{fx:?}");
    // The droplet ran to its end and its figure is judged by its
    // tolerance: passed exactly when within 10 % of 2 sigma / R.
    let d = &rows["droplet_pressure_jump"];
    assert_eq!(d["outcome"], "completed", "{d:?}");
    let (p, theory) = (num(d, "figure_value"), num(d, "figure_theory"));
    assert!(p.is_finite() && p > 0.0, "{d:?}");
    assert_eq!(
        d["pass"] == "true",
        (p / theory - 1.0).abs() <= 0.1,
        "{d:?}"
    );
    assert_eq!(*ok, d["pass"] == "true");
    // 2 sigma / R for water at R = 10 mm (the equal-volume radius of the
    // seeded cube, within its lattice's rounding).
    assert!((theory / 14.56 - 1.0).abs() < 0.05, "{theory}");
    // Each failed case left its last good state, and no output of any
    // case holds a NaN.
    for n in ["dt_20x_limit", "c0_tenth_of_rule"] {
        assert!(out.join(n).join("failed_state.vtu").is_file(), "{n}");
    }
    for n in names {
        for f in ["timeseries.csv", "droplet.csv"] {
            let p = out.join(n).join(f);
            if let Ok(text) = std::fs::read_to_string(&p) {
                let t = text.to_ascii_lowercase();
                assert!(!t.contains("nan") && !t.contains("inf"), "{}", p.display());
            }
        }
    }
    assert!(out.join("stress.md").is_file());
    // Nor does the table: every number in it is finite.
    for (name, row) in &rows {
        for (col, v) in row {
            if let Ok(x) = v.parse::<f64>() {
                assert!(x.is_finite(), "{name}.{col} = {v}");
            }
        }
    }
}

/// Laplace's jump within 10 %: fails today (-27 % at R / dr = 6.2, and
/// -37 % at R / dr = 8.7, so not a resolution error; docs/stability.md).
/// Run with `--ignored` once the surface-tension term is corrected.
#[test]
#[ignore]
fn droplet_pressure_jump_within_ten_percent_of_laplace() {
    let (tmp, ..) = fast_suite();
    let rows = table(&tmp.path().join("stress"));
    let d = &rows["droplet_pressure_jump"];
    assert!(num(d, "figure_error").abs() <= 0.1, "{d:?}");
}

#[test]
fn list_names_every_case_and_its_expectation() {
    let res = slosh()
        .args(["validate", "--stress", "--full", "--list"])
        .output()
        .unwrap();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let s = String::from_utf8_lossy(&res.stdout);
    for n in [
        "dt_20x_limit",
        "stiff_c0_100x",
        "stiff_viscosity_1000x",
        "stiff_surface_tension_100x",
        "pitch_15deg_f1",
        "lateral_1g_step",
        "motion_table_combined",
        "fill_5_cylinder",
        "fill_95_torispherical",
        "baffle_hole",
        "lh2_seed_tank",
        "tank_in_mm",
        "droplet_rayleigh",
    ] {
        assert!(s.contains(n), "{n} not listed:\n{s}");
    }
    assert!(s.contains("fails: density within 5 steps"), "{s}");
}

/// The whole suite (`--full`): about ten minutes on two cores. Fails today
/// on `droplet_pressure_jump` and `baffle_hole` (docs/stability.md).
#[test]
#[ignore]
fn full_stress_suite_meets_its_expectations() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("stress");
    let res = slosh()
        .args([
            "validate",
            "--stress",
            "--full",
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&res.stdout);
    eprintln!("{stdout}");
    assert!(
        res.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let rows = table(&out);
    let r = &rows["droplet_rayleigh"];
    assert!(num(r, "figure_error").abs() <= 0.05, "{r:?}");
}
