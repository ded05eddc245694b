//! `slosh run` of a tank other than a box, pitched and held: run.json's
//! `slosh.frequency` is the wall force's frequency after the motion stops
//! against the lowest mode `slosh modes` finds swaying the liquid along
//! that axis (`linear_modes.along`).

mod common;
use common::run_scene_ok;

#[test]
fn a_held_cylinder_reports_its_free_sloshing_frequency_against_its_mode() {
    let dir = tempfile::tempdir().unwrap();
    // A half-full horizontal cylinder, R = 5 cm, L = 10 cm, 6 across (about
    // 900 particles), pitched 2 degrees over 0.05-0.15 s and held to 1.1 s:
    // 2.4 periods of its first longitudinal mode (about 2.5 Hz).
    let mut table = String::from("t,roll_deg,pitch_deg,yaw_deg,x,y,z\n");
    for i in 0..=30 {
        let t = 0.01 * i as f64;
        let s = ((t - 0.05) / 0.1).clamp(0.0, 1.0);
        let a = 2.0 * (0.5 - 0.5 * (std::f64::consts::PI * s).cos());
        table.push_str(&format!("{t},0,{a},0,0,0,0\n"));
    }
    std::fs::write(dir.path().join("pitch.csv"), table).unwrap();
    let scene = dir.path().join("cyl.toml");
    std::fs::write(
        &scene,
        "name = \"held-cylinder\"\n[tank]\nshape = \"cylinder\"\nradius = 0.05\nlength = 0.1\n\
         [fill]\nlevel = 0.0\n[resolution]\nparticles_across_depth = 6\n\
         [motion.table]\npath = \"pitch.csv\"\n[output]\ntimeseries_interval = 0.002\n\
         [time]\nend = 1.1\n",
    )
    .unwrap();
    let run = dir.path().join("run");
    run_scene_ok(
        &scene,
        &run,
        &["--progress", "quiet", "--backend", "cpu", "--no-report"],
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    let along = v["linear_modes"]["along"].as_array().expect("along");
    let x = along
        .iter()
        .find(|a| a["axis"] == "x")
        .expect("a mode along x");
    assert_eq!(x["mode"], "longitudinal 1");
    let f_mode = x["frequency_hz"].as_f64().unwrap();
    assert_eq!(f_mode, v["linear_modes"]["first_mode_hz"].as_f64().unwrap());
    // The transverse mode sways along y (the cross-section's first mode).
    assert!(along
        .iter()
        .any(|a| a["axis"] == "y" && a["mode"] == "transverse 1"));
    let f = v["errors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"] == "slosh.frequency")
        .expect("slosh.frequency in run.json");
    let (m, r, e) = (
        f["measured"].as_f64().unwrap(),
        f["reference"].as_f64().unwrap(),
        f["value"].as_f64().unwrap(),
    );
    assert_eq!(r, f_mode);
    assert!((e - (m - r) / r).abs() < 1e-12);
    assert!(f["window"][0].as_f64().unwrap() >= 0.15, "{f}");
    assert!(f["what"].as_str().unwrap().contains("along x"), "{f}");
    // Free sloshing in the cylinders of docs/solver.md reads 2-5 % high at
    // 6-8 across (7 % here); within 10 % the fit has locked onto the first
    // mode, not onto noise; longitudinal 2 (1.53 times higher) lies outside
    // the fit's range of 0.5-1.5 times the reference.
    assert!(e.abs() < 0.10, "frequency error {:.2} %", 100.0 * e);
}
