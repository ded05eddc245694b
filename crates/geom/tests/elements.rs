//! Boundary elements: area and first moment preserved, size bound met,
//! normals unit and outward, tangents orthogonal, groups copied.

use slosh_geom::elements::ElementStats;
use slosh_geom::{BoundaryElements, GeomError, Mesh};

mod common;
use common::{cube, icosphere, soup};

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
