//! The error figures of `run.json` (`errors`), recomputed here from the
//! run's own `timeseries.csv`: a still box (its loads against the weight,
//! a height gauge against the fill level and against a reference table),
//! and a box pitched and held (its free-sloshing frequency against the
//! linear first mode).

mod driver_common;
use driver_common::box_case;
use slosh_run::output::{read_csv, RunReport};
use slosh_run::progress::ProgressMode;
use slosh_run::{run_case, RunOptions};
use std::path::Path;

fn opts(dir: &Path, t_end: f64) -> RunOptions {
    let mut o = RunOptions::new(dir.join("run"));
    o.progress = ProgressMode::Quiet;
    o.t_end = Some(t_end);
    o
}

fn figure<'a>(r: &'a RunReport, name: &str) -> &'a slosh_run::output::errors::ErrorFigure {
    r.errors
        .iter()
        .find(|f| f.name == name)
        .unwrap_or_else(|| panic!("no figure {name} in {:?}", r.errors))
}

#[test]
fn still_box_figures_match_the_time_series() {
    let tmp = tempfile::tempdir().unwrap();
    // The gauge's reference: the fill level (0.05 m above the gauge) with
    // a 1 mm step at 0.1 s, so that the RMS is known.
    std::fs::write(
        tmp.path().join("gauge.csv"),
        "t,h\n0.0,0.05\n0.1,0.05\n0.1001,0.051\n1.0,0.051\n",
    )
    .unwrap();
    let case = box_case(
        [0.1, 0.05, 0.1],
        0.0125,
        0.05,
        "[output]\ntimeseries_interval = 0.005\n\
         [[probes]]\nname = \"g\"\nkind = \"height\"\npoint = [0.0, 0.0, -0.05]\n\
         reference = { path = \"gauge.csv\", column = \"h\", scale = 0.05 }\n",
    );
    let t_end = 0.3;
    let rep = run_case(&case, tmp.path(), &opts(tmp.path(), t_end)).unwrap();
    let ts = read_csv(&tmp.path().join("run/timeseries.csv")).unwrap();
    let t = ts.column("t").unwrap();
    let weight: f64 = 9.81 * case.fluid.mass.iter().map(|&m| m as f64).sum::<f64>();
    let half = 0.5 * t.last().unwrap();
    let mean = |c: &str, sign: f64| {
        let y = ts.column(c).unwrap();
        let v: Vec<f64> = t
            .iter()
            .zip(&y)
            .filter(|p| *p.0 >= half)
            .map(|p| sign * p.1)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    // Gravity is -z: the load along it is -Fz.
    for (name, col) in [("rest.wall_load", "Fz"), ("rest.momentum_load", "Fz_fluid")] {
        let f = figure(&rep, name);
        let want = (mean(col, -1.0) - weight) / weight;
        eprintln!("{name}: {:.4e} (recomputed {want:.4e})", f.value);
        assert!(
            (f.value - want).abs() < 1e-12,
            "{name}: {} against {want}",
            f.value
        );
        // At 4 particles across the depth the load holds the weight to a
        // few per cent (the solver's still-box test holds 1 % at 8).
        assert!(f.value.abs() < 0.1, "{name}: {}", f.value);
    }
    let g = ts.column("probe_g").unwrap();
    let rest = figure(&rep, "rest.probe_g");
    let want = (mean("probe_g", 1.0) - 0.05) / 0.05;
    assert!(
        (rest.value - want).abs() < 1e-12,
        "{} against {want}",
        rest.value
    );
    // RMS against the stepped reference over 0-0.3 s.
    let diffs: Vec<f64> = t
        .iter()
        .zip(&g)
        .map(|(ti, gi)| {
            let r = if *ti <= 0.1 {
                0.05
            } else if *ti >= 0.1001 {
                0.051
            } else {
                0.05 + 0.001 * (ti - 0.1) / 0.0001
            };
            gi - r
        })
        .collect();
    let rms = (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len() as f64).sqrt();
    let f = figure(&rep, "probe.g.rms");
    assert!((f.value - rms).abs() < 1e-12, "{} against {rms}", f.value);
    assert!((figure(&rep, "probe.g.rms_scaled").value - rms / 0.05).abs() < 1e-12);
    // The report on disk holds the same.
    let disk = RunReport::read(&tmp.path().join("run/run.json")).unwrap();
    assert_eq!(disk.errors, rep.errors);
}

#[test]
fn a_missing_reference_is_a_warning_not_a_failure() {
    let tmp = tempfile::tempdir().unwrap();
    let case = box_case(
        [0.1, 0.05, 0.1],
        0.0125,
        0.05,
        "[[probes]]\nname = \"g\"\nkind = \"height\"\npoint = [0.0, 0.0, -0.05]\n\
         reference = { path = \"nowhere.csv\", column = \"h\" }\n",
    );
    let rep = run_case(&case, tmp.path(), &opts(tmp.path(), 0.02)).unwrap();
    assert!(
        rep.warnings
            .iter()
            .any(|w| w.contains("probe g") && w.contains("nowhere.csv")),
        "{:?}",
        rep.warnings
    );
    assert!(rep.errors.iter().all(|f| !f.name.starts_with("probe.")));
}

#[test]
fn held_box_sloshes_at_the_linear_first_mode() {
    let tmp = tempfile::tempdir().unwrap();
    // L = 0.1 m, h = 0.05 m, 8 particles across the depth; pitched 2 deg
    // over 0.05-0.15 s, then held for 2.3 periods of the first mode.
    let (l, h, g) = (0.1f64, 0.05f64, 9.81f64);
    let k = std::f64::consts::PI / l;
    let omega = (g * k * (k * h).tanh()).sqrt();
    let mut table = String::from("t,roll_deg,pitch_deg,yaw_deg,x,y,z\n");
    for i in 0..=100 {
        let t = 0.01 * i as f64;
        let s = ((t - 0.05) / 0.1).clamp(0.0, 1.0);
        let a = 2.0 * (0.5 - 0.5 * (std::f64::consts::PI * s).cos());
        table.push_str(&format!("{t},0,{a},0,0,0,0\n"));
    }
    std::fs::write(tmp.path().join("pitch.csv"), table).unwrap();
    let case = box_case(
        [l, 0.025, 0.1],
        h / 8.0,
        h,
        "[motion.table]\npath = \"pitch.csv\"\n[physics]\nalpha = 0.05\nshifting = false\n\
         [output]\ntimeseries_interval = 0.002\n",
    );
    let t_end = 0.15 + 2.3 * 2.0 * std::f64::consts::PI / omega;
    let rep = run_case(&case, tmp.path(), &opts(tmp.path(), t_end)).unwrap();
    let f = figure(&rep, "slosh.frequency");
    eprintln!("{f:?}");
    let f_lin = omega / (2.0 * std::f64::consts::PI);
    assert!((f.reference - f_lin).abs() < 1e-12 * f_lin);
    assert!(f.window[0] >= 0.15 - 1e-3, "window {:?}", f.window);
    assert!((f.value - (f.measured - f_lin) / f_lin).abs() < 1e-12);
    // The solver's sloshing tests hold 3 % at 8 across (validation.md).
    assert!(
        f.value.abs() < 0.05,
        "frequency error {:.2} %",
        100.0 * f.value
    );
}

#[test]
fn the_dam_breaks_references_read_from_the_shared_data() {
    // assets/spheric-dambreak.toml compares its four probes with the
    // experiment's table in ../shared (as CI has it beside the checkout).
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
    let path = assets.join("spheric-dambreak.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let scene = slosh_case::Scene::from_toml_str(&text, &path).unwrap();
    assert_eq!(scene.probes.len(), 4);
    for p in &scene.probes {
        let r = p.reference.as_ref().expect("every probe has a reference");
        let (t, y) = slosh_run::output::errors::reference_series(&assets.join(&r.path), &r.column)
            .unwrap_or_else(|e| panic!("{}: {e}", p.name));
        // The experiment's table: 0 to 6 s at about 1 kHz; H4 starts at the
        // column's 0.55 m and H2 dry.
        assert!(
            t.len() > 5000 && t[0] < 0.01 && *t.last().unwrap() > 5.9,
            "{}: {} rows",
            p.name,
            t.len()
        );
        match p.name.as_str() {
            "H4" => assert!((y[0] - 0.55).abs() < 0.01, "H4 starts at {}", y[0]),
            "H2" => assert!(y[0].abs() < 0.01, "H2 starts at {}", y[0]),
            _ => {}
        }
    }
}
