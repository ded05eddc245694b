//! `slosh modes`: the linear sloshing modes of a scene's tank at its fill
//! (docs/modes.md).

use anyhow::{bail, Context, Result};
use clap::Args;
use slosh_case::Scene;
use slosh_modes::{output, scene_modes, Options, SceneModes};
use std::path::{Path, PathBuf};

/// Arguments of `slosh modes`.
#[derive(Args, Debug)]
pub struct ModesArgs {
    /// Scene (.toml): its tank, obstacles, fill and gravity are used.
    pub scene: PathBuf,
    /// Output folder for modes.json, modes_surface.csv and
    /// modes_surface.vtk (default: modes/<scene name>).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Number of modes.
    #[arg(short = 'n', long, default_value_t = 6)]
    pub modes: usize,
    /// Grid cells across the liquid depth (the cell size follows).
    #[arg(long, default_value_t = 16)]
    pub cells_across_depth: usize,
    /// Cell size (m), instead of --cells-across-depth.
    #[arg(long, conflicts_with = "cells_across_depth")]
    pub cell_size: Option<f64>,
    /// Times a cell cut by a wall is split for its quadrature.
    #[arg(long, default_value_t = 3)]
    pub refine: u32,
    /// Print the result as JSON (modes.json's content) instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: ModesArgs) -> Result<()> {
    if a.scene.extension().and_then(|e| e.to_str()) != Some("toml") {
        bail!("{}: expected a scene (.toml)", a.scene.display());
    }
    if a.refine > 6 {
        bail!(
            "--refine {}: at most 6 (leaves of 1/64 of a cell)",
            a.refine
        );
    }
    let scene = Scene::from_file(&a.scene)?;
    scene.validate()?;
    let dir = a.scene.parent().unwrap_or(Path::new("."));
    let opts = Options {
        cells_across_depth: a.cells_across_depth,
        cell_size: a.cell_size,
        modes: a.modes,
        refine: a.refine,
        ..Options::default()
    };
    let m = scene_modes(&scene, dir, &opts)
        .with_context(|| format!("modes of {}", a.scene.display()))?;
    let out = a.output.clone().unwrap_or_else(|| {
        PathBuf::from("modes").join(crate::cmd_run::sanitize(&scene.name, "scene"))
    });
    output::write_all(&out, &m, &scene.name, &opts)?;
    if a.json {
        let j = output::json(&m, &scene.name, &opts);
        println!("{}", serde_json::to_string_pretty(&j)?);
    } else {
        print!("{}", table(&scene.name, &m, &opts));
    }
    println!(
        "wrote {}",
        [output::JSON, output::CSV, output::VTK]
            .map(|f| out.join(f).display().to_string())
            .join(", ")
    );
    Ok(())
}

/// The summary and the table of modes.
fn table(name: &str, m: &SceneModes, opts: &Options) -> String {
    let d = &m.modes.discretisation;
    let mut s = format!(
        "slosh modes: {name}: level {:.4} m, liquid {:.5e} m^3, g = {} m/s^2\n",
        m.level, m.volume, m.gravity
    );
    let across = match opts.cell_size {
        Some(h) => format!("cell size {h} m asked"),
        None => format!("{} across the depth", opts.cells_across_depth),
    };
    s.push_str(&format!(
        "grid: {} x {} x {} cells of at most {:.3e} m ({across}); {} with liquid, {} cut by walls; \
         {} dofs, {} on the free surface; volume {:+.1e} of exact; {} Lanczos steps; {:.2} s ({:.2} s assembly)\n",
        d.cells[0],
        d.cells[1],
        d.cells[2],
        d.cell_size,
        d.wet_cells,
        d.cut_cells,
        d.dofs,
        d.surface_dofs,
        d.volume / m.volume - 1.0,
        d.lanczos_steps,
        d.wall_s,
        d.assemble_s
    ));
    if d.bodies > 1 {
        s.push_str(&format!(
            "the plates split the liquid into {} bodies\n",
            d.bodies
        ));
    }
    if d.sealed_bodies > 0 {
        s.push_str(&format!(
            "{} body(ies) of liquid sealed from the free surface left out\n",
            d.sealed_bodies
        ));
    }
    s.push_str(&format!(
        "{:>5}  {:>10}  {:>13}  {:>10}  {:>12}  label\n",
        "mode", "f (Hz)", "omega (rad/s)", "period (s)", "lambda (1/m)"
    ));
    for md in &m.modes.modes {
        s.push_str(&format!(
            "{:>5}  {:>10.5}  {:>13.5}  {:>10.5}  {:>12.5}  {}\n",
            md.index, md.frequency_hz, md.omega, md.period_s, md.lambda, md.label.text
        ));
    }
    for f in &m.forcing {
        s.push_str(&format!(
            "forcing: {} at {} Hz = {:.3} x the first mode ({:.4} Hz)\n",
            f.motion, f.frequency_hz, f.ratio_to_first_mode, m.modes.modes[0].frequency_hz
        ));
    }
    s
}
