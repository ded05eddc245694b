//! `docs/scene.md` documents every key of the schema, every enum value, and
//! its full example is a valid scene equal to the asset it claims to be.

use slosh_case::scene::*;
use std::path::Path;

fn doc() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scene.md"))
        .unwrap()
}

/// Scenes that between them use every table, every tank shape and every
/// optional field (JSON writes absent options as null, so their keys show).
fn maximal_scenes() -> Vec<Scene> {
    let mut base = Scene::default_scene();
    base.motion.translation = Some(Translation {
        amplitude: [0.01, 0.0, 0.0],
        frequency: 1.0,
        start: 0.0,
        ramp_periods: 0.0,
        phase_deg: 0.0,
    });
    base.motion.table = Some(MotionTable {
        path: "m.csv".into(),
    });
    base.obstacles.push(Obstacle {
        name: Some("o".into()),
        min: [0.0; 3],
        max: [1.0; 3],
    });
    let baffles = vec![Baffle {
        position: 0.0,
        hole_radius: 0.0,
    }];
    let tanks = [
        Tank::Cylinder {
            radius: 1.0,
            length: 1.0,
            axis: Axis::Z,
            heads: Heads::Torispherical,
            crown_radius: Some(2.0),
            knuckle_radius: Some(0.2),
            baffles: baffles.clone(),
        },
        Tank::Box {
            size: [1.0; 3],
            baffles,
        },
        Tank::Sphere { radius: 1.0 },
        Tank::Mesh {
            path: "t.stl".into(),
            units: LengthUnit::Mm,
            transform: Transform::default(),
            orient: true,
            weld_tolerance: 1e-9,
        },
    ];
    tanks
        .into_iter()
        .map(|tank| Scene {
            tank,
            ..base.clone()
        })
        .collect()
}

fn keys(v: &serde_json::Value, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                out.push(k.clone());
                keys(x, out);
            }
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| keys(x, out)),
        _ => {}
    }
}

#[test]
fn every_key_is_documented() {
    let doc = doc();
    let mut all = Vec::new();
    for s in maximal_scenes() {
        keys(&serde_json::to_value(&s).unwrap(), &mut all);
    }
    all.sort();
    all.dedup();
    // Sanity: the walk saw keys from every level, including the tag.
    for k in [
        "shape",
        "crown_radius",
        "hole_radius",
        "rotate_deg",
        "phase_deg",
        "region_min",
        "max_neighbours",
    ] {
        assert!(all.iter().any(|a| a == k), "walk missed {k}");
    }
    let missing: Vec<&String> = all
        .iter()
        .filter(|k| !doc.contains(&format!("`{k}`")))
        .collect();
    assert!(missing.is_empty(), "docs/scene.md lacks {missing:?}");
}

#[test]
fn every_enum_value_is_documented() {
    let doc = doc();
    let mut values: Vec<serde_json::Value> = Vec::new();
    values.extend([Axis::X, Axis::Z].map(|v| serde_json::to_value(v).unwrap()));
    values.extend(
        [
            Heads::Flat,
            Heads::Hemispherical,
            Heads::Ellipsoidal,
            Heads::Torispherical,
        ]
        .map(|v| serde_json::to_value(v).unwrap()),
    );
    values.extend(
        [
            LengthUnit::M,
            LengthUnit::Cm,
            LengthUnit::Mm,
            LengthUnit::In,
        ]
        .map(|v| serde_json::to_value(v).unwrap()),
    );
    values.extend(
        [
            Diffusion::Full,
            Diffusion::Simple,
            Diffusion::Hydrostatic,
            Diffusion::None,
        ]
        .map(|v| serde_json::to_value(v).unwrap()),
    );
    values.extend([WallSlip::FreeSlip, WallSlip::NoSlip].map(|v| serde_json::to_value(v).unwrap()));
    values
        .extend([Switch::Auto, Switch::On, Switch::Off].map(|v| serde_json::to_value(v).unwrap()));
    for s in maximal_scenes() {
        values.push(serde_json::to_value(&s.tank).unwrap()["shape"].clone());
    }
    for field in slosh_case::scene::SNAPSHOT_FIELDS {
        assert!(
            doc.contains(&format!("`{field}`")),
            "snapshot field {field}"
        );
    }
    for v in values {
        let s = v.as_str().unwrap();
        assert!(
            doc.contains(&format!("`\"{s}\"`")) || doc.contains(&format!("\"{s}\"")),
            "{s}"
        );
    }
}

#[test]
fn full_example_is_the_grotle_asset() {
    let doc = doc();
    let start = doc.find("```toml\n").unwrap() + 8;
    let end = start + doc[start..].find("```").unwrap();
    let example = Scene::from_toml_str(&doc[start..end], Path::new("docs/scene.md")).unwrap();
    example.validate().unwrap();
    let asset = Scene::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/grotle-f057.toml"),
    )
    .unwrap();
    assert_eq!(example, asset);
}
