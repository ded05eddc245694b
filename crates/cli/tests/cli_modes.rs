//! `slosh modes` on the seed's scene: the table, the files, bad input.

mod common;
use common::{assert_refused, slosh};
use std::path::Path;

fn seed_scene() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/grotle-f057.toml")
        .display()
        .to_string()
}

#[test]
fn modes_of_the_seed_tank_print_a_table_and_write_the_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let o = slosh()
        .args(["modes", &seed_scene(), "-o", out.to_str().unwrap()])
        .args(["--cells-across-depth", "6", "-n", "3"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(text.contains("longitudinal 1"), "{text}");
    assert!(
        text.contains("forcing: motion.rotation at 0.57 Hz"),
        "{text}"
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("modes.json")).unwrap()).unwrap();
    let f1 = j["modes"][0]["frequency_hz"].as_f64().unwrap();
    // 6 cells across the depth: within 1 % of the 2D reduction's 0.62584 Hz
    // (scripts/modes_cylinder_2d.py; the method errs ~0.1 % at this size).
    assert!((f1 / 0.62584 - 1.0).abs() < 0.01, "{f1}");
    assert_eq!(j["modes"].as_array().unwrap().len(), 3);
    let r = j["forcing"][0]["ratio_to_first_mode"].as_f64().unwrap();
    assert!((r - 0.57 / f1).abs() < 1e-12);
    let csv = std::fs::read_to_string(out.join("modes_surface.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "x,y,z,weight,mode_1,mode_2,mode_3"
    );
    assert!(std::fs::read_to_string(out.join("modes_surface.vtk"))
        .unwrap()
        .contains("SCALARS mode_3 double 1"));
}

#[test]
fn modes_refuse_bad_input() {
    assert_refused(
        &["modes", "nope.npz"],
        &["nope.npz", "expected a scene (.toml)"],
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "name = \"b\"\n[tank]\nshape = \"box\"\nsize = [1.0, 1.0, 1.0]\n[fill]\nlevel = 2.0\n",
    )
    .unwrap();
    assert_refused(&["modes", bad.to_str().unwrap()], &["fill.level"]);
}
