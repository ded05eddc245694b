//! Property-based mutation tests of the three inputs a user hands slosh
//! besides meshes: the scene (TOML), the motion table (CSV) and the case
//! file (NPZ). Real inputs (the project's scenes, a motion table, a small
//! case) are damaged the ways files get damaged: lines cut, doubled,
//! swapped or deleted, values replaced by garbage, bytes flipped, the file
//! truncated, members rewritten. Every mutant must either read (and then
//! behave as a good input does) or give a typed error that names the file
//! and the place: line and column, line, key, member or array. None may
//! panic.

use proptest::prelude::*;
use slosh_case::npz::{NpzError, NpzReader, NpzWriter};
use slosh_case::scene::MotionTable;
use slosh_case::{BoundaryArrays, Case, CaseError, CaseMeta, FluidArrays, Scene, SceneError};
use std::collections::BTreeMap;
use std::path::Path;

// ---- mutations of text ----------------------------------------------------

/// Values a damaged or mistyped file may hold where a value belongs.
const GARBAGE: [&str; 16] = [
    "nan",
    "inf",
    "-inf",
    "1e400",
    "-1",
    "0",
    "99999999999999999999",
    "\"\"",
    "[]",
    "[1, 2",
    "{",
    "x",
    "true",
    "\"a\\q\"",
    "1.2.3",
    "",
];

/// Lines a damaged file may gain.
const LINES: [&str; 10] = [
    "[fill",
    "= 3",
    "level =",
    "[[probes]]",
    "[tank]",
    "unknown_key = 1",
    "t,roll_deg",
    "1,2,3,4,5,6,7,8",
    "\u{feff}# bom",
    "\"unterminated",
];

/// One mutation of a line-based text.
#[derive(Debug, Clone)]
enum Mutation {
    /// Cut the text at a byte (on a char boundary).
    Truncate(prop::sample::Index),
    /// Delete a line.
    Delete(prop::sample::Index),
    /// Write a line twice.
    Duplicate(prop::sample::Index),
    /// Swap two lines.
    Swap(prop::sample::Index, prop::sample::Index),
    /// Insert a line of [`LINES`] before a line.
    Insert(prop::sample::Index, usize),
    /// Replace the `k`-th number-like token of a line by a [`GARBAGE`] value.
    Value(prop::sample::Index, usize),
    /// Replace a character by another.
    Char(prop::sample::Index, char),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    use prop::sample::Index;
    prop_oneof![
        any::<Index>().prop_map(Mutation::Truncate),
        any::<Index>().prop_map(Mutation::Delete),
        any::<Index>().prop_map(Mutation::Duplicate),
        (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::Swap(a, b)),
        (any::<Index>(), 0..LINES.len()).prop_map(|(a, k)| Mutation::Insert(a, k)),
        (any::<Index>(), 0..GARBAGE.len()).prop_map(|(a, k)| Mutation::Value(a, k)),
        (any::<Index>(), any::<char>()).prop_map(|(a, c)| Mutation::Char(a, c)),
    ]
}

/// Replace the first number-like token (digits, sign, point, exponent) of
/// `line` by `by`; the line unchanged when it has none.
fn replace_number(line: &str, by: &str) -> String {
    let b = line.as_bytes();
    let Some(start) = b.iter().position(|c| c.is_ascii_digit()) else {
        return line.to_string();
    };
    let start = if start > 0 && b[start - 1] == b'-' {
        start - 1
    } else {
        start
    };
    let end = start
        + line[start..]
            .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
            .unwrap_or(line.len() - start);
    format!("{}{by}{}", &line[..start], &line[end..])
}

fn apply(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    if lines.is_empty() {
        return text.to_string();
    }
    let n = lines.len();
    match m {
        Mutation::Truncate(i) => {
            let mut k = i.index(text.len() + 1);
            while !text.is_char_boundary(k) {
                k -= 1;
            }
            return text[..k].to_string();
        }
        Mutation::Delete(i) => {
            lines.remove(i.index(n));
        }
        Mutation::Duplicate(i) => {
            let k = i.index(n);
            lines.insert(k, lines[k].clone());
        }
        Mutation::Swap(a, b) => lines.swap(a.index(n), b.index(n)),
        Mutation::Insert(i, k) => lines.insert(i.index(n + 1), LINES[*k].to_string()),
        Mutation::Value(i, k) => {
            let j = i.index(n);
            lines[j] = replace_number(&lines[j], GARBAGE[*k]);
        }
        Mutation::Char(i, c) => {
            let mut chars: Vec<char> = text.chars().collect();
            let k = i.index(chars.len());
            chars[k] = *c;
            return chars.into_iter().collect();
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out
}

// ---- scenes -----------------------------------------------------------------

const SCENES: [(&str, &str); 7] = [
    ("default.toml", include_str!("../../../assets/default.toml")),
    (
        "grotle-f057.toml",
        include_str!("../../../assets/grotle-f057.toml"),
    ),
    (
        "grotle-f029.toml",
        include_str!("../../../assets/grotle-f029.toml"),
    ),
    (
        "grotle-lh2-f057.toml",
        include_str!("../../../assets/grotle-lh2-f057.toml"),
    ),
    (
        "rectangular-tank.toml",
        include_str!("../../../assets/rectangular-tank.toml"),
    ),
    (
        "spheric-dambreak.toml",
        include_str!("../../../assets/spheric-dambreak.toml"),
    ),
    ("probes.toml", PROBES_SCENE),
];

/// A scene with the array-of-tables sections and a motion table.
const PROBES_SCENE: &str = r#"
name = "probes"
[tank]
shape = "box"
size = [0.4, 0.1, 0.3]
[fill]
level = -0.05
[resolution]
dr = 0.02
[motion.table]
path = "motion.csv"
[output]
timeseries_interval = 0.01
[[probes]]
name = "left"
kind = "height"
point = [-0.15, 0.0, -0.15]
[[probes]]
name = "wall"
kind = "pressure"
point = [0.2, 0.0, -0.1]
radius = 0.02
[[obstacles]]
min = [-0.05, -0.05, -0.15]
max = [0.05, 0.05, -0.1]
"#;

/// The scene's top-level keys: the first part of every dotted field name.
const SECTIONS: [&str; 12] = [
    "name",
    "tank",
    "fill",
    "resolution",
    "fluid",
    "physics",
    "motion",
    "output",
    "time",
    "guards",
    "obstacles",
    "probes",
];

/// The error of a mutated scene names the file and the place.
fn check_scene_error(e: &SceneError, origin: &str, text: &str) -> Result<(), TestCaseError> {
    let msg = e.to_string();
    match e {
        SceneError::Syntax {
            origin: o,
            line,
            column,
            message,
        } => {
            prop_assert_eq!(o.as_str(), origin);
            let n_lines = text.lines().count().max(1);
            // A missing key is reported at the end of the text: one line on.
            prop_assert!(
                *line >= 1 && *line <= n_lines + 1,
                "line {} of {}",
                line,
                n_lines
            );
            prop_assert!(*column >= 1);
            prop_assert!(!message.is_empty());
            let head = format!("{origin}:{line}:{column}: ");
            prop_assert!(msg.starts_with(&head), "{}", msg);
        }
        SceneError::Invalid { field, message } => {
            let top = field.split(['.', '[']).next().unwrap_or("");
            prop_assert!(SECTIONS.contains(&top), "field {:?}: {}", field, msg);
            prop_assert!(!message.is_empty());
            prop_assert!(msg.starts_with(field.as_str()));
        }
        // A file the scene names (a mesh, a motion table) that is absent.
        SceneError::Io { path, .. } | SceneError::Table { path, .. } => {
            prop_assert!(msg.starts_with(&path.display().to_string()), "{}", msg);
        }
        SceneError::Serialize(_) => {
            prop_assert!(false, "a parsed scene failed to serialise: {}", msg)
        }
    }
    prop_assert!(!msg.contains('\n'), "a multi-line error: {}", msg);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn mutated_scenes_read_or_name_the_place(which in 0..SCENES.len(),
                                             ms in prop::collection::vec(mutation(), 1..4)) {
        let (name, good) = SCENES[which];
        let mut text = good.to_string();
        for m in &ms {
            text = apply(&text, m);
        }
        match Scene::from_toml_str(&text, Path::new(name)) {
            Err(e) => {
                prop_assert!(matches!(e, SceneError::Syntax { .. }), "{}", e);
                check_scene_error(&e, name, &text)?;
            }
            Ok(scene) => match scene.validate() {
                Err(e) => check_scene_error(&e, name, &text)?,
                Ok(()) => {
                    // A valid mutant behaves as a scene: it is written and
                    // read back unchanged.
                    let out = scene.to_toml_string().unwrap();
                    let back = Scene::from_toml_str(&out, Path::new("back.toml")).unwrap();
                    prop_assert_eq!(back, scene);
                }
            },
        }
    }
}

// ---- motion tables ------------------------------------------------------------

/// A pitch-and-heave table: header, comment, 12 rows.
fn table_text() -> String {
    let mut s = String::from("# pitch and heave\nt, roll_deg, pitch_deg, yaw_deg, x, y, z\n");
    for k in 0..12 {
        let t = 0.05 * k as f64;
        let a = (2.0 * std::f64::consts::PI * t).sin();
        s.push_str(&format!("{t},0,{},0,0,0,{}\n", 2.0 * a, 0.01 * a));
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]

    #[test]
    fn mutated_motion_tables_read_or_name_the_line(ms in prop::collection::vec(mutation(), 1..4)) {
        let mut text = table_text();
        for m in &ms {
            text = apply(&text, m);
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("motion.csv");
        std::fs::write(&path, &text).unwrap();
        match MotionTable::load(&path) {
            Ok(d) => {
                // What reads is a usable table.
                prop_assert!(d.len() >= 2);
                prop_assert!(d.t.windows(2).all(|w| w[1] > w[0]));
                for col in [&d.t, &d.roll_deg, &d.pitch_deg, &d.yaw_deg, &d.x, &d.y, &d.z] {
                    prop_assert_eq!(col.len(), d.len());
                    prop_assert!(col.iter().all(|v| v.is_finite()));
                }
            }
            Err(e) => {
                let msg = e.to_string();
                let SceneError::Table { path: p, line, message } = &e else {
                    return Err(TestCaseError::fail(format!("not a table error: {msg}")));
                };
                prop_assert_eq!(p, &path);
                // Line 0: the file as a whole (empty, too few rows).
                prop_assert!(*line <= text.lines().count(), "line {} of {}", line, text.lines().count());
                prop_assert!(!message.is_empty());
                let head = format!("{}:{line}: ", path.display());
                prop_assert!(msg.starts_with(&head), "{}", msg);
                if *line > 0 {
                    // The line named is one that is not a good data row.
                    let l = text.lines().nth(line - 1).unwrap();
                    prop_assert!(!l.trim().is_empty() && !l.trim().starts_with('#'), "{:?}", l);
                }
            }
        }
    }
}

// ---- case files ----------------------------------------------------------------

/// A tiny valid case: 2 x 2 x 1 particles in a unit box, one element a face.
fn small_case() -> Case {
    let dr = 0.5f64;
    let mut fluid = FluidArrays::default();
    for i in 0..2 {
        for j in 0..2 {
            fluid
                .position
                .push([-0.25 + 0.5 * i as f32, -0.25 + 0.5 * j as f32, -0.25]);
            fluid.density.push(1000.0);
            fluid.mass.push(125.0);
        }
    }
    let mut b = BoundaryArrays::default();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut c = [0.0f32; 3];
            c[axis] = 0.5 * sign;
            let mut nrm = [0.0f32; 3];
            nrm[axis] = sign;
            let mut t = [0.0f32; 3];
            t[(axis + 1) % 3] = 1.0;
            b.centroid.push(c);
            b.normal.push(nrm);
            b.tangent.push(t);
            b.area.push(1.0);
            b.group.push(0);
        }
    }
    let mut scene = Scene::default_scene();
    scene.tank = slosh_case::scene::Tank::Box {
        size: [1.0; 3],
        baffles: vec![],
    };
    Case {
        meta: CaseMeta {
            format: slosh_case::casefile::FORMAT_NAME.into(),
            version: slosh_case::casefile::FORMAT_VERSION,
            units: "SI".into(),
            tool_version: "test".into(),
            scene,
            input_hashes: BTreeMap::new(),
            n_fluid: 4,
            n_boundary: 6,
            dr,
            h: 2.0 * dr,
            c0: 20.0,
            rho0: 1000.0,
            fill_level: 0.0,
            fill_fraction: 0.5,
            liquid_volume: 0.5,
            lattice_volume: 0.5,
            tank_volume: 1.0,
            tank_min: [-0.5; 3],
            tank_max: [0.5; 3],
            group_names: vec!["walls".into()],
        },
        fluid,
        boundary: b,
    }
}

/// The error of a damaged case file names the file and the place: the
/// member, the array (and element), `meta.json`, or the zip record.
fn check_case_error(e: &CaseError, path: &Path) -> Result<(), TestCaseError> {
    let msg = e.to_string();
    let file = path.display().to_string();
    prop_assert!(msg.starts_with(&format!("{file}: ")), "{}", msg);
    prop_assert!(!msg.contains('\n'), "a multi-line error: {}", msg);
    let place = match e {
        CaseError::Npz(n) => match n {
            NpzError::Corrupt { message, .. } => {
                // Where in the container: a record, an entry, a byte offset.
                [
                    "record",
                    "directory",
                    "entry",
                    "byte",
                    "zip",
                    "header",
                    "bytes",
                ]
                .iter()
                .any(|w| message.contains(w))
            }
            NpzError::Io { .. } => false,
            NpzError::Missing { member, .. }
            | NpzError::Truncated { member, .. }
            | NpzError::Crc { member, .. }
            | NpzError::Unsupported { member, .. }
            | NpzError::Npy { member, .. }
            | NpzError::Dtype { member, .. }
            | NpzError::Shape { member, .. } => !member.is_empty() && msg.contains(member.as_str()),
            _ => msg.contains("member"),
        },
        CaseError::Format { .. } | CaseError::Version { .. } | CaseError::Meta { .. } => {
            msg.contains("meta.json") || msg.contains("version")
        }
        CaseError::Invalid { array, .. } => !array.is_empty() && msg.contains(array.as_str()),
        #[allow(unreachable_patterns)]
        _ => true,
    };
    prop_assert!(place, "no place in: {}", msg);
    Ok(())
}

/// Damage to the bytes of a case file.
#[derive(Debug, Clone)]
enum Damage {
    Flip(prop::sample::Index, u8),
    Truncate(prop::sample::Index),
    Insert(prop::sample::Index, Vec<u8>),
}

/// Content a member can be rewritten with (the container stays valid, so
/// the checks behind the CRC are reached).
#[derive(Debug, Clone)]
enum Rewrite {
    /// A float of an array set to a value.
    Float(prop::sample::Index, prop::sample::Index, f32),
    /// `meta.json` text with a mutation applied.
    Meta(Mutation),
    /// A member left out.
    Drop(prop::sample::Index),
}

fn damage() -> impl Strategy<Value = Damage> {
    use prop::sample::Index;
    prop_oneof![
        (any::<Index>(), 1u8..=255).prop_map(|(i, m)| Damage::Flip(i, m)),
        any::<Index>().prop_map(Damage::Truncate),
        (any::<Index>(), prop::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(i, b)| Damage::Insert(i, b)),
    ]
}

fn rewrite() -> impl Strategy<Value = Rewrite> {
    use prop::sample::Index;
    let special = prop_oneof![
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(-1.0f32),
        Just(0.0f32),
        Just(1e30f32),
        -2.0f32..2.0,
    ];
    prop_oneof![
        (any::<Index>(), any::<Index>(), special).prop_map(|(m, i, v)| Rewrite::Float(m, i, v)),
        mutation().prop_map(Rewrite::Meta),
        any::<Index>().prop_map(Rewrite::Drop),
    ]
}

/// The members of `good` rewritten by `r` into a valid NPZ at `dst`.
fn rewritten(good: &Path, dst: &Path, r: &Rewrite) {
    let src = NpzReader::open(good).unwrap();
    let members: Vec<String> = src.members().iter().map(|s| s.to_string()).collect();
    // The f4 arrays, by member name (`<array>.npy`).
    let floats: Vec<String> = src
        .arrays()
        .into_iter()
        .filter(|a| src.info(a).is_ok_and(|i| i.descr.contains("f4")))
        .map(|a| format!("{a}.npy"))
        .collect();
    assert!(floats.len() >= 5, "{floats:?}");
    let mut w = NpzWriter::create(dst).unwrap();
    for m in &members {
        match r {
            Rewrite::Drop(i) if *m == members[i.index(members.len())] => continue,
            Rewrite::Float(k, i, v) if *m == floats[k.index(floats.len())] => {
                let array = m.strip_suffix(".npy").unwrap();
                let (shape, mut data) = src.read_f32(array).unwrap();
                let j = i.index(data.len());
                data[j] = *v;
                w.add_f32(array, &shape, &data).unwrap();
            }
            Rewrite::Meta(mu) if m == "meta.json" => {
                let text = String::from_utf8(src.read_bytes(m).unwrap().to_vec()).unwrap();
                // meta.json is one line: pretty-print it so that line
                // mutations hit one field each.
                let v: serde_json::Value = serde_json::from_str(&text).unwrap();
                let pretty = serde_json::to_string_pretty(&v).unwrap();
                w.add_bytes(m, apply(&pretty, mu).as_bytes()).unwrap();
            }
            _ => w.add_bytes(m, src.read_bytes(m).unwrap()).unwrap(),
        }
    }
    w.finish().unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn damaged_case_files_name_the_file_and_place(d in damage()) {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("good.npz");
        let case = small_case();
        case.write(&good).unwrap();
        let mut bytes = std::fs::read(&good).unwrap();
        match &d {
            Damage::Flip(i, m) => {
                let k = i.index(bytes.len());
                bytes[k] ^= m;
            }
            Damage::Truncate(i) => bytes.truncate(i.index(bytes.len())),
            Damage::Insert(i, b) => {
                let k = i.index(bytes.len() + 1);
                bytes.splice(k..k, b.iter().copied());
            }
        }
        let bad = dir.path().join("bad.npz");
        std::fs::write(&bad, &bytes).unwrap();
        match Case::read(&bad) {
            // Only a change the CRC cannot see reads (a byte of the zip
            // directory's unused fields): then it is the case written.
            Ok(c) => prop_assert_eq!(c, case),
            Err(e) => check_case_error(&e, &bad)?,
        }
    }

    #[test]
    fn rewritten_case_members_name_the_file_and_place(r in rewrite()) {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("good.npz");
        small_case().write(&good).unwrap();
        let bad = dir.path().join("rewritten.npz");
        rewritten(&good, &bad, &r);
        match Case::read(&bad) {
            // A value that is still valid (a position moved inside the
            // tank, a meta line swapped): the case reads and checks.
            Ok(c) => prop_assert!(c.check(&bad).is_ok()),
            Err(e) => check_case_error(&e, &bad)?,
        }
    }
}
