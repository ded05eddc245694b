//! Resolving a case: the sweep's keys applied to the base scene's TOML
//! tree, then the scene's own strict parser and validator on the result,
//! with an error that names the case, the key and the sweep file's line.

use super::file::{CaseSpec, Sweep};
use anyhow::{bail, Context, Result};
use slosh_case::{Scene, SceneError};
use std::path::{Path, PathBuf};

/// The base scene: its TOML tree and the folder its relative paths
/// refer to (absolute).
pub struct Base {
    /// The scene file.
    pub path: PathBuf,
    /// Its TOML tree.
    pub table: toml::Table,
    /// Its folder, absolute.
    pub dir: PathBuf,
}

impl Base {
    /// Read the base scene; it must parse as a scene by itself (its own
    /// errors name its own file and line).
    pub fn read(path: &Path) -> Result<Base> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        Scene::from_toml_str(&text, path)?;
        let table: toml::Table = toml::from_str(&text)
            .with_context(|| format!("{}: not a TOML table", path.display()))?;
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
        let dir = std::path::absolute(dir.unwrap_or(Path::new(".")))
            .with_context(|| format!("resolving the folder of {}", path.display()))?;
        Ok(Base {
            path: path.to_path_buf(),
            table,
            dir,
        })
    }
}

/// One edit of the tree: a key set to a value, or removed.
#[derive(Debug, Clone)]
struct Edit<'a> {
    key: &'a str,
    value: Option<&'a toml::Value>,
    line: usize,
    /// `unset`, `set` or `axis`.
    from: &'static str,
}

impl Edit<'_> {
    fn describe(&self) -> String {
        match self.value {
            Some(v) => format!("{} = {v}", self.key),
            None => format!("unset {}", self.key),
        }
    }
}

/// Segments of a dotted key: names, or indices into arrays.
enum Seg<'a> {
    Name(&'a str),
    Index(usize),
}

fn segments(key: &str) -> Vec<Seg<'_>> {
    key.split('.')
        .map(|s| match s.parse::<usize>() {
            Ok(i) => Seg::Index(i),
            Err(_) => Seg::Name(s),
        })
        .collect()
}

/// Set (`Some`) or remove (`None`) the value at a dotted key. Missing
/// tables on the way are created; an array is indexed by a number.
fn edit_tree(root: &mut toml::Table, key: &str, value: Option<&toml::Value>) -> Result<(), String> {
    let mut node = toml::Value::Table(std::mem::take(root));
    let r = edit_value(&mut node, &segments(key), "", key, value);
    if let toml::Value::Table(t) = node {
        *root = t;
    }
    r
}

fn edit_value(
    node: &mut toml::Value,
    segs: &[Seg],
    here: &str,
    key: &str,
    value: Option<&toml::Value>,
) -> Result<(), String> {
    let (seg, rest) = segs.split_first().expect("a key has a segment");
    let absent = || format!("`{key}` is not in the base scene");
    match seg {
        Seg::Name(name) => {
            let Some(t) = node.as_table_mut() else {
                return Err(format!(
                    "`{here}` is a {} in the base scene, not a table",
                    node.type_str()
                ));
            };
            let path = if here.is_empty() {
                name.to_string()
            } else {
                format!("{here}.{name}")
            };
            if rest.is_empty() {
                match value {
                    Some(v) => {
                        t.insert(name.to_string(), v.clone());
                    }
                    None => {
                        t.remove(*name).ok_or_else(absent)?;
                    }
                }
                return Ok(());
            }
            if value.is_none() && !t.contains_key(*name) {
                return Err(absent());
            }
            let next = t
                .entry(name.to_string())
                .or_insert_with(|| toml::Value::Table(Default::default()));
            edit_value(next, rest, &path, key, value)
        }
        Seg::Index(k) => {
            let Some(a) = node.as_array_mut() else {
                return Err(format!(
                    "`{here}` is not a list in the base scene; `{k}` indexes a list"
                ));
            };
            if *k >= a.len() {
                return Err(format!(
                    "`{here}` has {} entries in the base scene; index {k} is past its end",
                    a.len()
                ));
            }
            if rest.is_empty() {
                match value {
                    Some(v) => a[*k] = v.clone(),
                    None => {
                        a.remove(*k);
                    }
                }
                return Ok(());
            }
            edit_value(&mut a[*k], rest, &format!("{here}.{k}"), key, value)
        }
    }
}

/// The scene of one case, resolved and checked; its relative paths are
/// made absolute against the base scene's folder.
pub fn resolve_case(sweep: &Sweep, base: &Base, case: &CaseSpec, id: &str) -> Result<Scene> {
    let mut edits: Vec<Edit> = Vec::new();
    edits.extend(sweep.unset.iter().map(|k| Edit {
        key: &k.path,
        value: None,
        line: k.line,
        from: "unset",
    }));
    edits.extend(sweep.set.iter().map(|(k, v)| Edit {
        key: &k.path,
        value: Some(v),
        line: k.line,
        from: "set",
    }));
    edits.extend(case.params.iter().map(|p| Edit {
        key: &p.key,
        value: Some(&p.value),
        line: p.line,
        from: "axis",
    }));
    let origin = sweep.file.display().to_string();
    let case_name = format!("case {} ({id})", case.index);
    let mut table = base.table.clone();
    for e in &edits {
        edit_tree(&mut table, e.key, e.value).map_err(|m| {
            anyhow::anyhow!("{origin}:{}: {case_name}: {}: {m}", e.line, e.describe())
        })?;
    }
    if !edits.iter().any(|e| e.key == "description") {
        let params: Vec<String> = case
            .params
            .iter()
            .map(|p| format!("{} = {}", p.key, p.value))
            .collect();
        let lead = if sweep.description.is_empty() {
            format!("sweep {}", sweep.name)
        } else {
            sweep.description.clone()
        };
        table.insert(
            "description".into(),
            toml::Value::String(format!(
                "{lead}; case {}: {}",
                case.index,
                params.join(", ")
            )),
        );
    }
    if !edits.iter().any(|e| e.key == "name") {
        table.insert(
            "name".into(),
            toml::Value::String(format!("{}-{id}", sweep.name)),
        );
    }
    match check_tree(&table, &base.dir) {
        Ok(scene) => Ok(scene),
        Err(err) => {
            let blamed = blame(&err, &edits, base);
            let hint = if err.to_string().contains("give exactly one of") {
                " (a sweep removes a key of the base scene with `unset = [\"...\"]`)"
            } else {
                ""
            };
            let what = scene_message(&err);
            match blamed {
                Some(e) => bail!(
                    "{origin}:{}: {case_name}: {} ({}): {what}{hint}",
                    e.line,
                    e.describe(),
                    e.from
                ),
                None => {
                    let keys: Vec<String> = edits.iter().map(Edit::describe).collect();
                    bail!(
                        "{origin}: {case_name} with {}: {what}{hint}",
                        keys.join(", ")
                    )
                }
            }
        }
    }
}

/// Parse, resolve paths and validate a scene tree.
fn check_tree(table: &toml::Table, dir: &Path) -> Result<Scene, SceneError> {
    let text = toml::to_string(table).map_err(|e| SceneError::Serialize(e.to_string()))?;
    let mut scene = Scene::from_toml_str(&text, Path::new("resolved scene"))?;
    scene.resolve_paths(dir);
    scene.validate()?;
    Ok(scene)
}

/// The error without a position in the generated text (which the user
/// never sees).
fn scene_message(e: &SceneError) -> String {
    match e {
        SceneError::Syntax { message, .. } => message.clone(),
        other => other.to_string(),
    }
}

/// The edit an error comes from: the one whose key is the invalid field
/// (or inside it, or around it); else the first that fails alone on the
/// base scene.
fn blame<'a>(err: &SceneError, edits: &'a [Edit<'a>], base: &Base) -> Option<&'a Edit<'a>> {
    if let SceneError::Invalid { field, .. } = err {
        let related = |k: &str| {
            k == field || k.starts_with(&format!("{field}.")) || field.starts_with(&format!("{k}."))
        };
        // Scene fields write list entries as `obstacles[1].max`.
        let norm = |k: &str| {
            let mut s = String::new();
            for seg in k.split('.') {
                match seg.parse::<usize>() {
                    Ok(i) => s.push_str(&format!("[{i}]")),
                    Err(_) => {
                        if !s.is_empty() {
                            s.push('.');
                        }
                        s.push_str(seg);
                    }
                }
            }
            s
        };
        if let Some(e) = edits.iter().rev().find(|e| related(&norm(e.key))) {
            return Some(e);
        }
    }
    edits.iter().find(|e| {
        let mut t = base.table.clone();
        edit_tree(&mut t, e.key, e.value).is_err()
            || matches!(
                check_tree(&t, &base.dir),
                Err(SceneError::Syntax { .. }) | Err(SceneError::Serialize(_))
            ) && e.value.is_some()
    })
}
