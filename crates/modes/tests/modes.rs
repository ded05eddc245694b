//! The sloshing modes against exact and independent values, and the
//! method's own convergence. Grids are small (each test a second or so);
//! the fine-grid figures are in docs/modes.md.

use slosh_geom::{Aabb, CylinderAxis, Heads, Shape};
use slosh_modes::{compute, Liquid, Modes, Options, Plate};
use std::f64::consts::PI;

const G: f64 = 9.81;

/// A box tank `size` centred at the origin, filled to `depth`.
fn box_modes(size: [f64; 3], depth: f64, cells: usize, plates: Vec<Plate>) -> Modes {
    let shape = Shape::Box { size };
    let liquid = Liquid {
        sdf: &shape,
        bbox: shape.bbox(),
        level: -0.5 * size[2] + depth,
        plates,
        axis: None,
    };
    let opts = Options {
        cells_across_depth: cells,
        modes: 3,
        ..Options::default()
    };
    compute(&liquid, G, &opts).unwrap()
}

/// `omega^2 = g k tanh(k h)` of the rectangular tank, `k = m pi / L`.
fn rect_omega(m: f64, l: f64, h: f64) -> f64 {
    let k = m * PI / l;
    (G * k * (k * h).tanh()).sqrt()
}

#[test]
fn rectangular_tank_matches_the_exact_frequencies() {
    // L = 1 m, depth 0.5 m, narrow in y (the transverse modes, k = 10 pi,
    // lie far above). 16 cells across the depth: h = L / 32.
    let (l, depth) = (1.0, 0.5);
    let m = box_modes([l, 0.1, 0.8], depth, 16, Vec::new());
    for (i, mode) in m.modes.iter().take(2).enumerate() {
        let exact = rect_omega((i + 1) as f64, l, depth);
        let err = mode.omega / exact - 1.0;
        println!(
            "mode {}: omega {:.6} rad/s, exact {exact:.6}, error {:+.3} % ({})",
            i + 1,
            mode.omega,
            100.0 * err,
            mode.label.text
        );
        assert_eq!(mode.label.text, format!("longitudinal {}", i + 1));
        // Trilinear elements: omega errs by about (k h)^2 / 24; k h = pi / 32
        // (first mode) gives 0.04 %, the second 0.16 %: 0.5 % is the target.
        assert!(err.abs() < 0.005, "mode {}: {:.3} %", i + 1, 100.0 * err);
    }
    // No cut cells: the box fits the grid, the volume is exact.
    assert_eq!(m.discretisation.cut_cells, 0);
    assert!((m.discretisation.volume - l * 0.1 * depth).abs() < 1e-12);
}

#[test]
fn rectangular_tank_converges_at_second_order() {
    let (l, depth) = (1.0, 0.5);
    let exact = rect_omega(1.0, l, depth);
    let errs: Vec<f64> = [4, 8, 16]
        .iter()
        .map(|&n| {
            (box_modes([l, 0.1, 0.8], depth, n, Vec::new()).modes[0].omega / exact - 1.0).abs()
        })
        .collect();
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("relative errors at 4, 8, 16 cells across the depth: {errs:?}; observed orders {orders:.2?}");
    // Conforming trilinear elements: eigenvalue error O(h^2).
    for p in &orders {
        assert!((p - 2.0).abs() < 0.2, "{orders:?}");
    }
}

/// A horizontal cylinder (radius `r`, flat heads, length `len`) half
/// full: its modes.
fn cylinder_modes(r: f64, len: f64, cells: usize, modes: usize) -> Modes {
    let shape = Shape::Cylinder {
        radius: r,
        length: len,
        axis: CylinderAxis::X,
        heads: Heads::Flat,
    };
    let liquid = Liquid {
        sdf: &shape,
        bbox: shape.bbox(),
        level: 0.0,
        plates: Vec::new(),
        axis: Some(0),
    };
    let opts = Options {
        cells_across_depth: cells,
        modes,
        ..Options::default()
    };
    compute(&liquid, G, &opts).unwrap()
}

/// McIver (1982): the first transverse mode of the half-full circular
/// cylinder, `omega^2 R / g = 1.3557` (scripts/modes_cylinder_2d.py gets
/// 1.35573 on body-fitted triangles).
const MCIVER: f64 = 1.3557;

#[test]
fn half_full_cylinder_first_transverse_mode_matches_mciver() {
    // A short cylinder: the transverse modes do not depend on x (flat
    // heads), the longitudinal ones (k = pi / 0.05 m) lie far above.
    let r = 0.175;
    let mut errs = Vec::new();
    for cells in [8, 16, 32] {
        let m = cylinder_modes(r, 0.05, cells, 1);
        let mode = &m.modes[0];
        assert_eq!(mode.label.text, "transverse 1");
        let value = mode.omega * mode.omega * r / G;
        let err = value / MCIVER - 1.0;
        println!(
            "{cells} cells across the depth: omega^2 R / g = {value:.5} ({:+.3} %), {} cut cells, area error {:+.1e}",
            100.0 * err,
            m.discretisation.cut_cells,
            m.discretisation.surface_area / (2.0 * r * 0.05) - 1.0
        );
        errs.push(err.abs());
    }
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("observed orders {orders:.2?}");
    // At 32 cells across the depth (h = R / 32) within 0.1 %: McIver's
    // figure has 5 digits (4e-5 relative); the method errs by about
    // 0.25 % / (cells / 8)^2 (docs/modes.md), 0.02 % here.
    assert!(errs[2] < 1e-3, "{errs:?}");
    // The error falls with refinement at better than first order.
    assert!(orders.iter().all(|&p| p > 1.0), "{orders:?}");
}

#[test]
fn seed_tank_first_longitudinal_mode_matches_the_2d_reduction() {
    // The seed's tank (R = 0.175 m, L = 0.89 m, flat heads), half full. Its
    // modes are cos(pi x / L) psi(y, z); scripts/modes_cylinder_2d.py
    // solves the cross-section problem on body-fitted triangles and gets
    // f = 0.62584 Hz (extrapolated; observed order 2).
    let m = cylinder_modes(0.175, 0.89, 8, 2);
    let first = &m.modes[0];
    let err = first.frequency_hz / 0.62584 - 1.0;
    println!(
        "seed tank, 8 cells across the depth: {:.5} Hz ({:+.3} %), {}; second {:.4} Hz, {}; {:.2} s",
        first.frequency_hz,
        100.0 * err,
        first.label.text,
        m.modes[1].frequency_hz,
        m.modes[1].label.text,
        m.discretisation.wall_s
    );
    assert_eq!(first.label.text, "longitudinal 1");
    // At 8 cells across the depth the frequency errs by about 0.5 %
    // (docs/modes.md: 0.03 % at 32).
    assert!(err.abs() < 0.01, "{:.3} %", 100.0 * err);
}

#[test]
fn a_solid_baffle_halves_the_tank() {
    // A plate across the middle of a 1 m box without a hole: two
    // independent 0.5 m tanks, whose first mode (twice over) is the
    // rectangular L = 0.5 m one.
    let size = [1.0, 0.1, 0.8];
    let depth = 0.5;
    let shape = Shape::Box { size };
    let plate = Plate {
        axis: 0,
        position: 0.0,
        solid: Box::new(|_| true),
    };
    let m = box_modes(size, depth, 16, vec![plate]);
    let exact = rect_omega(1.0, 0.5, depth);
    for mode in &m.modes[..2] {
        let err = mode.omega / exact - 1.0;
        println!(
            "{:.6} rad/s, exact {exact:.6} ({:+.3} %)",
            mode.omega,
            100.0 * err
        );
        assert!(err.abs() < 0.005, "{:.3} %", 100.0 * err);
    }
    // Without the plate the first mode is the 1 m tank's, far lower.
    let _ = shape;
    let open = box_modes(size, depth, 16, Vec::new());
    assert!(open.modes[0].omega < 0.8 * exact);
}

#[test]
fn bad_fill_is_refused() {
    let shape = Shape::Box {
        size: [1.0, 1.0, 1.0],
    };
    let liquid = Liquid {
        sdf: &shape,
        bbox: Aabb {
            min: [-0.5; 3],
            max: [0.5; 3],
        },
        level: -0.6,
        plates: Vec::new(),
        axis: None,
    };
    let e = compute(&liquid, G, &Options::default()).unwrap_err();
    assert!(e.to_string().contains("fill"), "{e}");
}

#[test]
fn vertical_cylinder_matches_the_bessel_frequencies() {
    // Upright cylinder of radius a, liquid depth d: omega^2 = g k tanh(k d)
    // with k a = j'_mn, the zeros of J_m': 1.8412 (m = 1, the first pair),
    // 3.0542 (m = 2), 3.8317 (m = 0, axisymmetric).
    let (a, d) = (0.1, 0.1);
    let shape = Shape::Cylinder {
        radius: a,
        length: 0.2,
        axis: CylinderAxis::Z,
        heads: Heads::Flat,
    };
    let liquid = Liquid {
        sdf: &shape,
        bbox: shape.bbox(),
        level: -0.1 + d,
        plates: Vec::new(),
        axis: None,
    };
    let opts = Options {
        cells_across_depth: 12,
        modes: 6,
        ..Options::default()
    };
    let m = compute(&liquid, G, &opts).unwrap();
    let omega = |j: f64| (G * j / a * (j / a * d).tanh()).sqrt();
    for md in &m.modes {
        println!("{:.5} rad/s {}", md.omega, md.label.text);
    }
    let expect = [
        (1.8412, "azimuthal 1"),
        (1.8412, "azimuthal 1"),
        (3.0542, "azimuthal 2"),
        (3.0542, "azimuthal 2"),
        (3.8317, "axisymmetric"),
    ];
    for (md, (j, text)) in m.modes.iter().zip(expect) {
        let err = md.omega / omega(j) - 1.0;
        println!("mode {}: {:+.3} % against j' = {j}", md.index, 100.0 * err);
        assert_eq!(md.label.text, text);
        // 12 cells across the depth, 24 across the diameter: the curved
        // wall's cut cells err by a few 0.1 % (the half-full horizontal
        // cylinder at 8 across: 0.25 %); 1 % holds with a margin.
        assert!(err.abs() < 0.01, "mode {}: {:.3} %", md.index, 100.0 * err);
    }
}
