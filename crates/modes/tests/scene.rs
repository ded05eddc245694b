//! Modes of scenes: the fill level from a volume fraction, baffles with a
//! hole, the forcing ratio, the output files.

use slosh_case::Scene;
use slosh_modes::{first_mode, output, scene_modes, Options};
use std::f64::consts::PI;
use std::path::Path;

fn scene(tank: &str, fill: &str) -> Scene {
    let text = format!(
        "name = \"t\"\n[tank]\n{tank}\n[fill]\n{fill}\n[motion.rotation]\naxis = [0.0, 1.0, 0.0]\n\
         amplitude_deg = 1.0\nfrequency = 0.5\n"
    );
    Scene::from_toml_str(&text, Path::new("test.toml")).unwrap()
}

fn rect_hz(l: f64, h: f64) -> f64 {
    let k = PI / l;
    (9.81 * k * (k * h).tanh()).sqrt() / (2.0 * PI)
}

#[test]
fn box_scene_fill_fraction_and_forcing_ratio() {
    // 1 x 0.2 x 0.6 m box, 40 % full: depth 0.24 m, level -0.06 m.
    let s = scene("shape = \"box\"\nsize = [1.0, 0.2, 0.6]", "fraction = 0.4");
    let opts = Options {
        cells_across_depth: 12,
        modes: 2,
        ..Options::default()
    };
    let m = scene_modes(&s, Path::new("."), &opts).unwrap();
    assert!((m.level - (-0.06)).abs() < 1e-12, "{}", m.level);
    let f1 = m.modes.modes[0].frequency_hz;
    let exact = rect_hz(1.0, 0.24);
    // 12 cells across the depth (h = 0.02 m, k h = 0.063): omega errs by
    // about (k h)^2 / 24 = 0.02 %.
    assert!((f1 / exact - 1.0).abs() < 1e-3, "{f1} vs {exact}");
    assert_eq!(m.forcing.len(), 1);
    assert_eq!(m.forcing[0].motion, "motion.rotation");
    assert!((m.forcing[0].ratio_to_first_mode - 0.5 / f1).abs() < 1e-12);

    // The files: JSON with the modes, CSV with one column per mode, VTK.
    let dir = tempfile::tempdir().unwrap();
    output::write_all(dir.path(), &m, "t", &opts).unwrap();
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join(output::JSON)).unwrap())
            .unwrap();
    assert_eq!(j["modes"].as_array().unwrap().len(), 2);
    assert_eq!(j["modes"][0]["frequency_hz"].as_f64().unwrap(), f1);
    let csv = std::fs::read_to_string(dir.path().join(output::CSV)).unwrap();
    assert_eq!(csv.lines().next().unwrap(), "x,y,z,weight,mode_1,mode_2");
    assert_eq!(csv.lines().count(), 1 + m.modes.surface.points.len());
    let vtk = std::fs::read_to_string(dir.path().join(output::VTK)).unwrap();
    assert!(vtk.starts_with("# vtk DataFile Version 3.0\n"));
    assert!(vtk.contains(&format!("CELLS {} ", m.modes.surface.quads.len())));
    // The surface weights add up to the free-surface area, 1 x 0.2.
    let area: f64 = m.modes.surface.weights.iter().sum();
    assert!((area - 0.2).abs() < 1e-12, "{area}");
}

#[test]
fn a_baffle_with_a_hole_lowers_the_first_mode_as_the_hole_closes() {
    // Box 1 x 0.3 x 0.6 half full; a plate across x = 0 whose hole (centred
    // on the axis, wholly below the surface z = 0) is the only passage
    // between the halves. The first mode's flow must squeeze through it:
    // more inertia for the same surface, so the frequency falls below the
    // open tank's, the more the smaller the hole (it tends to 0 as the hole
    // closes: two basins, each level free).
    let depth = 0.3;
    let opts = Options {
        cells_across_depth: 12,
        modes: 1,
        ..Options::default()
    };
    let first = |baffle: &str| {
        let s = scene(
            &format!("shape = \"box\"\nsize = [1.0, 0.3, 0.6]\nbaffles = [{baffle}]"),
            "level = 0.0",
        );
        scene_modes(&s, Path::new("."), &opts).unwrap()
    };
    let open = rect_hz(1.0, depth);
    let wide = first("{ position = 0.0, hole_radius = 0.12 }");
    let narrow = first("{ position = 0.0, hole_radius = 0.06 }");
    let (fw, fn_) = (
        wide.modes.modes[0].frequency_hz,
        narrow.modes.modes[0].frequency_hz,
    );
    println!("open {open:.4} Hz > hole 0.12 m {fw:.4} Hz > hole 0.06 m {fn_:.4} Hz");
    assert!(fw < 0.98 * open && fn_ < 0.9 * fw, "{open} {fw} {fn_}");
    assert_eq!(wide.modes.discretisation.bodies, 1);
    assert_eq!(wide.modes.modes[0].label.text, "longitudinal 1");
    // Without a hole the halves are two bodies, each with the 0.5 m tank's
    // modes: the first is that tank's first.
    let split = first("{ position = 0.0 }");
    assert_eq!(split.modes.discretisation.bodies, 2);
    let f = split.modes.modes[0].frequency_hz;
    // k h = 2 pi / 0.5 x 0.025 = 0.157: omega errs by (k h)^2 / 24 = 0.1 %.
    assert!((f / rect_hz(0.5, depth) - 1.0).abs() < 3e-3, "{f}");
}

#[test]
fn seed_tank_quick_first_mode_and_refusals() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/grotle-f057.toml");
    let s = Scene::from_file(&path).unwrap();
    let q = first_mode(&s, path.parent().unwrap()).unwrap();
    // The coarse grid against the 2D reduction (scripts/modes_cylinder_2d.py,
    // 0.62584 Hz): 8 cells across the depth err by about 0.05 %.
    assert!(
        (q.frequency_hz / 0.62584 - 1.0).abs() < 2e-3,
        "{}",
        q.frequency_hz
    );
    assert_eq!(q.label, "longitudinal 1");
    assert!((q.forcing[0].ratio_to_first_mode - 0.57 / q.frequency_hz).abs() < 1e-12);

    // Gravity off the -z axis is refused, naming the key.
    let mut tilted = scene("shape = \"box\"\nsize = [1.0, 0.3, 0.6]", "level = 0.0");
    tilted.gravity = [1.0, 0.0, -9.81];
    let e = scene_modes(&tilted, Path::new("."), &Options::default()).unwrap_err();
    assert!(e.to_string().contains("gravity"), "{e}");
}
