//! `slosh mesh` end to end: every shared mesh, analytic tanks, bad inputs.

use std::path::{Path, PathBuf};

mod common;
use common::{assert_refused, slosh};

fn shared(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data")
        .join(rel)
}

fn mesh_json(args: &[&str]) -> serde_json::Value {
    let out = slosh()
        .arg("mesh")
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "slosh mesh {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}
#[test]
fn every_shared_mesh_reads_and_reports_its_own_sums() {
    let mut n = 0;
    for dir in ["meshes", "gmsh"] {
        for entry in std::fs::read_dir(shared(dir)).unwrap() {
            let path = entry.unwrap().path();
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            if !["stl", "obj", "msh"].contains(&ext) {
                continue;
            }
            let p = path.to_str().unwrap();
            if p.contains("fluent") {
                assert_refused(&["mesh", p], &["Fluent"]);
                continue;
            }
            let v = mesh_json(&[p]);
            let m = &v["mesh"];
            // The reported figures are those of the cleaned mesh: recompute
            // them from the library on the same pipeline as an independent
            // path through the code and compare to float precision.
            let prep = slosh_geom::prepare::load_mesh(
                &path,
                &slosh_geom::prepare::PrepareOptions::default(),
            )
            .unwrap();
            let area = prep.mesh.area();
            let vol = prep.mesh.volume();
            let ra = m["area"].as_f64().unwrap();
            let rv = m["volume"].as_f64().unwrap();
            assert!(
                (ra - area).abs() <= 1e-12 * area.abs(),
                "{p}: area {ra} vs {area}"
            );
            assert!(
                (rv - vol).abs() <= 1e-12 * vol.abs().max(1e-30),
                "{p}: volume {rv} vs {vol}"
            );
            let total = v["elements"]["total_area"].as_f64().unwrap();
            assert!(
                (total - area).abs() <= 1e-9 * area,
                "{p}: element area {total} vs {area}"
            );
            n += 1;
        }
    }
    assert!(n >= 18, "only {n} meshes read");
}

#[test]
fn gmsh_flavours_agree_and_the_seed_tank_is_closed() {
    let mut first: Option<serde_json::Value> = None;
    for f in [
        "grotle-tank-2.2-ascii.msh",
        "grotle-tank-2.2-binary.msh",
        "grotle-tank-4.1-ascii.msh",
        "grotle-tank-4.1-binary.msh",
    ] {
        let v = mesh_json(&[shared(&format!("gmsh/{f}")).to_str().unwrap()]);
        assert_eq!(v["mesh"]["closed"], true, "{f}");
        let key = serde_json::json!([
            v["mesh"]["n_triangles"],
            v["mesh"]["area"],
            v["mesh"]["volume"],
            v["elements"]["groups"]
        ]);
        match &first {
            None => first = Some(key),
            Some(k) => {
                assert_eq!(
                    k[0], key[0],
                    "{f}: triangle count differs from the 2.2 ASCII file"
                );
                assert_eq!(k[3], key[3], "{f}: groups differ from the 2.2 ASCII file");
                // ASCII gmsh prints 16 significant digits, which does not
                // always round-trip a double: node coordinates differ by a
                // few 1e-16 between flavours, so sums agree to ~1e-15.
                for i in [1, 2] {
                    let (a, b) = (k[i].as_f64().unwrap(), key[i].as_f64().unwrap());
                    assert!((a - b).abs() <= 1e-13 * a.abs(), "{f}: {a} vs {b}");
                }
            }
        }
    }
    // The tank of the seed: L = 0.89 m, D = 0.35 m; a faceted cylinder has
    // slightly less volume than pi R^2 L (inscribed polygon), within 1 %.
    let v = first.unwrap();
    let vol = v[2].as_f64().unwrap();
    let exact = std::f64::consts::PI * 0.175f64.powi(2) * 0.89;
    assert!(
        (vol - exact).abs() < 0.01 * exact,
        "volume {vol} vs {exact}"
    );
}

#[test]
fn analytic_tank_converges_at_second_order() {
    let mut errs = Vec::new();
    for size in ["0.04", "0.02", "0.01"] {
        let v = mesh_json(&[
            "--shape",
            "cylinder",
            "--heads",
            "hemispherical",
            "--element-size",
            size,
        ]);
        let e = v["exact"]["volume_rel_error"].as_f64().unwrap().abs();
        let exact = v["exact"]["volume"].as_f64().unwrap();
        let r = 0.175f64;
        let want =
            std::f64::consts::PI * r * r * 0.89 + 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        assert!((exact - want).abs() < 1e-12 * want);
        errs.push(e);
    }
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (1.6..2.6).contains(&order),
            "observed order {order} from {errs:?}"
        );
    }
}

#[test]
fn outputs_are_written_and_not_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("elements");
    let s = stem.to_str().unwrap();
    let out = slosh()
        .args(["mesh", "--dr", "0.02", "-o", s])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stem.with_extension("npz").exists() && stem.with_extension("vtu").exists());
    let r = slosh_case::npz::NpzReader::open(&stem.with_extension("npz")).unwrap();
    let (shape, area) = r.read_f64("area").unwrap();
    let exact =
        2.0 * std::f64::consts::PI * 0.175 * 0.89 + 2.0 * std::f64::consts::PI * 0.175f64.powi(2);
    let total: f64 = area.iter().sum();
    assert_eq!(shape.len(), 1);
    // Tessellation at 2 cm: the faceted area is within 0.5 % of the exact one.
    assert!((total - exact).abs() < 5e-3 * exact, "{total} vs {exact}");
    assert_refused(&["mesh", "--dr", "0.02", "-o", s], &["exists", "--force"]);
}

#[test]
fn bad_inputs_give_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.stl");
    std::fs::write(&empty, b"").unwrap();
    assert_refused(&["mesh", empty.to_str().unwrap()], &["empty.stl"]);

    let src = std::fs::read(shared("gmsh/grotle-tank-binary.stl")).unwrap();
    let cut = dir.path().join("cut.stl");
    std::fs::write(&cut, &src[..src.len() / 2]).unwrap();
    assert_refused(&["mesh", cut.to_str().unwrap()], &["cut.stl"]);

    let msh = std::fs::read_to_string(shared("gmsh/grotle-tank-4.1-ascii.msh")).unwrap();
    let trunc = dir.path().join("trunc.msh");
    std::fs::write(&trunc, &msh[..msh.len() / 3]).unwrap();
    assert_refused(&["mesh", trunc.to_str().unwrap()], &["trunc.msh", "line"]);

    let nan = dir.path().join("nan.obj");
    std::fs::write(&nan, "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n").unwrap();
    assert_refused(&["mesh", nan.to_str().unwrap()], &["nan.obj"]);

    let idx = dir.path().join("index.obj");
    std::fs::write(&idx, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap();
    assert_refused(&["mesh", idx.to_str().unwrap()], &["index.obj"]);

    let missing = dir.path().join("missing.stl");
    assert_refused(&["mesh", missing.to_str().unwrap()], &["missing.stl"]);

    let txt = dir.path().join("tank.step");
    std::fs::write(&txt, "ISO-10303-21;").unwrap();
    assert_refused(&["mesh", txt.to_str().unwrap()], &["tank.step"]);

    assert_refused(&["mesh", "--shape", "cylinder", "--radius=-1"], &["radius"]);
    assert_refused(&["mesh", "--shape", "cone"], &["--shape"]);
}

#[test]
fn elements_follow_dr_not_the_triangles() {
    // The seed tank from gmsh (6,944 triangles) and the analytic one, at 8
    // and 15 particles across the half-full depth: about one element per
    // dr^2 of wall (1.17 m^2) whatever the triangles.
    let msh = shared("gmsh/grotle-tank-4.1-binary.msh");
    for (n, want) in [(8.0, 2745), (15.0, 9185)] {
        let dr = format!("{}", 0.175 / (n + 0.5));
        for args in [
            vec![msh.to_str().unwrap(), "--dr", &dr],
            vec!["--shape", "cylinder", "--dr", &dr],
        ] {
            let v = mesh_json(&args);
            let e = &v["elements"];
            assert_eq!(e["count"], want, "{args:?}");
            assert!((e["area_mean_rel"].as_f64().unwrap() - 1.0).abs() < 0.01);
            assert!(e["in_range_share"].as_f64().unwrap() > 0.99);
            assert!(e["max_radius_rel"].as_f64().unwrap() <= 1.0607);
        }
    }
}
