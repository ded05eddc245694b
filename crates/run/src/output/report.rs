//! `run.json`: the run report.

use super::*;

/// State of a run in `run.json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// The run is in progress (or was killed without a chance to say so).
    Running,
    /// The run reached its end time.
    Completed,
    /// A guard stopped the run; the last good state is on disk.
    Failed,
    /// Stopped on request (Ctrl-C or a step limit); resumable.
    Interrupted,
}

impl RunStatus {
    /// Whether a command should exit with success: only `Completed`.
    pub fn is_success(self) -> bool {
        self == RunStatus::Completed
    }

    /// The status as written in `run.json`.
    pub fn as_str(self) -> &'static str {
        match self {
            RunStatus::Running => "running",
            RunStatus::Completed => "completed",
            RunStatus::Failed => "failed",
            RunStatus::Interrupted => "interrupted",
        }
    }
}

/// Paths of a run's outputs, relative to the run folder.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct OutputPaths {
    /// The scene the run was made from (TOML).
    pub scene: String,
    /// `timeseries.csv`.
    pub timeseries: String,
    /// `timeseries_filtered.csv`, when written.
    pub timeseries_filtered: Option<String>,
    /// `snapshots.pvd`, when snapshots are on.
    pub snapshots_pvd: Option<String>,
    /// Number of snapshots written.
    pub snapshots: usize,
    /// `checkpoint.npz`, when written.
    pub checkpoint: Option<String>,
    /// `failed_state.vtu`, after a guard trip.
    pub failed_state: Option<String>,
}

/// How often each limit of the time step set the step (`run.json`
/// `dt_limits`), and which set the last one.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DtLimits {
    /// Steps set by the sound speed, `C h / (c0 + U_max)`.
    pub cfl: u64,
    /// By the accelerations, `0.25 sqrt(h / |a|max)`.
    pub force: u64,
    /// By the viscosity, `0.125 h^2 / nu`.
    pub viscous: u64,
    /// By the surface tension, `0.25 sqrt(rho0 h^3 / (2 pi sigma))`.
    pub capillary: u64,
    /// By `time.fixed_dt`.
    pub fixed: u64,
    /// By the cap `time.max_dt`.
    pub max_dt: u64,
    /// The limit of the last step (`None` before the first).
    pub last: Option<StepLimit>,
}

impl DtLimits {
    /// Count a step set by `limit`.
    pub fn count(&mut self, limit: StepLimit) {
        *self.get_mut(limit) += 1;
        self.last = Some(limit);
    }

    /// Steps set by `limit`.
    pub fn get(&self, limit: StepLimit) -> u64 {
        match limit {
            StepLimit::Cfl => self.cfl,
            StepLimit::Force => self.force,
            StepLimit::Viscous => self.viscous,
            StepLimit::Capillary => self.capillary,
            StepLimit::Fixed => self.fixed,
            StepLimit::MaxDt => self.max_dt,
        }
    }

    fn get_mut(&mut self, limit: StepLimit) -> &mut u64 {
        match limit {
            StepLimit::Cfl => &mut self.cfl,
            StepLimit::Force => &mut self.force,
            StepLimit::Viscous => &mut self.viscous,
            StepLimit::Capillary => &mut self.capillary,
            StepLimit::Fixed => &mut self.fixed,
            StepLimit::MaxDt => &mut self.max_dt,
        }
    }

    /// Steps counted.
    pub fn total(&self) -> u64 {
        StepLimit::ALL.iter().map(|&l| self.get(l)).sum()
    }
}

/// The options a run was started with, as given (`None`: the scene's
/// value), recorded in `run.json` and applied again when the run resumes.
/// Per-session options (progress display, a step limit) are not recorded.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StartOptions {
    /// End time given on the command line (`--t-end`), else `None`; the
    /// resolved end time is [`RunReport::t_end`].
    pub t_end: Option<f64>,
    /// Wall-clock seconds between checkpoints (`--checkpoint-interval`).
    pub checkpoint_interval: Option<f64>,
    /// The GPU adapter asked for (`--adapter`).
    pub adapter: Option<String>,
}

/// The run report, `run.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// Always `slosh-run`.
    pub format: String,
    /// Version of the solver that wrote it.
    pub version: String,
    /// Scene name.
    pub scene: String,
    /// The backend that ran it (`cpu`, `gpu`).
    #[serde(default)]
    pub backend: String,
    /// The device it ran on (the GPU adapter, or the CPU's threads).
    #[serde(default)]
    pub device: String,
    /// Run state.
    pub status: RunStatus,
    /// One-line cause of the status.
    pub cause: String,
    /// The guard that stopped a failed run.
    pub failure: Option<GuardTrip>,
    /// Steps taken.
    pub steps: u64,
    /// Physical time reached (s).
    pub t: f64,
    /// Target end time (s).
    pub t_end: f64,
    /// Wall-clock time of the whole run, over all resumes (s).
    pub wall_s: f64,
    /// Fluid particles.
    pub n_particles: usize,
    /// Boundary elements.
    pub n_elements: usize,
    /// Fluid-fluid pair interactions evaluated, whole run.
    pub pair_interactions: u64,
    /// Pair interactions per wall second, this session's stepping loop.
    pub pair_interactions_per_s: f64,
    /// Particles times steps per wall second, this session's stepping loop.
    pub particle_steps_per_s: f64,
    /// Guard counters.
    pub counters: GuardCounters,
    /// Which limit set the time step, how often (whole run).
    #[serde(default)]
    pub dt_limits: DtLimits,
    /// Share of particle-steps on which the wall bounce (the penetration
    /// guard) acted: `counters.penetration / (n_particles steps)`.
    #[serde(default)]
    pub penetration_share: f64,
    /// The plan of passes, as the solver serialises it.
    pub plan: serde_json::Value,
    /// How moments are made non-dimensional (with loads on).
    pub moment_scale: Option<MomentScale>,
    /// Amplitudes of the filtered moments (with loads on).
    pub moments: Option<MomentFigures>,
    /// Output files.
    pub outputs: OutputPaths,
    /// Times this run was resumed from a checkpoint.
    pub resumed: u32,
    /// The options the run was started with (a resumed run keeps them).
    #[serde(default)]
    pub options: StartOptions,
    /// Notes about outputs that could not be produced as asked.
    pub warnings: Vec<String>,
    /// Error figures against the references the scene has (analytic at
    /// rest, the linear sloshing frequency of a box, probe reference
    /// series); see `output::errors`.
    #[serde(default)]
    pub errors: Vec<super::errors::ErrorFigure>,
    /// The tank's first linear sloshing mode and the forcing against it,
    /// when the caller computed it (`slosh run` does, on a coarse grid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_modes: Option<LinearModes>,
    /// The highest liquid next to each head over the run (see
    /// `output::heads`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heads: Option<super::heads::HeadHeights>,
}

/// The first linear sloshing mode of the tank at rest (docs/modes.md) and
/// each periodic forcing of the scene as a fraction of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearModes {
    /// Frequency of the first mode (Hz).
    pub first_mode_hz: f64,
    /// Its shape (`longitudinal 1`, `transverse 1`, `azimuthal 1`, ...).
    pub first_mode: String,
    /// Grid cells across the liquid depth it was computed with.
    pub cells_across_depth: usize,
    /// The scene's periodic motions against it.
    pub forcing: Vec<ForcingRatio>,
    /// The lowest mode swaying the liquid along `x` and along `y` (where
    /// the modes computed hold one): the reference of `slosh.frequency`
    /// for a tank other than a plain box.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub along: Vec<AxisMode>,
}

/// The lowest mode swaying the liquid along a horizontal axis of the tank
/// frame (one half-wave along it and none across, or a round surface's
/// `azimuthal 1`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisMode {
    /// `x` or `y`.
    pub axis: String,
    /// Its frequency (Hz).
    pub frequency_hz: f64,
    /// Its shape (`longitudinal 1`, `transverse 1`, `azimuthal 1`, ...).
    pub mode: String,
}

/// A periodic motion of the scene against the first mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForcingRatio {
    /// `motion.rotation` or `motion.translation`.
    pub motion: String,
    /// Its frequency (Hz).
    pub frequency_hz: f64,
    /// `frequency_hz / first_mode_hz`.
    pub ratio_to_first_mode: f64,
}

impl RunReport {
    /// Write `run.json` in `dir` atomically.
    pub fn write(&self, dir: &Path) -> Result<(), SolverError> {
        let path = dir.join(RUN_JSON);
        let text = serde_json::to_string_pretty(self).map_err(|e| io_err(&path, e))?;
        slosh_case::fsutil::write_atomic(&path, text.as_bytes()).map_err(|e| io_err(&path, e))
    }

    /// Read a `run.json`.
    pub fn read(path: &Path) -> Result<RunReport, SolverError> {
        let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
        serde_json::from_str(&text).map_err(|e| io_err(path, e))
    }
}
