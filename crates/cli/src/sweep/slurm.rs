//! `slosh sweep slurm`: an sbatch script for a job array, one task per
//! case, with the time and memory of a task estimated from the size of
//! the cases (the estimate is written in the script's comments).

use super::state::{view, State};
use super::study::{Entry, Study, SLURM_SCRIPT};
use anyhow::{Context, Result};
use rayon::prelude::*;
use slosh_case::{Case, Scene};
use slosh_run::output::{RunReport, RUN_JSON};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Particle-steps per second per core assumed when the study has no
/// completed case to measure it from: the seeded Grotle cylinder at 8
/// across ran 6.5e4 particle-steps/s on the 2 cores of the project's
/// reference machine, unloaded (docs/solver.md); half of it, per core.
pub const DEFAULT_RATE_PER_CORE: f64 = 3.0e4;
/// Fixed seconds per task besides the stepping: start, seeding, outputs.
pub const STARTUP_S: f64 = 60.0;
/// Memory per task: this factor times the seed's estimate, plus
/// [`BASE_MIB`]. Measured peak resident memory: 15 MB for 4,906
/// particles and 2,745 elements, 71 MB for 68,823 and 16,090 (3.7 times
/// the seed's estimate above the 14 MB of the process): the factor leaves
/// a third more.
pub const MEMORY_FACTOR: f64 = 5.0;
/// Memory of the process besides the case (MiB), with room to spare.
pub const BASE_MIB: f64 = 100.0;

/// Options of `slosh sweep slurm`.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    /// Cores per task.
    pub cpus: usize,
    /// At most this many tasks at once (`%M`); default: all.
    pub max_parallel: Option<usize>,
    /// Particle-steps per second per core; default: measured or
    /// [`DEFAULT_RATE_PER_CORE`].
    pub rate: Option<f64>,
    /// Safety factor on the time.
    pub margin: f64,
    /// `--partition`.
    pub partition: Option<String>,
    /// `--account`.
    pub account: Option<String>,
    /// Only the cases not completed, failed ones run again.
    pub retry_failed: bool,
    /// The slosh binary the tasks run.
    pub slosh: Option<PathBuf>,
}

/// The size of one case, as the estimate sees it.
#[derive(Debug, Clone)]
pub struct CaseSize {
    /// Fluid particles.
    pub particles: usize,
    /// Boundary elements.
    pub elements: usize,
    /// The step at rest (s).
    pub dt0: f64,
    /// End time (s).
    pub t_end: f64,
}

impl CaseSize {
    /// Steps to the end at the step at rest.
    pub fn steps(&self) -> f64 {
        (self.t_end / self.dt0).ceil()
    }
    /// Particles times steps.
    pub fn particle_steps(&self) -> f64 {
        self.particles as f64 * self.steps()
    }
    /// Estimated memory (MiB).
    pub fn memory_mib(&self) -> f64 {
        let bytes = self.particles as f64 * slosh_seed::BYTES_PER_PARTICLE
            + self.elements as f64 * slosh_seed::BYTES_PER_ELEMENT;
        MEMORY_FACTOR * bytes / 1048576.0 + BASE_MIB
    }
}

/// The step at rest of a seeded case's scene: `min(C h / c0, 0.125 h^2 /
/// nu)`, or the fixed step, capped by `max_dt` (the run's own rule with
/// no speed nor acceleration yet).
fn step_at_rest(scene: &Scene, dr: f64) -> f64 {
    if let Some(dt) = scene.time.fixed_dt {
        return dt;
    }
    let h = scene.resolution.h_over_dr * dr;
    let c0 = scene.fluid.sound_speed.unwrap_or(f64::INFINITY);
    let mut dt = scene.time.cfl * h / c0;
    let nu = scene.fluid.viscosity / scene.fluid.rho0;
    if nu > 0.0 {
        dt = dt.min(0.125 * h * h / nu);
    }
    if let Some(m) = scene.time.max_dt {
        dt = dt.min(m);
    }
    dt
}

/// The size of a case: from its run folder's case file when it has one,
/// else by seeding its scene.
pub fn case_size(study: &Study, e: &Entry) -> Result<CaseSize> {
    let copy = study.run_dir(e).join(crate::cmd_run::CASE_COPY);
    let meta = if copy.is_file() {
        Case::read_meta(&copy).with_context(|| format!("reading {}", copy.display()))?
    } else {
        let (case, _) = crate::cmd_seed::seed_scene_file(&study.scene_path(e))
            .with_context(|| format!("case {} ({})", e.index, e.id))?;
        case.meta
    };
    Ok(CaseSize {
        particles: meta.n_fluid,
        elements: meta.n_boundary,
        dt0: step_at_rest(&meta.scene, meta.dr),
        t_end: meta.scene.end_time()?,
    })
}

/// The rate per core measured by the study's completed cases (their
/// median), with how many there were.
fn measured_rate(study: &Study) -> Option<(f64, usize)> {
    let mut rates: Vec<f64> = study
        .manifest
        .entries
        .iter()
        .filter_map(|e| {
            let r = RunReport::read(&study.run_dir(e).join(RUN_JSON)).ok()?;
            let threads: f64 = r
                .device
                .strip_prefix("CPU, ")?
                .split_whitespace()
                .next()?
                .parse()
                .ok()?;
            (r.status.is_success() && r.particle_steps_per_s > 0.0)
                .then(|| r.particle_steps_per_s / threads)
        })
        .collect();
    if rates.is_empty() {
        return None;
    }
    rates.sort_by(f64::total_cmp);
    Some((rates[rates.len() / 2], rates.len()))
}

/// `[[h:]mm:]ss` for Slurm's `--time`.
pub fn slurm_time(seconds: f64) -> String {
    let s = seconds.ceil() as u64;
    format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

/// Indices as Slurm's array list: `0-3,5,7-9`.
pub fn array_list(indices: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let mut j = i;
        while j + 1 < indices.len() && indices[j + 1] == indices[j] + 1 {
            j += 1;
        }
        parts.push(if j > i {
            format!("{}-{}", indices[i], indices[j])
        } else {
            indices[i].to_string()
        });
        i = j + 1;
    }
    parts.join(",")
}

fn quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', "'\\''"))
}

/// Write `slurm.sh` into the study; returns its path and the tasks.
pub fn write_script(study: &Study, o: &SlurmOptions) -> Result<(PathBuf, Vec<usize>)> {
    let root = std::path::absolute(&study.root)?;
    let mut tasks = Vec::new();
    for e in &study.manifest.entries {
        let v = view(study, e, false)?;
        let take = if o.retry_failed {
            v.state != State::Completed
        } else {
            true
        };
        if take {
            tasks.push(e.index);
        }
    }
    let entries: Vec<&Entry> = tasks.iter().map(|&i| &study.manifest.entries[i]).collect();
    eprintln!(
        "slosh sweep slurm: sizing {} case(s) (seeding those not yet run)",
        entries.len()
    );
    let sizes: Vec<CaseSize> = entries
        .par_iter()
        .map(|e| case_size(study, e))
        .collect::<Result<_>>()?;
    let (rate, rate_note) = match (o.rate, measured_rate(study)) {
        (Some(r), _) => (r, "given with --rate".to_string()),
        (None, Some((r, k))) => (
            r,
            format!("the median of this study's {k} completed case(s), from their run.json"),
        ),
        (None, None) => (
            DEFAULT_RATE_PER_CORE,
            "slosh's default (docs/sweeps.md); --rate sets it, a study with completed cases measures it".to_string(),
        ),
    };
    let cpus = o.cpus.max(1);
    let est_s = |s: &CaseSize| o.margin * s.particle_steps() / (rate * cpus as f64) + STARTUP_S;
    let time_s = sizes.iter().map(est_s).fold(0.0, f64::max).max(300.0);
    let mem = sizes.iter().map(CaseSize::memory_mib).fold(0.0, f64::max);
    let mem_mib = (mem / 50.0).ceil() as u64 * 50;
    let slosh = match &o.slosh {
        Some(p) => p.clone(),
        None => std::env::current_exe()?,
    };
    let name: String = root
        .file_name()
        .and_then(|s| s.to_str())
        .unwrap_or("sweep")
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let mut s = String::new();
    writeln!(s, "#!/bin/bash")?;
    writeln!(
        s,
        "# Job array of the study {} ({} of its {} cases), written by `slosh sweep slurm`.",
        root.display(),
        tasks.len(),
        study.len()
    )?;
    writeln!(s, "# Submit: sbatch {}", quote(&root.join(SLURM_SCRIPT)))?;
    writeln!(s, "# Follow: slosh sweep status {}", quote(&root))?;
    writeln!(
        s,
        "# A task whose time runs out is sent SIGTERM: it writes a checkpoint and"
    )?;
    writeln!(
        s,
        "# stops `interrupted`; submitting again resumes it. A completed case's task"
    )?;
    writeln!(s, "# exits at once.")?;
    writeln!(s, "#")?;
    writeln!(
        s,
        "# Estimate per task (the largest case sets --time and --mem for all):"
    )?;
    writeln!(
        s,
        "#   time = {:.2} x particles x steps / ({rate:.3e} particle-steps/s per core x {cpus} cores) + {STARTUP_S:.0} s, at least 5 min;",
        o.margin
    )?;
    writeln!(s, "#   the rate is {rate_note};")?;
    writeln!(
        s,
        "#   steps = t_end / dt0, dt0 = min(C h / c0, 0.125 h^2 / nu), the step at rest"
    )?;
    writeln!(
        s,
        "#   (moving liquid shortens it by c0 / (c0 + |u|max), 0.9 at worst with the"
    )?;
    writeln!(s, "#   default c0, within the margin);")?;
    writeln!(
        s,
        "#   mem = {MEMORY_FACTOR} x ({} B per particle + {} B per element) + {BASE_MIB:.0} MiB.",
        slosh_seed::BYTES_PER_PARTICLE,
        slosh_seed::BYTES_PER_ELEMENT
    )?;
    writeln!(
        s,
        "#   case    particles  elements      steps  particle-steps  time (est.)  mem (MiB)"
    )?;
    for (e, z) in entries.iter().zip(&sizes) {
        writeln!(
            s,
            "#   {:<6} {:>10} {:>9} {:>10} {:>15.3e} {:>12} {:>10.0}",
            e.id,
            z.particles,
            z.elements,
            z.steps(),
            z.particle_steps(),
            slurm_time(est_s(z)),
            z.memory_mib()
        )?;
    }
    writeln!(s, "#SBATCH --job-name={name}")?;
    writeln!(
        s,
        "#SBATCH --array={}%{}",
        array_list(&tasks),
        o.max_parallel.unwrap_or(tasks.len()).max(1)
    )?;
    writeln!(s, "#SBATCH --ntasks=1")?;
    writeln!(s, "#SBATCH --cpus-per-task={cpus}")?;
    writeln!(s, "#SBATCH --time={}", slurm_time(time_s))?;
    writeln!(s, "#SBATCH --mem={mem_mib}M")?;
    writeln!(
        s,
        "#SBATCH --output={}/logs/slurm-%A_%a.log",
        root.display()
    )?;
    if let Some(p) = &o.partition {
        writeln!(s, "#SBATCH --partition={p}")?;
    }
    if let Some(a) = &o.account {
        writeln!(s, "#SBATCH --account={a}")?;
    }
    writeln!(s, "set -eu")?;
    writeln!(
        s,
        "exec {} sweep run {} --index \"$SLURM_ARRAY_TASK_ID\" --threads \"${{SLURM_CPUS_PER_TASK:-{cpus}}}\"{}",
        quote(&slosh),
        quote(&root),
        if o.retry_failed { " --retry-failed" } else { "" }
    )?;
    std::fs::create_dir_all(root.join("logs"))?;
    let path = root.join(SLURM_SCRIPT);
    slosh_case::fsutil::write_atomic(&path, s.as_bytes())
        .with_context(|| format!("writing {}", path.display()))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755))?;
    }
    println!(
        "wrote {}: {} task(s), --time={} --mem={mem_mib}M --cpus-per-task={cpus} (estimate in its comments)",
        path.display(),
        tasks.len(),
        slurm_time(time_s)
    );
    println!("  submit: sbatch {}", path.display());
    Ok((path, tasks))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_lists_and_times_are_slurm_syntax() {
        assert_eq!(array_list(&[0, 1, 2, 3]), "0-3");
        assert_eq!(array_list(&[2]), "2");
        assert_eq!(array_list(&[0, 1, 3, 5, 6, 7]), "0-1,3,5-7");
        assert_eq!(slurm_time(59.2), "0:01:00");
        assert_eq!(slurm_time(3600.0 * 26.0 + 61.0), "26:01:01");
    }
}
