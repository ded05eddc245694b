//! The hand-written STL and OBJ readers against the `stl_io` and `tobj`
//! crates as independent oracles, on every shared file they can read.
//!
//! Our readers keep f64 coordinates, several ASCII solids, line numbers and
//! no welding, which those crates do not; where both read a file, triangle
//! count and corner coordinates must agree (to f32 precision for `tobj`,
//! which stores f32; exactly for binary STL, whose data is f32).

use slosh_geom::io::{read_obj, read_stl};
use std::path::{Path, PathBuf};

fn shared_files(ext: &str) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for dir in ["meshes", "gmsh"] {
        let d = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/data")
            .join(dir);
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.extension().and_then(|x| x.to_str()) == Some(ext) {
                v.push(p);
            }
        }
    }
    v.sort();
    v
}

#[test]
fn stl_matches_stl_io() {
    let mut compared = 0;
    for p in shared_files("stl") {
        let mut f = std::fs::File::open(&p).unwrap();
        let oracle = stl_io::read_stl(&mut f).unwrap();
        let ours = read_stl(&p).unwrap();
        if ours.len() != oracle.faces.len() {
            // stl_io stops after the first `solid` block; ours keeps every
            // block as a group. Then its faces must be our first group's.
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            let solids = text
                .lines()
                .filter(|l| l.trim_start().starts_with("endsolid"))
                .count();
            assert!(
                solids > 1,
                "{}: {} vs {} faces",
                p.display(),
                ours.len(),
                oracle.faces.len()
            );
            let first = ours.group.iter().filter(|&&g| g == 0).count();
            assert_eq!(first, oracle.faces.len(), "{}", p.display());
        }
        for (t, face) in oracle.faces.iter().enumerate() {
            let c = ours.corners(t);
            for (k, (ck, &vi)) in c.iter().zip(&face.vertices).enumerate() {
                let v = oracle.vertices[vi];
                for (d, &a) in ck.iter().enumerate() {
                    // Both parse the same decimal or f32 text; ours keeps f64,
                    // so compare at f32 resolution of the coordinate.
                    let b = v[d] as f64;
                    assert!(
                        (a - b).abs() <= 1e-6 * a.abs().max(1.0),
                        "{} triangle {t} corner {k}: {a} vs {b}",
                        p.display()
                    );
                }
            }
        }
        compared += 1;
    }
    assert!(compared >= 8, "only {compared} STL files compared");
}

#[test]
fn obj_matches_tobj() {
    let mut compared = 0;
    for p in shared_files("obj") {
        let opts = tobj::LoadOptions {
            triangulate: true,
            single_index: false,
            ..Default::default()
        };
        let (models, _) = tobj::load_obj(&p, &opts).unwrap();
        let ours = read_obj(&p).unwrap();
        let n: usize = models.iter().map(|m| m.mesh.indices.len() / 3).sum();
        assert_eq!(ours.len(), n, "{}", p.display());
        // Triangles come in file order in both; compare corner coordinates.
        let mut t = 0;
        for m in &models {
            for tri in m.mesh.indices.chunks_exact(3) {
                let c = ours.corners(t);
                for (k, (ck, &i)) in c.iter().zip(tri).enumerate() {
                    let i = i as usize;
                    for (d, &a) in ck.iter().enumerate() {
                        let b = m.mesh.positions[3 * i + d] as f64;
                        assert!(
                            (a - b).abs() <= 1e-6 * a.abs().max(1.0),
                            "{} triangle {t} corner {k}: {a} vs {b}",
                            p.display()
                        );
                    }
                }
                t += 1;
            }
        }
        compared += 1;
    }
    assert_eq!(compared, 5);
}
