//! Probes on the hydrostatic state of a box: a height gauge reads the
//! depth of the liquid above its foot and a pressure sensor on a wall the
//! hydrostatic pressure there.

mod common;
use common::*;
use slosh_solver::{FrameState, Simulation};

#[test]
fn probes_read_the_hydrostatic_box() {
    // Box 0.1 x 0.05 x 0.1 m, liquid 0.05 m deep, 8 particles across it:
    // the floor at z = -0.05 m, the level at z = 0.
    let mut s = BoxSpec::new([0.1, 0.05, 0.1], 0.00625, 0.05);
    s.extra_toml = r#"
[[probes]]
name = "floor"
kind = "height"
point = [0.0, 0.0, -0.05]

[[probes]]
name = "mid"
kind = "height"
point = [0.02, 0.0, -0.03]

[[probes]]
name = "dry"
kind = "height"
point = [0.0, 0.0, 0.02]

[[probes]]
name = "bottom"
kind = "pressure"
point = [0.0, 0.0, -0.05]
radius = 0.01

[[probes]]
name = "side"
kind = "pressure"
point = [0.05, 0.0, -0.025]

[[probes]]
name = "corner"
kind = "pressure"
point = [0.05, 0.0, -0.045]
radius = 0.01
"#
    .into();
    let case = box_case(&s);
    let mut sim = Simulation::new(&case).unwrap();
    // One step to set up the sums; the liquid is at rest.
    sim.step(&|t| FrameState::at_rest(t)).unwrap();
    let v = sim.probe_values();
    eprintln!("probes: {v:?}");
    let dr = s.dr;
    // Heights: the level is 0.05 m above the floor and 0.03 m above the
    // mid foot; the kernel's half-fraction crossing sits at the level
    // within dr/2 (the top particles are dr/2 below it).
    assert!((v[0] - 0.05).abs() < 0.5 * dr, "floor gauge {}", v[0]);
    assert!((v[1] - 0.03).abs() < 0.5 * dr, "mid gauge {}", v[1]);
    assert_eq!(v[2], 0.0, "a gauge with its foot above the liquid is dry");
    // Pressures: rho0 g depth at the sensor, 490.5 Pa on the floor and
    // 245 Pa at half depth on the side wall, within 3 % of the floor
    // value (the particles' extrapolation to the wall).
    let p_floor = 1000.0 * 9.81 * 0.05;
    assert!(
        (v[3] - p_floor).abs() < 0.03 * p_floor,
        "floor sensor {}",
        v[3]
    );
    assert!(
        (v[4] - 0.5 * p_floor).abs() < 0.03 * p_floor,
        "side sensor {}",
        v[4]
    );
}

#[test]
fn dam_break_gauges_read_the_column_at_rest() {
    // The SPHERIC test-2 asset at a coarse dr = 0.0367 m (15 particles over
    // the column): at t = 0 the reservoir gauge H4 (its foot on the floor,
    // in the column) reads the column's 0.55 m, the gauge H2 in the empty
    // tank and the sensors P1, P3 on the dry box read nothing.
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/spheric-dambreak.toml");
    let mut scene = slosh_case::Scene::from_file(&path).unwrap();
    scene.resolution.dr = Some(0.0367);
    let (case, _) = slosh_seed::seed(&scene, path.parent().unwrap()).unwrap();
    let sim = Simulation::new(&case).unwrap();
    let names: Vec<&str> = scene.probes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["H2", "H4", "P1", "P3"]);
    let v = sim.probe_values();
    eprintln!("dam break probes at t = 0: {v:?}");
    assert!((v[1] - 0.55).abs() < 0.5 * 0.0367, "H4 {}", v[1]);
    assert_eq!(v[0], 0.0, "H2 {}", v[0]);
    assert_eq!(v[2], 0.0, "P1 {}", v[2]);
    assert_eq!(v[3], 0.0, "P3 {}", v[3]);
}
