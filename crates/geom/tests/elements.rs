//! Boundary elements: area and first moment preserved, the size rule met,
//! normals unit and outward, tangents orthogonal, groups and creases never
//! merged across.

use slosh_geom::elements::{ElementStats, AREA_MAX, MAX_RADIUS};
use slosh_geom::{BoundaryElements, GeomError, Mesh};

mod common;
use common::{cube, icosphere, soup};

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Checks that hold for any element set: unit normals, unit tangents
/// orthogonal to them, positive areas, and the size limits of the rule
/// (`stats` as returned with `e`).
fn check_invariants(e: &BoundaryElements, stats: &ElementStats, size: f64) {
    assert_eq!(e.len(), e.centroid.len());
    assert_eq!(e.len(), e.normal.len());
    assert_eq!(e.len(), e.tangent.len());
    assert_eq!(e.len(), e.group.len());
    for i in 0..e.len() {
        assert!((dot(e.normal[i], e.normal[i]) - 1.0).abs() < 1e-14);
        assert!((dot(e.tangent[i], e.tangent[i]) - 1.0).abs() < 1e-14);
        assert!(dot(e.normal[i], e.tangent[i]).abs() < 1e-14);
        assert!(e.area[i] > 0.0 && e.area[i] <= AREA_MAX * size * size * (1.0 + 1e-12));
    }
    assert!(stats.max_radius <= MAX_RADIUS * size * (1.0 + 1e-12));
    assert_eq!(stats.large_elements, 0);
}

/// `sum s r` (Kahan-compensated).
fn first_moment(e: &BoundaryElements) -> [f64; 3] {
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
    mom
}

/// `sum A c` over the mesh triangles.
fn mesh_first_moment(m: &Mesh) -> [f64; 3] {
    let mut s = [0.0; 3];
    for t in 0..m.len() {
        let a = m.triangle_area(t);
        let c = m.corners(t);
        for k in 0..3 {
            s[k] += a * (c[0][k] + c[1][k] + c[2][k]) / 3.0;
        }
    }
    s
}

#[test]
fn cube_faces_become_squares() {
    // 1 m faces at size 0.3: round(1 / 0.3) = 3 cells a side, 1/9 m^2 each.
    let m = cube();
    let (e, stats) = BoundaryElements::from_mesh_with_stats(&m, 0.3).unwrap();
    check_invariants(&e, &stats, 0.3);
    assert_eq!(e.len(), 6 * 9);
    assert_eq!(stats.planar_regions, 6);
    for &a in &e.area {
        assert!((a * 9.0 - 1.0).abs() < 1e-14, "{a}");
    }
    assert!((e.total_area() / 6.0 - 1.0).abs() < 1e-14);
    let s = e.area_vector_sum();
    assert!(s.iter().all(|x| x.abs() < 1e-14), "{s:?}");
    for i in 0..e.len() {
        let c = e.centroid[i];
        let d = [c[0] - 0.5, c[1] - 0.5, c[2] - 0.5];
        // On the face, outward, at a cell centre (1/6, 1/2 or 5/6).
        assert!((dot(d, e.normal[i]) - 0.5).abs() < 1e-14, "{c:?}");
        for k in 0..3 {
            let in_plane = e.normal[i][k] == 0.0;
            let cell = (c[k] * 6.0 - 1.0) / 2.0;
            assert!(!in_plane || (cell - cell.round()).abs() < 1e-12, "{c:?}");
        }
        // The tangent runs along a side of the face.
        let t = e.tangent[i];
        assert!(t.iter().filter(|x| x.abs() == 1.0).count() == 1, "{t:?}");
    }
    assert_eq!(e.group_names, vec!["cube".to_string()]);
}

#[test]
fn a_coarse_triangle_is_refined_with_area_first_moment_and_normal_kept() {
    let m = Mesh {
        vertices: vec![[0.1, -0.3, 0.2], [2.7, 0.4, -0.5], [0.9, 1.9, 1.3]],
        triangles: vec![[0, 1, 2]],
        group: vec![0],
        group_names: vec!["t".into()],
    };
    let area = m.area();
    let n = m.area_vector2(0).map(|x| x / (2.0 * area));
    for h in [1.0, 0.2, 0.013] {
        let (e, stats) = BoundaryElements::from_mesh_with_stats(&m, h).unwrap();
        check_invariants(&e, &stats, h);
        // The count follows the size: area / h^2 to within the cut cells.
        let want = area / (h * h);
        if want > 100.0 {
            assert!(
                (e.len() as f64 / want - 1.0).abs() < 0.1,
                "{} vs {want}",
                e.len()
            );
        }
        assert!((e.total_area() / area - 1.0).abs() < 1e-12);
        let mom = first_moment(&e);
        let c = mesh_first_moment(&m);
        for k in 0..3 {
            assert!(
                (mom[k] - c[k]).abs() < 1e-12 * area,
                "h {h}: {mom:?} vs {c:?}"
            );
        }
        // A flat region: every normal is the triangle's, sum s n = A n.
        let s = e.area_vector_sum();
        for en in &e.normal {
            assert!((0..3).all(|k| (en[k] - n[k]).abs() < 1e-14), "{en:?}");
        }
        assert!((0..3).all(|k| (s[k] - area * n[k]).abs() < 1e-12 * area));
    }
}

#[test]
fn curved_surfaces_are_coarsened_outward_and_close() {
    // A fine icosphere (20480 triangles, edges ~0.05 m) and the ellipsoid
    // it stretches to, coarsened to 0.2 m: the count follows the size, not
    // the triangles. The sphere gets a chart (bands of latitude), the
    // ellipsoid clusters.
    let c0 = [0.3, -1.0, 2.0];
    let semi = [1.5, 1.2, 0.9];
    let sphere = icosphere(5, 1.5, c0);
    let mut ellipsoid = sphere.clone();
    for v in &mut ellipsoid.vertices {
        for k in 0..3 {
            v[k] = c0[k] + (v[k] - c0[k]) * semi[k] / 1.5;
        }
    }
    let h = 0.2;
    for (m, semi, spherical) in [(&sphere, [1.5; 3], true), (&ellipsoid, semi, false)] {
        let (e, stats) = BoundaryElements::from_mesh_with_stats(m, h).unwrap();
        check_invariants(&e, &stats, h);
        assert_eq!(
            (stats.spherical_regions, stats.clustered_regions),
            if spherical { (1, 0) } else { (0, 1) }
        );
        let want = m.area() / (h * h);
        assert!(
            (e.len() as f64 / want - 1.0).abs() < 0.05,
            "{} vs {want}",
            e.len()
        );
        assert!((e.total_area() / m.area() - 1.0).abs() < 1e-12);
        let mom = first_moment(&e);
        let mm = mesh_first_moment(m);
        for k in 0..3 {
            assert!((mom[k] - mm[k]).abs() < 1e-12 * m.area() * 3.0);
        }
        // Closed surface: sum n s = 0 up to the normalisation of the merged
        // normals, (1 - |mean n|) per element, second order in h / R.
        let s = e.area_vector_sum();
        assert!(s.iter().all(|x| x.abs() < 1e-4 * m.area()), "{s:?}");
        for i in 0..e.len() {
            // f = sum (x_k / a_k)^2: 1 on the surface, its gradient outward.
            let d = [0, 1, 2].map(|k| (e.centroid[i][k] - c0[k]) / semi[k]);
            let grad = [0, 1, 2].map(|k| d[k] / semi[k]);
            assert!(dot(grad, e.normal[i]) > 0.99 * dot(grad, grad).sqrt());
            // Centroids lie just inside (a cap of radius 1.06 h has a
            // sagitta below 3 % of the smallest radius of curvature).
            let f = dot(d, d);
            assert!(f < 1.0 && f > 0.97, "{f}");
        }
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
    // One element per face (a face is smaller than an element).
    assert_eq!(e.len(), 6);
    assert_eq!(e.group, vec![0, 1, 0, 0, 0, 0]);
    assert_eq!(e.group_names, vec!["cube".to_string(), "lid".to_string()]);
    assert_eq!(e.normal[1], [0.0, 0.0, 1.0]);
    assert_eq!(stats.small_elements, 6);
}

#[test]
fn groups_and_creases_are_never_merged_across() {
    // A cube, one group: the 90 degree edges are creases, so every element
    // lies on one face (its normal is exactly a face normal), for elements
    // larger than the faces too.
    for h in [0.3, 0.7, 3.0] {
        let e = BoundaryElements::from_mesh(&cube(), h).unwrap();
        for n in &e.normal {
            assert_eq!(n.iter().filter(|x| x.abs() == 1.0).count(), 1, "{n:?}");
        }
    }
    // A plate folded by 40 degrees, one group: two regions. The same plate
    // folded by 10 degrees in two groups: two regions too.
    let fold = |deg: f64, groups: [u32; 2]| {
        let (s, c) = deg.to_radians().sin_cos();
        Mesh {
            vertices: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 1.0 + c, s],
                [1.0, 1.0 + c, s],
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3], [3, 2, 5], [3, 5, 4]],
            group: vec![groups[0], groups[0], groups[1], groups[1]],
            group_names: vec!["a".into(), "b".into()],
        }
    };
    for (m, h) in [(fold(40.0, [0, 0]), 0.25), (fold(10.0, [0, 1]), 0.25)] {
        let (e, stats) = BoundaryElements::from_mesh_with_stats(&m, h).unwrap();
        assert_eq!(stats.planar_regions, 2);
        let unit = |v: [f64; 3]| v.map(|x| x / dot(v, v).sqrt());
        let n0 = unit(m.area_vector2(0));
        let n1 = unit(m.area_vector2(2));
        for (i, n) in e.normal.iter().enumerate() {
            let on0 = (0..3).all(|k| (n[k] - n0[k]).abs() < 1e-14);
            let on1 = (0..3).all(|k| (n[k] - n1[k]).abs() < 1e-14);
            assert!(on0 != on1, "{n:?}");
            assert_eq!(e.group[i], if on0 { m.group[0] } else { m.group[2] });
        }
        assert_eq!(e.len(), 32);
    }
    // A 10 degree fold in one group is one smooth region (two facets of a
    // cylinder, as it happens).
    let (_, stats) = BoundaryElements::from_mesh_with_stats(&fold(10.0, [0, 0]), 0.25).unwrap();
    assert_eq!(stats.planar_regions, 0);
    assert_eq!(stats.cylindrical_regions + stats.clustered_regions, 1);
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
    // A welded mesh and its triangle soup give the same elements, on
    // charts (cube, sphere) and clustered (an ellipsoid).
    let a = BoundaryElements::from_mesh(&cube(), 0.4).unwrap();
    let b = BoundaryElements::from_mesh(&soup(&cube()), 0.4).unwrap();
    assert_eq!(a, b);
    let mut s = icosphere(3, 1.0, [0.0; 3]);
    let a = BoundaryElements::from_mesh(&s, 0.2).unwrap();
    let b = BoundaryElements::from_mesh(&soup(&s), 0.2).unwrap();
    assert_eq!(a, b);
    s.vertices.iter_mut().for_each(|v| v[2] *= 0.7);
    let a = BoundaryElements::from_mesh(&s, 0.2).unwrap();
    let b = BoundaryElements::from_mesh(&soup(&s), 0.2).unwrap();
    assert_eq!(a, b);
}
