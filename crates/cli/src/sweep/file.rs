//! Sweep files (docs/sweeps.md): a base scene, keys removed from it, keys
//! given to every case, and the axes of the study; the cases they make.
//!
//! The file is read twice: once into `toml` values (what each key holds)
//! and once into `toml`'s spanned document (where each key and value is
//! written), so that every later error can name the file's line.

use anyhow::{bail, Context, Result};
use serde::Deserialize;
use slosh_case::scene::line_column;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// The sweep file's own keys, strictly (an unknown key is an error).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    name: Option<String>,
    #[serde(default)]
    description: String,
    base: String,
    #[serde(default)]
    unset: Vec<String>,
    #[serde(default)]
    set: toml::Table,
    #[serde(default)]
    axis: Vec<toml::Table>,
}

/// A dotted scene key as written in the sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    /// The dotted path, e.g. `motion.rotation.frequency`.
    pub path: String,
    /// Line of the key in the sweep file, from 1.
    pub line: usize,
}

/// One axis of the study: keys whose value lists are walked together.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The keys, in the order written.
    pub keys: Vec<Key>,
    /// `values[k][i]`: the `i`-th value of key `k`.
    pub values: Vec<Vec<toml::Value>>,
    /// Line of each value, as `values`.
    pub lines: Vec<Vec<usize>>,
}

impl Axis {
    /// Number of points on the axis.
    pub fn len(&self) -> usize {
        self.values.first().map_or(0, Vec::len)
    }
}

/// A parsed sweep file.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The sweep file.
    pub file: PathBuf,
    /// Study name (default: the file's stem).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The base scene, resolved against the sweep file's folder.
    pub base: PathBuf,
    /// Keys removed from the base scene before anything is set.
    pub unset: Vec<Key>,
    /// Keys given the same value in every case.
    pub set: Vec<(Key, toml::Value)>,
    /// The axes, in the order written; the first varies slowest.
    pub axes: Vec<Axis>,
}

/// A parameter of one case: a key of an axis and its value there.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// The dotted key.
    pub key: String,
    /// Its value in this case.
    pub value: toml::Value,
    /// Line of the value in the sweep file.
    pub line: usize,
}

/// One case of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseSpec {
    /// Index, from 0 (the Slurm array index).
    pub index: usize,
    /// The axis parameters, axis by axis, key by key.
    pub params: Vec<Param>,
}

/// A dotted key, its line and its value's spanned form, in file order.
struct Leaf<'a> {
    path: String,
    line: usize,
    value: &'a Spanned<DeValue<'a>>,
}

/// The leaves of a spanned table: tables are walked into, anything else
/// (arrays included) is a leaf. Quoted keys with dots split like bare
/// dotted keys.
fn leaves<'a>(t: &'a DeTable<'a>, prefix: &str, text: &str, out: &mut Vec<Leaf<'a>>) {
    for (k, v) in t.iter() {
        let path = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        match v.get_ref() {
            DeValue::Table(sub) => leaves(sub, &path, text, out),
            _ => out.push(Leaf {
                path,
                line: line_column(text, k.span().start).0,
                value: v,
            }),
        }
    }
}

/// The value at a dotted path of a plain table (as [`leaves`] splits it).
fn lookup<'a>(t: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    // A quoted key may hold dots: try the longest key first at each level.
    let segs: Vec<&str> = path.split('.').collect();
    fn go<'a>(t: &'a toml::Table, segs: &[&str]) -> Option<&'a toml::Value> {
        for n in (1..=segs.len()).rev() {
            let k = segs[..n].join(".");
            if let Some(v) = t.get(&k) {
                if n == segs.len() {
                    return Some(v);
                }
                if let Some(sub) = v.as_table() {
                    if let Some(found) = go(sub, &segs[n..]) {
                        return Some(found);
                    }
                }
            }
        }
        None
    }
    go(t, &segs)
}

fn de_table<'a>(v: &'a Spanned<DeValue<'a>>) -> Option<&'a DeTable<'a>> {
    match v.get_ref() {
        DeValue::Table(t) => Some(t),
        _ => None,
    }
}

impl Sweep {
    /// Read and check a sweep file (its keys and the shape of its lists;
    /// the scene keys themselves are checked when the cases are resolved).
    pub fn from_file(path: &Path) -> Result<Sweep> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        Sweep::from_str(&text, path)
    }

    /// Parse sweep-file text; `path` labels errors and anchors `base`.
    pub fn from_str(text: &str, path: &Path) -> Result<Sweep> {
        let origin = path.display().to_string();
        let at = |line: usize| format!("{origin}:{line}");
        let raw: Raw = toml::from_str(text).map_err(|e| {
            let (line, col) = e.span().map_or((1, 1), |s| line_column(text, s.start));
            anyhow::anyhow!("{origin}:{line}:{col}: {}", e.message().trim())
        })?;
        let doc = DeTable::parse(text)
            .map_err(|e| anyhow::anyhow!("{origin}: {}", e.message().trim()))?;
        let doc = doc.get_ref();
        let top_line = |key: &str| {
            doc.iter()
                .find(|(k, _)| k.get_ref() == key)
                .map_or(1, |(k, _)| line_column(text, k.span().start).0)
        };
        let name = match raw.name {
            Some(n) => n,
            None => path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("sweep")
                .to_string(),
        };
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        {
            bail!(
                "{}: name {name:?}: use letters, digits, `-`, `_` or `.` (it names the cases' scenes)",
                at(top_line("name"))
            );
        }
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
        let base = dir.unwrap_or(Path::new(".")).join(&raw.base);
        if !base.is_file() {
            bail!(
                "{}: base = {:?}: no such scene file ({}; relative to the sweep file's folder)",
                at(top_line("base")),
                raw.base,
                base.display()
            );
        }
        // unset: the lines of its items.
        let mut unset = Vec::new();
        let unset_items =
            doc.iter()
                .find(|(k, _)| k.get_ref() == "unset")
                .and_then(|(_, v)| match v.get_ref() {
                    DeValue::Array(a) => Some(a),
                    _ => None,
                });
        for (i, key) in raw.unset.iter().enumerate() {
            let line = unset_items
                .and_then(|a| a.get(i))
                .map_or(top_line("unset"), |v| line_column(text, v.span().start).0);
            check_key(key).map_err(|m| anyhow::anyhow!("{}: unset: {m}", at(line)))?;
            unset.push(Key {
                path: key.clone(),
                line,
            });
        }
        // set: every leaf, one value each.
        let mut set = Vec::new();
        if let Some(t) = doc
            .iter()
            .find(|(k, _)| k.get_ref() == "set")
            .and_then(|(_, v)| de_table(v))
        {
            let mut ls = Vec::new();
            leaves(t, "", text, &mut ls);
            ls.sort_by_key(|l| l.value.span().start);
            for l in ls {
                check_key(&l.path).map_err(|m| anyhow::anyhow!("{}: set.{m}", at(l.line)))?;
                let v = lookup(&raw.set, &l.path).expect("the two readings agree");
                set.push((
                    Key {
                        path: l.path,
                        line: l.line,
                    },
                    v.clone(),
                ));
            }
        }
        // axes: every leaf a non-empty list, all lists of an axis as long.
        let mut axes = Vec::new();
        let axis_items = doc
            .iter()
            .find(|(k, _)| k.get_ref() == "axis")
            .and_then(|(_, v)| match v.get_ref() {
                DeValue::Array(a) => Some(a),
                _ => None,
            });
        for (ai, table) in raw.axis.iter().enumerate() {
            let spanned = axis_items
                .and_then(|a| a.get(ai))
                .and_then(de_table)
                .context("axis: expected [[axis]] tables")?;
            let mut ls = Vec::new();
            leaves(spanned, "", text, &mut ls);
            ls.sort_by_key(|l| l.value.span().start);
            if ls.is_empty() {
                bail!(
                    "{}: axis {}: an [[axis]] table needs at least one key with a list of values",
                    at(top_line("axis")),
                    ai + 1
                );
            }
            let mut axis = Axis {
                keys: vec![],
                values: vec![],
                lines: vec![],
            };
            for l in ls {
                check_key(&l.path)
                    .map_err(|m| anyhow::anyhow!("{}: axis {}: {m}", at(l.line), ai + 1))?;
                let v = lookup(table, &l.path).expect("the two readings agree");
                let (Some(list), DeValue::Array(items)) = (v.as_array(), l.value.get_ref()) else {
                    bail!(
                        "{}: axis {}: {} = {v}: expected a list of values, e.g. [0.3, 0.5]",
                        at(l.line),
                        ai + 1,
                        l.path
                    );
                };
                if list.is_empty() {
                    bail!(
                        "{}: axis {}: {}: the list is empty",
                        at(l.line),
                        ai + 1,
                        l.path
                    );
                }
                if let Some(first) = axis.keys.first() {
                    if list.len() != axis.len() {
                        bail!(
                            "{}: axis {}: {} has {} values but {} (line {}) has {}; the keys of one axis are zipped and need lists of one length (put them in separate [[axis]] tables for a grid)",
                            at(l.line),
                            ai + 1,
                            l.path,
                            list.len(),
                            first.path,
                            first.line,
                            axis.len()
                        );
                    }
                }
                axis.lines.push(
                    items
                        .iter()
                        .map(|it| line_column(text, it.span().start).0)
                        .collect(),
                );
                axis.values.push(list.clone());
                axis.keys.push(Key {
                    path: l.path,
                    line: l.line,
                });
            }
            axes.push(axis);
        }
        let sweep = Sweep {
            file: path.to_path_buf(),
            name,
            description: raw.description,
            base,
            unset,
            set,
            axes,
        };
        sweep.check_overlaps()?;
        Ok(sweep)
    }

    /// A key given twice, or a key inside another given key, is refused.
    fn check_overlaps(&self) -> Result<()> {
        let mut all: Vec<(&Key, &str)> = self.unset.iter().map(|k| (k, "unset")).collect();
        all.extend(self.set.iter().map(|(k, _)| (k, "set")));
        for a in &self.axes {
            all.extend(a.keys.iter().map(|k| (k, "axis")));
        }
        for (i, (a, wa)) in all.iter().enumerate() {
            for (b, wb) in &all[..i] {
                let nested = a.path.starts_with(&format!("{}.", b.path))
                    || b.path.starts_with(&format!("{}.", a.path));
                if a.path == b.path || nested {
                    bail!(
                        "{}:{}: {} ({wa}) overlaps {} ({wb}, line {}); give each scene key once",
                        self.file.display(),
                        a.line,
                        a.path,
                        b.path,
                        b.line
                    );
                }
            }
        }
        Ok(())
    }

    /// Number of cases: the product of the axes' lengths (1 without axes).
    pub fn case_count(&self) -> usize {
        self.axes.iter().map(Axis::len).product()
    }

    /// The cases, the first axis varying slowest (as nested loops written
    /// in the file's order).
    pub fn cases(&self) -> Vec<CaseSpec> {
        let n = self.case_count();
        (0..n)
            .map(|index| {
                let mut rest = index;
                let mut picks = vec![0; self.axes.len()];
                for (a, axis) in self.axes.iter().enumerate().rev() {
                    picks[a] = rest % axis.len();
                    rest /= axis.len();
                }
                let mut params = Vec::new();
                for (axis, &i) in self.axes.iter().zip(&picks) {
                    for (k, key) in axis.keys.iter().enumerate() {
                        params.push(Param {
                            key: key.path.clone(),
                            value: axis.values[k][i].clone(),
                            line: axis.lines[k][i],
                        });
                    }
                }
                CaseSpec { index, params }
            })
            .collect()
    }

    /// The axis keys, in the order of [`CaseSpec::params`].
    pub fn param_keys(&self) -> Vec<String> {
        self.axes
            .iter()
            .flat_map(|a| a.keys.iter().map(|k| k.path.clone()))
            .collect()
    }
}

/// A dotted key's own form: non-empty segments.
fn check_key(key: &str) -> Result<(), String> {
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(format!(
            "{key:?}: expected a dotted scene key such as fill.fraction"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Sweep> {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("base.toml"), "").unwrap();
        let p = dir.path().join("s.toml");
        let r = Sweep::from_str(text, &p);
        drop(dir);
        r
    }

    #[test]
    fn grid_and_zip_make_the_cases_in_order() {
        let s = parse(
            "base = \"base.toml\"\nunset = [\"fill.level\"]\n[set]\ntime.end = 0.5\n\
             [[axis]]\nmotion.rotation.frequency = [0.3, 0.4, 0.5]\n\"time.cfl\" = [0.1, 0.2, 0.3]\n\
             [[axis]]\nfill.fraction = [0.3, 0.7]\n",
        )
        .unwrap();
        assert_eq!(s.name, "s");
        assert_eq!(s.case_count(), 6);
        assert_eq!(
            s.param_keys(),
            ["motion.rotation.frequency", "time.cfl", "fill.fraction"]
        );
        assert_eq!(s.set[0].0.line, 4);
        let cases = s.cases();
        // The first axis slowest, its two keys together.
        let v = |c: &CaseSpec, k: usize| c.params[k].value.as_float().unwrap();
        assert_eq!(
            (v(&cases[0], 0), v(&cases[0], 1), v(&cases[0], 2)),
            (0.3, 0.1, 0.3)
        );
        assert_eq!((v(&cases[1], 0), v(&cases[1], 2)), (0.3, 0.7));
        assert_eq!(
            (v(&cases[5], 0), v(&cases[5], 1), v(&cases[5], 2)),
            (0.5, 0.3, 0.7)
        );
        assert_eq!(cases[5].params[2].line, 9);
    }

    #[test]
    fn bad_sweep_files_name_the_line() {
        let e = parse("base = \"base.toml\"\nbogus = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml:2:1") && e.contains("bogus"), "{e}");
        let e = parse("base = \"nowhere.toml\"\n").unwrap_err().to_string();
        assert!(e.contains("s.toml:1") && e.contains("nowhere.toml"), "{e}");
        let e = parse("base = \"base.toml\"\n[[axis]]\na.b = [1, 2]\nc = [1]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml:4") && e.contains("zipped"), "{e}");
        let e = parse("base = \"base.toml\"\n[[axis]]\na.b = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml:3") && e.contains("list"), "{e}");
        let e = parse("base = \"base.toml\"\n[set]\na.b = 1\n[[axis]]\na = [{b = 1}]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml:5") && e.contains("overlaps"), "{e}");
    }
}
