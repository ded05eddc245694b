//! A study folder and its manifest (docs/sweeps.md):
//!
//!     study/
//!       sweep.toml          the sweep file as planned
//!       manifest.csv        one line per case: index, id, scene, run, parameters
//!       scenes/c000.toml    each case's resolved scene
//!       runs/c000/          each case's run folder (as `slosh run` writes it)
//!       status/c000.json    each case's last attempt (written by the case's process)
//!       status/c000.lock    held while the case runs
//!       logs/c000.log       each case's output
//!       results.csv         `slosh sweep collect`
//!       slurm.sh            `slosh sweep slurm`

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// File name of the manifest.
pub const MANIFEST: &str = "manifest.csv";
/// File name of the sweep file's copy.
pub const SWEEP_COPY: &str = "sweep.toml";
/// File name of the collected results.
pub const RESULTS: &str = "results.csv";
/// File name of the sbatch script.
pub const SLURM_SCRIPT: &str = "slurm.sh";

/// The manifest's fixed columns, before the parameters.
pub const MANIFEST_COLUMNS: [&str; 4] = ["index", "id", "scene", "run"];

/// One line of the manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Index, from 0 (the Slurm array index).
    pub index: usize,
    /// Short name, `c000`: the file names of the case.
    pub id: String,
    /// The resolved scene, relative to the study folder.
    pub scene: String,
    /// The run folder, relative to the study folder.
    pub run: String,
    /// The parameter values as TOML text, in the order of [`Manifest::keys`].
    pub values: Vec<String>,
}

/// The manifest: the parameter keys and one entry per case.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    /// The axis keys (dotted scene keys).
    pub keys: Vec<String>,
    /// The cases, by index.
    pub entries: Vec<Entry>,
}

/// The id of case `index` among `n`: `c` and at least three digits.
pub fn case_id(index: usize, n: usize) -> String {
    let width = n.saturating_sub(1).to_string().len().max(3);
    format!("c{index:0width$}")
}

impl Manifest {
    /// The manifest as CSV text.
    pub fn to_csv(&self) -> Result<String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut header: Vec<&str> = MANIFEST_COLUMNS.to_vec();
        header.extend(self.keys.iter().map(String::as_str));
        w.write_record(&header)?;
        for e in &self.entries {
            let mut rec = vec![
                e.index.to_string(),
                e.id.clone(),
                e.scene.clone(),
                e.run.clone(),
            ];
            rec.extend(e.values.iter().cloned());
            w.write_record(&rec)?;
        }
        Ok(String::from_utf8(w.into_inner()?)?)
    }

    /// Read a manifest.
    pub fn read(path: &Path) -> Result<Manifest> {
        let mut r = csv::Reader::from_path(path).with_context(|| {
            format!(
                "reading {} (plan the study first: slosh sweep plan sweep.toml -o <study>)",
                path.display()
            )
        })?;
        let header: Vec<String> = r
            .headers()
            .with_context(|| format!("{}: header", path.display()))?
            .iter()
            .map(str::to_string)
            .collect();
        if header.len() < 4 || header[..4] != MANIFEST_COLUMNS {
            bail!(
                "{}:1: expected the columns {} first",
                path.display(),
                MANIFEST_COLUMNS.join(",")
            );
        }
        let mut entries = Vec::new();
        for (i, rec) in r.records().enumerate() {
            let line = i + 2;
            let rec = rec.with_context(|| format!("{}:{line}", path.display()))?;
            let index: usize = rec[0]
                .parse()
                .with_context(|| format!("{}:{line}: index {:?}", path.display(), &rec[0]))?;
            if index != entries.len() {
                bail!(
                    "{}:{line}: index {index} out of order (expected {})",
                    path.display(),
                    entries.len()
                );
            }
            entries.push(Entry {
                index,
                id: rec[1].to_string(),
                scene: rec[2].to_string(),
                run: rec[3].to_string(),
                values: rec.iter().skip(4).map(str::to_string).collect(),
            });
        }
        Ok(Manifest {
            keys: header[4..].to_vec(),
            entries,
        })
    }
}

/// A planned study: its folder and manifest.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study folder.
    pub root: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
}

impl Study {
    /// Open a planned study folder.
    pub fn open(root: &Path) -> Result<Study> {
        let manifest = Manifest::read(&root.join(MANIFEST))?;
        Ok(Study {
            root: root.to_path_buf(),
            manifest,
        })
    }

    /// Number of cases.
    pub fn len(&self) -> usize {
        self.manifest.entries.len()
    }

    /// The entry of case `index`, or an error naming the valid range.
    pub fn entry(&self, index: usize) -> Result<&Entry> {
        self.manifest.entries.get(index).with_context(|| {
            format!(
                "{}: no case {index}: the study has cases 0 to {}",
                self.root.display(),
                self.len().saturating_sub(1)
            )
        })
    }

    /// The resolved scene of a case.
    pub fn scene_path(&self, e: &Entry) -> PathBuf {
        self.root.join(&e.scene)
    }

    /// The run folder of a case.
    pub fn run_dir(&self, e: &Entry) -> PathBuf {
        self.root.join(&e.run)
    }

    /// The status file of a case.
    pub fn status_path(&self, e: &Entry) -> PathBuf {
        self.root.join("status").join(format!("{}.json", e.id))
    }

    /// The lock file of a case.
    pub fn lock_path(&self, e: &Entry) -> PathBuf {
        self.root.join("status").join(format!("{}.lock", e.id))
    }

    /// The log of a case.
    pub fn log_path(&self, e: &Entry) -> PathBuf {
        self.root.join("logs").join(format!("{}.log", e.id))
    }

    /// The parameters of a case as `key=value` pairs.
    pub fn describe(&self, e: &Entry) -> String {
        self.manifest
            .keys
            .iter()
            .zip(&e.values)
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_wide_enough_and_sort() {
        assert_eq!(case_id(0, 6), "c000");
        assert_eq!(case_id(999, 1000), "c999");
        assert_eq!(case_id(7, 1001), "c0007");
    }

    #[test]
    fn manifest_round_trips_through_csv() {
        let m = Manifest {
            keys: vec!["tank.size".into(), "name".into()],
            entries: vec![Entry {
                index: 0,
                id: "c000".into(),
                scene: "scenes/c000.toml".into(),
                run: "runs/c000".into(),
                values: vec!["[0.4, 0.1, 0.3]".into(), "\"a,b\"".into()],
            }],
        };
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(MANIFEST);
        std::fs::write(&p, m.to_csv().unwrap()).unwrap();
        assert_eq!(Manifest::read(&p).unwrap(), m);
    }
}
