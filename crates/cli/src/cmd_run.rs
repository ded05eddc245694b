//! `slosh run`: run a scene (seeded on the fly) or a case file.

use anyhow::{bail, Context, Result};
use clap::Args;
use slosh_case::{Case, Scene};
use slosh_run::output::{AxisMode, ForcingRatio, LinearModes, RunReport};
use slosh_run::progress::ProgressMode;
use slosh_run::{run_case, run_case_on, RunOptions};
use std::path::{Path, PathBuf};

/// Arguments of `slosh run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scene (.toml) or case file (.npz). Without it, the built-in default
    /// scene (assets/default.toml) runs.
    pub input: Option<PathBuf>,
    /// Run folder (default: runs/<scene name>).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// End time (s), overriding the scene's.
    #[arg(long)]
    pub t_end: Option<f64>,
    /// Stop after this many steps (for tests and quick looks).
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// Continue the run in this folder from its last checkpoint.
    #[arg(long, conflicts_with_all = ["input", "output"])]
    pub resume: Option<PathBuf>,
    /// Overwrite an existing run folder.
    #[arg(long)]
    pub force: bool,
    /// Progress: auto (bar on a terminal, log lines otherwise), bar, log, quiet.
    #[arg(long, default_value = "auto", value_parser = ["auto", "bar", "log", "quiet"])]
    pub progress: String,
    /// Wall-clock seconds between checkpoints (default: the scene's).
    #[arg(long)]
    pub checkpoint_interval: Option<f64>,
    /// Backend: cpu (rayon), gpu (wgpu), or auto (the default): the GPU
    /// when a hardware adapter exists and the scene needs nothing the GPU
    /// backend lacks (the energy audit, frozen positions), else the CPU.
    /// With --resume: the backend the run was on, unless given.
    #[arg(long, value_parser = ["auto", "cpu", "gpu"])]
    pub backend: Option<String>,
    /// The GPU adapter whose name contains NAME (case-insensitive); see
    /// `slosh run --list-adapters`. With --resume: the one the run asked
    /// for, unless given.
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
    /// List the GPU adapters of this machine and exit.
    #[arg(long)]
    pub list_adapters: bool,
    /// Do not draw the report plots at the end (see `slosh report`).
    #[arg(long)]
    pub no_report: bool,
}

/// Which backend runs, and why (said on stderr before the run). A resumed
/// run goes on where it ran (`recorded`: run.json's backend) unless
/// `--backend` says otherwise: the backend changes where the run goes on,
/// not what it computes (the backends agree to their parity tolerance), so
/// moving a run to another machine stays possible.
fn choose_backend(a: &RunArgs, case: &Case, recorded: Option<&str>) -> (bool, String) {
    let s = &case.meta.scene;
    let cpu_only = if s.output.energy_audit {
        Some("the energy audit runs on the CPU backend")
    } else if s.physics.freeze_positions {
        Some("frozen positions run on the CPU backend")
    } else if !slosh_solver::plates::of_tank(&s.tank).is_empty() {
        Some("baffle plates run on the CPU backend")
    } else {
        None
    };
    match (a.backend.as_deref(), recorded) {
        (Some("cpu"), _) => (false, "cpu (asked for)".into()),
        (Some("gpu"), _) => (true, "gpu (asked for)".into()),
        (None, Some("cpu")) => (false, "cpu (as the run started)".into()),
        (None, Some("gpu")) => (true, "gpu (as the run started)".into()),
        _ => {
            if let Some(why) = cpu_only {
                return (false, format!("cpu ({why})"));
            }
            match slosh_gpu::device::find_adapter(a.adapter.as_deref(), false) {
                Some(ad) => (true, format!("gpu ({}, {})", ad.name, ad.backend)),
                None => {
                    let adapters = slosh_gpu::list_adapters();
                    if adapters.is_empty() {
                        return (false, "cpu (no GPU adapter)".into());
                    }
                    let names: Vec<&str> = adapters.iter().map(|a| a.name.as_str()).collect();
                    (
                        false,
                        format!(
                            "cpu (only software adapters: {}; --backend gpu runs there, slowly)",
                            names.join(", ")
                        ),
                    )
                }
            }
        }
    }
}

pub fn run(a: RunArgs) -> Result<()> {
    if a.list_adapters {
        let all = slosh_gpu::list_adapters();
        if all.is_empty() {
            println!("no GPU adapter (install mesa-vulkan-drivers for lavapipe, a software one)");
        }
        for ad in all {
            println!(
                "{} ({}, {}{}), storage binding limit {} MiB",
                ad.name,
                ad.backend,
                ad.device_type,
                if ad.software { ", software" } else { "" },
                ad.max_storage_binding >> 20
            );
        }
        return Ok(());
    }
    let progress = match a.progress.as_str() {
        "bar" => ProgressMode::Bar,
        "log" => ProgressMode::Log,
        "quiet" => ProgressMode::Quiet,
        _ => ProgressMode::Auto,
    };
    let mut recorded = None;
    let (case, case_dir, out_dir, resume, seeding) = if let Some(dir) = &a.resume {
        let case_path = dir.join(CASE_COPY);
        let case = Case::read(&case_path)
            .with_context(|| format!("resuming {}: reading its case file", dir.display()))?;
        // The options the run was started with (the driver applies the
        // rest of them again and refuses a conflicting end time).
        let report = RunReport::read(&dir.join(slosh_run::output::RUN_JSON))
            .with_context(|| format!("resuming {}", dir.display()))?;
        // The seeding's notes, which only the first start could make.
        let seeding: Vec<String> = report
            .warnings
            .iter()
            .filter(|w| w.starts_with(SEEDING_NOTE))
            .cloned()
            .collect();
        recorded = Some(report);
        (case, dir.clone(), dir.clone(), true, seeding)
    } else {
        // Refuse an occupied run folder before any heavy work.
        if let Some(out) = &a.output {
            refuse_occupied(out, a.force)?;
        }
        let (case, case_dir, notes) = load_input(a.input.as_deref())?;
        let seeding: Vec<String> = notes.iter().map(|w| format!("{SEEDING_NOTE}{w}")).collect();
        if progress != ProgressMode::Quiet {
            for w in &seeding {
                eprintln!("warning: {w}");
            }
        }
        let out = a
            .output
            .clone()
            .unwrap_or_else(|| PathBuf::from("runs").join(sanitize(&case.meta.scene.name, "run")));
        refuse_occupied(&out, a.force)?;
        // The case travels with the run so that `--resume` needs nothing else.
        std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
        case.write(&out.join(CASE_COPY))
            .with_context(|| format!("writing {}", out.join(CASE_COPY).display()))?;
        (case, case_dir, out, false, seeding)
    };
    let opts = RunOptions {
        out_dir: out_dir.clone(),
        t_end: a.t_end,
        // The folder was checked above; only the case copy is in it.
        force: true,
        resume,
        progress,
        checkpoint_interval_wall_s: a.checkpoint_interval,
        max_steps: a.max_steps,
        linear_modes: linear_modes(&case, &case_dir, progress),
        adapter: a.adapter.clone(),
        warnings: seeding,
    };
    if !resume && progress != ProgressMode::Quiet {
        eprintln!(
            "slosh run: {} fluid particles, {} boundary elements, dr = {:.4e} m -> {}",
            case.meta.n_fluid,
            case.meta.n_boundary,
            case.meta.dr,
            out_dir.display()
        );
    }
    let (gpu, why) = choose_backend(&a, &case, recorded.as_ref().map(|r| r.backend.as_str()));
    if progress != ProgressMode::Quiet {
        eprintln!("backend: {why}");
    }
    let adapter = a
        .adapter
        .clone()
        .or_else(|| recorded.and_then(|r| r.options.adapter));
    let report = if gpu {
        if let Some(name) = &adapter {
            std::env::set_var(slosh_gpu::sim::ADAPTER_ENV, name);
        }
        run_case_on::<slosh_gpu::GpuSimulation>(&case, &case_dir, &opts)?
    } else {
        run_case(&case, &case_dir, &opts)?
    };
    println!("{}", summary_line(&report));
    println!("results: {}", out_dir.display());
    if !a.no_report {
        // A run's results stand without their plots: a plot that cannot be
        // drawn is said, not an error.
        match crate::cmd_report::write_report(&out_dir) {
            Ok(files) => {
                let png: Vec<String> = files
                    .iter()
                    .filter(|f| f.extension().is_some_and(|e| e == "png"))
                    .map(|f| f.display().to_string())
                    .collect();
                println!("plots (PNG and SVG): {}", png.join(", "));
            }
            Err(e) => eprintln!("note: no plots: {e:#}"),
        }
    }
    if !report.status.is_success() {
        bail!("run {}: {}", report.status.as_str(), report.cause);
    }
    Ok(())
}

/// The tank's first sloshing mode for run.json (a coarse grid, a fraction
/// of a second for the seed tank; docs/modes.md). A tank the modes cannot
/// be computed for is said on stderr and the run goes on without them.
fn linear_modes(case: &Case, case_dir: &Path, progress: ProgressMode) -> Option<LinearModes> {
    match slosh_modes::first_mode(&case.meta.scene, case_dir) {
        Ok(m) => {
            if progress != ProgressMode::Quiet {
                let forcing: Vec<String> = m
                    .forcing
                    .iter()
                    .map(|f| {
                        format!(
                            "{} {} Hz = {:.3} of it",
                            f.motion, f.frequency_hz, f.ratio_to_first_mode
                        )
                    })
                    .collect();
                eprintln!(
                    "first sloshing mode: {:.4} Hz ({}){}{}",
                    m.frequency_hz,
                    m.label,
                    if forcing.is_empty() { "" } else { "; " },
                    forcing.join(", ")
                );
            }
            Some(LinearModes {
                first_mode_hz: m.frequency_hz,
                first_mode: m.label,
                cells_across_depth: m.cells_across_depth,
                forcing: m
                    .forcing
                    .into_iter()
                    .map(|f| ForcingRatio {
                        motion: f.motion,
                        frequency_hz: f.frequency_hz,
                        ratio_to_first_mode: f.ratio_to_first_mode,
                    })
                    .collect(),
                along: m
                    .along
                    .into_iter()
                    .map(|a| AxisMode {
                        axis: ["x", "y"][a.axis].into(),
                        frequency_hz: a.frequency_hz,
                        mode: a.label,
                    })
                    .collect(),
            })
        }
        Err(e) => {
            if progress != ProgressMode::Quiet {
                eprintln!("note: no linear sloshing modes in run.json: {e}");
            }
            None
        }
    }
}

/// File name of the case copy in a run folder.
pub const CASE_COPY: &str = "case.npz";

fn refuse_occupied(out: &Path, force: bool) -> Result<()> {
    let occupied = out.is_dir() && std::fs::read_dir(out)?.next().is_some();
    if occupied && !force {
        bail!(
            "{}: the run folder exists and is not empty; use --force to replace its outputs or --resume to continue",
            out.display()
        );
    }
    Ok(())
}

fn summary_line(r: &RunReport) -> String {
    let mut s = format!(
        "{}: {} steps to t = {:.4} s in {:.1} s wall; {} particles, {} elements; {:.3e} particle-steps/s, {:.3e} pair interactions/s",
        r.status.as_str(),
        r.steps,
        r.t,
        r.wall_s,
        r.n_particles,
        r.n_elements,
        r.particle_steps_per_s,
        r.pair_interactions_per_s
    );
    if let Some(m) = &r.moments {
        s.push_str(&format!(
            "; filtered moment amplitude (tank frame) [{:.4e}, {:.4e}, {:.4e}] N m over t in [{:.2}, {:.2}] s",
            m.amplitude[0], m.amplitude[1], m.amplitude[2], m.window[0], m.window[1]
        ));
    }
    if r.counters.penetration > 0 {
        s.push_str(&format!(
            "; penetration guard fired {} times",
            r.counters.penetration
        ));
    }
    s
}

/// How run.json's `warnings` mark a note of the seeding.
const SEEDING_NOTE: &str = "seeding: ";

/// The case to run, the folder its relative paths refer to, and the
/// seeding's warnings (none for a case file).
fn load_input(input: Option<&Path>) -> Result<(Case, PathBuf, Vec<String>)> {
    match input {
        None => {
            let scene = Scene::default_scene();
            scene.validate()?;
            let (case, r) = crate::cmd_seed::seed_scene(&scene, Path::new("."))?;
            Ok((case, PathBuf::from("."), r.warnings))
        }
        Some(p) => {
            let dir = p
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from("."));
            match p.extension().and_then(|e| e.to_str()) {
                Some("npz") => {
                    let case = Case::read(p).with_context(|| format!("reading {}", p.display()))?;
                    Ok((case, dir, Vec::new()))
                }
                Some("toml") => {
                    let (case, r) = crate::cmd_seed::seed_scene_file(p)?;
                    Ok((case, dir, r.warnings))
                }
                _ => bail!(
                    "{}: expected a scene (.toml) or a case file (.npz)",
                    p.display()
                ),
            }
        }
    }
}

/// A folder name from a scene name (`fallback` for a name with nothing
/// left).
pub(crate) fn sanitize(name: &str, fallback: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        fallback.into()
    } else {
        s
    }
}
