//! Opening a run: the settings resolved from the scene and the options,
//! the run folder prepared (fresh, replaced with `force`, or resumed from
//! its checkpoint), the writers and the initial report.

use super::{Driver, RunOptions, SCENE_COPY};
use crate::checkpoint::{read_checkpoint, DriverState, CHECKPOINT};
use crate::output::heads::HeadHeights;
use crate::output::{
    io_err, Columns, MomentScale, OutputPaths, RunReport, RunStatus, SnapshotField, SnapshotWriter,
    StartOptions, TimeSeriesWriter, FAILED_STATE, RUN_JSON, SNAPSHOTS_DIR, SNAPSHOTS_PVD,
    TIMESERIES, TIMESERIES_FILTERED,
};
use slosh_case::scene::{Scene, Tank};
use slosh_case::Case;
use slosh_solver::motion::MotionLaw;
use slosh_solver::{Backend, SolverError};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Reference length of the non-dimensional moment: the diameter of a
/// cylinder or sphere, otherwise the tank's height (bounding box in z).
pub fn reference_length(case: &Case) -> (f64, &'static str) {
    match &case.meta.scene.tank {
        Tank::Cylinder { radius, .. } | Tank::Sphere { radius } => (2.0 * radius, "diameter"),
        _ => (case.meta.tank_max[2] - case.meta.tank_min[2], "height"),
    }
}

/// Outputs a run writes; removed from a folder reused with `force`.
const OUTPUTS: [&str; 7] = [
    RUN_JSON,
    SCENE_COPY,
    TIMESERIES,
    TIMESERIES_FILTERED,
    SNAPSHOTS_PVD,
    CHECKPOINT,
    FAILED_STATE,
];

fn prepare_dir(out: &Path, opts: &RunOptions) -> Result<(), SolverError> {
    if opts.resume {
        if !out.join(CHECKPOINT).is_file() {
            return Err(io_err(
                out,
                format!("cannot resume: no {CHECKPOINT} in the run folder"),
            ));
        }
        return remove_temp_files(out);
    }
    if out.exists() {
        let non_empty = std::fs::read_dir(out)
            .map_err(|e| io_err(out, e))?
            .next()
            .is_some();
        if non_empty {
            if !opts.force {
                return Err(io_err(
                    out,
                    "the run folder exists and is not empty; use --force to replace its outputs or --resume to continue",
                ));
            }
            for name in OUTPUTS {
                let p = out.join(name);
                if p.is_file() {
                    std::fs::remove_file(&p).map_err(|e| io_err(&p, e))?;
                }
            }
            let snaps = out.join(SNAPSHOTS_DIR);
            if snaps.is_dir() {
                std::fs::remove_dir_all(&snaps).map_err(|e| io_err(&snaps, e))?;
            }
            remove_temp_files(out)?;
        }
    }
    std::fs::create_dir_all(out).map_err(|e| io_err(out, e))
}

/// Remove what writes killed mid-way left in the run folder and its
/// snapshot folder (temporary files never renamed into place).
fn remove_temp_files(out: &Path) -> Result<(), SolverError> {
    for dir in [out.to_path_buf(), out.join(SNAPSHOTS_DIR)] {
        if dir.is_dir() {
            slosh_case::fsutil::remove_temp_files(&dir).map_err(|e| io_err(&dir, e))?;
        }
    }
    Ok(())
}

/// Folder to resolve a relative motion-table path against: the case's
/// folder when the table is found there, else the working directory (the
/// case crate resolves scene paths against the scene's folder at seeding).
fn motion_dir(scene: &Scene, case_dir: &Path) -> PathBuf {
    if let Some(t) = &scene.motion.table {
        if t.path.is_relative() && !case_dir.join(&t.path).exists() {
            return PathBuf::from(".");
        }
    }
    case_dir.to_path_buf()
}

fn positive(name: &str, v: f64) -> Result<f64, SolverError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SolverError::InvalidCase(format!(
            "{name} must be a positive number, got {v}"
        )))
    }
}

/// The options a run goes on with, and the record of them for `run.json`.
/// A fresh run records `opts` as given. A resumed run applies again what
/// its `run.json` recorded where `opts` gives nothing: the end time is the
/// one the run was started to (a different `t_end` is refused: it would
/// make another run of the same folder), the checkpoint interval and the
/// adapter are the recorded ones unless given again (they change how the
/// run goes on, not what it computes; the new values are recorded).
pub(super) fn start_options(opts: &RunOptions) -> Result<(RunOptions, StartOptions), SolverError> {
    let given = StartOptions {
        t_end: opts.t_end,
        checkpoint_interval: opts.checkpoint_interval_wall_s,
        adapter: opts.adapter.clone(),
    };
    if !opts.resume {
        return Ok((opts.clone(), given));
    }
    let path = opts.out_dir.join(RUN_JSON);
    if !opts.out_dir.join(CHECKPOINT).is_file() {
        return Err(io_err(
            &opts.out_dir,
            format!("cannot resume: no {CHECKPOINT} in the run folder"),
        ));
    }
    if !path.is_file() {
        return Err(io_err(
            &path,
            format!("cannot resume: no {RUN_JSON} in the run folder"),
        ));
    }
    let old = RunReport::read(&path)?;
    if let Some(v) = opts.t_end {
        if v != old.t_end {
            let how = match old.options.t_end {
                Some(_) => format!("--t-end {}", old.t_end),
                None => "the scene's end time".to_string(),
            };
            return Err(SolverError::InvalidCase(format!(
                "{}: the run was started to t = {} s ({how}); --t-end {v} conflicts: a resumed run keeps the options it was started with (start a new run to change the end time)",
                path.display(),
                old.t_end
            )));
        }
    }
    let mut run = opts.clone();
    run.t_end = Some(old.t_end);
    run.checkpoint_interval_wall_s = opts
        .checkpoint_interval_wall_s
        .or(old.options.checkpoint_interval);
    run.adapter = opts.adapter.clone().or(old.options.adapter.clone());
    let record = StartOptions {
        t_end: old.options.t_end,
        checkpoint_interval: run.checkpoint_interval_wall_s,
        adapter: run.adapter.clone(),
    };
    Ok((run, record))
}

/// The run's settings, from the scene and the options.
pub(super) struct Settings {
    law: MotionLaw,
    t_end: f64,
    ts_interval: f64,
    snap_interval: Option<f64>,
    ck_interval: f64,
    fields: Vec<SnapshotField>,
    /// The resolved scene, as copied to (or checked against) `scene.toml`.
    scene_text: String,
    cols: Columns,
    /// Folder the probes' reference tables are relative to.
    case_dir: PathBuf,
    /// The options as recorded in `run.json`.
    record: StartOptions,
}

impl Settings {
    /// Resolve and check the motion law, the end time and the intervals.
    pub(super) fn resolve(
        case: &Case,
        case_dir: &Path,
        opts: &RunOptions,
        record: StartOptions,
    ) -> Result<Settings, SolverError> {
        let scene = &case.meta.scene;
        let law = MotionLaw::from_scene(&scene.motion, &motion_dir(scene, case_dir))?;
        let t_end = opts
            .t_end
            .or(scene.time.end)
            .or(law.default_end_time())
            .unwrap_or(1.0);
        if !t_end.is_finite() {
            return Err(SolverError::InvalidCase(format!(
                "end time must be finite, got {t_end}"
            )));
        }
        let ts_interval = positive(
            "output.timeseries_interval",
            scene.output.timeseries_interval,
        )?;
        let snap_interval = scene
            .output
            .snapshot_interval
            .map(|v| positive("output.snapshot_interval", v))
            .transpose()?;
        let ck_interval = positive(
            "checkpoint interval",
            opts.checkpoint_interval_wall_s
                .unwrap_or(scene.output.checkpoint_interval),
        )?;
        let fields = SnapshotField::parse_list(&scene.output.fields)?;
        let scene_text = scene
            .to_toml_string()
            .map_err(|e| io_err(&opts.out_dir.join(SCENE_COPY), e))?;
        Ok(Settings {
            law,
            t_end,
            ts_interval,
            snap_interval,
            ck_interval,
            fields,
            scene_text,
            cols: Columns::of(scene),
            case_dir: case_dir.to_path_buf(),
            record,
        })
    }
}

/// Prepare the run folder and start the simulation and the time series:
/// afresh (the scene copied to `scene.toml`), or from the folder's
/// checkpoint when resuming (the scene must be the one copied there).
fn open_run<B: Backend>(
    case: &Case,
    opts: &RunOptions,
    s: &Settings,
) -> Result<(B, DriverState, TimeSeriesWriter), SolverError> {
    let out = &opts.out_dir;
    prepare_dir(out, opts)?;
    let scene_path = out.join(SCENE_COPY);
    if !opts.resume {
        slosh_case::fsutil::write_atomic(&scene_path, s.scene_text.as_bytes())
            .map_err(|e| io_err(&scene_path, e))?;
        let sim = B::start(case)?;
        let ts = TimeSeriesWriter::create(&out.join(TIMESERIES), s.cols.clone())?;
        return Ok((sim, DriverState::default(), ts));
    }
    let old = std::fs::read_to_string(&scene_path).map_err(|e| io_err(&scene_path, e))?;
    if old != s.scene_text {
        return Err(SolverError::InvalidCase(format!(
            "{}: the run folder was made from a different scene than this case's; run it afresh elsewhere",
            scene_path.display()
        )));
    }
    let (ck, mut state) = read_checkpoint(&out.join(CHECKPOINT))?;
    let sim = B::resume(case, &ck)?;
    state.resumed += 1;
    let ts = TimeSeriesWriter::resume(&out.join(TIMESERIES), s.cols.clone(), state.rows)?;
    Ok((sim, state, ts))
}

/// The snapshot writer (with `output.snapshot_interval`), holding the
/// snapshots a resumed run has already written.
fn snapshot_writer(
    out: &Path,
    s: &Settings,
    state: &DriverState,
) -> Result<Option<SnapshotWriter>, SolverError> {
    if s.snap_interval.is_none() {
        return Ok(None);
    }
    let entries: Vec<(f64, String)> = state
        .snapshot_t
        .iter()
        .copied()
        .zip(state.snapshots.iter().cloned())
        .collect();
    Ok(Some(SnapshotWriter::new(out, s.fields.clone(), entries)?))
}

/// The report of a run starting (or resuming) in `out`.
fn new_report<B: Backend>(
    case: &Case,
    out: &Path,
    sim: &B,
    state: &DriverState,
    s: &Settings,
) -> Result<RunReport, SolverError> {
    let m_fluid: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    let (length, length_is) = reference_length(case);
    let plan = serde_json::to_value(sim.plan()).map_err(|e| io_err(&out.join(RUN_JSON), e))?;
    Ok(RunReport {
        format: "slosh-run".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        scene: case.meta.scene.name.clone(),
        backend: B::NAME.into(),
        device: sim.device(),
        status: RunStatus::Running,
        cause: "running".into(),
        failure: None,
        steps: sim.steps(),
        t: sim.time(),
        t_end: s.t_end,
        wall_s: state.wall_s,
        n_particles: sim.n_particles(),
        n_elements: sim.n_elements(),
        pair_interactions: state.pairs,
        pair_interactions_per_s: 0.0,
        particle_steps_per_s: 0.0,
        penetration_share: 0.0,
        counters: sim.counters(),
        dt_limits: state.dt_limits.clone(),
        plan,
        moment_scale: s
            .cols
            .loads
            .then(|| MomentScale::new(m_fluid, length, length_is)),
        moments: None,
        outputs: OutputPaths {
            scene: SCENE_COPY.into(),
            timeseries: TIMESERIES.into(),
            snapshots_pvd: s.snap_interval.map(|_| SNAPSHOTS_PVD.into()),
            ..Default::default()
        },
        resumed: state.resumed,
        options: s.record.clone(),
        warnings: Vec::new(),
        errors: Vec::new(),
        linear_modes: None,
        heads: state.heads.clone(),
    })
}

impl<'a, B: Backend> Driver<'a, B> {
    /// Open (or resume) the run folder and set up the writers and the report.
    pub(super) fn open(
        case: &'a Case,
        opts: &RunOptions,
        s: Settings,
    ) -> Result<Self, SolverError> {
        let out = opts.out_dir.clone();
        let (sim, mut state, ts) = open_run::<B>(case, opts, &s)?;
        if state.heads.is_none() {
            // A fresh run, or a checkpoint of a run made before the figure:
            // the heads are sampled from here on.
            state.heads = Some(HeadHeights::new(&case.meta));
        }
        let snaps = snapshot_writer(&out, &s, &state)?;
        let mut report = new_report(case, &out, &sim, &state, &s)?;
        report.linear_modes = opts.linear_modes.clone();
        report.warnings = opts.warnings.clone();
        let wall_before = state.wall_s;
        Ok(Driver {
            case,
            out,
            law: s.law,
            case_dir: s.case_dir,
            sim,
            ts,
            snaps,
            state,
            report,
            t_end: s.t_end,
            ts_interval: s.ts_interval,
            snap_interval: s.snap_interval,
            ck_interval: s.ck_interval,
            cols: s.cols,
            session_start: Instant::now(),
            wall_before,
            loop_wall: 0.0,
            loop_steps: 0,
            loop_pairs: 0,
        })
    }
}
