//! Damaged or random input gives errors, never panics, and never gives back
//! data that differs from what was written without an error.

use proptest::prelude::*;
use slosh_case::npz::{NpzReader, NpzWriter};
use slosh_case::Scene;
use std::path::Path;

fn archive(a: &[f32], b: &[u32]) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.npz");
    let mut w = NpzWriter::create(&p).unwrap();
    w.add_f32("a", &[a.len()], a).unwrap();
    w.add_u32("b", &[b.len()], b).unwrap();
    w.add_json("meta.json", &serde_json::json!({"n": a.len()}))
        .unwrap();
    w.finish().unwrap();
    std::fs::read(&p).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn npz_round_trips(a in prop::collection::vec(-1e30f32..1e30, 0..200),
                       b in prop::collection::vec(any::<u32>(), 0..200)) {
        let r = NpzReader::from_bytes(archive(&a, &b), Path::new("x.npz")).unwrap();
        prop_assert_eq!(r.read_1d::<f32>("a", Some(a.len())).unwrap(), a);
        prop_assert_eq!(r.read_1d::<u32>("b", Some(b.len())).unwrap(), b);
    }

    #[test]
    fn corrupted_npz_never_panics_nor_lies(a in prop::collection::vec(-1e3f32..1e3, 1..50),
                                           pos in any::<prop::sample::Index>(),
                                           mask in 1u8..=255,
                                           cut in any::<prop::sample::Index>()) {
        let b: Vec<u32> = (0..a.len() as u32).collect();
        let good = archive(&a, &b);
        let mut flipped = good.clone();
        flipped[pos.index(good.len())] ^= mask;
        let truncated = good[..cut.index(good.len())].to_vec();
        for bytes in [flipped, truncated] {
            if let Ok(r) = NpzReader::from_bytes(bytes, Path::new("x.npz")) {
                // Whatever reads without error is what was written: the CRC
                // (or a header check) catches every single-byte change.
                if let Ok(v) = r.read_1d::<f32>("a", None) { prop_assert_eq!(&v, &a); }
                if let Ok(v) = r.read_1d::<u32>("b", None) { prop_assert_eq!(&v, &b); }
                let _ = r.read_json("meta.json");
            }
        }
    }

    #[test]
    fn random_scene_text_never_panics(text in "[\\[\\]a-z_=\"'.,{}0-9 \\n#-]{0,200}") {
        let _ = Scene::from_toml_str(&text, Path::new("s.toml"));
    }

    #[test]
    fn damaged_asset_never_panics(pos in any::<prop::sample::Index>(), c in any::<char>()) {
        let text = include_str!("../../../assets/spheric-dambreak.toml");
        let mut chars: Vec<char> = text.chars().collect();
        let i = pos.index(chars.len());
        chars[i] = c;
        let damaged: String = chars.into_iter().collect();
        if let Ok(s) = Scene::from_toml_str(&damaged, Path::new("s.toml")) {
            let _ = s.validate();
            let _ = s.to_toml_string();
        }
    }
}
