//! Element counts follow the particle spacing: the seed's tank (analytic,
//! gmsh and STL meshes of it) at 8 and 15 particles across the depth, and a
//! mesh far finer than the elements.

use slosh_geom::elements::{ElementStats, AREA_MAX, AREA_MIN, MAX_RADIUS};
use slosh_geom::prepare::{load_mesh, PrepareOptions};
use slosh_geom::shapes::Tank;
use slosh_geom::{BoundaryElements, CylinderAxis, Heads, Mesh, Shape};
use std::path::Path;

const GMSH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/gmsh");

/// The seed's tank: R = 0.175 m, L = 0.89 m, axis x.
fn seed_tank(heads: Heads) -> Tank {
    Tank {
        shape: Shape::Cylinder {
            radius: 0.175,
            length: 0.89,
            axis: CylinderAxis::X,
            heads,
        },
        baffles: vec![],
    }
}

/// Particle spacing at `n` particles across the half-full tank's depth.
fn dr(n: f64) -> f64 {
    0.175 / (n + 0.5)
}

/// Share of elements with area in `[AREA_MIN, AREA_MAX] size^2`, counted
/// here rather than taken from the statistics.
fn in_range(e: &BoundaryElements, size: f64) -> f64 {
    let (lo, hi) = (AREA_MIN * size * size, AREA_MAX * size * size);
    e.area.iter().filter(|&&a| a >= lo && a <= hi).count() as f64 / e.len() as f64
}

/// The rule on a closed mesh: count within `count_tol` of area / size^2,
/// 99 % of the areas in range, none too large or too wide, area kept, and
/// `|sum s n|` within `closure` of the area.
fn check_rule(name: &str, m: &Mesh, size: f64, count_tol: f64, closure: f64) -> usize {
    let (e, st): (BoundaryElements, ElementStats) =
        BoundaryElements::from_mesh_with_stats(m, size).unwrap();
    let want = m.area() / (size * size);
    let v = e.area_vector_sum();
    let res = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() / m.area();
    let mean = e.total_area() / e.len() as f64 / (size * size);
    eprintln!(
        "{name}: {} triangles -> {} elements (area / size^2 = {want:.0}); element area / size^2 \
         min {:.3} mean {mean:.3} max {:.3}; {:.1} % in [0.5, 1.5]; max radius {:.3} size; \
         |sum s n| / A = {res:.1e}",
        m.len(),
        e.len(),
        st.area_min / (size * size),
        st.area_max / (size * size),
        100.0 * in_range(&e, size),
        st.max_radius / size,
    );
    assert!((e.len() as f64 / want - 1.0).abs() < count_tol, "{name}");
    assert!(in_range(&e, size) >= 0.99, "{name}");
    assert_eq!(st.large_elements, 0, "{name}");
    assert!(st.max_radius <= MAX_RADIUS * size, "{name}");
    // The mesh area compensated, as the element total is.
    let (mut sum, mut comp) = (0.0f64, 0.0f64);
    for t in 0..m.len() {
        let y = m.triangle_area(t) - comp;
        let s = sum + y;
        comp = (s - sum) - y;
        sum = s;
    }
    let da = e.total_area() / sum - 1.0;
    assert!(da.abs() < 1e-12, "{name}: area {da:e}");
    assert!(res < closure, "{name}: {res}");
    e.len()
}

#[test]
fn the_seed_tank_gets_about_one_element_per_dr_squared() {
    // Analytic tessellation at the element size, as the seeder builds it.
    // Before: 4^k splits gave 7,440 elements at 8 across and 24,672 at 15.
    for (n, want) in [(8.0, 2745), (15.0, 9185)] {
        let m = seed_tank(Heads::Flat).tessellate(dr(n)).unwrap();
        let got = check_rule(&format!("analytic, {n} across"), &m, dr(n), 0.01, 1e-8);
        assert_eq!(got, want);
    }
    // Hemispherical heads get a spherical chart, torispherical ones are
    // clustered.
    for heads in [Heads::Hemispherical, Heads::torispherical_default(0.175)] {
        let m = seed_tank(heads).tessellate(dr(8.0)).unwrap();
        check_rule(&format!("{heads:?}, 8 across"), &m, dr(8.0), 0.02, 1e-5);
    }
}

#[test]
fn the_seed_tank_meshes_give_the_analytic_counts() {
    // gmsh (lc = 0.02 m) and STL exports of the same tank, and a coarse STL:
    // the count follows dr, not the triangles.
    for f in [
        "grotle-tank-2.2-ascii.msh",
        "grotle-tank-4.1-binary.msh",
        "grotle-tank-binary.stl",
        "grotle-tank-coarse-ascii.stl",
    ] {
        let p = load_mesh(&Path::new(GMSH).join(f), &PrepareOptions::default()).unwrap();
        for n in [8.0, 15.0] {
            check_rule(&format!("{f}, {n} across"), &p.mesh, dr(n), 0.01, 2e-4);
        }
    }
}

#[test]
fn a_fine_mesh_is_coarsened_to_the_spacing() {
    // The seed tank with hemispherical heads tessellated 8 times finer than
    // the elements: the count is that of the tessellation at the element
    // size, within 1 %.
    let h = dr(8.0);
    let tank = seed_tank(Heads::Hemispherical);
    let fine = tank.tessellate(h / 8.0).unwrap();
    let coarse = tank.tessellate(h).unwrap();
    assert!(fine.len() > 40 * coarse.len());
    let a = check_rule("fine capsule", &fine, h, 0.02, 1e-5);
    let b = check_rule("coarse capsule", &coarse, h, 0.02, 1e-5);
    assert!((a as f64 / b as f64 - 1.0).abs() < 0.01, "{a} vs {b}");
}
