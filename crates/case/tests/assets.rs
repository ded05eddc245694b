//! Every scene in `assets/` parses, validates and round-trips; the numbers
//! the comments promise hold.

use slosh_case::scene::Tank;
use slosh_case::Scene;
use std::path::{Path, PathBuf};

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

fn load(name: &str) -> Scene {
    let s = Scene::from_file(&assets().join(name)).unwrap_or_else(|e| panic!("{e}"));
    s.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
    s
}

#[test]
fn every_asset_parses_validates_and_round_trips() {
    let mut n = 0;
    for entry in std::fs::read_dir(assets()).unwrap() {
        let path = entry.unwrap().path();
        // Sweep files (`*-sweep.toml`, docs/sweeps.md) are not scenes; the
        // CLI's sweep tests plan them.
        let sweep = path.to_str().is_some_and(|p| p.ends_with("-sweep.toml"));
        if path.extension().is_some_and(|e| e == "toml") && !sweep {
            let s = load(path.file_name().unwrap().to_str().unwrap());
            let text = s.to_toml_string().unwrap();
            assert_eq!(
                Scene::from_toml_str(&text, &path).unwrap(),
                s,
                "{}",
                path.display()
            );
            assert_eq!(
                format!("{}.toml", s.name),
                path.file_name().unwrap().to_str().unwrap()
            );
            n += 1;
        }
    }
    assert!(n >= 7, "found {n} scenes");
}

#[test]
fn default_asset_is_the_default_scene() {
    assert_eq!(load("default.toml"), Scene::default_scene());
}

#[test]
fn grotle_cases_run_twenty_periods_after_the_ramp() {
    for (file, f) in [
        ("grotle-f029.toml", 0.29),
        ("grotle-f040.toml", 0.40),
        ("grotle-f057.toml", 0.57),
        ("grotle-lh2-f057.toml", 0.57),
    ] {
        let s = load(file);
        let r = s.motion.rotation.as_ref().unwrap();
        assert_eq!(
            (r.frequency, r.amplitude_deg, r.start, r.ramp_periods),
            (f, 3.0, 5.0, 2.0)
        );
        assert_eq!(r.axis, [0.0, 1.0, 0.0]);
        // 5 s at rest, 2 ramp periods, 20 full periods (decimal rounding only).
        assert!(
            (s.time.end.unwrap() - (5.0 + 22.0 / f)).abs() < 1e-9,
            "{file}"
        );
        assert_eq!(s.end_time().unwrap(), s.time.end.unwrap());
        assert_eq!(s.resolution.particles_across_depth, Some(15.0));
        assert_eq!(s.fill.level, Some(0.0));
        match s.tank {
            Tank::Cylinder { radius, length, .. } => assert_eq!((radius, length), (0.175, 0.89)),
            _ => panic!("{file}: not a cylinder"),
        }
    }
    let lh2 = load("grotle-lh2-f057.toml").fluid;
    assert_eq!(
        (lh2.rho0, lh2.viscosity, lh2.surface_tension),
        (70.8, 1.3e-5, 1.9e-3)
    );
    assert_eq!(load("grotle-f057.toml").fluid.surface_tension, 0.0);
}

#[test]
fn rectangular_tank_is_spheric_test_10_low_fill() {
    let s = load("rectangular-tank.toml");
    let Tank::Box { size, .. } = s.tank else {
        panic!("not a box")
    };
    assert_eq!(size, [0.9, 0.062, 0.508]);
    // Depth 93 mm above the bottom at -size/2.
    assert!((s.fill.level.unwrap() - (-0.5 * size[2] + 0.093)).abs() < 1e-12);
    // Frequency of the first mode, omega^2 = g k tanh(k h), k = pi / L.
    let k = std::f64::consts::PI / size[0];
    let f1 = (9.81 * k * (k * 0.093).tanh()).sqrt() / (2.0 * std::f64::consts::PI);
    let f = s.motion.rotation.unwrap().frequency;
    // The file uses 1 / 1.919 s (validation.md's period); the formula with
    // g = 9.81 gives T1 = 1.917 s, 0.1 % shorter.
    assert!((f - 1.0 / 1.919).abs() < 1e-4, "f = {f}");
    assert!((f - f1).abs() / f1 < 2e-3, "f = {f}, f1 = {f1}");
    assert_eq!(s.motion.pivot, [0.0, 0.0, -0.254]);
}

#[test]
fn dam_break_geometry_matches_the_experiment() {
    let s = load("spheric-dambreak.toml");
    let Tank::Box { size, .. } = s.tank else {
        panic!("not a box")
    };
    // Experiment frame -> tank frame: subtract half the tank size.
    let shift = size.map(|x| 0.5 * x);
    let to_tank = |p: [f64; 3]| [p[0] - shift[0], p[1] - shift[1], p[2] - shift[2]];
    let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-12);
    assert!(close(
        s.fill.region_min.unwrap(),
        to_tank([1.992, 0.0, 0.0])
    ));
    assert!(close(
        s.fill.region_max.unwrap(),
        to_tank([3.22, 1.0, 0.55])
    ));
    assert_eq!(s.obstacles.len(), 1);
    assert!(close(s.obstacles[0].min, to_tank([0.6635, 0.295, 0.0])));
    assert!(close(s.obstacles[0].max, to_tank([0.8245, 0.698, 0.161])));
    // 30 particles over the 0.55 m column.
    assert!((0.55 / s.resolution.dr.unwrap() - 30.0).abs() < 0.1);
    // The gauges at the experiment's positions (README of the data): H2 and
    // H4 at y = 0.5 m on the floor, P1 and P3 on the box's face to the water
    // at z = 0.021 and 0.101 m, on its centre line y = (0.295 + 0.698) / 2.
    let probe = |name: &str| s.probes.iter().find(|p| p.name == name).unwrap().point;
    assert!(close(probe("H2"), to_tank([0.992, 0.5, 0.0])));
    assert!(close(probe("H4"), to_tank([2.638, 0.5, 0.0])));
    assert!(close(probe("P1"), to_tank([0.8245, 0.4965, 0.021])));
    assert!(close(probe("P3"), to_tank([0.8245, 0.4965, 0.101])));
}
