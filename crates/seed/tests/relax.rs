//! Relaxed seeding (`resolution.relax`, the default): the particles spread
//! over the liquid, inside the walls, with equal volumes and a small
//! consistency error.

use slosh_case::scene::{Axis, Fill, Heads, Resolution, Tank};
use slosh_case::Scene;
use std::f64::consts::PI;
use std::path::Path;

const R: f64 = 0.175;
const L: f64 = 0.89;

fn scene(tank: Tank, fill: Fill, resolution: Resolution) -> Scene {
    let mut s = Scene::default_scene();
    s.tank = tank;
    s.fill = fill;
    s.motion = Default::default();
    s.resolution = resolution;
    s
}

#[test]
fn relaxed_cylinder_fills_the_liquid_evenly() {
    // The seed's tank half full at 8 particles across the depth.
    let tank = Tank::Cylinder {
        radius: R,
        length: L,
        axis: Axis::X,
        heads: Heads::Flat,
        crown_radius: None,
        knuckle_radius: None,
        baffles: Vec::new(),
    };
    let fill = Fill {
        level: Some(0.0),
        ..Fill::default()
    };
    let res = Resolution {
        dr: None,
        particles_across_depth: Some(8.0),
        ..Resolution::default()
    };
    let (case, report) = slosh_seed::seed(&scene(tank, fill, res), Path::new(".")).unwrap();
    let m = &case.meta;
    let dr = m.dr;
    let exact = PI * R * R * L / 2.0;
    // As many particles as lattice cells fit in the liquid, equal masses,
    // the exact liquid mass (f32 masses: relative rounding 6e-8 each).
    let n = case.fluid.position.len();
    assert_eq!(n, (exact / dr.powi(3)).round() as usize);
    let total: f64 = case.fluid.mass.iter().map(|&v| v as f64).sum();
    assert!(
        (total - 1000.0 * exact).abs() < 1e-6 * 1000.0 * exact,
        "{total}"
    );
    let m0 = case.fluid.mass[0];
    assert!(case.fluid.mass.iter().all(|&v| v == m0));
    // The consistency error falls well below that of a lattice next to a
    // flat wall (9.5e-3 / dr at dr/2): measured 2.1e-2 -> 3.4e-3 / dr.
    let r = report.relaxation.expect("relaxed");
    println!("{r:?}");
    assert!(r.residual_after < 5e-3, "{r:?}");
    assert!(r.residual_after < 0.25 * r.residual_before, "{r:?}");
    // Every particle at least the clearance inside the shell, the heads
    // and the level.
    let clear = 0.2 * dr * (1.0 - 1e-4);
    for p in &case.fluid.position {
        let q = [p[0] as f64, p[1] as f64, p[2] as f64];
        let shell = R - q[1].hypot(q[2]);
        let head = 0.5 * L - q[0].abs();
        assert!(
            shell.min(head) >= clear,
            "{q:?} closer than 0.2 dr to a wall"
        );
        assert!(q[2] <= -clear, "{q:?} above the level");
    }
    // Spread evenly: the particles' centroid is the liquid's, -4R/(3 pi)
    // below the axis (measured 0.013 dr off, and 0.013 dr along x; the
    // lattice with equal masses misses the height by 0.059 dr).
    let mean = |k: usize| case.fluid.position.iter().map(|p| p[k] as f64).sum::<f64>() / n as f64;
    assert!(
        (mean(2) + 4.0 * R / (3.0 * PI)).abs() < 0.03 * dr,
        "{}",
        mean(2)
    );
    assert!(mean(0).abs() < 0.03 * dr, "{}", mean(0));
    assert!(mean(1).abs() < 0.03 * dr, "{}", mean(1));
}

#[test]
fn relaxed_box_column_stays_in_its_region() {
    // A dam-break column: the liquid fills a region of a box tank; its
    // faces inside the tank are free boundaries the relaxation must keep
    // (and a flat-walled lattice barely moves).
    let tank = Tank::Box {
        size: [1.0, 0.4, 0.5],
        baffles: Vec::new(),
    };
    let fill = Fill {
        region_min: Some([-0.5, -0.2, -0.25]),
        region_max: Some([-0.2, 0.2, 0.05]),
        ..Fill::default()
    };
    let res = Resolution {
        dr: Some(0.02),
        particles_across_depth: None,
        ..Resolution::default()
    };
    let (case, report) = slosh_seed::seed(&scene(tank, fill, res), Path::new(".")).unwrap();
    let dr = case.meta.dr;
    let r = report.relaxation.expect("relaxed");
    println!("{r:?}");
    assert_eq!(case.fluid.position.len(), 15 * 20 * 15);
    assert!(r.max_displacement < 1.0, "{r:?}");
    let clear = 0.2 * dr * (1.0 - 1e-4);
    for p in &case.fluid.position {
        let q = [p[0] as f64, p[1] as f64, p[2] as f64];
        assert!(q[0] >= -0.5 + clear && q[0] <= -0.2 - clear, "{q:?}");
        assert!(q[1].abs() <= 0.2 - clear, "{q:?}");
        assert!(q[2] >= -0.25 + clear && q[2] <= 0.05 - clear, "{q:?}");
    }
}
