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

// The same checks on the boundary elements the seeder builds (slosh-geom),
// at the solver's spacing: elements of about dr^2, h = 2 dr.

use slosh_geom::shapes::Tank;
use slosh_geom::{BoundaryElements, CylinderAxis, Heads, Mesh, Shape};
use slosh_solver::kernel::wendland;

fn built(mesh: &Mesh, size: f64) -> Vec<E> {
    let e = BoundaryElements::from_mesh(mesh, size).unwrap();
    (0..e.len())
        .map(|i| (e.centroid[i], e.normal[i], e.tangent[i], e.area[i]))
        .collect()
}

/// Every triangle of `mesh` as an element: the fine reference.
fn triangles(mesh: &Mesh) -> Vec<E> {
    (0..mesh.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            let v = mesh.area_vector2(t);
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let n = v.map(|x| x / l);
            let e = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let le = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
            let centroid = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
            (centroid, n, e.map(|x| x / le), 0.5 * l)
        })
        .collect()
}

#[test]
fn built_elements_give_the_wall_edge_and_corner_values() {
    // The box [-1/2, 1/2]^3 tessellated and meshed into elements at dr =
    // h/2: its faces become the squares of side dr of the test above.
    let h = 0.04;
    let dr = 0.02;
    let mesh = Shape::Box {
        size: [1.0, 1.0, 1.0],
    }
    .tessellate(dr)
    .unwrap();
    let els = built(&mesh, dr);
    assert_eq!(els.len(), 6 * 50 * 50);
    let eps = 1e-4 * h;
    let (lo, c) = (-0.5, 0.01);
    let g = gamma([0.0, 0.0, 0.0], &els, h);
    assert!((g - 1.0).abs() < 1e-3, "inside {g}");
    for (x, exact, what) in [
        ([c, c, lo + eps], 0.5, "wall"),
        ([c, lo + eps, lo + eps], 0.25, "edge"),
        ([lo + eps, lo + eps, lo + eps], 0.125, "corner"),
    ] {
        let g = gamma(x, &els, h);
        let gf = shepard_gamma_fast(x, els.iter().copied(), h);
        eprintln!("built elements, {what}: gamma = {g:.6}, fast {gf:.6} (exact {exact})");
        assert!((g - exact).abs() < 1e-3, "{what}: {g}");
        assert!((gf - exact).abs() < 1e-3, "fast, {what}: {gf}");
    }
}

#[test]
fn built_elements_give_the_flat_wall_values() {
    // A 12h x 12h plate (two triangles, normal -z) meshed at dr = h/2: the
    // squares of side h/2 of `plane`, so the same gamma to round-off. Within
    // 1e-4 of the exact values, above an element centre and at random
    // lateral positions: the one-point rule on elements of h/2 adds up to
    // 5e-5 to the 5e-6 rounding of the published values (elements of h/40
    // stay within 5e-5, above).
    let h = 1.0;
    let a = 6.0 * h;
    let plate = Mesh {
        vertices: vec![[-a, -a, 0.0], [-a, a, 0.0], [a, a, 0.0], [a, -a, 0.0]],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        group: vec![0, 0],
        group_names: vec!["plate".into()],
    };
    let els = built(&plate, 0.5 * h);
    assert_eq!(els.len(), 576);
    let squares = plane(
        [0.0; 3],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, -1.0],
        [-a, -a],
        [a, a],
        0.5 * h,
    );
    let mut lateral = Vec::new();
    let mut s = 0x9e3779b97f4a7c15u64;
    for _ in 0..20 {
        let mut r = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        lateral.push([r(), r()]);
    }
    for (d, exact) in [
        (0.25, 0.68093),
        (0.5, 0.82758),
        (1.0, 0.97461),
        (1.5, 0.99940),
    ] {
        let centre = gamma([0.25, 0.25, d * h], &els, h) - exact;
        let mut worst = 0.0f64;
        for p in &lateral {
            let x = [p[0], p[1], d * h];
            let g = gamma(x, &els, h);
            assert!((g - gamma(x, &squares, h)).abs() < 1e-12);
            worst = if (g - exact).abs() > worst.abs() {
                g - exact
            } else {
                worst
            };
        }
        eprintln!(
            "built elements, d/h = {d}: gamma error {centre:+.2e} above a centre, \
             {worst:+.2e} worst elsewhere"
        );
        assert!(centre.abs() < 1e-4, "d/h {d}: {centre}");
        assert!(worst.abs() < 1e-4, "d/h {d}: {worst}");
    }
}

/// `sum_b W(r_b - x) n_b s_b` (1/m).
fn wall_sum(x: [f64; 3], els: &[E], h: f64) -> [f64; 3] {
    let mut s = [0.0; 3];
    for (c, n, _, a) in els {
        let r = ((c[0] - x[0]).powi(2) + (c[1] - x[1]).powi(2) + (c[2] - x[2]).powi(2)).sqrt();
        let w = wendland(r / h) / (h * h * h) * a;
        for k in 0..3 {
            s[k] += w * n[k];
        }
    }
    s
}

#[test]
fn one_point_elements_of_dr_squared_keep_the_wall_sum() {
    // The seed's tank at 15 across (dr = 11.3 mm, h = 2 dr), flat and
    // hemispherical heads: the wall sum at 0.5 dr inside a flat head, the
    // shell and a hemispherical head, from the elements the seeder builds,
    // against every triangle of a tessellation 8 times finer. Within 2 %
    // (of |sum|; 0.5 % is seen); the Shepard factor there within 6e-3 (its
    // solid angle comes from the square the solver puts in place of each
    // element, which fits near-square elements best: 4e-3 is seen).
    let dr = 0.175 / 15.5;
    let h = 2.0 * dr;
    let (r, half) = (0.175, 0.445);
    for heads in [Heads::Flat, Heads::Hemispherical] {
        let tank = Tank {
            shape: Shape::Cylinder {
                radius: r,
                length: 2.0 * half,
                axis: CylinderAxis::X,
                heads,
            },
            baffles: vec![],
        };
        let els = built(&tank.tessellate(dr).unwrap(), dr);
        let fine = triangles(&tank.tessellate(dr / 8.0).unwrap());
        let near = |x: [f64; 3], v: &[E]| -> Vec<E> {
            v.iter()
                .copied()
                .filter(|e| {
                    (e.0[0] - x[0]).powi(2) + (e.0[1] - x[1]).powi(2) + (e.0[2] - x[2]).powi(2)
                        < 36.0 * h * h
                })
                .collect()
        };
        let mut points: Vec<(&str, [f64; 3])> = Vec::new();
        for k in 0..12 {
            let t = std::f64::consts::FRAC_PI_6 * k as f64 + 0.1;
            let (s, c) = t.sin_cos();
            // Shell: radius R - dr/2 at x away from the heads.
            points.push((
                "shell",
                [
                    0.02 * k as f64 - 0.1,
                    (r - 0.5 * dr) * c,
                    (r - 0.5 * dr) * s,
                ],
            ));
            let rho = 0.04 + 0.008 * k as f64;
            let head = match heads {
                Heads::Flat => [-half + 0.5 * dr, rho * c, rho * s],
                _ => {
                    // On the sphere of radius R - dr/2 about the head centre.
                    let q = (r - 0.5 * dr) / r;
                    let x = -(r * r - rho * rho).sqrt();
                    [-half + q * x, q * rho * c, q * rho * s]
                }
            };
            points.push(("head", head));
        }
        let mut worst = [[0.0f64; 2]; 2];
        for (what, x) in points {
            let (a, b) = (near(x, &els), near(x, &fine));
            let (sa, sb) = (wall_sum(x, &a, h), wall_sum(x, &b, h));
            let d = ((0..3).map(|k| (sa[k] - sb[k]).powi(2)).sum::<f64>()).sqrt();
            let m = ((0..3).map(|k| sb[k] * sb[k]).sum::<f64>()).sqrt();
            let dg = gamma(x, &a, h) - gamma(x, &b, h);
            let w = &mut worst[usize::from(what == "head")];
            w[0] = w[0].max(d / m);
            w[1] = w[1].max(dg.abs());
            assert!(d < 0.02 * m, "{heads:?} {what} {x:?}: {sa:?} vs {sb:?}");
            assert!(dg.abs() < 6e-3, "{heads:?} {what} {x:?}: gamma off by {dg}");
        }
        for (k, part) in ["shell", "head"].iter().enumerate() {
            eprintln!(
                "{heads:?} heads, {part}: {} elements; worst wall-sum error {:.2} %, worst \
                 gamma error {:.1e}",
                els.len(),
                100.0 * worst[k][0],
                worst[k][1]
            );
        }
    }
}

#[test]
fn the_f32_form_agrees_with_f64_on_the_references() {
    // The GPU computes the geometry pass in f32. On the box's wall, edge
    // and corner and at the flat-wall distances, with the elements within
    // 2h that a pass sums, the f32 Shepard factor (fast form) agrees with
    // the f64 one to 2e-6 (measured: at most 4e-7): some fifty terms of
    // up to 0.1 each, each to a few f32 ulps (1e-7 relative), against the
    // 1e-3 the references are held to.
    let f32v = |v: [f64; 3]| [v[0] as f32, v[1] as f32, v[2] as f32];
    let check = |x: [f64; 3], els: &[E], h: f64, what: &str| {
        let near: Vec<E> = els
            .iter()
            .copied()
            .filter(|e| {
                let d = [e.0[0] - x[0], e.0[1] - x[1], e.0[2] - x[2]];
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() < 2.0 * h
            })
            .collect();
        let g64 = shepard_gamma_fast(x, near.iter().copied(), h);
        let g32 = shepard_gamma_fast(
            f32v(x),
            near.iter()
                .map(|e| (f32v(e.0), f32v(e.1), f32v(e.2), e.3 as f32)),
            h as f32,
        );
        let err = (g32 as f64 - g64).abs();
        eprintln!("{what}: gamma f64 {g64:.7}, f32 {g32:.7}, difference {err:.1e}");
        assert!(err < 2e-6, "{what}: f32 {g32} against f64 {g64}");
        assert!(near.len() > 20, "{what}: {} elements in reach", near.len());
    };
    let (h, dr) = (0.04, 0.02);
    let els = unit_box(dr);
    let c = 0.51;
    for (x, what) in [
        ([c, c, 0.25 * dr], "wall"),
        ([c, 0.3 * dr, 0.6 * dr], "edge"),
        ([0.5 * dr, 0.4 * dr, 0.45 * dr], "corner"),
        ([c, c, 1.5 * dr], "near wall"),
    ] {
        check(x, &els, h, what);
    }
    let h = 1.0;
    let plate = plane(
        [0.0; 3],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, -1.0],
        [-3.0, -3.0],
        [3.0, 3.0],
        h / 2.0,
    );
    for d in [0.25, 0.5, 1.0, 1.5] {
        check([0.1, 0.2, d * h], &plate, h, &format!("flat wall at {d} h"));
    }
}
