//! Geometric Shepard factor (validation.md, geometry): flat wall, edge and
//! corner of a box, and the exact values at distance d from a flat wall.

use slosh_solver::walls::{shepard_gamma, shepard_gamma_fast};

type E = ([f64; 3], [f64; 3], [f64; 3], f64);

/// Square elements of side `a` tiling `[-half, half]^2` of the plane
/// through `origin` spanned by `t1, t2`, normal `n`.
fn plane(
    origin: [f64; 3],
    t1: [f64; 3],
    t2: [f64; 3],
    n: [f64; 3],
    lo: [f64; 2],
    hi: [f64; 2],
    a: f64,
) -> Vec<E> {
    let n1 = ((hi[0] - lo[0]) / a).round() as usize;
    let n2 = ((hi[1] - lo[1]) / a).round() as usize;
    let (d1, d2) = ((hi[0] - lo[0]) / n1 as f64, (hi[1] - lo[1]) / n2 as f64);
    let mut v = Vec::with_capacity(n1 * n2);
    for i in 0..n1 {
        for j in 0..n2 {
            let u = lo[0] + (i as f64 + 0.5) * d1;
            let w = lo[1] + (j as f64 + 0.5) * d2;
            let c = [
                origin[0] + u * t1[0] + w * t2[0],
                origin[1] + u * t1[1] + w * t2[1],
                origin[2] + u * t1[2] + w * t2[2],
            ];
            v.push((c, n, t1, d1 * d2));
        }
    }
    v
}

fn gamma(x: [f64; 3], els: &[E], h: f64) -> f64 {
    shepard_gamma(x, els.iter().copied(), h)
}

#[test]
fn distance_from_a_flat_wall_matches_the_exact_values() {
    // Wall z = 0, fluid above, normal -z (out of the fluid). Elements of side
    // h/40 over a 6h x 6h square (beyond 2h the two terms cancel exactly in
    // the continuum). Exact: 1 - integral of W beyond the wall (validation.md).
    let h = 1.0;
    let els = plane(
        [0.0; 3],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, -1.0],
        [-3.0, -3.0],
        [3.0, 3.0],
        h / 40.0,
    );
    for (d, exact) in [
        (0.25, 0.68093),
        (0.5, 0.82758),
        (1.0, 0.97461),
        (1.5, 0.99940),
    ] {
        // Particle above an element centre.
        let g = gamma([0.0125, 0.0125, d * h], &els, h);
        eprintln!("d/h = {d}: gamma = {g:.6} (exact {exact})");
        // 5e-5: the published values have 5 decimals (rounding 5e-6); the
        // midpoint rule on elements of h/40 adds O((a/h)^2) ~ 1e-5.
        assert!((g - exact).abs() < 5e-5, "d/h {d}: {g} vs {exact}");
        // The solver's form, point elements beyond 4 sides: the neglected
        // terms add (side / r)^2 / 24 relative on the far elements.
        let gf = shepard_gamma_fast([0.0125, 0.0125, d * h], els.iter().copied(), h);
        eprintln!("d/h = {d}: fast gamma = {gf:.6}");
        assert!((gf - exact).abs() < 5e-5, "fast, d/h {d}: {gf} vs {exact}");
    }
}

/// The six faces of the box `[0, 1]^3` with elements of side `a`.
fn unit_box(a: f64) -> Vec<E> {
    let mut v = Vec::new();
    let x = [1.0, 0.0, 0.0];
    let y = [0.0, 1.0, 0.0];
    let z = [0.0, 0.0, 1.0];
    let neg = |u: [f64; 3]| [-u[0], -u[1], -u[2]];
    v.extend(plane([0.0; 3], x, y, neg(z), [0.0, 0.0], [1.0, 1.0], a));
    v.extend(plane([0.0, 0.0, 1.0], x, y, z, [0.0, 0.0], [1.0, 1.0], a));
    v.extend(plane([0.0; 3], y, z, neg(x), [0.0, 0.0], [1.0, 1.0], a));
    v.extend(plane([1.0, 0.0, 0.0], y, z, x, [0.0, 0.0], [1.0, 1.0], a));
    v.extend(plane([0.0; 3], z, x, neg(y), [0.0, 0.0], [1.0, 1.0], a));
    v.extend(plane([0.0, 1.0, 0.0], z, x, y, [0.0, 0.0], [1.0, 1.0], a));
    v
}

#[test]
fn box_interior_wall_edge_and_corner() {
    // h = 0.04, dr = h/2 = 0.02, elements of side dr (validation.md: to 1e-3
    // with elements no larger than dr). Points at eps = 1e-4 h off the
    // walls, above element centres; gamma(eps) differs from the limit by
    // about eps * (kernel integral over the plane) ~ 1e-4.
    let h = 0.04;
    let dr = 0.02;
    let els = unit_box(dr);
    let eps = 1e-4 * h;
    let c = 0.51;
    // Deep inside: all elements (the far field cancels the solid angle).
    let g = gamma([0.5, 0.5, 0.5], &els, h);
    eprintln!("inside {g:.6}");
    assert!((g - 1.0).abs() < 1e-3, "inside {g}");
    // And with only the elements within 2h, as the solver sums: exactly 1.
    let near: Vec<E> = els
        .iter()
        .copied()
        .filter(|e| {
            ((e.0[0] - 0.5f64).powi(2) + (e.0[1] - 0.5).powi(2) + (e.0[2] - 0.5).powi(2)).sqrt()
                < 2.0 * h
        })
        .collect();
    assert!(near.is_empty());
    for (x, exact, what) in [
        ([c, c, eps], 0.5, "wall"),
        ([c, eps, eps], 0.25, "edge"),
        ([eps, eps, eps], 0.125, "corner"),
    ] {
        let g = gamma(x, &els, h);
        eprintln!("{what}: gamma = {g:.6} (exact {exact})");
        assert!((g - exact).abs() < 1e-3, "{what}: {g}");
        let gf = shepard_gamma_fast(x, els.iter().copied(), h);
        eprintln!("{what}: fast gamma = {gf:.6}");
        assert!((gf - exact).abs() < 1e-3, "fast, {what}: {gf}");
    }
}
