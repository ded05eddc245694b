//! `slosh validate --stress`: a table of small scenes put under stress,
//! each with the outcome it must have. A case either holds (completes, no
//! guard trips, every particle inside the tank at the end, the mass kept)
//! or fails cleanly: with one of the named guards, within a stated number
//! of steps, its last good state loadable. No output may hold a NaN or an
//! infinity. The suite prints a table and writes it as CSV.

use anyhow::{bail, Context, Result};
use clap::Args;
use slosh_case::Case;
use slosh_run::checkpoint::read_checkpoint;
use slosh_run::output::{RunReport, RunStatus};
use slosh_run::progress::ProgressMode;
use slosh_run::{run_case, RunOptions};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `slosh validate`.
#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// Run the stress suite (the only suite so far).
    #[arg(long)]
    pub stress: bool,
    /// Folder for the cases' run folders and `stress.csv`.
    #[arg(short, long, default_value = "runs/stress")]
    pub output: PathBuf,
    /// Run only the cases whose name contains this.
    #[arg(long)]
    pub only: Option<String>,
}

/// What a case must do.
#[derive(Debug, Clone, Copy)]
pub enum Expect {
    /// Complete with no guard trip and every particle inside the tank.
    Holds,
    /// Stop with one of these guards within `steps` steps.
    Fails {
        /// The guards that may stop it.
        guards: &'static [&'static str],
        /// The most steps it may take before.
        steps: u64,
    },
}

impl Expect {
    fn describe(&self) -> String {
        match self {
            Expect::Holds => "holds".into(),
            Expect::Fails { guards, steps } => {
                format!("fails: {} within {steps} steps", guards.join("|"))
            }
        }
    }
}

/// One case of the suite.
pub struct StressCase {
    /// Short name (the run folder's).
    pub name: &'static str,
    /// Why it is in the suite.
    pub what: &'static str,
    /// The scene (TOML).
    pub scene: String,
    /// The outcome it must have.
    pub expect: Expect,
}

/// A 20 x 10 x 20 cm box at dr = 2 cm, filled to `level` (m above the
/// centre), `extra` TOML appended.
fn box_scene(name: &str, level: f64, extra: &str) -> String {
    format!(
        "name = \"{name}\"\n[tank]\nshape = \"box\"\nsize = [0.2, 0.1, 0.2]\n[fill]\nlevel = {level}\n\
         [resolution]\ndr = 0.02\n[output]\ntimeseries_interval = 0.001\n{extra}"
    )
}

/// The fast part of the suite.
pub fn cases() -> Vec<StressCase> {
    // Half full: H = 0.1 m, the rule's c0 = 10 sqrt(g H) = 9.9 m/s and the
    // CFL step 0.25 h / c0 = 1.0e-3 s (h = 2 dr = 4 cm).
    vec![
        StressCase {
            name: "dt_20x_limit",
            what: "a fixed step 20 times the stable one",
            scene: box_scene("dt_20x_limit", 0.0, "[time]\nend = 0.2\nfixed_dt = 0.02\n"),
            expect: Expect::Fails {
                guards: &["density", "non_finite", "leak"],
                steps: 10,
            },
        },
        StressCase {
            name: "c0_tenth_of_rule",
            what: "sound speed sqrt(g H), a tenth of the rule",
            scene: box_scene(
                "c0_tenth_of_rule",
                0.0,
                "[fluid]\nsound_speed = 0.99\n[time]\nend = 0.2\n",
            ),
            expect: Expect::Fails {
                guards: &["density"],
                steps: 5,
            },
        },
        StressCase {
            name: "fill_95",
            what: "a box 95 % full (roof 1 cm above the liquid)",
            scene: box_scene("fill_95", 0.09, "[time]\nend = 0.05\n"),
            expect: Expect::Holds,
        },
    ]
}

/// What a case did.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The case.
    pub name: String,
    /// What it puts under stress.
    pub what: String,
    /// Its expectation, in words.
    pub expect: String,
    /// `completed`, or the guard that stopped it.
    pub outcome: String,
    /// Whether that is what was expected (and every check passed).
    pub pass: bool,
    /// Why not, when it is not.
    pub why: String,
    /// Steps taken.
    pub steps: u64,
    /// Wall seconds.
    pub wall_s: f64,
    /// Share of particle-steps the wall bounce acted on.
    pub penetration_share: f64,
    /// Largest |rho - rho0| / rho0 of the last good state.
    pub density_deviation: f64,
    /// Change of Ekin + Epot over the run over the initial potential
    /// energy scale `m g H`.
    pub energy_drift: f64,
}

/// Whether a CSV output holds a NaN or an infinity (absent: no).
fn non_finite_in(path: &Path) -> Result<bool> {
    if !path.is_file() {
        return Ok(false);
    }
    let t = slosh_run::output::read_csv(path)?;
    Ok(t.rows.iter().flatten().any(|v| !v.is_finite()))
}

/// Run one case in `dir` and check it against its expectation.
pub fn run_one(c: &StressCase, dir: &Path) -> Result<Outcome> {
    let scene = slosh_case::Scene::from_toml_str(&c.scene, Path::new(c.name))?;
    scene.validate()?;
    let (case, _) = crate::cmd_seed::seed_scene(&scene, Path::new("."))?;
    let mut o = RunOptions::new(dir);
    o.force = true;
    o.progress = ProgressMode::Quiet;
    let t0 = Instant::now();
    let rep = run_case(&case, Path::new("."), &o)?;
    let wall_s = t0.elapsed().as_secs_f64();
    let mut why = Vec::new();
    let outcome = match &rep.failure {
        Some(trip) => trip.guard.clone(),
        None => rep.status.as_str().to_string(),
    };
    match c.expect {
        Expect::Holds => {
            if rep.status != RunStatus::Completed {
                why.push(format!("did not complete: {}", rep.cause));
            }
        }
        Expect::Fails { guards, steps } => match &rep.failure {
            Some(trip) if guards.contains(&trip.guard.as_str()) => {
                if trip.step > steps {
                    why.push(format!("tripped at step {} > {steps}", trip.step));
                }
            }
            _ => why.push(format!(
                "expected {}, got {}",
                c.expect.describe(),
                rep.cause
            )),
        },
    }
    for name in ["timeseries.csv", "timeseries_filtered.csv"] {
        if non_finite_in(&dir.join(name))? {
            why.push(format!("{name} holds a NaN or an infinity"));
        }
    }
    // JSON has no NaN: a non-finite figure would be written as null and
    // not read back as a number.
    if RunReport::read(&dir.join(slosh_run::output::RUN_JSON)).is_err() {
        why.push("run.json does not read back".into());
    }
    let (ck, _) = read_checkpoint(&dir.join(slosh_run::checkpoint::CHECKPOINT))?;
    if slosh_solver::Simulation::from_checkpoint(&case, &ck).is_err() {
        why.push("the last good state does not load".into());
    }
    let density_deviation = ck
        .density
        .iter()
        .map(|&r| ((r as f64 - case.meta.rho0) / case.meta.rho0).abs())
        .fold(0.0, f64::max);
    if matches!(c.expect, Expect::Holds) {
        check_holds(&case, &ck, &mut why);
    }
    let energy_drift = energy_drift(dir, &case)?;
    Ok(Outcome {
        name: c.name.into(),
        what: c.what.into(),
        expect: c.expect.describe(),
        outcome,
        pass: why.is_empty(),
        why: why.join("; "),
        steps: rep.steps,
        wall_s,
        penetration_share: rep.penetration_share,
        density_deviation,
        energy_drift,
    })
}

/// A case that holds: the mass kept and every particle inside the box.
fn check_holds(case: &Case, ck: &slosh_solver::Checkpoint, why: &mut Vec<String>) {
    let m0: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    let m1: f64 = ck.mass.iter().map(|&m| m as f64).sum();
    if m1 != m0 {
        why.push(format!("mass {m1} kg, started with {m0} kg"));
    }
    // The tank is a box: its exact signed distance is the largest of the
    // distances past the faces.
    let (lo, hi) = (case.meta.tank_min, case.meta.tank_max);
    let outside = ck
        .position
        .iter()
        .filter(|x| (0..3).any(|k| (x[k] as f64) < lo[k] || (x[k] as f64) > hi[k]))
        .count();
    if outside > 0 {
        why.push(format!("{outside} particles outside the tank"));
    }
}

/// `(Ekin + Epot)_end - (Ekin + Epot)_0` over `m g H` (H the fill depth).
fn energy_drift(dir: &Path, case: &Case) -> Result<f64> {
    let ts = slosh_run::output::read_csv(&dir.join(slosh_run::output::TIMESERIES))?;
    let (Some(k), Some(p)) = (ts.column("Ekin"), ts.column("Epot")) else {
        return Ok(0.0);
    };
    let e: Vec<f64> = k.iter().zip(&p).map(|(a, b)| a + b).collect();
    let m: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    let depth = case.meta.fill_level - case.meta.tank_min[2];
    let scale = m * 9.81 * depth;
    Ok(match (e.first(), e.last()) {
        (Some(a), Some(b)) if scale > 0.0 => (b - a) / scale,
        _ => 0.0,
    })
}

/// The suite's table as CSV.
pub fn csv(rows: &[Outcome]) -> String {
    let mut s = String::from(
        "case,expectation,outcome,pass,steps,wall_s,penetration_share,density_deviation,energy_drift,why,what\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{:.3},{:.3e},{:.3e},{:.3e},\"{}\",\"{}\"\n",
            r.name,
            r.expect,
            r.outcome,
            r.pass,
            r.steps,
            r.wall_s,
            r.penetration_share,
            r.density_deviation,
            r.energy_drift,
            r.why.replace('"', "'"),
            r.what
        ));
    }
    s
}

pub fn run(a: ValidateArgs) -> Result<()> {
    if !a.stress {
        bail!("slosh validate: say which suite (--stress)");
    }
    std::fs::create_dir_all(&a.output).with_context(|| a.output.display().to_string())?;
    let mut rows = Vec::new();
    println!(
        "{:<18} {:<48} {:<10} {:>4} {:>6} {:>8} {:>10} {:>10} {:>10}",
        "case", "expectation", "outcome", "ok", "steps", "wall s", "bounce", "max drho", "E drift"
    );
    for c in cases() {
        if a.only.as_deref().is_some_and(|o| !c.name.contains(o)) {
            continue;
        }
        let r = run_one(&c, &a.output.join(c.name))?;
        println!(
            "{:<18} {:<48} {:<10} {:>4} {:>6} {:>8.2} {:>10.2e} {:>10.2e} {:>10.2e}{}",
            r.name,
            r.expect,
            r.outcome,
            if r.pass { "yes" } else { "NO" },
            r.steps,
            r.wall_s,
            r.penetration_share,
            r.density_deviation,
            r.energy_drift,
            if r.pass {
                String::new()
            } else {
                format!("  ({})", r.why)
            }
        );
        rows.push(r);
    }
    let path = a.output.join("stress.csv");
    slosh_case::fsutil::write_atomic(&path, csv(&rows).as_bytes())
        .with_context(|| path.display().to_string())?;
    println!("table: {}", path.display());
    let failed: Vec<&str> = rows
        .iter()
        .filter(|r| !r.pass)
        .map(|r| r.name.as_str())
        .collect();
    if !failed.is_empty() {
        bail!("stress suite: {} not as expected", failed.join(", "));
    }
    Ok(())
}
