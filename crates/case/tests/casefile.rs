//! Case file round trips, damaged case files, and the numpy-only check
//! script `tests/python/check_case.py`.

use slosh_case::npz::{NpzError, NpzReader, NpzWriter};
use slosh_case::{BoundaryArrays, Case, CaseError, CaseMeta, FluidArrays, Scene};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A unit box `[-0.5, 0.5]^3` filled to z = 0 with a 10 x 10 x 5 lattice
/// (dr = 0.1), so the lattice volume equals the liquid volume 0.5 m^3, and
/// each face split into 2 x 2 elements with normals out of the fluid.
fn synthetic() -> Case {
    let dr = 0.1f64;
    let rho0 = 1000.0f64;
    let c0 = 20.0f64;
    let g = 9.81f64;
    let mut fluid = FluidArrays::default();
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..5 {
                let p = [
                    -0.45 + 0.1 * i as f64,
                    -0.45 + 0.1 * j as f64,
                    -0.45 + 0.1 * k as f64,
                ];
                fluid.position.push(p.map(|x| x as f32));
                // Hydrostatic density for p = rho0 g (0 - z).
                let rho = rho0 + rho0 * g * (-p[2]) / (c0 * c0);
                fluid.density.push(rho as f32);
                // Same volume per particle, mass from the reference density.
                fluid.mass.push((rho0 * dr.powi(3)) as f32);
            }
        }
    }
    let mut b = BoundaryArrays::default();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for a in [-0.25f32, 0.25] {
                for c in [-0.25f32, 0.25] {
                    let mut centroid = [0.0f32; 3];
                    centroid[axis] = 0.5 * sign;
                    centroid[u] = a;
                    centroid[v] = c;
                    let mut normal = [0.0f32; 3];
                    normal[axis] = sign;
                    let mut tangent = [0.0f32; 3];
                    tangent[u] = 1.0;
                    b.centroid.push(centroid);
                    b.normal.push(normal);
                    b.tangent.push(tangent);
                    b.area.push(0.25);
                    b.group.push(u32::from(axis == 2 && sign > 0.0));
                }
            }
        }
    }
    let n = fluid.position.len();
    let nb = b.area.len();
    let mut scene = Scene::default_scene();
    scene.tank = slosh_case::scene::Tank::Box {
        size: [1.0, 1.0, 1.0],
        baffles: vec![],
    };
    let mut input_hashes = BTreeMap::new();
    input_hashes.insert("scene.toml".into(), "00".repeat(32));
    Case {
        meta: CaseMeta {
            format: slosh_case::casefile::FORMAT_NAME.into(),
            version: slosh_case::casefile::FORMAT_VERSION,
            units: "SI".into(),
            tool_version: env!("CARGO_PKG_VERSION").into(),
            scene,
            input_hashes,
            n_fluid: n,
            n_boundary: nb,
            dr,
            h: 2.0 * dr,
            c0,
            rho0,
            fill_level: 0.0,
            fill_fraction: 0.5,
            liquid_volume: 0.5,
            lattice_volume: n as f64 * dr.powi(3),
            tank_volume: 1.0,
            tank_min: [-0.5; 3],
            tank_max: [0.5; 3],
            group_names: vec!["walls".into(), "lid".into()],
        },
        fluid,
        boundary: b,
    }
}

#[test]
fn round_trip_with_and_without_velocity() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("case.npz");
    let mut case = synthetic();
    case.write(&p).unwrap();
    let r = NpzReader::open(&p).unwrap();
    assert!(!r.has_array("fluid_velocity"));
    assert_eq!(r.arrays().len(), 8);
    assert_eq!(Case::read(&p).unwrap(), case);
    assert_eq!(Case::read_meta(&p).unwrap(), case.meta);

    case.fluid.velocity = (0..case.meta.n_fluid)
        .map(|i| [i as f32 * 1e-3, -0.5, 0.25])
        .collect();
    case.write(&p).unwrap();
    assert!(NpzReader::open(&p).unwrap().has_array("fluid_velocity"));
    assert_eq!(Case::read(&p).unwrap(), case);
}

#[test]
fn meta_floats_round_trip_exactly() {
    // Values a seed produced whose JSON text the default serde_json parser
    // reads back 1 ulp off (13.102480681153477, 0.011666666666666664).
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("case.npz");
    let mut case = synthetic();
    case.meta.c0 = 13.102480681153475;
    case.meta.scene.fluid.sound_speed = Some(13.102480681153475);
    case.meta.scene.resolution.dr = Some(0.011666666666666665);
    case.meta.scene.resolution.particles_across_depth = None;
    case.write(&p).unwrap();
    let back = Case::read(&p).unwrap();
    assert_eq!(back.meta.c0.to_bits(), case.meta.c0.to_bits());
    assert_eq!(back.meta, case.meta);
}

#[test]
fn write_refuses_an_invalid_case_and_keeps_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("case.npz");
    let case = synthetic();
    case.write(&p).unwrap();
    let before = std::fs::read(&p).unwrap();
    let mut bad = case.clone();
    bad.fluid.mass[3] = -1.0;
    let e = bad.write(&p).unwrap_err();
    assert!(e.to_string().contains("fluid_mass[3]"), "{e}");
    let mut bad = case.clone();
    bad.fluid.density.pop();
    let e = bad.write(&p).unwrap_err();
    assert!(
        e.to_string()
            .contains("fluid_density: has 499 rows, meta.json n_fluid = 500"),
        "{e}"
    );
    assert_eq!(std::fs::read(&p).unwrap(), before);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

/// Copy `src` to `dst` leaving out member `skip` and adding what `add` writes.
fn mutate(src: &Path, dst: &Path, skip: &str, add: impl FnOnce(&mut NpzWriter)) {
    let r = NpzReader::open(src).unwrap();
    let mut w = NpzWriter::create(dst).unwrap();
    for m in r.members() {
        if m != skip {
            w.add_bytes(m, r.read_bytes(m).unwrap()).unwrap();
        }
    }
    add(&mut w);
    w.finish().unwrap();
}

fn flat(v: &[[f32; 3]]) -> Vec<f32> {
    v.iter().flatten().copied().collect()
}

#[test]
fn every_validation_error_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.npz");
    let case = synthetic();
    case.write(&good).unwrap();
    let n = case.meta.n_fluid;
    let nb = case.meta.n_boundary;
    let bad = dir.path().join("bad.npz");
    let meta = serde_json::to_value(&case.meta).unwrap();

    let invalid = |expect_array: &str, expect_index: Option<usize>| match Case::read(&bad) {
        Err(CaseError::Invalid { array, index, .. }) => {
            assert_eq!((array.as_str(), index), (expect_array, expect_index))
        }
        other => panic!("{expect_array}: expected Invalid, got {other:?}"),
    };
    let with_meta = |m: serde_json::Value| {
        mutate(&good, &bad, "meta.json", |w| {
            w.add_json("meta.json", &m).unwrap()
        });
    };

    let mut m = meta.clone();
    m["format"] = "something-else".into();
    with_meta(m);
    assert!(matches!(Case::read(&bad), Err(CaseError::Format { .. })));

    let mut m = meta.clone();
    m["version"] = 2.into();
    with_meta(m);
    let e = Case::read(&bad).unwrap_err();
    assert!(matches!(e, CaseError::Version { found: 2, .. }), "{e}");
    assert!(e.to_string().contains("version 2 is not supported"), "{e}");

    let mut m = meta.clone();
    m.as_object_mut().unwrap().remove("rho0");
    with_meta(m);
    let e = Case::read(&bad).unwrap_err();
    assert!(
        matches!(e, CaseError::Meta { .. }) && e.to_string().contains("rho0"),
        "{e}"
    );

    let mut m = meta.clone();
    m["n_fluid"] = (n + 1).into();
    with_meta(m);
    let e = Case::read(&bad).unwrap_err();
    assert!(
        matches!(&e, CaseError::Npz(NpzError::Shape { member, .. }) if member == "fluid_position.npy"),
        "{e}"
    );

    let mut m = meta.clone();
    m["dr"] = 0.0.into();
    with_meta(m);
    invalid("meta.json dr", None);

    let mut m = meta.clone();
    m["group_names"] = serde_json::json!(["walls"]);
    with_meta(m);
    // Element 20 is the first on the lid (axis z, + side), group 1.
    invalid("boundary_group", Some(20));

    let mut mass = case.fluid.mass.clone();
    mass[7] = 0.0;
    mutate(&good, &bad, "fluid_mass.npy", |w| {
        w.add_f32("fluid_mass", &[n], &mass).unwrap()
    });
    invalid("fluid_mass", Some(7));

    mutate(&good, &bad, "fluid_mass.npy", |w| {
        w.add_f32("fluid_mass", &[n - 1], &mass[1..]).unwrap()
    });
    let e = Case::read(&bad).unwrap_err();
    assert!(e.to_string().contains(&format!("expected ({n},)")), "{e}");

    let mut rho = case.fluid.density.clone();
    rho[0] = -3.0;
    mutate(&good, &bad, "fluid_density.npy", |w| {
        w.add_f32("fluid_density", &[n], &rho).unwrap()
    });
    invalid("fluid_density", Some(0));

    let mut pos = flat(&case.fluid.position);
    pos[3 * 11 + 1] = f32::NAN;
    mutate(&good, &bad, "fluid_position.npy", |w| {
        w.add_f32("fluid_position", &[n, 3], &pos).unwrap()
    });
    invalid("fluid_position", Some(11));

    let pos64: Vec<f64> = flat(&case.fluid.position)
        .iter()
        .map(|&x| x as f64)
        .collect();
    mutate(&good, &bad, "fluid_position.npy", |w| {
        w.add_f64("fluid_position", &[n, 3], &pos64).unwrap()
    });
    let e = Case::read(&bad).unwrap_err();
    assert!(matches!(e, CaseError::Npz(NpzError::Dtype { .. })), "{e}");

    mutate(&good, &bad, "", |w| {
        w.add_f32("fluid_velocity", &[n, 2], &vec![0.0; 2 * n])
            .unwrap()
    });
    let e = Case::read(&bad).unwrap_err();
    assert!(
        matches!(&e, CaseError::Npz(NpzError::Shape { member, .. }) if member == "fluid_velocity.npy"),
        "{e}"
    );

    mutate(&good, &bad, "", |w| {
        let mut v = vec![0.0f32; 3 * n];
        v[3 * 5] = f32::INFINITY;
        w.add_f32("fluid_velocity", &[n, 3], &v).unwrap()
    });
    invalid("fluid_velocity", Some(5));

    let mut normal = flat(&case.boundary.normal);
    normal[3 * 4] *= 1.002; // |n| off by 2e-3 > 1e-3
    mutate(&good, &bad, "boundary_normal.npy", |w| {
        w.add_f32("boundary_normal", &[nb, 3], &normal).unwrap()
    });
    invalid("boundary_normal", Some(4));

    let mut normal = flat(&case.boundary.normal);
    normal[3 * 4] *= 1.0005; // within tolerance
    mutate(&good, &bad, "boundary_normal.npy", |w| {
        w.add_f32("boundary_normal", &[nb, 3], &normal).unwrap()
    });
    Case::read(&bad).unwrap();

    // Element 0 has normal -x: a tangent along x is not perpendicular.
    let mut tangent = flat(&case.boundary.tangent);
    tangent[0..3].copy_from_slice(&[1.0, 0.0, 0.0]);
    mutate(&good, &bad, "boundary_tangent.npy", |w| {
        w.add_f32("boundary_tangent", &[nb, 3], &tangent).unwrap()
    });
    invalid("boundary_tangent", Some(0));

    let mut area = case.boundary.area.clone();
    area[9] = 0.0;
    mutate(&good, &bad, "boundary_area.npy", |w| {
        w.add_f32("boundary_area", &[nb], &area).unwrap()
    });
    invalid("boundary_area", Some(9));

    let mut group = case.boundary.group.clone();
    group[2] = 2;
    mutate(&good, &bad, "boundary_group.npy", |w| {
        w.add_u32("boundary_group", &[nb], &group).unwrap()
    });
    invalid("boundary_group", Some(2));

    mutate(&good, &bad, "boundary_area.npy", |_| {});
    let e = Case::read(&bad).unwrap_err();
    assert!(
        matches!(&e, CaseError::Npz(NpzError::Missing { member, .. }) if member == "boundary_area.npy"),
        "{e}"
    );

    // A flipped byte in the middle of the file is caught by the CRC.
    let mut bytes = std::fs::read(&good).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 1;
    std::fs::write(&bad, bytes).unwrap();
    let e = Case::read(&bad).unwrap_err();
    assert!(matches!(e, CaseError::Npz(NpzError::Crc { .. })), "{e}");
}

fn venv_python() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python");
    p.exists().then_some(p)
}

fn check_case(path: &Path) -> std::process::Output {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/python/check_case.py");
    std::process::Command::new(venv_python().unwrap())
        .arg(script)
        .arg(path)
        .output()
        .unwrap()
}

#[test]
fn python_check_accepts_a_good_case_and_rejects_a_bad_one() {
    if venv_python().is_none() {
        eprintln!("note: .venv/bin/python not found, check_case.py not run");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("case.npz");
    let mut case = synthetic();
    case.write(&p).unwrap();
    let out = check_case(&p);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("500 fluid") && stdout.contains("24 boundary"),
        "{stdout}"
    );

    // 0.2 % too much mass: beyond the 1e-3 tolerance of the script.
    for m in &mut case.fluid.mass {
        *m *= 1.002;
    }
    case.write(&p).unwrap();
    let out = check_case(&p);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("mass"),
        "{out:?}"
    );
}
