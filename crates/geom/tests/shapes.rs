//! Analytic tanks: exact measures, signed distance, liquid volume, levels and
//! tessellation, each checked against an independent computation.

use slosh_geom::shapes::{Baffle, Tank};
use slosh_geom::{CylinderAxis, GeomError, Heads, Mesh, Sdf, Shape};
use std::collections::HashMap;
use std::f64::consts::PI;

const R: f64 = 0.175;
const L: f64 = 0.89;

fn cyl(axis: CylinderAxis, heads: Heads) -> Shape {
    Shape::Cylinder {
        radius: R,
        length: L,
        axis,
        heads,
    }
}

fn tori() -> Heads {
    Heads::torispherical_default(R)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

// ---------------------------------------------------------------------------
// Independent helpers
// ---------------------------------------------------------------------------

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// Composite Gauss-Legendre over [a, b] with `panels` panels.
fn composite(f: &dyn Fn(f64) -> f64, a: f64, b: f64, panels: usize, gl: &[(f64, f64)]) -> f64 {
    let h = (b - a) / panels as f64;
    let mut s = 0.0;
    for p in 0..panels {
        let c = a + (p as f64 + 0.5) * h;
        for &(x, w) in gl {
            s += w * 0.5 * h * f(c + 0.5 * h * x);
        }
    }
    s
}

/// Wall radius of a horizontal cylinder at `x`, found from the SDF alone
/// (bisection along +y of the sign of the SDF).
fn radius_from_sdf(s: &Shape, x: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 2.0 * R);
    if s.signed_distance([x, 0.0, 0.0]) >= 0.0 {
        return 0.0;
    }
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if s.signed_distance([x, m, 0.0]) < 0.0 {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

/// Area of a disc of radius rho below height z (textbook circular segment).
fn disc_below(rho: f64, z: f64) -> f64 {
    if rho <= 0.0 || z <= -rho {
        0.0
    } else if z >= rho {
        PI * rho * rho
    } else {
        let th = 2.0 * (-z / rho).acos(); // central angle of the part below
        0.5 * rho * rho * (th - th.sin())
    }
}

/// Independent torispherical profile for the +x head (relative to the
/// tangent plane): (axial offset, radius) points, dense.
fn tori_profile_points(radius: f64, crown: f64, knuckle: f64, n: usize) -> Vec<(f64, f64)> {
    // Knuckle centre (0, R - rk), crown centre (-d, 0) with
    // |crown centre - knuckle centre| = Rc - rk.
    let d = ((crown - knuckle).powi(2) - (radius - knuckle).powi(2)).sqrt();
    let phi = (radius - knuckle).atan2(d);
    let mut pts = Vec::new();
    for i in 0..=n {
        let t = phi + (PI / 2.0 - phi) * i as f64 / n as f64;
        pts.push((knuckle * t.cos(), radius - knuckle + knuckle * t.sin()));
    }
    for i in 0..=n {
        let t = phi * i as f64 / n as f64;
        pts.push((-d + crown * t.cos(), crown * t.sin()));
    }
    pts
}

/// Closest distance from p to triangle abc (Ericson, Real-Time Collision
/// Detection, 5.1.5).
fn point_triangle(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let sub = |u: [f64; 3], v: [f64; 3]| [u[0] - v[0], u[1] - v[1], u[2] - v[2]];
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let dist = |q: [f64; 3]| dot(sub(p, q), sub(p, q)).sqrt();
    let lerp = |u: [f64; 3], v: [f64; 3], t: f64| {
        [
            u[0] + t * (v[0] - u[0]),
            u[1] + t * (v[1] - u[1]),
            u[2] + t * (v[2] - u[2]),
        ]
    };
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return dist(a);
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return dist(b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return dist(lerp(a, b, d1 / (d1 - d3)));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return dist(c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return dist(lerp(a, c, d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return dist(lerp(b, c, (d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    dist([
        a[0] + ab[0] * v + ac[0] * w,
        a[1] + ab[1] * v + ac[1] * w,
        a[2] + ab[2] * v + ac[2] * w,
    ])
}

/// Small deterministic generator (xorshift) for sample points.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn point_in(&mut self, min: [f64; 3], max: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| min[k] + (max[k] - min[k]) * self.next())
    }
}

/// Every directed edge appears once and its reverse once: closed, manifold,
/// consistently oriented, no cracks.
fn assert_watertight(m: &Mesh) {
    let mut e: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            *e.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &e {
        assert_eq!(n, 1, "directed edge {a}->{b} used {n} times");
        assert_eq!(e.get(&(b, a)), Some(&1), "edge {a}->{b} has no twin");
    }
}

fn max_edge(m: &Mesh) -> f64 {
    let mut mx: f64 = 0.0;
    for t in 0..m.len() {
        let c = m.corners(t);
        for k in 0..3 {
            let (p, q) = (c[k], c[(k + 1) % 3]);
            mx = mx.max(
                ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt(),
            );
        }
    }
    mx
}

/// Least-squares slope of log(err) against log(size).
fn order(sizes: &[f64], errs: &[f64]) -> f64 {
    let n = sizes.len() as f64;
    let xs: Vec<f64> = sizes.iter().map(|s| s.ln()).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

// ---------------------------------------------------------------------------
// Exact measures
// ---------------------------------------------------------------------------

#[test]
fn default_tank_is_the_seed_cylinder() {
    let s = Shape::default_tank();
    assert_eq!(
        s,
        Shape::Cylinder {
            radius: 0.175,
            length: 0.89,
            axis: CylinderAxis::X,
            heads: Heads::Flat
        }
    );
    assert_eq!(s.lowest_z_at_centre(), -0.175);
    let bb = s.bbox();
    assert_eq!(bb.min, [-0.445, -0.175, -0.175]);
    assert_eq!(bb.max, [0.445, 0.175, 0.175]);
}

#[test]
fn volumes_and_areas_match_validation_formulas() {
    let flat = cyl(CylinderAxis::X, Heads::Flat);
    assert!(rel(flat.volume(), PI * R * R * L) < 1e-14);
    assert!(rel(flat.area(), 2.0 * PI * R * L + 2.0 * PI * R * R) < 1e-14);
    let hemi = cyl(CylinderAxis::Z, Heads::Hemispherical);
    assert!(rel(hemi.volume(), PI * R * R * L + 4.0 / 3.0 * PI * R.powi(3)) < 1e-14);
    assert!(rel(hemi.area(), 2.0 * PI * R * L + 4.0 * PI * R * R) < 1e-14);
    let ell = cyl(CylinderAxis::X, Heads::Ellipsoidal);
    assert!(rel(ell.volume(), PI * R * R * L + 2.0 / 3.0 * PI * R.powi(3)) < 1e-14);
    // Oblate spheroid (R, R, R/2): 2 pi R^2 (1 + (1-e^2)/e atanh e), e^2 = 3/4.
    let e = 0.75f64.sqrt();
    let spheroid = 2.0 * PI * R * R * (1.0 + (1.0 - e * e) / e * e.atanh());
    assert!(rel(ell.area(), 2.0 * PI * R * L + spheroid) < 1e-14);
    let sph = Shape::Sphere { radius: R };
    assert!(rel(sph.volume(), 4.0 / 3.0 * PI * R.powi(3)) < 1e-15);
    let bx = Shape::Box {
        size: [1.0, 0.5, 0.25],
    };
    assert!(rel(bx.volume(), 0.125) < 1e-15);
    assert!(rel(bx.area(), 2.0 * (0.5 + 0.125 + 0.25)) < 1e-15);
}

#[test]
fn torispherical_volume_and_area_against_quadrature() {
    // Volume: integral of pi R(x)^2, R(x) from the SDF's sign alone;
    // composite Gauss-Legendre, panels aligned with the tangent line and the
    // knuckle-crown junction so each panel is smooth (error ~1e-12).
    let s = cyl(CylinderAxis::X, tori());
    let (rc, rk) = (2.0 * R, 0.2 * R);
    let d = ((rc - rk).powi(2) - (R - rk).powi(2)).sqrt();
    let phi = (R - rk).atan2(d);
    let xj = L / 2.0 + rk * phi.cos();
    let end = L / 2.0 + rc - d;
    assert!(rel(s.bbox().max[0], end) < 1e-15);
    let gl = gauss_legendre(12);
    let f = |x: f64| PI * radius_from_sdf(&s, x).powi(2);
    let head = composite(&f, L / 2.0, xj, 40, &gl) + composite(&f, xj, end, 40, &gl);
    let v = PI * R * R * L + 2.0 * head;
    // Bisection resolves R to 2e-17 m; the quadrature to ~1e-12.
    assert!(rel(s.volume(), v) < 1e-9, "{} vs {v}", s.volume());
    // Standard crown/knuckle formula (torus segment + spherical cap),
    // written independently: the knuckle (0 <= u <= u_j) by Pappus on the
    // circle segment, the crown as a spherical cap of height Rc - (d + u_j).
    let uj = rk * phi.cos();
    let kn = PI
        * ((R - rk).powi(2) * uj + rk * rk * uj - uj.powi(3) / 3.0
            + (R - rk) * (uj * (rk * rk - uj * uj).sqrt() + rk * rk * (uj / rk).asin()));
    let hcap = rc - (d + uj);
    let cap = PI * hcap * hcap * (3.0 * rc - hcap) / 3.0;
    assert!(rel(s.volume(), PI * R * R * L + 2.0 * (kn + cap)) < 1e-12);
    // Area: knuckle 2 pi rk [ (R - rk)(pi/2 - phi) + rk cos phi ], crown cap
    // 2 pi Rc h_cap.
    let ak = 2.0 * PI * rk * ((R - rk) * (PI / 2.0 - phi) + rk * phi.cos());
    let ac = 2.0 * PI * rc * hcap;
    assert!(rel(s.area(), 2.0 * PI * R * L + 2.0 * (ak + ac)) < 1e-12);
}

// ---------------------------------------------------------------------------
// Signed distance
// ---------------------------------------------------------------------------

#[test]
fn sdf_analytic_values() {
    let flat = cyl(CylinderAxis::X, Heads::Flat);
    assert!(rel(flat.signed_distance([0.0; 3]), -(R.min(L / 2.0))) < 1e-15);
    // Short flat cylinder: the heads are nearer than the shell.
    let short = Shape::Cylinder {
        radius: 1.0,
        length: 0.6,
        axis: CylinderAxis::Z,
        heads: Heads::Flat,
    };
    assert!(rel(short.signed_distance([0.0; 3]), -0.3) < 1e-15);
    // Beyond a flat head, outside the rim: distance to the rim circle.
    let p = [L / 2.0 + 0.1, 0.0, R + 0.2];
    assert!(rel(flat.signed_distance(p), 0.1f64.hypot(0.2)) < 1e-14);
    // Hemispherical heads: a capsule, sdf = distance to the axis segment - R.
    let caps = cyl(CylinderAxis::X, Heads::Hemispherical);
    let mut rng = Rng(7);
    for _ in 0..2000 {
        let p = rng.point_in([-1.0, -0.4, -0.4], [1.0, 0.4, 0.4]);
        let ax = p[0].clamp(-L / 2.0, L / 2.0);
        let exact = ((p[0] - ax).powi(2) + p[1] * p[1] + p[2] * p[2]).sqrt() - R;
        let d = caps.signed_distance(p);
        assert!((d - exact).abs() <= 1e-12 * R, "{p:?}: {d} vs {exact}");
    }
    // Sphere and box.
    let s = Shape::Sphere { radius: 2.0 };
    assert!(rel(Sdf::signed_distance(&s, [1.0, 1.0, 1.0]), 3f64.sqrt() - 2.0) < 1e-15);
    let b = Shape::Box {
        size: [2.0, 4.0, 6.0],
    };
    assert_eq!(b.signed_distance([0.0, 0.0, 0.0]), -1.0);
    assert!(rel(b.signed_distance([0.5, 1.9, 0.0]), -0.1) < 1e-14);
    assert!(rel(b.signed_distance([2.0, 3.0, 0.0]), 2f64.sqrt()) < 1e-15);
}

#[test]
fn sdf_exact_against_dense_profile_samples() {
    // Torispherical and 2:1 heads on a short cylinder, so head pieces are
    // the nearest wall for many points (including points between the
    // tangent planes, near the axis). The meridian distance is compared
    // with the minimum over a dense independent sampling of the exact
    // profile; sampling at spacing s overestimates a distance d by at most
    // s^2 / (8 d) + rounding, so 1e-6 relative holds for d > 1e-3 R.
    let (r, len) = (1.0, 0.3);
    let n = 400_000;
    let (rc, rk) = (2.0, 0.2);
    let half: Vec<(f64, f64)> = tori_profile_points(r, rc, rk, n);
    let ell: Vec<(f64, f64)> = (0..=n)
        .map(|i| {
            let t = PI / 2.0 * i as f64 / n as f64;
            (0.5 * t.cos(), t.sin())
        })
        .collect();
    for (heads, head_pts) in [
        (
            Heads::Torispherical {
                crown: rc,
                knuckle: rk,
            },
            half,
        ),
        (Heads::Ellipsoidal, ell),
    ] {
        let s = Shape::Cylinder {
            radius: r,
            length: len,
            axis: CylinderAxis::X,
            heads,
        };
        let end = s.bbox().max[0];
        let mut rng = Rng(11);
        let mut checked = 0;
        while checked < 60 {
            let p = rng.point_in([-end - 0.3, -1.3, -1.3], [end + 0.3, 1.3, 1.3]);
            let (a, rr) = (p[0].abs(), p[1].hypot(p[2]));
            // Distance to the a >= 0 half of the profile: shell segment
            // (0..L/2 at r = 1) and the head points shifted by L/2.
            let ac = a.clamp(0.0, len / 2.0);
            let mut best = (a - ac).hypot(rr - r);
            for &(u, w) in &head_pts {
                best = best.min((a - len / 2.0 - u).hypot(rr - w));
            }
            if best < 1e-3 {
                continue;
            }
            let d = s.signed_distance(p);
            assert!(
                (d.abs() - best).abs() <= 1e-6 * best,
                "{heads:?} {p:?}: |sdf| {} vs sampled {best}",
                d.abs()
            );
            checked += 1;
        }
        // Points near the axis just inside a tangent plane (the quarter
        // ellipse's other quadrant).
        for &a in &[0.1, 0.14, 0.149] {
            let p: [f64; 3] = [a, 0.03, 0.0];
            let mut best: f64 = (p[0] - p[0].clamp(0.0, len / 2.0)).hypot(0.03 - r);
            for &(u, w) in &head_pts {
                best = best.min((a - len / 2.0 - u).hypot(0.03 - w));
            }
            let d = s.signed_distance(p);
            assert!(
                d < 0.0 && (d.abs() - best).abs() <= 1e-6 * best,
                "{heads:?} {p:?}: {d} vs {best}"
            );
        }
    }
}

#[test]
fn sdf_against_fine_tessellation_brute_force() {
    // Every shape, small: |sdf| vs the nearest triangle of a fine
    // tessellation. The mesh is inscribed, so the two differ by at most the
    // chord sagitta ~ t^2 / (8 rho_min) (rho_min the smallest curvature
    // radius): tolerance 2 t^2 / rho_min.
    let shapes = [
        (cyl(CylinderAxis::X, Heads::Flat), R),
        (cyl(CylinderAxis::Z, Heads::Hemispherical), R),
        (cyl(CylinderAxis::X, Heads::Ellipsoidal), R / 4.0),
        (cyl(CylinderAxis::X, tori()), 0.2 * R),
        (Shape::Sphere { radius: R }, R),
        (
            Shape::Box {
                size: [0.3, 0.2, 0.1],
            },
            1.0,
        ),
    ];
    for (s, rho_min) in shapes {
        let t = 0.012;
        let m = s.tessellate(t).unwrap();
        let bb = s.bbox();
        let mut rng = Rng(3);
        let lo = [0, 1, 2].map(|k| bb.min[k] - 0.05);
        let hi = [0, 1, 2].map(|k| bb.max[k] + 0.05);
        for _ in 0..25 {
            let p = rng.point_in(lo, hi);
            let dm = (0..m.len())
                .map(|k| {
                    let [a, b, c] = m.corners(k);
                    point_triangle(p, a, b, c)
                })
                .fold(f64::INFINITY, f64::min);
            let d = s.signed_distance(p);
            assert!(
                (d.abs() - dm).abs() <= 2.0 * t * t / rho_min + 1e-12,
                "{s:?} {p:?}: sdf {d}, mesh {dm}"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// Tessellation
// ---------------------------------------------------------------------------

#[test]
fn tessellation_is_closed_outward_and_grouped() {
    let cases: Vec<(Shape, Vec<&str>)> = vec![
        (
            cyl(CylinderAxis::X, Heads::Flat),
            vec!["head_min", "shell", "head_max"],
        ),
        (
            cyl(CylinderAxis::Z, Heads::Hemispherical),
            vec!["head_min", "shell", "head_max"],
        ),
        (
            cyl(CylinderAxis::X, Heads::Ellipsoidal),
            vec!["head_min", "shell", "head_max"],
        ),
        (
            cyl(CylinderAxis::Z, tori()),
            vec!["head_min", "shell", "head_max"],
        ),
        (Shape::Sphere { radius: R }, vec!["sphere"]),
        (
            Shape::Box {
                size: [0.3, 0.2, 0.1],
            },
            vec!["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"],
        ),
    ];
    for (s, groups) in cases {
        let t = 0.02;
        let m = s.tessellate(t).unwrap();
        assert_watertight(&m);
        assert_eq!(m.group_names, groups);
        for g in 0..groups.len() as u32 {
            assert!(m.group.contains(&g), "{s:?}: group {g} empty");
        }
        // Outward: every triangle's normal agrees with the SDF gradient at
        // its centroid (central differences).
        for k in 0..m.len() {
            let [a, b, c] = m.corners(k);
            let cen = [0, 1, 2].map(|i| (a[i] + b[i] + c[i]) / 3.0);
            let n = m.area_vector2(k);
            let eps = 1e-6;
            let grad = [0, 1, 2].map(|i| {
                let mut p = cen;
                let mut q = cen;
                p[i] += eps;
                q[i] -= eps;
                s.signed_distance(p) - s.signed_distance(q)
            });
            let dot = n[0] * grad[0] + n[1] * grad[1] + n[2] * grad[2];
            assert!(dot > 0.0, "{s:?}: triangle {k} points inwards");
        }
        // Edges: at most the target (the boundary elements refine any
        // longer triangle 4-fold, so this matters).
        let e = max_edge(&m);
        println!("{s:?}: max edge / target = {:.4}", e / t);
        assert!(e <= t, "{s:?}: max edge {e} for target {t}");
        // Vertices lie on the surface.
        for v in &m.vertices {
            assert!(
                s.signed_distance(*v).abs() < 1e-12,
                "{s:?}: {v:?} off the wall"
            );
        }
    }
}

#[test]
fn tessellated_area_and_volume_converge_at_second_order() {
    let shapes = [
        cyl(CylinderAxis::X, Heads::Flat),
        cyl(CylinderAxis::X, Heads::Hemispherical),
        cyl(CylinderAxis::Z, Heads::Ellipsoidal),
        cyl(CylinderAxis::X, tori()),
        Shape::Sphere { radius: R },
    ];
    let sizes = [R / 6.0, R / 12.0, R / 24.0];
    for s in shapes {
        let (mut ea, mut ev) = (Vec::new(), Vec::new());
        for &t in &sizes {
            let m = s.tessellate(t).unwrap();
            assert!(max_edge(&m) <= t, "{s:?}: max edge {} > {t}", max_edge(&m));
            ea.push(rel(m.area(), s.area()));
            ev.push(rel(m.volume(), s.volume()));
        }
        let (pa, pv) = (order(&sizes, &ea), order(&sizes, &ev));
        println!("{s:?}: area errors {ea:?} order {pa:.3}; volume errors {ev:?} order {pv:.3}");
        assert!((1.8..=2.2).contains(&pa), "{s:?}: area order {pa}");
        assert!((1.8..=2.2).contains(&pv), "{s:?}: volume order {pv}");
    }
    // The box is represented exactly.
    let b = Shape::Box {
        size: [0.3, 0.2, 0.1],
    };
    let m = b.tessellate(0.03).unwrap();
    assert!(rel(m.area(), b.area()) < 1e-13);
    assert!(rel(m.volume(), b.volume()) < 1e-13);
}

// ---------------------------------------------------------------------------
// Liquid volume and levels
// ---------------------------------------------------------------------------

#[test]
fn volume_below_horizontal_against_double_quadrature() {
    // V(z) = integral over x of the disc-segment area below z, with the
    // wall radius R(x) found from the SDF sign: independent of the profile
    // formulas and of the head integration. Panels are aligned with the
    // tangent planes; the integrand has (x - x_b)^(3/2) kinks where
    // R(x) = |z|, which 400 panels x 12 points resolve to ~1e-8.
    let gl = gauss_legendre(12);
    for heads in [
        Heads::Flat,
        Heads::Hemispherical,
        Heads::Ellipsoidal,
        tori(),
    ] {
        let s = cyl(CylinderAxis::X, heads);
        let end = s.bbox().max[0];
        for &z in &[-0.16, -0.1, 0.0, 0.07, 0.17] {
            let f = |x: f64| disc_below(radius_from_sdf(&s, x), z);
            let v = disc_below(R, z) * L + 2.0 * composite(&f, L / 2.0, end, 400, &gl);
            let got = s.volume_below(z);
            assert!(rel(got, v) < 1e-7, "{heads:?} z={z}: {got} vs {v}");
        }
        assert!(rel(s.volume_below(0.0), 0.5 * s.volume()) < 1e-13);
        assert_eq!(s.volume_below(R), s.volume());
        assert_eq!(s.volume_below(-R), 0.0);
    }
}

#[test]
fn volume_below_vertical_box_sphere() {
    let gl = gauss_legendre(12);
    for heads in [
        Heads::Flat,
        Heads::Hemispherical,
        Heads::Ellipsoidal,
        tori(),
    ] {
        let s = cyl(CylinderAxis::Z, heads);
        let h = cyl(CylinderAxis::X, heads);
        let end = s.bbox().max[2];
        for &z in &[-end + 0.01, -0.3, 0.0, 0.2, end - 0.02] {
            // pi R(z)^2 with R from the horizontal twin's SDF (same profile).
            let f = |x: f64| PI * radius_from_sdf(&h, x).powi(2);
            let mut v = 0.0;
            let cuts = [-end, -L / 2.0, L / 2.0, end];
            for w in cuts.windows(2) {
                let (a, b) = (w[0], w[1].min(z));
                if b > a {
                    v += composite(&f, a, b, 200, &gl);
                }
            }
            assert!(rel(s.volume_below(z), v) < 1e-8, "{heads:?} z={z}");
        }
        assert!(rel(s.volume_below(0.0), 0.5 * s.volume()) < 1e-14);
    }
    let b = Shape::Box {
        size: [1.0, 2.0, 3.0],
    };
    assert!(rel(b.volume_below(0.5), 2.0 * 2.0) < 1e-15);
    let sp = Shape::Sphere { radius: 1.0 };
    // Cap of height 0.5: pi h^2 (3R - h)/3.
    assert!(rel(sp.volume_below(-0.5), PI * 0.25 * 2.5 / 3.0) < 1e-15);
}

#[test]
fn levels_for_fractions_on_torispherical_cylinder() {
    for axis in [CylinderAxis::X, CylinderAxis::Z] {
        let s = cyl(axis, tori());
        for &f in &[0.05, 0.5, 0.95] {
            let z = s.level_for_fraction(f).unwrap();
            let got = s.volume_below(z) / s.volume();
            assert!((got - f).abs() <= 1e-9 * f, "{axis:?} {f}: {got}");
        }
        assert!(s.level_for_fraction(0.5).unwrap().abs() < 1e-12);
        let v = 0.3 * s.volume();
        let z = s.level_for_volume(v).unwrap();
        assert!(rel(s.volume_below(z), v) < 1e-12);
    }
    let s = Shape::default_tank();
    assert!(matches!(
        s.level_for_fraction(1.5),
        Err(GeomError::InvalidParameter { ref name, .. }) if name == "fraction"
    ));
}

// ---------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------

fn param_name(e: GeomError) -> String {
    match e {
        GeomError::InvalidParameter { name, .. } => name,
        other => panic!("unexpected error {other}"),
    }
}

#[test]
fn validate_names_the_field() {
    let bad = |radius: f64, length: f64, heads: Heads| {
        param_name(
            Shape::Cylinder {
                radius,
                length,
                axis: CylinderAxis::X,
                heads,
            }
            .validate()
            .unwrap_err(),
        )
    };
    assert_eq!(bad(-1.0, 1.0, Heads::Flat), "radius");
    assert_eq!(bad(1.0, f64::NAN, Heads::Flat), "length");
    assert_eq!(bad(1.0, 0.0, Heads::Flat), "length");
    assert_eq!(
        bad(
            1.0,
            1.0,
            Heads::Torispherical {
                crown: 2.0,
                knuckle: 1.5
            }
        ),
        "heads.knuckle"
    );
    // A crown smaller than the radius is blamed first, even when the
    // knuckle exceeds it too.
    assert_eq!(
        bad(
            1.0,
            1.0,
            Heads::Torispherical {
                crown: 0.5,
                knuckle: 0.6
            }
        ),
        "heads.crown"
    );
    // A knuckle equal to the radius leaves no torus (and no crown).
    assert_eq!(
        bad(
            1.0,
            1.0,
            Heads::Torispherical {
                crown: 2.0,
                knuckle: 1.0
            }
        ),
        "heads.knuckle"
    );
    assert_eq!(
        bad(
            1.0,
            1.0,
            Heads::Torispherical {
                crown: 0.8,
                knuckle: 0.1
            }
        ),
        "heads.crown"
    );
    assert_eq!(
        bad(
            1.0,
            1.0,
            Heads::Torispherical {
                crown: 2.0,
                knuckle: 0.0
            }
        ),
        "heads.knuckle"
    );
    assert!(cyl(CylinderAxis::X, tori()).validate().is_ok());
    // Sphere-like limit: hemispherical with zero shell is valid.
    assert!(Shape::Cylinder {
        radius: 1.0,
        length: 0.0,
        axis: CylinderAxis::Z,
        heads: Heads::Hemispherical
    }
    .validate()
    .is_ok());
    assert_eq!(
        param_name(
            Shape::Box {
                size: [1.0, 0.0, 1.0]
            }
            .validate()
            .unwrap_err()
        ),
        "size[1]"
    );
    assert_eq!(
        param_name(Shape::Sphere { radius: 0.0 }.validate().unwrap_err()),
        "radius"
    );
    assert_eq!(
        param_name(Shape::default_tank().tessellate(0.0).unwrap_err()),
        "target_size"
    );
}

// ---------------------------------------------------------------------------
// Baffles
// ---------------------------------------------------------------------------

#[test]
fn baffles_sdf_mesh_and_validation() {
    let tank = Tank {
        shape: Shape::default_tank(),
        baffles: vec![
            Baffle {
                position: 0.0,
                hole_radius: 0.05,
            },
            Baffle {
                position: 0.3,
                hole_radius: 0.0,
            },
        ],
    };
    tank.validate().unwrap();
    // Near the first plate, off the hole: the plate is nearer than the wall.
    let p = [0.01, 0.0, 0.1];
    assert!(rel(tank.signed_distance(p), -0.01) < 1e-14);
    // In the hole, on the plate's plane: distance to the hole rim.
    assert!(rel(tank.distance_to_baffle(0, [0.0, 0.02, 0.0]), 0.03) < 1e-14);
    // Far from plates the shape's SDF is unchanged.
    let q = [-0.2, 0.0, -0.17];
    assert_eq!(tank.signed_distance(q), tank.shape.signed_distance(q));
    assert_eq!(tank.volume(), tank.shape.volume());
    // Volume is unchanged by plates.
    assert_eq!(tank.volume_below(0.0), tank.shape.volume_below(0.0));

    // Meshes: each plate two-sided (opposite normals, equal areas), area
    // converging to the exact annulus/disc area; wall part still closed.
    let t = 0.01;
    let m = tank.tessellate(t).unwrap();
    let wall = tank.shape.tessellate(t).unwrap();
    assert_eq!(m.group_names[..3], wall.group_names[..]);
    assert_eq!(&m.group_names[3..], &["baffle_0", "baffle_1"]);
    for k in 0..2 {
        let bm = tank.baffle_mesh(k, t).unwrap();
        let half = bm.len() / 2;
        let mut nx = [0.0, 0.0];
        for tri in 0..bm.len() {
            nx[usize::from(tri >= half)] += 0.5 * bm.area_vector2(tri)[0];
        }
        assert!(nx[0] > 0.0 && rel(-nx[1], nx[0]) < 1e-14);
        let exact = tank.baffle_area(k);
        assert!(
            rel(bm.area() / 2.0, exact) < 2e-3,
            "baffle {k}: {} vs {exact}",
            bm.area() / 2.0
        );
        assert!(max_edge(&bm) <= t);
    }
    // Box with a holed plate.
    let bt = Tank {
        shape: Shape::Box {
            size: [0.6, 0.3, 0.2],
        },
        baffles: vec![Baffle {
            position: 0.1,
            hole_radius: 0.04,
        }],
    };
    bt.validate().unwrap();
    let bm = bt.baffle_mesh(0, 0.01).unwrap();
    assert!(rel(bm.area() / 2.0, 0.3 * 0.2 - PI * 0.0016) < 2e-3);
    // On the plate (off the hole) the seeding SDF is zero.
    assert_eq!(bt.signed_distance([0.1, 0.12, 0.0]), 0.0);
    assert!(rel(bt.signed_distance([0.1, 0.0, 0.0]), -0.04) < 1e-14);
    // Validation names the baffle field.
    let mut bad = tank.clone();
    bad.baffles[1].position = 0.6;
    assert_eq!(
        param_name(bad.validate().unwrap_err()),
        "baffles[1].position"
    );
    let mut bad = tank.clone();
    bad.baffles[0].hole_radius = 0.2;
    assert_eq!(
        param_name(bad.validate().unwrap_err()),
        "baffles[0].hole_radius"
    );
}
