//! Property tests of the mesh readers on damaged input: truncation, flipped
//! bytes, inserted garbage lines, numbers replaced by `nan` or huge
//! integers, overwritten binary counts. Every case must return `Ok` (with a
//! well-formed mesh) or a typed error, never panic, and finish promptly.
//!
//! The seeds are small real files from shared/data and synthetic gmsh files
//! of every flavour (2.2/4.1, ASCII/binary) written here; the synthetic
//! flavours are first checked to read to the same mesh.

use std::path::Path;
use std::time::{Duration, Instant};

use proptest::prelude::*;
use slosh_geom::io::{parse_mesh, parse_msh, parse_msh_with_notes, parse_obj, parse_stl};
use slosh_geom::Mesh;

const MESHES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/meshes");

// ---- a small gmsh mesh in four flavours -----------------------------------

/// Nodes (non-contiguous tags) of a unit tetrahedron plus a fifth corner
/// for a quadrangle in the z = 0 plane.
const NODES: [(u64, [f64; 3]); 5] = [
    (10, [0.0, 0.0, 0.0]),
    (20, [1.0, 0.0, 0.0]),
    (30, [0.0, 1.0, 0.0]),
    (40, [0.0, 0.0, 1.0]),
    (55, [1.0, 1.0, 0.0]),
];

/// An element: gmsh type, entity dimension, entity tag, physical tag (0 =
/// none), nodes.
struct El {
    ty: i32,
    dim: i32,
    entity: i32,
    phys: i32,
    nodes: &'static [u64],
}

const ELEMENTS: [El; 8] = [
    El {
        ty: 15,
        dim: 0,
        entity: 1,
        phys: 0,
        nodes: &[10],
    },
    El {
        ty: 1,
        dim: 1,
        entity: 1,
        phys: 0,
        nodes: &[10, 20],
    },
    El {
        ty: 2,
        dim: 2,
        entity: 1,
        phys: 5,
        nodes: &[10, 30, 20],
    },
    El {
        ty: 2,
        dim: 2,
        entity: 1,
        phys: 5,
        nodes: &[10, 20, 40],
    },
    El {
        ty: 2,
        dim: 2,
        entity: 2,
        phys: 0,
        nodes: &[20, 30, 40],
    },
    El {
        ty: 2,
        dim: 2,
        entity: 2,
        phys: 0,
        nodes: &[10, 40, 30],
    },
    El {
        ty: 3,
        dim: 2,
        entity: 3,
        phys: 6,
        nodes: &[10, 20, 55, 30],
    },
    El {
        ty: 4,
        dim: 3,
        entity: 1,
        phys: 0,
        nodes: &[10, 20, 30, 40],
    },
];

const PHYS_NAMES: &str = "$PhysicalNames\n1\n2 5 \"bottom\"\n$EndPhysicalNames\n";

fn msh22_ascii() -> Vec<u8> {
    let mut s = String::from("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n");
    s += PHYS_NAMES;
    s += &format!("$Nodes\n{}\n", NODES.len());
    for (t, p) in NODES {
        s += &format!("{t} {} {} {}\n", p[0], p[1], p[2]);
    }
    s += &format!("$EndNodes\n$Elements\n{}\n", ELEMENTS.len());
    for (i, e) in ELEMENTS.iter().enumerate() {
        s += &format!("{} {} 2 {} {}", i + 1, e.ty, e.phys, e.entity);
        for n in e.nodes {
            s += &format!(" {n}");
        }
        s += "\n";
    }
    s += "$EndElements\n";
    s.into_bytes()
}

fn i32b(v: &mut Vec<u8>, x: i32) {
    v.extend_from_slice(&x.to_le_bytes());
}
fn u64b(v: &mut Vec<u8>, x: u64) {
    v.extend_from_slice(&x.to_le_bytes());
}
fn f64b(v: &mut Vec<u8>, x: f64) {
    v.extend_from_slice(&x.to_le_bytes());
}

fn msh22_binary() -> Vec<u8> {
    let mut v = b"$MeshFormat\n2.2 1 8\n".to_vec();
    i32b(&mut v, 1);
    v.extend_from_slice(b"\n$EndMeshFormat\n");
    v.extend_from_slice(PHYS_NAMES.as_bytes());
    v.extend_from_slice(format!("$Nodes\n{}\n", NODES.len()).as_bytes());
    for (t, p) in NODES {
        i32b(&mut v, t as i32);
        p.iter().for_each(|&x| f64b(&mut v, x));
    }
    v.extend_from_slice(format!("\n$EndNodes\n$Elements\n{}\n", ELEMENTS.len()).as_bytes());
    // The two surface-1 triangles share one header block (2 elements).
    let mut i = 0;
    while i < ELEMENTS.len() {
        let e = &ELEMENTS[i];
        let follow: usize = if i == 2 { 2 } else { 1 };
        i32b(&mut v, e.ty);
        i32b(&mut v, follow as i32);
        i32b(&mut v, 2);
        for e in &ELEMENTS[i..i + follow] {
            i += 1;
            i32b(&mut v, i as i32);
            i32b(&mut v, e.phys);
            i32b(&mut v, e.entity);
            e.nodes.iter().for_each(|&n| i32b(&mut v, n as i32));
        }
    }
    v.extend_from_slice(b"\n$EndElements\n");
    v
}

/// An MSH 4.1 element block: entity dimension, entity tag, element type and
/// the (tag, element) pairs.
type Block = (i32, i32, i32, Vec<(usize, &'static El)>);

/// Element blocks of MSH 4.1: consecutive elements of one entity and type.
fn blocks() -> Vec<Block> {
    let mut out: Vec<Block> = Vec::new();
    for (i, e) in ELEMENTS.iter().enumerate() {
        match out.last_mut() {
            Some(b) if b.0 == e.dim && b.1 == e.entity && b.2 == e.ty => b.3.push((i + 1, e)),
            _ => out.push((e.dim, e.entity, e.ty, vec![(i + 1, e)])),
        }
    }
    out
}

fn msh41_ascii() -> Vec<u8> {
    let mut s = String::from("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    s += PHYS_NAMES;
    s += "$Entities\n1 1 3 1\n1 0 0 0 0\n1 0 0 0 1 0 0 0 2 1 -1\n";
    s += "1 0 0 0 1 1 0 1 5 0\n2 0 0 0 1 1 1 0 0\n3 0 0 0 1 1 0 1 6 0\n";
    s += "1 0 0 0 1 1 1 0 3 1 2 3\n$EndEntities\n";
    // Node 10 on point 1 (not parametric); the others on surface 1 with
    // parametric (u, v) coordinates, which the reader must skip.
    s += "$Nodes\n2 5 10 55\n0 1 0 1\n10\n0 0 0\n2 1 1 4\n20\n30\n40\n55\n";
    for (_, p) in &NODES[1..] {
        s += &format!("{} {} {} 0.25 0.75\n", p[0], p[1], p[2]);
    }
    s += "$EndNodes\n$Elements\n";
    let b = blocks();
    s += &format!("{} {} 1 {}\n", b.len(), ELEMENTS.len(), ELEMENTS.len());
    for (dim, ent, ty, els) in &b {
        s += &format!("{dim} {ent} {ty} {}\n", els.len());
        for (tag, e) in els {
            s += &tag.to_string();
            for n in e.nodes {
                s += &format!(" {n}");
            }
            s += "\n";
        }
    }
    s += "$EndElements\n";
    s.into_bytes()
}

fn msh41_binary() -> Vec<u8> {
    let mut v = b"$MeshFormat\n4.1 1 8\n".to_vec();
    i32b(&mut v, 1);
    v.extend_from_slice(b"\n$EndMeshFormat\n");
    v.extend_from_slice(PHYS_NAMES.as_bytes());
    v.extend_from_slice(b"$Entities\n");
    [1, 1, 3, 1].iter().for_each(|&n| u64b(&mut v, n));
    // Point 1.
    i32b(&mut v, 1);
    (0..3).for_each(|_| f64b(&mut v, 0.0));
    u64b(&mut v, 0);
    // Curve 1, bounded by points 1 and -1.
    let bbox = |v: &mut Vec<u8>| (0..6).for_each(|k| f64b(v, (k / 3) as f64));
    i32b(&mut v, 1);
    bbox(&mut v);
    u64b(&mut v, 0);
    u64b(&mut v, 2);
    i32b(&mut v, 1);
    i32b(&mut v, -1);
    // Surfaces 1, 2, 3 with physical tags [5], [], [6].
    for (tag, phys) in [(1, Some(5)), (2, None), (3, Some(6))] {
        i32b(&mut v, tag);
        bbox(&mut v);
        match phys {
            Some(p) => {
                u64b(&mut v, 1);
                i32b(&mut v, p);
            }
            None => u64b(&mut v, 0),
        }
        u64b(&mut v, 0);
    }
    // Volume 1, bounded by the three surfaces.
    i32b(&mut v, 1);
    bbox(&mut v);
    u64b(&mut v, 0);
    u64b(&mut v, 3);
    (1..=3).for_each(|s| i32b(&mut v, s));
    v.extend_from_slice(b"\n$EndEntities\n$Nodes\n");
    [2, 5, 10, 55].iter().for_each(|&n| u64b(&mut v, n));
    // Block 1: point 1, node 10.
    i32b(&mut v, 0);
    i32b(&mut v, 1);
    i32b(&mut v, 0);
    u64b(&mut v, 1);
    u64b(&mut v, 10);
    (0..3).for_each(|_| f64b(&mut v, 0.0));
    // Block 2: surface 1, parametric, the other nodes.
    i32b(&mut v, 2);
    i32b(&mut v, 1);
    i32b(&mut v, 1);
    u64b(&mut v, 4);
    NODES[1..].iter().for_each(|(t, _)| u64b(&mut v, *t));
    for (_, p) in &NODES[1..] {
        p.iter().for_each(|&x| f64b(&mut v, x));
        f64b(&mut v, 0.25);
        f64b(&mut v, 0.75);
    }
    v.extend_from_slice(b"\n$EndNodes\n$Elements\n");
    let b = blocks();
    for n in [
        b.len() as u64,
        ELEMENTS.len() as u64,
        1,
        ELEMENTS.len() as u64,
    ] {
        u64b(&mut v, n);
    }
    for (dim, ent, ty, els) in &b {
        i32b(&mut v, *dim);
        i32b(&mut v, *ent);
        i32b(&mut v, *ty);
        u64b(&mut v, els.len() as u64);
        for (tag, e) in els {
            u64b(&mut v, *tag as u64);
            e.nodes.iter().for_each(|&n| u64b(&mut v, n));
        }
    }
    v.extend_from_slice(b"\n$EndElements\n");
    v
}

fn flavours() -> Vec<(&'static str, Vec<u8>)> {
    vec![
        ("2.2 ASCII", msh22_ascii()),
        ("2.2 binary", msh22_binary()),
        ("4.1 ASCII", msh41_ascii()),
        ("4.1 binary", msh41_binary()),
    ]
}

#[test]
fn synthetic_gmsh_flavours_read_to_the_expected_mesh() {
    // Expected from the element list above: vertices in node-tag order
    // (10, 20, 30, 40, 55 -> 0..4); the quad 10-20-55-30 split into two
    // triangles; point, line and tetrahedron skipped.
    let expect = Mesh {
        vertices: NODES.iter().map(|n| n.1).collect(),
        triangles: vec![
            [0, 2, 1],
            [0, 1, 3],
            [1, 2, 3],
            [0, 3, 2],
            [0, 1, 4],
            [0, 4, 2],
        ],
        group: vec![0, 0, 1, 1, 2, 2],
        group_names: vec!["bottom".into(), "surface 2".into(), "physical 6".into()],
    };
    for (name, bytes) in flavours() {
        let (m, notes) = parse_msh_with_notes(&bytes, Path::new("tet.msh"))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m, expect, "{name}");
        let all = notes.join("\n");
        for skipped in ["1 point elements", "1 line elements", "1 volume elements"] {
            assert!(all.contains(skipped), "{name}: {all}");
        }
    }
}

// ---- mutations ------------------------------------------------------------

#[derive(Debug, Clone)]
enum Mutation {
    /// Cut the input at a fraction of its length.
    Truncate(f64),
    /// XOR one byte.
    Flip(f64, u8),
    /// Insert a garbage line at a fraction of the length (snapped to the
    /// next line start).
    InsertLine(f64, usize),
    /// Replace the k-th decimal number token by a hostile value.
    ReplaceNumber(usize, usize),
    /// Overwrite 4 or 8 bytes with a huge or negative integer.
    Overwrite(f64, usize),
    /// Delete a range of bytes.
    Delete(f64, f64),
}

const GARBAGE: [&str; 10] = [
    "nan nan nan",
    "$Nodes",
    "$EndElements",
    "facet normal 0 0 1",
    "f 1 2 99999999999",
    "endsolid",
    "9999999999999999999 1 2 3",
    "\u{0}\u{1}\u{ff}garbage",
    "v 1e400 0 0",
    "2 1 2 -5 4",
];

const HOSTILE: [&str; 10] = [
    "nan",
    "inf",
    "-1",
    "0",
    "4294967295",
    "4294967296",
    "18446744073709551615",
    "-9223372036854775808",
    "1e309",
    "99999999999999999999999",
];

const HOSTILE_BYTES: [u64; 6] = [
    u64::MAX,
    u32::MAX as u64,
    i32::MAX as u64,
    0x8000_0000,
    1 << 40,
    0,
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0.0..1.0f64).prop_map(Mutation::Truncate),
        (0.0..1.0f64, 1..=255u8).prop_map(|(p, x)| Mutation::Flip(p, x)),
        (0.0..1.0f64, 0..GARBAGE.len()).prop_map(|(p, g)| Mutation::InsertLine(p, g)),
        (0..400usize, 0..HOSTILE.len()).prop_map(|(k, h)| Mutation::ReplaceNumber(k, h)),
        (0.0..1.0f64, 0..2 * HOSTILE_BYTES.len()).prop_map(|(p, h)| Mutation::Overwrite(p, h)),
        (0.0..1.0f64, 0.0..0.2f64).prop_map(|(p, l)| Mutation::Delete(p, l)),
    ]
}

fn at(len: usize, f: f64) -> usize {
    ((len as f64 * f) as usize).min(len)
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let len = bytes.len();
    match *m {
        Mutation::Truncate(f) => bytes.truncate(at(len, f)),
        Mutation::Flip(f, x) => {
            if len > 0 {
                let i = at(len - 1, f);
                bytes[i] ^= x;
            }
        }
        Mutation::InsertLine(f, g) => {
            let mut i = at(len, f);
            while i > 0 && i < len && bytes[i - 1] != b'\n' {
                i += 1;
            }
            let line = format!("{}\n", GARBAGE[g]);
            bytes.splice(i..i, line.into_bytes());
        }
        Mutation::ReplaceNumber(k, h) => {
            // Find the k-th maximal run of [0-9.eE+-] starting with a digit
            // or sign (modulo the number of runs).
            let mut runs = Vec::new();
            let mut i = 0;
            while i < len {
                if bytes[i].is_ascii_digit() || bytes[i] == b'-' {
                    let s = i;
                    while i < len && (bytes[i].is_ascii_digit() || b".eE+-".contains(&bytes[i])) {
                        i += 1;
                    }
                    runs.push((s, i));
                } else {
                    i += 1;
                }
            }
            if !runs.is_empty() {
                let (s, e) = runs[k % runs.len()];
                bytes.splice(s..e, HOSTILE[h].bytes());
            }
        }
        Mutation::Overwrite(f, h) => {
            let (v, w) = (HOSTILE_BYTES[h / 2], if h % 2 == 0 { 8 } else { 4 });
            if len >= w {
                let i = at(len - w, f);
                bytes[i..i + w].copy_from_slice(&v.to_le_bytes()[..w]);
            }
        }
        Mutation::Delete(f, l) => {
            let s = at(len, f);
            let e = (s + at(len, l)).min(len);
            bytes.drain(s..e);
        }
    }
}

/// A mesh a reader returns must be usable: indices in range, one group per
/// triangle, finite coordinates.
fn well_formed(m: &Mesh) -> bool {
    m.group.len() == m.triangles.len()
        && m.group.iter().all(|&g| (g as usize) < m.group_names.len())
        && m.triangles
            .iter()
            .all(|t| t.iter().all(|&v| (v as usize) < m.vertices.len()))
        && m.vertices.iter().all(|p| p.iter().all(|x| x.is_finite()))
}

type Parser = fn(&[u8], &Path) -> slosh_geom::Result<Mesh>;

fn check(seed: &[u8], muts: &[Mutation], parser: Parser, name: &str) -> Result<(), TestCaseError> {
    let mut bytes = seed.to_vec();
    for m in muts {
        apply(&mut bytes, m);
    }
    let path = Path::new(name);
    let t0 = Instant::now();
    // The format reader directly, and through extension + content dispatch.
    for r in [parser(&bytes, path), parse_mesh(&bytes, path)] {
        match r {
            Ok(m) => prop_assert!(well_formed(&m), "{muts:?}: malformed mesh"),
            Err(e) => {
                let s = e.to_string();
                prop_assert!(s.contains(name), "{muts:?}: error without file name: {s}");
            }
        }
    }
    // A hang guard, not a speed test: the seeds are a few KiB and parse in
    // microseconds; a loop over an unchecked declared count would take
    // minutes or exhaust memory.
    prop_assert!(t0.elapsed() < Duration::from_secs(10), "{muts:?}: too slow");
    Ok(())
}

fn seed(name: &str) -> Vec<u8> {
    std::fs::read(Path::new(MESHES).join(name)).unwrap()
}

/// 256 cases per format (a fraction of a second); set `PROPTEST_CASES` for
/// a deeper run.
fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(256);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn stl_survives_damage(which in 0..2usize, muts in prop::collection::vec(mutation(), 1..4)) {
        let s = [seed("trixi-cuboid.stl"), seed("sphinxsys-triangle_prism.stl")];
        check(&s[which], &muts, parse_stl, "damaged.stl")?;
    }

    #[test]
    fn obj_survives_damage(which in 0..2usize, muts in prop::collection::vec(mutation(), 1..4)) {
        let s = [seed("splishsplash-UnitBox.obj"), seed("splishsplash-BoxOpenedHole.obj")];
        check(&s[which], &muts, parse_obj, "damaged.obj")?;
    }

    #[test]
    fn msh_survives_damage(which in 0..4usize, muts in prop::collection::vec(mutation(), 1..4)) {
        let f = flavours();
        check(&f[which].1, &muts, parse_msh, "damaged.msh")?;
    }
}
