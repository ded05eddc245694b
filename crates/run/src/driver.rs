//! The run driver: steps a [`Simulation`] under the scene's motion law to
//! the end time and writes the run folder.
//!
//! Run folder (`RunOptions::out_dir`):
//!
//! | file | content |
//! |---|---|
//! | `run.json` | [`RunReport`], rewritten atomically at start, at each checkpoint and at the end |
//! | `scene.toml` | the resolved scene the run was made from |
//! | `timeseries.csv` | one row per `output.timeseries_interval` (see [`crate::output`]) |
//! | `timeseries_filtered.csv` | filtered and non-dimensional moments (with `output.loads`) |
//! | `snapshots/snap_NNNNN.vtu`, `snapshots.pvd` | with `output.snapshot_interval` |
//! | `checkpoint.npz` | at the start, every `checkpoint_interval` wall seconds, on interrupt, on failure and at the end |
//! | `failed_state.vtu` | the last good state after a guard trip |
//!
//! Sampling: row `k` is written after the first step that reaches
//! `t >= k * timeseries_interval` (k = 0 is the initial state), snapshots
//! likewise; when a step jumps over several sample times one row is written.
//!
//! **Failure convention.** A guard trip is a result, not an error:
//! [`run_case`] writes the last good state (checkpoint and
//! `failed_state.vtu`), `run.json` with status `failed`, and returns
//! `Ok(report)` with [`RunStatus::Failed`]. Callers must check
//! [`RunStatus::is_success`] (the CLI exits non-zero unless `completed`).
//! `Err` is returned for everything else: an unusable case or options, a
//! refused run folder, a file that cannot be written.
//!
//! **Interruption.** Ctrl-C (SIGINT), SIGTERM (what Slurm sends at a job's
//! time limit) and SIGHUP set a flag (the handler is installed once per
//! process; a second signal exits at once with status 130); the loop then
//! writes a checkpoint and `run.json` with status `interrupted`.
//! [`RunOptions::max_steps`] stops the same way. Such a run continues with
//! [`RunOptions::resume`] and ends as an uninterrupted one would (see
//! `tests/driver_run.rs`).

use crate::checkpoint::{write_checkpoint, DriverState, CHECKPOINT};
use crate::output::{
    write_filtered, write_snapshot_vtu, Columns, RunReport, RunStatus, SnapshotField,
    SnapshotWriter, TimeSeriesRow, TimeSeriesWriter, FAILED_STATE, TIMESERIES, TIMESERIES_FILTERED,
};
use crate::progress::{Progress, ProgressMode};
use slosh_case::Case;
use slosh_solver::motion::MotionLaw;
use slosh_solver::{Backend, GuardTrip, Simulation, SolverError, StepInfo};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;
use std::time::Instant;

mod open;
pub use open::reference_length;
use open::Settings;

/// File name of the scene copy in a run folder.
pub const SCENE_COPY: &str = "scene.toml";

/// Options of one run besides the case.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// The run folder.
    pub out_dir: PathBuf,
    /// End time (s), overriding the scene's `time.end` and the motion's default.
    pub t_end: Option<f64>,
    /// Replace the outputs of an existing run folder.
    pub force: bool,
    /// Continue the run in `out_dir` from its `checkpoint.npz`.
    pub resume: bool,
    /// Progress on stderr.
    pub progress: ProgressMode,
    /// Wall-clock seconds between checkpoints (default: the scene's
    /// `output.checkpoint_interval`).
    pub checkpoint_interval_wall_s: Option<f64>,
    /// Stop (status `interrupted`, resumable) once the simulation has taken
    /// this many steps in total. A limit of this session only: not recorded
    /// for a resume.
    pub max_steps: Option<u64>,
    /// Written into run.json as `linear_modes` (the caller computes it).
    pub linear_modes: Option<crate::output::LinearModes>,
    /// The GPU adapter asked for; recorded in `run.json` so that a resume
    /// asks for it again (the GPU backend reads its choice itself).
    pub adapter: Option<String>,
    /// Notes for run.json's `warnings` from before the run (the seeding's,
    /// each as `seeding: ...`).
    pub warnings: Vec<String>,
}

impl RunOptions {
    /// Defaults: fresh run in `out_dir`, scene end time, automatic progress.
    pub fn new(out_dir: impl Into<PathBuf>) -> RunOptions {
        RunOptions {
            out_dir: out_dir.into(),
            t_end: None,
            force: false,
            resume: false,
            progress: ProgressMode::Auto,
            checkpoint_interval_wall_s: None,
            max_steps: None,
            linear_modes: None,
            adapter: None,
            warnings: Vec::new(),
        }
    }
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static HANDLER: OnceLock<bool> = OnceLock::new();

/// Install the Ctrl-C / SIGTERM / SIGHUP handler (once per process). Returns whether this
/// crate's handler is active; `false` when another handler was installed
/// first (the run still stops on [`request_interrupt`]).
pub fn install_interrupt_handler() -> bool {
    *HANDLER.get_or_init(|| {
        ctrlc::set_handler(|| {
            if INTERRUPTED.swap(true, Ordering::SeqCst) {
                // Second Ctrl-C: the user does not want to wait for the checkpoint.
                std::process::exit(130);
            }
        })
        .is_ok()
    })
}

/// Ask running loops to stop at the next step (as Ctrl-C does).
pub fn request_interrupt() {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Whether an interrupt was requested and not cleared.
pub fn interrupt_requested() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Clear a pending interrupt (e.g. before the next run of a batch).
pub fn clear_interrupt() {
    INTERRUPTED.store(false, Ordering::SeqCst);
}

/// Everything the loop writes, with its bookkeeping.
struct Driver<'a, B: Backend> {
    case: &'a Case,
    out: PathBuf,
    law: MotionLaw,
    /// Folder the probes' reference tables are relative to.
    case_dir: PathBuf,
    sim: B,
    ts: TimeSeriesWriter,
    snaps: Option<SnapshotWriter>,
    state: DriverState,
    report: RunReport,
    t_end: f64,
    ts_interval: f64,
    snap_interval: Option<f64>,
    ck_interval: f64,
    cols: Columns,
    session_start: Instant,
    wall_before: f64,
    loop_wall: f64,
    loop_steps: u64,
    loop_pairs: u64,
}

/// Tolerance, in units of the sampling interval, for a time to count as
/// having reached a sample time (absorbs rounding of `t / interval`).
const SAMPLE_EPS: f64 = 1e-9;

/// Index of the first sample time `k * interval` not yet reached at `t`
/// (the same tolerance as [`due`]).
fn next_index(t: f64, interval: f64) -> u64 {
    ((t / interval + SAMPLE_EPS).floor().max(-1.0) + 1.0) as u64
}

/// Whether sample `k` is due at time `t`.
fn due(t: f64, k: u64, interval: f64) -> bool {
    t / interval >= k as f64 - SAMPLE_EPS
}

impl<B: Backend> Driver<'_, B> {
    fn row(&mut self, info: Option<&StepInfo>) -> Result<(), SolverError> {
        let t = self.sim.time();
        let frame = self.law.frame(t);
        let u_max = match info {
            Some(i) => i.u_max,
            None => self
                .case
                .fluid
                .velocity
                .iter()
                .map(|v| ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64).sqrt())
                .fold(0.0, f64::max),
        };
        let row = TimeSeriesRow {
            t,
            angle: frame.angle,
            displacement: frame.displacement,
            rotation: frame.rotation,
            loads: self.cols.loads.then(|| self.sim.loads()),
            fluid_loads: self.cols.loads.then(|| self.sim.momentum_loads()),
            energies: self.cols.energies.then(|| self.sim.energies(&frame)),
            audit: self.sim.energy_audit(),
            probes: self.sim.probe_values(),
            dt: info.map_or(0.0, |i| i.dt),
            u_max,
            counters: self.sim.counters(),
        };
        self.ts.write_row(&row)?;
        if let Some(h) = &mut self.state.heads {
            h.sample(t, &self.sim.snapshot().position);
        }
        self.state.rows = self.ts.rows();
        self.state.next_row = next_index(t, self.ts_interval).max(self.state.next_row + 1);
        Ok(())
    }

    fn snapshot(&mut self) -> Result<(), SolverError> {
        let (Some(w), Some(iv)) = (&mut self.snaps, self.snap_interval) else {
            return Ok(());
        };
        let snap = self.sim.snapshot();
        let rel = w.write(&snap)?;
        self.state.snapshots.push(rel);
        self.state.snapshot_t.push(snap.t);
        self.state.next_snapshot = next_index(snap.t, iv).max(self.state.next_snapshot + 1);
        Ok(())
    }

    fn outputs_after_step(&mut self, info: &StepInfo) -> Result<(), SolverError> {
        let t = self.sim.time();
        if due(t, self.state.next_row, self.ts_interval) {
            self.row(Some(info))?;
        }
        if let Some(iv) = self.snap_interval {
            if due(t, self.state.next_snapshot, iv) {
                self.snapshot()?;
            }
        }
        Ok(())
    }

    fn wall_s(&self) -> f64 {
        self.wall_before + self.session_start.elapsed().as_secs_f64()
    }

    fn checkpoint(&mut self) -> Result<(), SolverError> {
        self.state.pairs = self.report.pair_interactions;
        self.state.wall_s = self.wall_s();
        let path = self.out.join(CHECKPOINT);
        write_checkpoint(&path, &self.sim.checkpoint(), &self.state)?;
        self.report.outputs.checkpoint = Some(CHECKPOINT.into());
        Ok(())
    }

    fn update_report(&mut self, status: RunStatus, cause: String) {
        let r = &mut self.report;
        r.status = status;
        r.cause = cause;
        r.steps = self.sim.steps();
        r.t = self.sim.time();
        r.wall_s = self.wall_before + self.session_start.elapsed().as_secs_f64();
        r.counters = self.sim.counters();
        r.dt_limits = self.state.dt_limits.clone();
        r.heads = self.state.heads.clone();
        let particle_steps = self.sim.n_particles() as f64 * r.steps as f64;
        r.penetration_share = if particle_steps > 0.0 {
            r.counters.penetration as f64 / particle_steps
        } else {
            0.0
        };
        if self.loop_wall > 0.0 {
            r.pair_interactions_per_s = self.loop_pairs as f64 / self.loop_wall;
            r.particle_steps_per_s =
                (self.sim.n_particles() as u64 * self.loop_steps) as f64 / self.loop_wall;
        }
        r.outputs.snapshots = self.state.snapshots.len();
        if let Some(w) = &self.snaps {
            for m in w.missing_fields() {
                let note = format!(
                    "output.fields: `{m}` is not computed by this plan; left out of the snapshots"
                );
                if !r.warnings.contains(&note) {
                    r.warnings.push(note);
                }
            }
        }
    }

    /// Filtered moments and their figures (with loads on).
    fn filtered(&mut self) -> Result<(), SolverError> {
        let Some(scale) = self.report.moment_scale.clone() else {
            return Ok(());
        };
        let window = self.law.period().map(|p| 2.0 * p);
        let fig = write_filtered(
            &self.out.join(TIMESERIES),
            &self.out.join(TIMESERIES_FILTERED),
            self.case.meta.scene.output.filter_cutoff,
            &scale,
            window,
        )?;
        if fig.is_some() {
            self.report.outputs.timeseries_filtered = Some(TIMESERIES_FILTERED.into());
        }
        self.report.moments = fig;
        Ok(())
    }

    /// The error figures against the scene's references (`run.json`).
    fn error_figures(&mut self) {
        let (figs, notes) = crate::output::errors::figures_of_run(
            &self.out.join(TIMESERIES),
            self.case,
            &self.case_dir,
            &self.law,
            self.report.linear_modes.as_ref(),
        );
        self.report.errors = figs;
        for n in notes {
            if !self.report.warnings.contains(&n) {
                self.report.warnings.push(n);
            }
        }
    }

    fn fail(&mut self, trip: GuardTrip) -> Result<(), SolverError> {
        // The simulation holds the last good state.
        self.checkpoint()?;
        let mut snap = self.sim.snapshot();
        snap.t = self.sim.time();
        write_snapshot_vtu(&self.out.join(FAILED_STATE), &snap, &SnapshotField::ALL)?;
        self.report.outputs.failed_state = Some(FAILED_STATE.into());
        self.filtered()?;
        let worst = match trip.particle {
            Some((i, x)) => format!("; worst particle {i} at ({}, {}, {}) m", x[0], x[1], x[2]),
            None => String::new(),
        };
        let cause = format!(
            "guard `{}` tripped at step {} (t = {:.6} s): {}{worst}",
            trip.guard, trip.step, trip.t, trip.cause
        );
        self.report.failure = Some(trip);
        self.update_report(RunStatus::Failed, cause);
        self.report.write(&self.out)
    }
}

/// Run (or resume) `case` into `opts.out_dir`; see the module docs for the
/// folder, the failure convention and interruption. `case_dir` is the
/// folder of the case file (relative motion-table paths are looked up
/// there first). End time: `opts.t_end`, else `time.end`, else the motion
/// law's default, else 1 s. Prints nothing but progress on stderr.
pub fn run_case(case: &Case, case_dir: &Path, opts: &RunOptions) -> Result<RunReport, SolverError> {
    run_case_on::<Simulation>(case, case_dir, opts)
}

/// [`run_case`] on the backend `B`: resolve the settings (nothing is
/// written before they check out), open or resume the run folder, write
/// the initial outputs, step to the end, and close the run.
pub fn run_case_on<B: Backend>(
    case: &Case,
    case_dir: &Path,
    opts: &RunOptions,
) -> Result<RunReport, SolverError> {
    let (opts, record) = open::start_options(opts)?;
    let opts = &opts;
    let settings = Settings::resolve(case, case_dir, opts, record)?;
    let mut d = Driver::<B>::open(case, opts, settings)?;
    d.start(!opts.resume)?;
    install_interrupt_handler();
    let mut progress = Progress::new(opts.progress, &case.meta.scene.name, d.sim.time(), d.t_end);
    let stop = d.step_loop(opts.max_steps, &mut progress)?;
    d.finish(stop, &mut progress)
}

/// How the step loop ended.
enum Stop {
    /// The end time, the step limit or an interrupt: status and cause.
    End(RunStatus, String),
    /// A guard tripped; the simulation holds the last good state.
    Guard(GuardTrip),
    /// Any other error of a step.
    Error(SolverError),
}

impl<B: Backend> Driver<'_, B> {
    /// The initial row, snapshot and checkpoint of a fresh run, and `run.json`.
    fn start(&mut self, fresh: bool) -> Result<(), SolverError> {
        if fresh {
            self.row(None)?;
            self.snapshot()?;
        }
        self.update_report(RunStatus::Running, "running".into());
        self.report.write(&self.out)?;
        if fresh {
            // A run killed before its first periodic checkpoint resumes
            // from the start instead of needing a new run (run.json, which
            // a resume reads, is already there).
            self.checkpoint()?;
            self.report.write(&self.out)?;
        }
        Ok(())
    }

    /// Why the loop stops before the next step, if it does.
    fn stop_before_step(&self, max_steps: Option<u64>, tol: f64) -> Option<Stop> {
        let t = self.sim.time();
        if t >= self.t_end - tol {
            let cause = format!("reached t = {t:.6} s (end {} s)", self.t_end);
            return Some(Stop::End(RunStatus::Completed, cause));
        }
        if let Some(m) = max_steps {
            if self.sim.steps() >= m {
                let cause = format!("stopped after max_steps = {m} at t = {t:.6} s");
                return Some(Stop::End(RunStatus::Interrupted, cause));
            }
        }
        if interrupt_requested() {
            let cause = format!("interrupted at t = {t:.6} s");
            return Some(Stop::End(RunStatus::Interrupted, cause));
        }
        None
    }

    /// Step until the end time, a stop or a failure, writing the outputs
    /// as they fall due and a checkpoint every `ck_interval` wall seconds.
    fn step_loop(
        &mut self,
        max_steps: Option<u64>,
        progress: &mut Progress,
    ) -> Result<Stop, SolverError> {
        let mut last_ck = Instant::now();
        let loop_start = Instant::now();
        let tol = 1e-12 * self.t_end.abs().max(1.0);
        let stop = loop {
            if let Some(stop) = self.stop_before_step(max_steps, tol) {
                break stop;
            }
            let law = &self.law;
            let info = match self.sim.step(&|t| law.frame(t)) {
                Ok(info) => info,
                Err(SolverError::Guard(trip)) => break Stop::Guard(trip),
                Err(e) => break Stop::Error(e),
            };
            self.loop_steps += 1;
            self.loop_pairs += info.pairs;
            self.state.dt_limits.count(info.limit);
            self.report.pair_interactions += info.pairs;
            self.outputs_after_step(&info)?;
            progress.update(info.t, self.sim.steps(), info.dt);
            if last_ck.elapsed().as_secs_f64() >= self.ck_interval {
                self.loop_wall = loop_start.elapsed().as_secs_f64();
                self.checkpoint()?;
                self.update_report(RunStatus::Running, "running".into());
                self.report.write(&self.out)?;
                last_ck = Instant::now();
            }
        };
        self.loop_wall = loop_start.elapsed().as_secs_f64();
        Ok(stop)
    }

    /// Close the run as the loop ended: the last checkpoint, the filtered
    /// moments and `run.json` (see the failure convention in the module docs).
    fn finish(mut self, stop: Stop, progress: &mut Progress) -> Result<RunReport, SolverError> {
        let (t, steps) = (self.sim.time(), self.sim.steps());
        match stop {
            Stop::End(status, cause) => {
                progress.finish(status.as_str(), t, steps);
                self.checkpoint()?;
                self.filtered()?;
                self.error_figures();
                self.update_report(status, cause);
                self.report.write(&self.out)?;
                Ok(self.report)
            }
            Stop::Guard(trip) => {
                progress.finish("failed", t, steps);
                self.fail(trip)?;
                Ok(self.report)
            }
            Stop::Error(e) => {
                progress.finish("failed", t, steps);
                self.checkpoint()?;
                self.update_report(RunStatus::Failed, e.to_string());
                self.report.write(&self.out)?;
                Err(e)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_indices_agree_with_due() {
        // For times around every sample time of a long run, the next index
        // is the first sample not yet due: no row is skipped or repeated.
        let iv = 0.01;
        for k in [0u64, 1, 7, 999, 1000, 6000, 123_456] {
            for off in [-1e-6, -1e-12, 0.0, 1e-12, 1e-6, 0.5] {
                let t = (k as f64 + off) * iv;
                let n = next_index(t, iv);
                assert!(
                    n == 0 || due(t, n - 1, iv),
                    "k={k} off={off}: {n} - 1 not due"
                );
                assert!(!due(t, n, iv), "k={k} off={off}: {n} already due");
            }
        }
    }
}
