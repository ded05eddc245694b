//! The mesh readers on every shared mesh file, each checked against an
//! independent reading of the raw file (counts, coordinates, groups), plus
//! the errors on damaged copies.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use slosh_geom::error::GeomError;
use slosh_geom::io::{
    parse_mesh, parse_msh, read_mesh, read_mesh_with_notes, read_msh, read_obj, read_stl,
};
use slosh_geom::Mesh;

const MESHES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/meshes");
const GMSH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/gmsh");
const FLUENT: &str = "sphinxsys-Channel_ICEM-fluent.msh";

fn files(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    v
}

fn ext(p: &Path) -> String {
    p.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

fn is_ascii_stl(bytes: &[u8]) -> bool {
    // Independent of the reader's rule: an ASCII STL here is pure text.
    bytes.starts_with(b"solid") && bytes.iter().all(|b| b.is_ascii())
}

fn nums(s: &str) -> Vec<f64> {
    s.split_whitespace().map(|w| w.parse().unwrap()).collect()
}

/// Triangle count and the corners of every facet, read from an ASCII STL
/// with plain string handling.
fn ascii_stl_facts(text: &str) -> (usize, Vec<[f64; 3]>, Vec<String>) {
    let facets = text
        .lines()
        .filter(|l| l.trim_start().starts_with("facet normal"))
        .count();
    let corners = text
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("vertex "))
        .map(|r| {
            let v = nums(r);
            [v[0], v[1], v[2]]
        })
        .collect();
    let mut names: Vec<String> = Vec::new();
    for l in text.lines() {
        if let Some(n) = l.trim_start().strip_prefix("solid") {
            let n = n.trim().to_string();
            if !names.contains(&n) {
                names.push(n);
            }
        }
    }
    (facets, corners, names)
}

fn f32_at(b: &[u8], off: usize) -> f64 {
    f32::from_le_bytes(b[off..off + 4].try_into().unwrap()) as f64
}

fn check_stl(path: &Path, mesh: &Mesh) {
    let bytes = std::fs::read(path).unwrap();
    let name = path.display();
    if is_ascii_stl(&bytes) {
        let text = String::from_utf8(bytes).unwrap();
        let (facets, corners, names) = ascii_stl_facts(&text);
        assert_eq!(mesh.len(), facets, "{name}");
        assert_eq!(mesh.vertices, corners, "{name}: corners in file order");
        assert_eq!(mesh.group_names, names, "{name}: one group per solid");
    } else {
        let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
        assert_eq!(mesh.len(), n, "{name}");
        assert_eq!(
            mesh.vertices.len(),
            3 * n,
            "{name}: three vertices per facet"
        );
        for t in [0, n / 2, n - 1] {
            for k in 0..3 {
                let o = 84 + 50 * t + 12 + 12 * k;
                let p = [
                    f32_at(&bytes, o),
                    f32_at(&bytes, o + 4),
                    f32_at(&bytes, o + 8),
                ];
                assert_eq!(mesh.corners(t)[k], p, "{name}: triangle {t} corner {k}");
            }
        }
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        assert_eq!(mesh.group_names, vec![stem], "{name}");
    }
}

fn check_obj(path: &Path, mesh: &Mesh) {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path.display();
    let v: Vec<[f64; 3]> = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|r| {
            let x = nums(r);
            [x[0], x[1], x[2]]
        })
        .collect();
    // A polygon of k corners gives k - 2 fan triangles.
    let tris: usize = text
        .lines()
        .filter_map(|l| l.strip_prefix("f "))
        .map(|r| r.split_whitespace().count() - 2)
        .sum();
    assert_eq!(mesh.vertices, v, "{name}: positions exactly as in the file");
    assert_eq!(mesh.len(), tris, "{name}");
    let first_face: Vec<u32> = text
        .lines()
        .find_map(|l| l.strip_prefix("f "))
        .unwrap()
        .split_whitespace()
        .map(|w| w.split('/').next().unwrap().parse::<u32>().unwrap() - 1)
        .collect();
    assert_eq!(
        mesh.triangles[0].to_vec(),
        first_face[..3].to_vec(),
        "{name}"
    );
}

#[test]
fn every_shared_mesh_reads_and_matches_the_raw_file() {
    let mut read = 0;
    for path in files(MESHES).into_iter().chain(files(GMSH)) {
        let e = ext(&path);
        if e == "geo" {
            continue;
        }
        if path.file_name().unwrap() == FLUENT {
            continue;
        }
        let (mesh, _notes) =
            read_mesh_with_notes(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!mesh.is_empty(), "{}", path.display());
        assert_eq!(mesh.group.len(), mesh.len());
        assert!(mesh
            .group
            .iter()
            .all(|&g| (g as usize) < mesh.group_names.len()));
        assert!(mesh
            .triangles
            .iter()
            .all(|t| t.iter().all(|&v| (v as usize) < mesh.vertices.len())));
        match e.as_str() {
            "stl" => {
                check_stl(&path, &mesh);
                assert_eq!(read_stl(&path).unwrap(), mesh);
            }
            "obj" => {
                check_obj(&path, &mesh);
                assert_eq!(read_obj(&path).unwrap(), mesh);
            }
            "msh" => assert_eq!(read_msh(&path).unwrap(), mesh),
            other => panic!("unexpected file type {other}"),
        }
        read += 1;
    }
    // 9 STL + 5 OBJ in meshes/, 4 MSH + 2 STL in gmsh/.
    assert_eq!(read, 20);
}

#[test]
fn cuboid_has_one_group_per_solid_and_unit_volume() {
    let m = read_mesh(&Path::new(MESHES).join("trixi-cuboid.stl")).unwrap();
    let names = ["front", "back", "left", "right", "top", "bottom"];
    assert_eq!(m.group_names, names.map(String::from).to_vec());
    // Two facets per face, in file order.
    assert_eq!(m.group, vec![0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5]);
    // The unit cube [0,1]^3, closed and outward: volume 1 up to round-off.
    assert!((m.volume() - 1.0).abs() < 1e-12, "{}", m.volume());
}

/// Triangles per physical tag and the node count, read from the gmsh 2.2
/// ASCII text with plain string handling.
fn gmsh22_facts(text: &str) -> (usize, BTreeMap<i64, usize>, Vec<[f64; 3]>) {
    let lines: Vec<&str> = text.lines().collect();
    let nodes_at = lines.iter().position(|l| *l == "$Nodes").unwrap();
    let nn: usize = lines[nodes_at + 1].trim().parse().unwrap();
    let mut coords: Vec<(u64, [f64; 3])> = lines[nodes_at + 2..nodes_at + 2 + nn]
        .iter()
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (
                w[0].parse().unwrap(),
                [
                    w[1].parse().unwrap(),
                    w[2].parse().unwrap(),
                    w[3].parse().unwrap(),
                ],
            )
        })
        .collect();
    coords.sort_by_key(|c| c.0);
    let el = lines.iter().position(|l| *l == "$Elements").unwrap();
    let ne: usize = lines[el + 1].trim().parse().unwrap();
    let mut per_phys = BTreeMap::new();
    for l in &lines[el + 2..el + 2 + ne] {
        let w: Vec<i64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
        let per_element = match w[1] {
            2 => 1,
            3 => 2,
            _ => 0,
        };
        *per_phys.entry(w[3]).or_insert(0) += per_element;
    }
    (nn, per_phys, coords.into_iter().map(|c| c.1).collect())
}

/// Triangles and groups identical; vertices equal to the last bits that
/// `%.16g` text can hold (gmsh's ASCII writer prints 16 significant digits,
/// which does not always round-trip a double: 1 ulp differences occur).
fn same_mesh(a: &Mesh, b: &Mesh, what: &str) {
    assert_eq!(a.triangles, b.triangles, "{what}: triangles");
    assert_eq!(a.group, b.group, "{what}: groups");
    assert_eq!(a.group_names, b.group_names, "{what}: group names");
    assert_eq!(a.vertices.len(), b.vertices.len(), "{what}: vertex count");
    let mut worst = 0.0f64;
    for (p, q) in a.vertices.iter().zip(&b.vertices) {
        for k in 0..3 {
            // Relative to the tank size (0.89 m), 16 digits give 1e-16.
            worst = worst.max((p[k] - q[k]).abs());
        }
    }
    assert!(worst <= 4e-16, "{what}: vertices differ by up to {worst:e}");
}

#[test]
fn gmsh_flavours_are_identical_and_match_the_geo_groups() {
    let flavours = [
        "grotle-tank-2.2-ascii.msh",
        "grotle-tank-2.2-binary.msh",
        "grotle-tank-4.1-ascii.msh",
        "grotle-tank-4.1-binary.msh",
    ];
    let meshes: Vec<Mesh> = flavours
        .iter()
        .map(|f| read_mesh(&Path::new(GMSH).join(f)).unwrap())
        .collect();
    for (m, f) in meshes.iter().zip(flavours) {
        same_mesh(m, &meshes[0], f);
    }
    let m = &meshes[0];
    // grotle-tank.geo: Physical Surface "shell" = {1}, "cap_x_max" = {2},
    // "cap_x_min" = {3} (tags 1, 2, 3); the physical volume is not a surface.
    let text = std::fs::read_to_string(Path::new(GMSH).join(flavours[0])).unwrap();
    let (nn, per_phys, coords) = gmsh22_facts(&text);
    let mut by_name = BTreeMap::new();
    for &g in &m.group {
        *by_name
            .entry(m.group_names[g as usize].as_str())
            .or_insert(0) += 1;
    }
    let expect: BTreeMap<&str, usize> = [
        ("shell", per_phys[&1]),
        ("cap_x_max", per_phys[&2]),
        ("cap_x_min", per_phys[&3]),
    ]
    .into();
    assert_eq!(by_name, expect);
    assert_eq!(m.len(), per_phys.values().sum::<usize>());
    // Every node is on the surface, so all are kept, in node-tag order.
    assert_eq!(m.vertices.len(), nn);
    assert_eq!(m.vertices, coords);
    // A cylinder L = 0.89, R = 0.175: the inscribed polyhedron (edge
    // lc = 0.02, about 55 segments round) loses ~(2 pi / 55)^2 / 6 = 0.2 %
    // of the volume; allow 1 %.
    let (l, r) = (0.89, 0.175);
    let v = std::f64::consts::PI * r * r * l;
    assert!(
        (m.volume().abs() - v).abs() < 0.01 * v,
        "{} vs {v}",
        m.volume()
    );
    let a = 2.0 * std::f64::consts::PI * r * (l + r);
    assert!((m.area() - a).abs() < 0.01 * a, "{} vs {a}", m.area());
}

#[test]
fn gmsh_binary_stl_is_the_same_mesh_as_the_msh() {
    let msh = read_mesh(&Path::new(GMSH).join("grotle-tank-4.1-binary.msh")).unwrap();
    let stl = read_mesh(&Path::new(GMSH).join("grotle-tank-binary.stl")).unwrap();
    // Compare the triangles as sets of corners rounded to f32 (the STL
    // precision), each triangle's corners sorted.
    let key = |m: &Mesh, t: usize| {
        let mut c: Vec<[u32; 3]> = m
            .corners(t)
            .iter()
            .map(|p| p.map(|x| (x as f32).to_bits()))
            .collect();
        c.sort();
        c
    };
    let mut a: Vec<_> = (0..msh.len()).map(|t| key(&msh, t)).collect();
    let mut b: Vec<_> = (0..stl.len()).map(|t| key(&stl, t)).collect();
    a.sort();
    b.sort();
    assert!(a == b, "the binary STL is not the gmsh mesh");
    assert_eq!(stl.len(), msh.len());
}

#[test]
fn fluent_mesh_is_refused_with_a_clear_message() {
    let p = Path::new(MESHES).join(FLUENT);
    let e = read_mesh(&p).unwrap_err();
    assert!(matches!(e, GeomError::Unsupported { .. }), "{e}");
    let s = e.to_string();
    assert!(
        s.contains(FLUENT) && s.contains("Fluent") && s.contains("$MeshFormat"),
        "{s}"
    );
    assert!(s.contains("2.2/4.1") && s.contains("STL"), "{s}");
}

fn err(bytes: &[u8], name: &str) -> String {
    parse_mesh(bytes, Path::new(name)).unwrap_err().to_string()
}

#[test]
fn damaged_files_give_located_errors() {
    // Binary STL cut in the middle of triangle 100.
    let b = std::fs::read(Path::new(MESHES).join("trixi-sphere.stl")).unwrap();
    let cut = 84 + 50 * 100 + 17;
    let e = err(&b[..cut], "sphere.stl");
    assert!(e.starts_with(&format!("sphere.stl: byte {cut}:")), "{e}");
    assert!(
        e.contains(&format!("{}", 84 + 50 * 3072)),
        "expected size named: {e}"
    );

    // ASCII STL with a bad number on line 5.
    let t = std::fs::read_to_string(Path::new(MESHES).join("trixi-cuboid.stl")).unwrap();
    let mut lines: Vec<String> = t.lines().map(String::from).collect();
    assert!(lines[4].trim_start().starts_with("vertex"));
    lines[4] = "      vertex 1 0 x1".into();
    let e = err(lines.join("\n").as_bytes(), "cuboid.stl");
    assert!(e.starts_with("cuboid.stl: line 5:"), "{e}");

    // OBJ with a face pointing past the vertices.
    let e = err(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n", "tri.obj");
    assert!(
        e.starts_with("tri.obj: line 5:") && e.contains("vertex 4"),
        "{e}"
    );

    // gmsh ASCII: a node coordinate replaced by `nan`.
    let g = std::fs::read_to_string(Path::new(GMSH).join("grotle-tank-4.1-ascii.msh")).unwrap();
    let mut lines: Vec<String> = g.lines().map(String::from).collect();
    let n = lines.iter().position(|l| l == "$Nodes").unwrap();
    // Header, first block header, its tag(s)... find the first coordinate line.
    let k = (n + 2..)
        .find(|&i| lines[i].split_whitespace().count() == 3)
        .unwrap();
    lines[k] = "nan 0 0".into();
    let e = err(lines.join("\n").as_bytes(), "tank.msh");
    assert!(e.starts_with(&format!("tank.msh: line {}:", k + 1)), "{e}");

    // gmsh binary cut inside $Elements: the byte offset and the need.
    let g = std::fs::read(Path::new(GMSH).join("grotle-tank-4.1-binary.msh")).unwrap();
    let e = err(&g[..g.len() - 1000], "tank.msh");
    assert!(
        e.starts_with("tank.msh: byte ") && e.contains("truncated"),
        "{e}"
    );

    // gmsh with an unknown version.
    let e = err(b"$MeshFormat\n3.0 0 8\n$EndMeshFormat\n", "old.msh");
    assert!(
        e.contains("old.msh") && e.contains("3.0") && e.contains("4.1"),
        "{e}"
    );

    // Empty files of every kind.
    for name in ["e.stl", "e.obj", "e.msh"] {
        let e = err(b"", name);
        assert!(e.contains(name) && e.contains("empty"), "{e}");
    }
}

#[test]
fn wrong_extension_suggests_the_right_one() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("tank.mesh");
    std::fs::copy(Path::new(GMSH).join("grotle-tank-2.2-ascii.msh"), &p).unwrap();
    let e = read_mesh(&p).unwrap_err();
    assert!(matches!(e, GeomError::Unsupported { .. }), "{e}");
    let s = e.to_string();
    assert!(
        s.contains("tank.mesh") && s.contains("`.mesh`") && s.contains("*.msh"),
        "{s}"
    );
    // An OBJ named .stl is refused, naming what it is.
    let p = dir.path().join("box.stl");
    std::fs::copy(Path::new(MESHES).join("splishsplash-UnitBox.obj"), &p).unwrap();
    let s = read_mesh(&p).unwrap_err().to_string();
    assert!(
        s.contains("box.stl") && s.contains("Wavefront OBJ") && s.contains("*.obj"),
        "{s}"
    );
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let e = read_mesh(Path::new("/nonexistent/tank.stl")).unwrap_err();
    assert!(matches!(e, GeomError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/tank.stl"));
    let e = parse_msh(
        b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n",
        Path::new("n.msh"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("n.msh") && e.contains("$Nodes"), "{e}");
}

#[test]
fn binary_stl_writer_round_trips_through_the_reader() {
    // A tetrahedron with non-dyadic coordinates: written as f32 and read
    // back, corners agree to f32 rounding and normals are consistent.
    let m = slosh_geom::Mesh {
        vertices: vec![
            [0.1, 0.2, 0.3],
            [1.3, 0.2, 0.3],
            [0.1, 1.7, 0.3],
            [0.1, 0.2, 2.9],
        ],
        triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        group: vec![0; 4],
        group_names: vec!["tet".into()],
    };
    let bytes = slosh_geom::io::stl_binary_bytes(&m);
    assert_eq!(bytes.len(), 84 + 50 * 4);
    let back = slosh_geom::io::parse_stl(&bytes, std::path::Path::new("tet.stl")).unwrap();
    assert_eq!(back.len(), 4);
    for t in 0..4 {
        for (a, b) in m.corners(t).iter().zip(back.corners(t).iter()) {
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() <= 1e-7 * a[k].abs(), "{a:?} vs {b:?}");
            }
        }
    }
    // Volume of the tetrahedron 1.2 x 1.5 x 2.6 / 6, outward.
    let v = back.volume();
    assert!((v - 1.2 * 1.5 * 2.6 / 6.0).abs() < 1e-6, "{v}");
}
