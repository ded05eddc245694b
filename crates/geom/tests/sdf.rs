//! Signed distance, closest point, winding number and vertical rays of
//! `MeshSdf`, against exact distances, brute force and parry3d.

use slosh_geom::sdf::SignMethod;
use slosh_geom::{Mesh, MeshSdf, Sdf};

mod common;
use common::{cube, icosphere, soup, torus};

/// Deterministic uniform numbers in [0, 1) (splitmix64).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn point(&mut self, lo: f64, hi: f64) -> [f64; 3] {
        [0, 1, 2].map(|_| lo + (hi - lo) * self.next())
    }
}

/// Exact signed distance of the box [0,1]^3.
fn box_sdf(p: [f64; 3]) -> f64 {
    let q = p.map(|x| (x - 0.5).abs() - 0.5);
    let out = q.map(|x| x.max(0.0));
    let outside = (out[0] * out[0] + out[1] * out[1] + out[2] * out[2]).sqrt();
    outside + q[0].max(q[1]).max(q[2]).min(0.0)
}

/// Binary STL as a triangle soup (80-byte header, count, 50 bytes per
/// facet: normal, three corners as little-endian f32, attribute).
fn read_binary_stl(path: &str) -> Mesh {
    let b = std::fs::read(path).unwrap();
    let n = u32::from_le_bytes(b[80..84].try_into().unwrap()) as usize;
    assert_eq!(b.len(), 84 + 50 * n, "{path} is not a binary STL");
    let f = |o: usize| f32::from_le_bytes(b[o..o + 4].try_into().unwrap()) as f64;
    let mut m = Mesh {
        group: vec![0; n],
        group_names: vec!["stl".into()],
        ..Default::default()
    };
    for t in 0..n {
        let o = 84 + 50 * t + 12;
        for k in 0..3 {
            m.vertices
                .push([f(o + 12 * k), f(o + 12 * k + 4), f(o + 12 * k + 8)]);
        }
        let v = 3 * t as u32;
        m.triangles.push([v, v + 1, v + 2]);
    }
    m
}

/// Brute-force distance to the mesh through parry3d (f32).
fn parry_distance(m: &Mesh) -> impl Fn([f64; 3]) -> f64 {
    use parry3d::math::Vec3;
    use parry3d::query::PointQuery;
    let v = m
        .vertices
        .iter()
        .map(|p| Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32))
        .collect();
    let tm = parry3d::shape::TriMesh::new(v, m.triangles.clone()).unwrap();
    move |p| {
        tm.distance_to_local_point(Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32), false) as f64
    }
}

#[test]
fn cube_sdf_matches_exact_box_distance() {
    let sdf = MeshSdf::new(&cube()).unwrap();
    assert_eq!(sdf.sign_method(), SignMethod::PseudoNormal);
    assert!(sdf.warnings().is_empty());
    let mut rng = Rng(1);
    let mut inside = 0;
    for _ in 0..5000 {
        let p = rng.point(-0.6, 1.6);
        let d = sdf.signed_distance(p);
        let e = box_sdf(p);
        // Exact up to round-off of a few operations on O(1) numbers.
        assert!((d - e).abs() < 1e-9, "{p:?}: {d} vs {e}");
        assert_eq!(sdf.is_inside(p), e < 0.0);
        inside += (e < 0.0) as usize;
    }
    // About (1 / 2.2)^3 of the points are inside: the test saw both sides.
    assert!(inside > 300 && inside < 650, "{inside}");
}

#[test]
fn cube_points_near_edges_and_corners() {
    // Points whose closest feature is an edge or a vertex, inside and out:
    // these exercise the edge and vertex pseudo-normals.
    let sdf = MeshSdf::new(&cube()).unwrap();
    let pts = [
        [1.0 + 1e-3, 1.0 + 1e-3, 0.5],
        [1.0 - 1e-3, 1.0 - 2e-3, 0.5],
        [-0.2, -0.3, -0.1],
        [0.01, 0.01, 0.01],
        [1.0 - 1e-9, 0.5, 0.5],
        [0.5, 0.5, 1.0 + 1e-9],
        [0.999, 0.0 - 0.1, 0.999],
    ];
    for p in pts {
        let (d, e) = (sdf.signed_distance(p), box_sdf(p));
        assert!((d - e).abs() < 1e-12, "{p:?}: {d} vs {e}");
    }
    let (q, t) = sdf.closest_point([0.5, 0.25, 2.0]);
    assert!((q[0] - 0.5).abs() < 1e-15 && (q[1] - 0.25).abs() < 1e-15 && q[2] == 1.0);
    assert!(t == 2 || t == 3, "closest triangle {t} is on the top face");
    assert!((sdf.unsigned_distance([0.5, 0.25, 2.0]) - 1.0).abs() < 1e-15);
}

#[test]
fn inward_cube_keeps_the_sign_with_a_warning() {
    let mut m = cube();
    m.flip_all();
    let sdf = MeshSdf::new(&m).unwrap();
    assert_eq!(sdf.warnings().len(), 1);
    assert!(sdf.signed_distance([0.5, 0.5, 0.5]) < 0.0);
    assert!(sdf.signed_distance([1.5, 0.5, 0.5]) > 0.0);
}

#[test]
fn sphere_sign_agrees_with_brute_force_winding_number() {
    let m = icosphere(4, 1.0, [0.1, -0.2, 0.3]);
    let sdf = MeshSdf::new(&m).unwrap();
    assert_eq!(sdf.sign_method(), SignMethod::PseudoNormal);
    let mut rng = Rng(7);
    let pts: Vec<[f64; 3]> = (0..2000)
        .map(|_| {
            let p = rng.point(-1.3, 1.3);
            [p[0] + 0.1, p[1] - 0.2, p[2] + 0.3]
        })
        .collect();
    let sd = sdf.signed_distance_batch(&pts);
    let mut inside = 0;
    for (p, &d) in pts.iter().zip(&sd) {
        // The batch (Morton-ordered, warm-started) equals single queries up
        // to the last bits on exact ties.
        assert!((d - sdf.signed_distance(*p)).abs() < 1e-14, "{d}");
        let w = sdf.winding_number(*p);
        // A closed surface: the winding number is 0 or 1 up to round-off.
        assert!(w.abs() < 1e-9 || (w - 1.0).abs() < 1e-9, "{w}");
        assert_eq!(d < 0.0, w > 0.5, "{p:?}: sd {d}, winding {w}");
        inside += (w > 0.5) as usize;
    }
    // Volume fraction 4.19 / 2.6^3 = 0.238: about 476 of 2000 inside.
    assert!(inside > 400 && inside < 560, "{inside}");
}

#[test]
fn sphere_distance_matches_parry_and_brute_force() {
    let m = icosphere(3, 2.0, [0.0; 3]);
    let sdf = MeshSdf::new(&m).unwrap();
    let parry = parry_distance(&m);
    let mut rng = Rng(3);
    for _ in 0..500 {
        let p = rng.point(-3.0, 3.0);
        let d = sdf.unsigned_distance(p);
        // parry3d works in f32: agreement to ~1e-6 of the size.
        assert!((d - parry(p)).abs() < 2e-5, "{p:?}: {d} vs {}", parry(p));
        // Brute force over all triangles with our closest point.
        let (q, t) = sdf.closest_point(p);
        let dq = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
        assert!((dq - d).abs() < 1e-12);
        // The closest point lies in the plane of its triangle.
        let [a, b, c] = m.corners(t);
        let n = m.area_vector2(t);
        let off = (0..3).map(|k| (q[k] - a[k]) * n[k]).sum::<f64>();
        assert!(off.abs() < 1e-12, "{off}");
        let _ = (b, c);
    }
}

#[test]
fn stl_sphere_sign_and_distance() {
    // ../shared beside the checkout, as CI has it.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/meshes/trixi-sphere.stl"
    );
    if !std::path::Path::new(path).exists() {
        eprintln!("{path} missing: skipped");
        return;
    }
    let mut m = read_binary_stl(path);
    let bb = m.bbox();
    let size = bb.size();
    let diag = (size[0] * size[0] + size[1] * size[1] + size[2] * size[2]).sqrt();
    m.weld(1e-9 * diag);
    m.remove_degenerate(0.0);
    m.orient_outward().unwrap();
    let r = m.check();
    assert!(r.closed && r.outward, "{:?}", r.warnings);
    let sdf = MeshSdf::new(&m).unwrap();
    assert_eq!(sdf.sign_method(), SignMethod::PseudoNormal);
    let parry = parry_distance(&m);
    let mut rng = Rng(11);
    let mut inside = 0;
    for _ in 0..2000 {
        let u = rng.point(-0.1, 1.1);
        let p = [0, 1, 2].map(|k| bb.min[k] + u[k] * size[k]);
        let d = sdf.signed_distance(p);
        let w = sdf.winding_number(p);
        if d.abs() > 1e-9 * diag {
            assert_eq!(d < 0.0, w > 0.5, "{p:?}: sd {d}, winding {w}");
        }
        assert!(
            (d.abs() - parry(p)).abs() < 1e-5 * diag,
            "{d} vs {}",
            parry(p)
        );
        inside += (d < 0.0) as usize;
    }
    assert!(inside > 200, "{inside}");
}

#[test]
fn open_mesh_uses_the_winding_number() {
    // Cube without its top: inside/outside from the winding number, which
    // is 1 - (solid angle of the missing lid) / 4 pi inside.
    let mut m = cube();
    m.triangles.drain(2..4);
    m.group.truncate(10);
    let sdf = MeshSdf::new(&m).unwrap();
    assert_eq!(sdf.sign_method(), SignMethod::WindingNumber);
    assert!(!sdf.warnings().is_empty());
    // From the centre the lid subtends 1/6 of the sphere: w = 5/6.
    let w = sdf.winding_number([0.5, 0.5, 0.5]);
    assert!((w - 5.0 / 6.0).abs() < 1e-12, "{w}");
    assert!((sdf.winding_number_fast([0.5, 0.5, 0.5]) - w).abs() < 1e-12);
    assert!(sdf.signed_distance([0.5, 0.5, 0.3]) < 0.0);
    assert!(sdf.signed_distance([0.5, 0.5, -0.3]) > 0.0);
    assert!(sdf.signed_distance([1.5, 0.5, 0.5]) > 0.0);
}

#[test]
fn hierarchical_winding_number_is_accurate() {
    // A sphere with a cap removed (open), so the far-field path is used.
    let mut m = icosphere(4, 1.0, [0.0; 3]);
    let keep: Vec<usize> = (0..m.len())
        .filter(|&t| m.corners(t).iter().all(|p| p[2] < 0.8))
        .collect();
    m.triangles = keep.iter().map(|&t| m.triangles[t]).collect();
    m.group = vec![0; m.triangles.len()];
    let sdf = MeshSdf::new(&m).unwrap();
    assert_eq!(sdf.sign_method(), SignMethod::WindingNumber);
    let mut rng = Rng(5);
    let mut worst = 0.0f64;
    for _ in 0..500 {
        let p = rng.point(-1.5, 1.5);
        let e = sdf.winding_number(p);
        let f = sdf.winding_number_fast(p);
        worst = worst.max((e - f).abs());
        // The sign decision agrees wherever the exact number is not close
        // to the 1/2 threshold (near the rim of the hole).
        if (e - 0.5).abs() > 0.05 {
            assert_eq!(e > 0.5, sdf.is_inside(p), "{p:?}: {e} vs {f}");
        }
    }
    // Second-order far field accepted at 3 radii: the error decays as
    // beta^-2 (measured 0.034 at 2.5, 0.008 at 5); a few 1e-2 at 3.
    eprintln!("worst hierarchical winding-number error {worst:.3e}");
    assert!(worst < 0.03, "worst winding-number error {worst}");
}

#[test]
fn vertical_rays() {
    let sdf = MeshSdf::new(&cube()).unwrap();
    // Through the centre: bottom and top, each hit on a shared diagonal
    // edge reported once.
    assert_eq!(sdf.ray_z_hits(0.5, 0.5), vec![0.0, 1.0]);
    assert_eq!(sdf.ray_z_hits(0.3, 0.6), vec![0.0, 1.0]);
    assert!(sdf.ray_z_hits(1.5, 0.5).is_empty());
    assert_eq!(sdf.lowest_z(0.2, 0.9), Some(0.0));
    assert_eq!(sdf.lowest_z(-0.1, 0.5), None);
    let m = icosphere(4, 1.0, [0.0, 0.0, 2.0]);
    let s = MeshSdf::new(&m).unwrap();
    let mut rng = Rng(9);
    for _ in 0..200 {
        let (x, y) = (rng.next() * 1.4 - 0.7, rng.next() * 1.4 - 0.7);
        let hits = s.ray_z_hits(x, y);
        assert_eq!(hits.len(), 2, "({x}, {y}): {hits:?}");
        // Inscribed polyhedron: within the sagitta of an edge (~0.1^2 / 8 R).
        let h = (1.0 - x * x - y * y).sqrt();
        assert!((hits[0] - (2.0 - h)).abs() < 3e-3 / h, "{hits:?}");
        assert!((hits[1] - (2.0 + h)).abs() < 3e-3 / h, "{hits:?}");
        // The hits are on the mesh.
        assert!(s.unsigned_distance([x, y, hits[0]]) < 1e-12);
    }
}

#[test]
fn invalid_meshes_are_rejected() {
    assert!(MeshSdf::new(&Mesh::default()).is_err());
    let mut m = cube();
    m.vertices[3][1] = f64::NAN;
    assert!(MeshSdf::new(&m).is_err());
    let mut m = cube();
    m.triangles[0][2] = 99;
    assert!(MeshSdf::new(&m).is_err());
}

#[test]
fn unwelded_soup_falls_back_to_winding_number() {
    // An STL-like soup has no shared edges: it is "open" to the topology
    // check, but its winding number is still exact, so signs stay right.
    let sdf = MeshSdf::new(&soup(&cube())).unwrap();
    assert_eq!(sdf.sign_method(), SignMethod::WindingNumber);
    assert!(sdf.warnings()[0].contains("boundary edges"));
    let mut rng = Rng(13);
    for _ in 0..500 {
        let p = rng.point(-0.6, 1.6);
        let (d, e) = (sdf.signed_distance(p), box_sdf(p));
        assert!((d - e).abs() < 1e-9, "{p:?}: {d} vs {e}");
    }
}

/// Distance from `p` to triangle `t` by a route independent of the
/// library's: projection onto the plane when it falls inside (barycentric
/// test), else the nearest of the three edges.
fn tri_distance(p: [f64; 3], t: [[f64; 3]; 3]) -> f64 {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let seg = |a: [f64; 3], b: [f64; 3]| {
        let d = sub(b, a);
        let s = (dot(sub(p, a), d) / dot(d, d)).clamp(0.0, 1.0);
        let q = [a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]];
        dot(sub(p, q), sub(p, q)).sqrt()
    };
    let (u, v, w) = (sub(t[1], t[0]), sub(t[2], t[0]), sub(p, t[0]));
    let (uu, uv, vv, wu, wv) = (dot(u, u), dot(u, v), dot(v, v), dot(w, u), dot(w, v));
    let den = uu * vv - uv * uv;
    let s = (vv * wu - uv * wv) / den;
    let r = (uu * wv - uv * wu) / den;
    if s >= 0.0 && r >= 0.0 && s + r <= 1.0 {
        let q = [0, 1, 2].map(|k| t[0][k] + s * u[k] + r * v[k]);
        return dot(sub(p, q), sub(p, q)).sqrt();
    }
    seg(t[0], t[1]).min(seg(t[1], t[2])).min(seg(t[2], t[0]))
}

#[test]
fn batch_matches_brute_force_on_sphere_and_torus() {
    for (name, m) in [
        ("icosphere", icosphere(3, 0.5, [0.1, -0.2, 0.3])),
        ("torus", torus(40, 16)),
        // Far from the origin: the f32 bounds of the hierarchy round at
        // ~1e-4 m there and must stay lower bounds.
        (
            "shifted icosphere",
            icosphere(2, 0.5, [1000.0, -500.0, 250.0]),
        ),
    ] {
        let sdf = MeshSdf::new(&m).unwrap();
        assert_eq!(sdf.sign_method(), SignMethod::PseudoNormal, "{name}");
        let bb = m.bbox();
        let size = bb.size().iter().fold(0.0f64, |a, &b| a.max(b));
        let mut rng = Rng(11);
        let mut pts = Vec::new();
        // Uniform in the box padded by 10 %.
        for _ in 0..1500 {
            pts.push([0, 1, 2].map(|k| {
                let (lo, hi) = (bb.min[k] - 0.1 * size, bb.max[k] + 0.1 * size);
                lo + (hi - lo) * rng.next()
            }));
        }
        // Far outside the box (up to 100 sizes away).
        for _ in 0..200 {
            pts.push(rng.point(-100.0 * size, 100.0 * size));
        }
        // On the surface: random points of random triangles.
        let mut on = Vec::new();
        for _ in 0..300 {
            let t = m.corners((rng.next() * m.len() as f64) as usize % m.len());
            let (mut s, mut r) = (rng.next(), rng.next());
            if s + r > 1.0 {
                (s, r) = (1.0 - s, 1.0 - r);
            }
            on.push(pts.len());
            pts.push(
                [0, 1, 2].map(|k| t[0][k] + s * (t[1][k] - t[0][k]) + r * (t[2][k] - t[0][k])),
            );
        }
        let batch = sdf.signed_distance_batch(&pts);
        for (i, &p) in pts.iter().enumerate() {
            let exact = (0..m.len())
                .map(|t| tri_distance(p, m.corners(t)))
                .fold(f64::INFINITY, f64::min);
            let d = batch[i];
            // Both are exact in real arithmetic; rounding of O(1e-16) per
            // operation gives well under 1e-9 of the distance (plus an
            // absolute 1e-12 of the size for points on the surface).
            let tol = 1e-9 * exact + 1e-12 * size;
            assert!(
                (d.abs() - exact).abs() <= tol,
                "{name} {p:?}: {d} vs {exact}"
            );
            // Same answer as the single query.
            let single = sdf.signed_distance(p);
            assert!((single - d).abs() <= tol, "{name} {p:?}: {single} vs {d}");
            if on.contains(&i) {
                assert!(d.abs() < 1e-12 * size, "{name} {p:?} on the surface: {d}");
            } else if exact > 1e-6 * size {
                // Sign against the brute-force winding number.
                let inside = sdf.winding_number(p) > 0.5;
                assert_eq!(d < 0.0, inside, "{name} {p:?}: {d}");
            }
        }
    }
}
