//! Boundary elements: area and first moment preserved, size bound met,
//! normals unit and outward, tangents orthogonal, groups copied.

use slosh_geom::elements::ElementStats;
use slosh_geom::{BoundaryElements, GeomError, Mesh};

/// Unit cube [0,1]^3, 12 triangles wound counter-clockwise from outside.
/// Vertex `i + 2j + 4k` is at `(i, j, k)`.
fn cube() -> Mesh {
    let vertices = (0..8)
        .map(|v| [(v & 1) as f64, ((v >> 1) & 1) as f64, ((v >> 2) & 1) as f64])
        .collect();
    let triangles = vec![
        [0, 2, 3],
        [0, 3, 1], // z = 0
        [4, 5, 7],
        [4, 7, 6], // z = 1
        [0, 1, 5],
        [0, 5, 4], // y = 0
        [2, 6, 7],
        [2, 7, 3], // y = 1
        [0, 4, 6],
        [0, 6, 2], // x = 0
        [1, 3, 7],
        [1, 7, 5], // x = 1
    ];
    Mesh {
        vertices,
        triangles,
        group: vec![0; 12],
        group_names: vec!["cube".into()],
    }
}

/// The cube as an STL-like soup: every triangle has its own 3 vertices.
fn soup(m: &Mesh) -> Mesh {
    let mut out = Mesh {
        group: m.group.clone(),
        group_names: m.group_names.clone(),
        ..Default::default()
    };
    for t in 0..m.len() {
        let c = m.corners(t);
        let b = out.vertices.len() as u32;
        out.vertices.extend_from_slice(&c);
        out.triangles.push([b, b + 1, b + 2]);
    }
    out
}

/// Icosahedron subdivided `level` times, projected on the sphere of radius
/// `r` centred at `c`; outward.
fn icosphere(level: u32, r: f64, c: [f64; 3]) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let unit = |p: [f64; 3]| {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    };
    v.iter_mut().for_each(|p| *p = unit(*p));
    for _ in 0..level {
        let mut mid = std::collections::HashMap::new();
        let mut nf = Vec::with_capacity(4 * f.len());
        for tri in &f {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (tri[k].min(tri[(k + 1) % 3]), tri[k].max(tri[(k + 1) % 3]));
                m[k] = *mid.entry((a, b)).or_insert_with(|| {
                    let (pa, pb) = (v[a as usize], v[b as usize]);
                    v.push(unit([pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]]));
                    (v.len() - 1) as u32
                });
            }
            nf.push([tri[0], m[0], m[2]]);
            nf.push([tri[1], m[1], m[0]]);
            nf.push([tri[2], m[2], m[1]]);
            nf.push(m);
        }
        f = nf;
    }
    let n = f.len();
    Mesh {
        vertices: v
            .iter()
            .map(|p| [c[0] + r * p[0], c[1] + r * p[1], c[2] + r * p[2]])
            .collect(),
        triangles: f,
        group: vec![0; n],
        group_names: vec!["sphere".into()],
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Checks that hold for any element set built from an outward mesh.
fn check_invariants(e: &BoundaryElements) {
    assert_eq!(e.len(), e.centroid.len());
    assert_eq!(e.len(), e.normal.len());
    assert_eq!(e.len(), e.tangent.len());
    assert_eq!(e.len(), e.group.len());
    for i in 0..e.len() {
        assert!((dot(e.normal[i], e.normal[i]) - 1.0).abs() < 1e-14);
        assert!((dot(e.tangent[i], e.tangent[i]) - 1.0).abs() < 1e-14);
        assert!(dot(e.normal[i], e.tangent[i]).abs() < 1e-14);
        assert!(e.area[i] > 0.0);
    }
}

#[test]
fn cube_elements() {
    let m = cube();
    let (e, stats) = BoundaryElements::from_mesh_with_stats(&m, 0.3).unwrap();
    check_invariants(&e);
    // Every cube triangle has a sqrt(2) hypotenuse: sqrt(2) / 8 <= 0.3 <
    // sqrt(2) / 4, so 8 x 8 = 64 elements per triangle.
    assert_eq!(e.len(), 12 * 64);
    assert_eq!(
        stats,
        ElementStats {
            skipped_degenerate: 0,
            max_edge: 2f64.sqrt() / 8.0,
            max_level: 3
        }
    );
    assert!((e.total_area() / 6.0 - 1.0).abs() < 1e-12);
    let s = e.area_vector_sum();
    assert!(s.iter().all(|x| x.abs() < 1e-12), "{s:?}");
    // Centroids lie on the cube surface, normals along the face axis and
    // outward: (c - centre) . n = 1/2.
    for i in 0..e.len() {
        let c = e.centroid[i];
        let d = [c[0] - 0.5, c[1] - 0.5, c[2] - 0.5];
        assert!(
            (dot(d, e.normal[i]) - 0.5).abs() < 1e-14,
            "{c:?} {:?}",
            e.normal[i]
        );
        assert!(c.iter().all(|&x| (0.0..=1.0).contains(&x)));
    }
    assert_eq!(e.group_names, vec!["cube".to_string()]);
}

#[test]
fn area_and_first_moment_are_preserved() {
    // An irregular triangle refined deeply: the element areas sum to its
    // area and the area-weighted centroids to its centroid times area.
    let m = Mesh {
        vertices: vec![[0.1, -0.3, 0.2], [2.7, 0.4, -0.5], [0.9, 1.9, 1.3]],
        triangles: vec![[0, 1, 2]],
        group: vec![0],
        group_names: vec!["t".into()],
    };
    let area = m.area();
    for h in [1.0, 0.2, 0.013] {
        let (e, stats) = BoundaryElements::from_mesh_with_stats(&m, h).unwrap();
        check_invariants(&e);
        assert!(stats.max_edge <= h);
        // The next coarser level would have been too coarse.
        assert!(2.0 * stats.max_edge > h);
        assert_eq!(e.len(), 1 << (2 * stats.max_level));
        assert!(
            (e.total_area() / area - 1.0).abs() < 1e-12,
            "{} {area}",
            e.total_area()
        );
        // Kahan-compensated first moment (up to 65536 terms).
        let mut mom = [0.0; 3];
        let mut comp = [0.0; 3];
        for i in 0..e.len() {
            for k in 0..3 {
                let y = e.area[i] * e.centroid[i][k] - comp[k];
                let t = mom[k] + y;
                comp[k] = (t - mom[k]) - y;
                mom[k] = t;
            }
        }
        let c = [0, 1, 2].map(|k| (0..3).map(|v| m.vertices[v][k]).sum::<f64>() / 3.0);
        for k in 0..3 {
            assert!(
                (mom[k] / area - c[k]).abs() < 1e-12,
                "h {h}: {mom:?} vs {c:?}"
            );
        }
        // Tangent along the first edge.
        let t = e.tangent[0];
        let ab = [2.6, 0.7, -0.7];
        let l = dot(ab, ab).sqrt();
        assert!((dot(t, ab) / l - 1.0).abs() < 1e-14);
    }
}

#[test]
fn sphere_elements_are_outward_and_close() {
    let c0 = [0.3, -1.0, 2.0];
    let m = icosphere(3, 1.5, c0);
    let h = 0.05;
    let e = BoundaryElements::from_mesh(&m, h).unwrap();
    check_invariants(&e);
    assert!((e.total_area() / m.area() - 1.0).abs() < 1e-12);
    // Closed surface: sum n s = 0 relative to the area.
    let s = e.area_vector_sum();
    assert!(s.iter().all(|x| x.abs() < 1e-12 * m.area()), "{s:?}");
    for i in 0..e.len() {
        let c = e.centroid[i];
        let d = [c[0] - c0[0], c[1] - c0[1], c[2] - c0[2]];
        // Outward: the normal is within a few degrees of the radius.
        assert!(dot(d, e.normal[i]) > 0.99 * dot(d, d).sqrt());
    }
}

#[test]
fn degenerate_triangles_are_skipped_and_groups_copied() {
    let mut m = cube();
    m.group_names.push("lid".into());
    m.group[2] = 1;
    m.group[3] = 1;
    m.vertices.push([0.5, 0.0, 0.0]);
    m.triangles.push([0, 8, 1]); // collinear
    m.triangles.push([4, 4, 5]); // repeated vertex
    m.group.extend([0, 0]);
    let (e, stats) = BoundaryElements::from_mesh_with_stats(&m, 2.0).unwrap();
    assert_eq!(stats.skipped_degenerate, 2);
    assert_eq!(e.len(), 12);
    assert_eq!(e.group, vec![0, 0, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0]);
    assert_eq!(e.group_names, vec!["cube".to_string(), "lid".to_string()]);
    // Elements from the lid point up.
    assert_eq!(e.normal[2], [0.0, 0.0, 1.0]);
}

#[test]
fn bad_inputs_are_errors() {
    let m = cube();
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            BoundaryElements::from_mesh(&m, h),
            Err(GeomError::InvalidParameter { .. })
        ));
    }
    // Billions of elements.
    assert!(BoundaryElements::from_mesh(&m, 1e-6).is_err());
    assert!(matches!(
        BoundaryElements::from_mesh(&Mesh::default(), 0.1),
        Err(GeomError::InvalidMesh(_))
    ));
}

#[test]
fn elements_do_not_depend_on_connectivity() {
    // A welded mesh and its triangle soup give the same elements.
    let a = BoundaryElements::from_mesh(&cube(), 0.4).unwrap();
    let b = BoundaryElements::from_mesh(&soup(&cube()), 0.4).unwrap();
    assert_eq!(a, b);
}
