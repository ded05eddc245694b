//! `slosh sweep plan`: a sweep file into a study folder (the resolved
//! scenes and the manifest), every case checked before anything is written.

use super::apply::{resolve_case, Base};
use super::file::Sweep;
use super::study::{case_id, Entry, Manifest, MANIFEST, SWEEP_COPY};
use anyhow::{bail, Context, Result};
use slosh_case::fsutil::write_atomic;
use std::path::Path;

/// Plan `sweep_file` into `out`. Refuses a folder with a plan unless
/// `force`, and always one that holds runs (their scenes would no longer
/// be the manifest's).
pub fn plan(sweep_file: &Path, out: &Path, force: bool) -> Result<Manifest> {
    let sweep = Sweep::from_file(sweep_file)?;
    let base = Base::read(&sweep.base)?;
    let cases = sweep.cases();
    let n = cases.len();
    let mut scenes = Vec::with_capacity(n);
    for c in &cases {
        let id = case_id(c.index, n);
        let scene = resolve_case(&sweep, &base, c, &id)?;
        let text = scene
            .to_toml_string()
            .with_context(|| format!("case {} ({id}): writing its scene", c.index))?;
        scenes.push((id, c, text));
    }
    // Only now touch the folder.
    let runs = out.join("runs");
    if runs.is_dir() && std::fs::read_dir(&runs)?.next().is_some() {
        bail!(
            "{}: the study has run folders; plan into a new folder (or remove {} first)",
            out.display(),
            runs.display()
        );
    }
    if out.join(MANIFEST).exists() && !force {
        bail!(
            "{}: already planned; use --force to plan it again",
            out.display()
        );
    }
    std::fs::create_dir_all(out.join("scenes"))
        .with_context(|| format!("creating {}", out.join("scenes").display()))?;
    let mut entries = Vec::with_capacity(n);
    for (id, c, text) in &scenes {
        let rel = format!("scenes/{id}.toml");
        let header = format!(
            "# Case {} ({id}) of sweep {:?}{}: {}\n# Resolved by `slosh sweep plan` from {}; every value explicit.\n",
            c.index,
            sweep.name,
            if sweep.description.is_empty() {
                String::new()
            } else {
                format!(" ({})", sweep.description.replace('\n', " "))
            },
            if c.params.is_empty() {
                "the base scene".to_string()
            } else {
                c.params
                    .iter()
                    .map(|p| format!("{} = {}", p.key, p.value))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
            base.path.display()
        );
        write_atomic(&out.join(&rel), format!("{header}{text}").as_bytes())
            .with_context(|| format!("writing {}", out.join(&rel).display()))?;
        entries.push(Entry {
            index: c.index,
            id: id.clone(),
            scene: rel,
            run: format!("runs/{id}"),
            values: c.params.iter().map(|p| p.value.to_string()).collect(),
        });
    }
    let sweep_text = std::fs::read(sweep_file)?;
    write_atomic(&out.join(SWEEP_COPY), &sweep_text)?;
    let manifest = Manifest {
        keys: sweep.param_keys(),
        entries,
    };
    // The manifest last: its presence means a whole plan.
    write_atomic(&out.join(MANIFEST), manifest.to_csv()?.as_bytes())
        .with_context(|| format!("writing {}", out.join(MANIFEST).display()))?;
    let axes: Vec<String> = sweep
        .axes
        .iter()
        .map(|a| {
            let keys: Vec<&str> = a.keys.iter().map(|k| k.path.as_str()).collect();
            format!("{} x{}", keys.join(" + "), a.len())
        })
        .collect();
    println!(
        "planned {n} case{} of sweep {:?}{}{} in {}",
        if n == 1 { "" } else { "s" },
        sweep.name,
        if axes.is_empty() { "" } else { ": " },
        axes.join(" by "),
        out.display()
    );
    println!(
        "  {} (one line per case), scenes/ (the resolved scenes)",
        out.join(MANIFEST).display()
    );
    println!(
        "  run: slosh sweep run {} -j 2   (or slosh sweep slurm {})",
        out.display(),
        out.display()
    );
    Ok(manifest)
}
