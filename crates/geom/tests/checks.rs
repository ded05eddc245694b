//! Mesh checks, repairs, transforms and the volume below a plane, against
//! hand-built meshes with known answers.

use slosh_geom::clip::{level_for_volume, volume_below};
use slosh_geom::{GeomError, Mesh, Units};

mod common;
use common::{cube, icosphere, soup};

/// Box `[lo, hi]` with each face split into an `n x n` grid of quads
/// (2 n^2 triangles per face, shared vertices), outward.
fn tessellated_box(lo: [f64; 3], hi: [f64; 3], n: usize) -> Mesh {
    let mut m = Mesh {
        group_names: vec!["box".into()],
        ..Default::default()
    };
    // Face: fixed axis `a` at side `s` (0 = lo, 1 = hi); (u, v) axes so that
    // u x v points along +a; reversed on the lo side.
    for a in 0..3 {
        let (u, v) = ((a + 1) % 3, (a + 2) % 3);
        for s in 0..2 {
            let base = m.vertices.len() as u32;
            for i in 0..=n {
                for j in 0..=n {
                    let mut p = [0.0; 3];
                    p[a] = if s == 0 { lo[a] } else { hi[a] };
                    p[u] = lo[u] + (hi[u] - lo[u]) * i as f64 / n as f64;
                    p[v] = lo[v] + (hi[v] - lo[v]) * j as f64 / n as f64;
                    m.vertices.push(p);
                }
            }
            let id = |i: usize, j: usize| base + (i * (n + 1) + j) as u32;
            for i in 0..n {
                for j in 0..n {
                    let (p00, p10, p11, p01) =
                        (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                    if s == 1 {
                        m.triangles.push([p00, p10, p11]);
                        m.triangles.push([p00, p11, p01]);
                    } else {
                        m.triangles.push([p00, p11, p10]);
                        m.triangles.push([p00, p01, p11]);
                    }
                }
            }
        }
    }
    m.group = vec![0; m.triangles.len()];
    m.weld(0.0);
    m
}

#[test]
fn cube_report_is_exact() {
    let r = cube().check();
    assert_eq!((r.n_vertices, r.n_triangles, r.n_groups), (8, 12, 1));
    assert!(r.closed && r.consistently_oriented && r.outward);
    assert_eq!(
        (r.boundary_edges, r.non_manifold_edges, r.n_degenerate),
        (0, 0, 0)
    );
    assert_eq!(r.n_components, 1);
    // Exact polyhedron: volume 1, area 6, to round-off.
    assert!((r.volume - 1.0).abs() < 1e-14, "volume {}", r.volume);
    assert!((r.area - 6.0).abs() < 1e-14);
    // 12 unit edges and 6 face diagonals.
    assert!((r.edge_min - 1.0).abs() < 1e-15);
    assert!((r.edge_max - 2f64.sqrt()).abs() < 1e-15);
    assert!((r.edge_mean - (12.0 + 6.0 * 2f64.sqrt()) / 18.0).abs() < 1e-15);
    assert!((r.tri_area_min - 0.5).abs() < 1e-15 && (r.tri_area_max - 0.5).abs() < 1e-15);
    assert_eq!(r.bbox.min, [0.0; 3]);
    assert_eq!(r.bbox.max, [1.0; 3]);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

#[test]
fn flipped_triangle_is_detected_and_fixed() {
    let good = cube();
    let mut m = good.clone();
    m.triangles[5].swap(0, 1);
    let r = m.check();
    assert!(r.closed);
    assert!(!r.consistently_oriented && !r.outward);
    let flipped = m.orient_outward().unwrap();
    assert_eq!(flipped, 1);
    let r = m.check();
    assert!(r.consistently_oriented && r.outward);
    assert!((r.volume - 1.0).abs() < 1e-14);
    // Same vertex cycle as the original triangle.
    let t = m.triangles[5];
    let g = good.triangles[5];
    let rot = |a: [u32; 3], k: usize| [a[k % 3], a[(k + 1) % 3], a[(k + 2) % 3]];
    assert!((0..3).any(|k| rot(t, k) == g));
}

#[test]
fn inverted_cube_is_flipped_whole() {
    let mut m = cube();
    m.flip_all();
    assert!(m.volume() < 0.0);
    let r = m.check();
    assert!(r.closed && r.consistently_oriented && !r.outward);
    assert_eq!(m.orient_outward().unwrap(), 12);
    assert!((m.volume() - 1.0).abs() < 1e-14);
    // Already outward: nothing to do.
    assert_eq!(m.orient_outward().unwrap(), 0);
}

#[test]
fn missing_triangle_opens_the_mesh() {
    let mut m = cube();
    m.triangles.remove(3);
    m.group.remove(3);
    let r = m.check();
    assert!(!r.closed && !r.outward);
    assert_eq!(r.boundary_edges, 3);
    assert_eq!(r.non_manifold_edges, 0);
    assert!(r.consistently_oriented);
    assert!(r.warnings.iter().any(|w| w.contains("open")));
}

#[test]
fn open_box_is_made_consistent_with_a_warning() {
    // Cube without its top (z = 1) face, one side triangle flipped.
    let mut m = cube();
    m.triangles.drain(2..4);
    m.group.truncate(10);
    m.triangles[4].swap(1, 2);
    let rep = m.orient().unwrap();
    assert_eq!(rep.open_components, 1);
    assert_eq!(rep.flipped, 1);
    assert!(!rep.warnings.is_empty());
    let r = m.check();
    assert!(r.consistently_oriented);
    assert_eq!(r.boundary_edges, 4);
}

#[test]
fn nested_cube_is_oriented_inwards() {
    // A unit cube with a small outward cube inside: the inner one is a
    // solid in the fluid, its normals must point into it.
    let mut m = cube();
    let inner = {
        let mut c = cube();
        c.scale(0.25);
        c.transform(
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            [0.4, 0.4, 0.4],
        );
        c
    };
    let off = m.vertices.len() as u32;
    m.vertices.extend_from_slice(&inner.vertices);
    m.triangles.extend(
        inner
            .triangles
            .iter()
            .map(|t| [t[0] + off, t[1] + off, t[2] + off]),
    );
    m.group.extend_from_slice(&inner.group);
    let rep = m.orient().unwrap();
    assert_eq!(
        (rep.components, rep.nested_components, rep.open_components),
        (2, 1, 0)
    );
    assert_eq!(rep.flipped, 12);
    // Fluid volume: 1 - 0.25^3.
    assert!((m.volume() - (1.0 - 0.25f64.powi(3))).abs() < 1e-14);
    assert_eq!(m.check().n_components, 2);
}

#[test]
fn moebius_strip_is_rejected() {
    let n = 12;
    let mut m = Mesh::default();
    for i in 0..n {
        let u = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        for s in [-0.3, 0.3] {
            let w = s * (0.5 * u).cos();
            m.vertices.push([
                (1.0 + w) * u.cos(),
                (1.0 + w) * u.sin(),
                s * (0.5 * u).sin(),
            ]);
        }
    }
    let (t, b) = (|i: usize| (2 * i) as u32, |i: usize| (2 * i + 1) as u32);
    for i in 0..n - 1 {
        m.triangles.push([t(i), b(i), b(i + 1)]);
        m.triangles.push([t(i), b(i + 1), t(i + 1)]);
    }
    // The half twist: top meets bottom.
    m.triangles.push([t(n - 1), b(n - 1), t(0)]);
    m.triangles.push([t(n - 1), t(0), b(0)]);
    m.group = vec![0; m.triangles.len()];
    let before = m.clone();
    assert!(matches!(m.orient_outward(), Err(GeomError::InvalidMesh(_))));
    assert_eq!(m, before, "a failed orient leaves the mesh unchanged");
}

#[test]
fn weld_soup_gives_eight_vertices() {
    let mut m = soup(&cube());
    assert_eq!(m.vertices.len(), 36);
    assert!(!m.check().closed);
    assert_eq!(m.weld(1e-9), 28);
    assert_eq!(m.vertices.len(), 8);
    let r = m.check();
    assert!(r.closed && r.outward);
    assert!((r.volume - 1.0).abs() < 1e-14);
}

#[test]
fn weld_tolerance_is_respected() {
    // Jitter every soup vertex by up to 1e-7 (deterministic pattern).
    let mut m = soup(&cube());
    for (i, p) in m.vertices.iter_mut().enumerate() {
        for (k, x) in p.iter_mut().enumerate() {
            *x += 1e-7 * (((i * 7 + k * 3) % 11) as f64 / 10.0 - 0.5);
        }
    }
    let mut loose = m.clone();
    // Copies of a corner are at most sqrt(3) * 1e-7 apart.
    assert_eq!(loose.weld(1e-6), 28);
    assert_eq!(loose.vertices.len(), 8);
    assert!(loose.check().closed);
    // A tolerance below the jitter merges (almost) nothing.
    let mut tight = m.clone();
    let merged = tight.weld(1e-12);
    assert_eq!(tight.vertices.len(), 36 - merged);
    assert!(tight.vertices.len() > 8);
}

#[test]
fn weld_drops_unused_vertices() {
    let mut m = cube();
    m.vertices.push([5.0, 5.0, 5.0]);
    m.vertices.push([0.0, 0.0, 0.0]); // unused copy of vertex 0
    assert_eq!(m.weld(1e-9), 0);
    assert_eq!(m.vertices.len(), 8);
    assert_eq!(m, cube());
}

#[test]
fn remove_degenerate_drops_bad_and_duplicate_triangles() {
    let mut m = cube();
    m.vertices.push([0.5, 0.0, 0.0]); // on the edge 0-1: collinear triangle
    m.triangles.push([0, 8, 1]); // zero area
    m.triangles.push([2, 2, 3]); // repeated index
    m.triangles.push([3, 0, 2]); // duplicate of [0, 2, 3] (rotated)
    m.triangles.push([0, 3, 2]); // duplicate, opposite orientation
    m.group.extend([0, 0, 0, 0]);
    assert_eq!(m.check().n_degenerate, 2);
    assert_eq!(m.remove_degenerate(1e-12), 4);
    assert_eq!(m.triangles, cube().triangles);
    assert_eq!(m.group.len(), 12);
}

#[test]
fn transforms_keep_outward_orientation() {
    let mut m = cube();
    m.scale(2.0);
    assert!((m.volume() - 8.0).abs() < 1e-13);
    // Rotation by 30 degrees about z, then translation: volume unchanged.
    let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
    m.transform(
        [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
        [1.0, -2.0, 3.0],
    );
    assert!((m.volume() - 8.0).abs() < 1e-12);
    assert!(m.check().outward);
    // A mirror (det < 0) must keep the normals outward.
    m.transform(
        [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [0.0; 3],
    );
    assert!((m.volume() - 8.0).abs() < 1e-12);
    assert!(m.check().outward);
    m.scale(-0.5);
    assert!((m.volume() - 1.0).abs() < 1e-12);
    assert!(m.check().outward);
}

#[test]
fn unit_conversion() {
    let mut m = cube();
    m.scale(250.0); // a 250 mm cube
    m.convert_units(Units::Mm);
    assert!((m.volume() - 0.25f64.powi(3)).abs() < 1e-15);
    let mut i = cube();
    i.convert_units(Units::In);
    assert!((i.bbox().max[0] - 0.0254).abs() < 1e-16);
}

#[test]
fn check_on_sphere_counts_edges_by_euler() {
    let m = icosphere(3, 1.0, [0.0; 3]);
    let r = m.check();
    // Closed genus-0 surface: V - E + F = 2, E = 3F/2.
    assert_eq!(r.n_triangles, 20 * 64);
    assert_eq!(r.n_vertices, r.n_triangles / 2 + 2);
    assert!(r.closed && r.outward);
    // Inscribed polyhedron: a little smaller than the sphere.
    let v = 4.0 / 3.0 * std::f64::consts::PI;
    assert!(r.volume < v && r.volume > 0.98 * v, "{}", r.volume);
}

#[test]
fn volume_below_box_is_exact() {
    let lo = [-1.0, 0.0, -0.5];
    let hi = [2.0, 3.0, 1.5];
    let m = tessellated_box(lo, hi, 3);
    assert!(m.check().outward);
    let base = 3.0 * 3.0;
    for level in [-0.7, -0.5, -0.2, 0.0, 0.123, 0.5, 1.0, 1.49, 1.5, 2.0] {
        let exact = base * (level - lo[2]).clamp(0.0, hi[2] - lo[2]);
        let v = volume_below(&m, level);
        assert!(
            (v - exact).abs() < 1e-13 * 18.0,
            "level {level}: {v} vs {exact}"
        );
    }
    // Also a box rotated about x by 90 degrees so that its faces are
    // vertical triangles split differently: volume stays exact.
    let mut r = tessellated_box(lo, hi, 2);
    r.transform(
        [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
        [0.0; 3],
    );
    // Now z spans [0, 3] and the horizontal section is 3 x 2.
    for level in [0.0, 0.7, 1.5, 3.0] {
        let v = volume_below(&r, level);
        assert!((v - 6.0 * level).abs() < 1e-13 * 18.0, "{v}");
    }
}

#[test]
fn volume_below_tilted_cube_matches_mirror() {
    // Tilted cube: the plane cuts triangles in all ways. Independent check:
    // below(L) + below of the mirrored mesh at -L = total volume.
    let mut m = tessellated_box([0.0; 3], [1.0; 3], 2);
    let (a, b) = (0.4f64, 0.7f64);
    let rx = [
        [1.0, 0.0, 0.0],
        [0.0, a.cos(), -a.sin()],
        [0.0, a.sin(), a.cos()],
    ];
    let ry = [
        [b.cos(), 0.0, b.sin()],
        [0.0, 1.0, 0.0],
        [-b.sin(), 0.0, b.cos()],
    ];
    m.transform(rx, [0.0; 3]);
    m.transform(ry, [0.0; 3]);
    let mut mirror = m.clone();
    mirror.transform(
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]],
        [0.0; 3],
    );
    let bb = m.bbox();
    for i in 0..=20 {
        let level = bb.min[2] + (bb.max[2] - bb.min[2]) * i as f64 / 20.0;
        let v = volume_below(&m, level) + volume_below(&mirror, -level);
        assert!((v - 1.0).abs() < 1e-14 * 12.0, "level {level}: {v}");
    }
}

#[test]
fn volume_below_sphere_converges_to_cap() {
    let cap = |h: f64| std::f64::consts::PI * h * h * (3.0 - h) / 3.0;
    let mut prev_err = f64::INFINITY;
    for level in [3, 4, 5] {
        let m = icosphere(level, 1.0, [0.0; 3]);
        // Sum of the errors of the polyhedral caps at a few levels.
        let err: f64 = [-0.8, -0.3, 0.0, 0.45, 0.9]
            .iter()
            .map(|&z| (volume_below(&m, z) - cap(z + 1.0)).abs())
            .sum();
        // Second order in the edge length: halving it divides the error by ~4.
        assert!(err < prev_err / 3.5, "level {level}: {err} vs {prev_err}");
        prev_err = err;
    }
    // At level 5 (edge ~0.03) the caps are within 0.1 % of the sphere's.
    assert!(prev_err < 4e-3 * 5.0, "{prev_err}");
}

#[test]
fn level_for_volume_inverts_volume_below() {
    let m = cube();
    for target in [1e-6, 0.3, 0.5, 0.999] {
        let z = level_for_volume(&m, target, 1e-9).unwrap();
        assert!((z - target).abs() < 1e-9, "{z} vs {target}");
    }
    let s = icosphere(4, 1.0, [0.0, 0.0, 2.0]);
    let total = s.volume();
    for frac in [0.1, 0.5, 0.77] {
        let z = level_for_volume(&s, frac * total, 1e-9).unwrap();
        let v = volume_below(&s, z);
        assert!((v / (frac * total) - 1.0).abs() <= 1e-9, "{frac}: {v}");
    }
    // The icosphere is symmetric under z -> 4 - z: half fill at the centre.
    let z = level_for_volume(&s, 0.5 * total, 1e-12).unwrap();
    assert!((z - 2.0).abs() < 1e-10, "{z}");
    assert!(level_for_volume(&m, 1.5, 1e-9).is_err());
    assert!(level_for_volume(&m, -0.1, 1e-9).is_err());
    assert!(level_for_volume(&m, 0.5, 0.0).is_err());
    let mut inv = cube();
    inv.flip_all();
    assert!(matches!(
        level_for_volume(&inv, 0.5, 1e-9),
        Err(GeomError::InvalidMesh(_))
    ));
}
