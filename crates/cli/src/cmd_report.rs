//! `slosh report`: the plots of a run folder (docs/report.md).

use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `slosh report`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Run folder (holds run.json and timeseries.csv).
    pub run: PathBuf,
}

pub fn run(a: ReportArgs) -> Result<()> {
    if !a.run.join(slosh_run::output::RUN_JSON).is_file() {
        bail!(
            "{}: not a run folder (no {})",
            a.run.display(),
            slosh_run::output::RUN_JSON
        );
    }
    for f in write_report(&a.run)? {
        println!("{}", f.display());
    }
    Ok(())
}

/// Draw the plots of the run in `dir` (PNG and SVG in `dir/plots`).
pub fn write_report(dir: &Path) -> Result<Vec<PathBuf>> {
    slosh_report::run_report(dir).with_context(|| format!("plots of {}", dir.display()))
}
