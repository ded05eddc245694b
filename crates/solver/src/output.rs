//! Files of a run folder: `timeseries.csv`, `timeseries_filtered.csv`,
//! `run.json` and snapshots (`snapshots/snap_00001.vtu` + `snapshots.pvd`).
//!
//! ## `timeseries.csv`
//!
//! One header line, then one row per sample, numbers in shortest
//! round-trip form ([`fmt_num`]). Columns, in order (groups absent when their output is
//! off in the scene):
//!
//! | column | meaning |
//! |---|---|
//! | `t` | time (s) |
//! | `angle_deg` | rotation angle of the motion law (deg) |
//! | `Fx, Fy, Fz` | fluid force on the tank, tank frame (N) — `output.loads` |
//! | `Mx, My, Mz` | moment about the pivot, tank frame (N m) — `output.loads` |
//! | `Fx_world, Fy_world, Fz_world` | the force, world frame (N) — `output.loads` |
//! | `Mx_world, My_world, Mz_world` | the moment about the pivot, world frame (N m) — `output.loads` |
//! | `Ekin, Epot` | kinetic (tank frame) and potential energy (J) — `output.energies` |
//! | `dt` | last time step (s; 0 for the initial row) |
//! | `u_max` | largest particle speed (m/s) |
//! | `penetration, shifting_capped, density_clamped` | guard counters so far |
//!
//! ## `timeseries_filtered.csv` (only with `output.loads`)
//!
//! `t, Mx, My, Mz, Mx_world, My_world, Mz_world` low-pass filtered at
//! `output.filter_cutoff` (taper: [`filter::default_taper`]), then
//! `Mx_nd, My_nd, Mz_nd, Mx_world_nd, My_world_nd, Mz_world_nd`, the
//! filtered moments over [`filter::moment_scale`] (formula:
//! [`filter::MOMENT_ND_FORMULA`], also written in `run.json`).

use crate::filter;
use crate::types::{Energies, GuardCounters, GuardTrip, Loads, Snapshot, SolverError};
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// File name of the time series.
pub const TIMESERIES: &str = "timeseries.csv";
/// File name of the filtered moments.
pub const TIMESERIES_FILTERED: &str = "timeseries_filtered.csv";
/// File name of the run report.
pub const RUN_JSON: &str = "run.json";
/// File name of the snapshot collection.
pub const SNAPSHOTS_PVD: &str = "snapshots.pvd";
/// Folder of the snapshots.
pub const SNAPSHOTS_DIR: &str = "snapshots";
/// Snapshot of the last good state after a guard tripped.
pub const FAILED_STATE: &str = "failed_state.vtu";

/// An output error naming `path` (a leading `path: ` in the message, as
/// the case crate's errors write it, is not repeated).
pub(crate) fn io_err(path: &Path, e: impl std::fmt::Display) -> SolverError {
    let msg = e.to_string();
    let prefix = format!("{}: ", path.display());
    let msg = msg.strip_prefix(&prefix).map(str::to_string).unwrap_or(msg);
    SolverError::Io {
        path: path.to_path_buf(),
        msg,
    }
}

/// A number as CSV text that parses back to the same `f64`: plain decimal
/// for magnitudes in `[1e-4, 1e15)` (and 0), shortest scientific notation
/// otherwise (`3.128e-8`), so tiny values do not print as long zero runs.
pub fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Which optional column groups `timeseries.csv` has.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Columns {
    /// Loads (`output.loads`).
    pub loads: bool,
    /// Energies (`output.energies`).
    pub energies: bool,
    /// Energy audit (`output.energy_audit`).
    pub audit: bool,
    /// Probe names (`[[probes]]`): one `probe_<name>` column each.
    pub probes: Vec<String>,
}

impl Columns {
    /// The groups a scene asks for.
    pub fn of(scene: &slosh_case::Scene) -> Columns {
        let o = &scene.output;
        Columns {
            loads: o.loads,
            energies: o.energies,
            audit: o.energy_audit,
            probes: scene.probes.iter().map(|p| p.name.clone()).collect(),
        }
    }
}

/// Header of `timeseries.csv` for the given column groups.
pub fn timeseries_header(cols: &Columns) -> Vec<String> {
    let mut h = vec!["t", "angle_deg"];
    if cols.loads {
        h.extend([
            "Fx", "Fy", "Fz", "Mx", "My", "Mz", "Fx_world", "Fy_world", "Fz_world", "Mx_world",
            "My_world", "Mz_world", "Fx_fluid", "Fy_fluid", "Fz_fluid", "Mx_fluid", "My_fluid",
            "Mz_fluid",
        ]);
    }
    if cols.energies {
        h.extend(["Ekin", "Epot"]);
    }
    if cols.audit {
        h.extend(crate::audit::COLUMNS);
    }
    let mut h: Vec<String> = h.into_iter().map(String::from).collect();
    h.extend(cols.probes.iter().map(|p| format!("probe_{p}")));
    h.extend(
        [
            "dt",
            "u_max",
            "penetration",
            "shifting_capped",
            "density_clamped",
        ]
        .map(String::from),
    );
    h
}

/// One sample of the time series.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeriesRow {
    /// Time (s).
    pub t: f64,
    /// Motion angle (rad).
    pub angle: f64,
    /// Rotation world-from-tank at `t`, for the world-frame loads.
    pub rotation: [[f64; 3]; 3],
    /// Loads from the wall pressure, when the output is on.
    pub loads: Option<Loads>,
    /// Loads from the fluid's momentum balance (tank frame), when the
    /// output is on.
    pub fluid_loads: Option<Loads>,
    /// Energies, when the output is on.
    pub energies: Option<Energies>,
    /// Energy audit, when the output is on.
    pub audit: Option<crate::audit::EnergyAudit>,
    /// Probe values, in the scene's order.
    pub probes: Vec<f64>,
    /// Last time step (s).
    pub dt: f64,
    /// Largest particle speed (m/s).
    pub u_max: f64,
    /// Guard counters so far.
    pub counters: GuardCounters,
}

fn rotate(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    let mut o = [0.0; 3];
    for (i, oi) in o.iter_mut().enumerate() {
        *oi = r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2];
    }
    o
}

impl TimeSeriesRow {
    /// The row's cells as text, in [`timeseries_header`] order.
    fn cells(&self, cols: &Columns) -> Vec<String> {
        let mut c = vec![fmt_num(self.t), fmt_num(self.angle.to_degrees())];
        if cols.loads {
            let l = self.loads.unwrap_or_default();
            let fw = rotate(&self.rotation, l.force);
            let mw = rotate(&self.rotation, l.moment);
            let lf = self.fluid_loads.unwrap_or_default();
            for v in l
                .force
                .iter()
                .chain(&l.moment)
                .chain(&fw)
                .chain(&mw)
                .chain(&lf.force)
                .chain(&lf.moment)
            {
                c.push(fmt_num(*v));
            }
        }
        if cols.energies {
            let e = self.energies.unwrap_or_default();
            c.push(fmt_num(e.kinetic));
            c.push(fmt_num(e.potential));
        }
        if cols.audit {
            let a = self.audit.unwrap_or_default();
            c.extend(a.values().iter().map(|v| fmt_num(*v)));
        }
        for k in 0..cols.probes.len() {
            c.push(fmt_num(self.probes.get(k).copied().unwrap_or(f64::NAN)));
        }
        c.push(fmt_num(self.dt));
        c.push(fmt_num(self.u_max));
        c.push(self.counters.penetration.to_string());
        c.push(self.counters.shifting_capped.to_string());
        c.push(self.counters.density_clamped.to_string());
        c
    }
}

/// Appends rows to `timeseries.csv`, flushing each one so a crash loses
/// nothing already reported.
#[derive(Debug)]
pub struct TimeSeriesWriter {
    path: PathBuf,
    file: BufWriter<File>,
    cols: Columns,
    rows: u64,
}

impl TimeSeriesWriter {
    /// Create (or replace) the file and write the header.
    pub fn create(path: &Path, cols: Columns) -> Result<TimeSeriesWriter, SolverError> {
        let file = File::create(path).map_err(|e| io_err(path, e))?;
        let header = timeseries_header(&cols).join(",");
        let mut w = TimeSeriesWriter {
            path: path.to_path_buf(),
            file: BufWriter::new(file),
            cols,
            rows: 0,
        };
        writeln!(w.file, "{header}").map_err(|e| io_err(path, e))?;
        w.file.flush().map_err(|e| io_err(path, e))?;
        Ok(w)
    }

    /// Reopen an existing file for a resumed run: check the header, keep the
    /// first `keep_rows` rows and drop the rest (rows written after the
    /// checkpoint being resumed).
    pub fn resume(
        path: &Path,
        cols: Columns,
        keep_rows: u64,
    ) -> Result<TimeSeriesWriter, SolverError> {
        let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
        let header = timeseries_header(&cols).join(",");
        let mut lines = text.split_inclusive('\n');
        match lines.next() {
            Some(h) if h.trim_end() == header => {}
            other => {
                return Err(io_err(
                    path,
                    format!(
                        "line 1: expected the header `{header}`, found `{}`",
                        other.unwrap_or("").trim_end()
                    ),
                ))
            }
        }
        let mut keep = header.len() + 1;
        let mut n = 0;
        for line in lines.take(keep_rows as usize) {
            if !line.ends_with('\n') {
                break; // a partial last line (crash mid-write) is dropped
            }
            keep += line.len();
            n += 1;
        }
        if n < keep_rows {
            return Err(io_err(
                path,
                format!("the checkpoint expects {keep_rows} rows, the file has {n}"),
            ));
        }
        let file = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| io_err(path, e))?;
        file.set_len(keep as u64).map_err(|e| io_err(path, e))?;
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| io_err(path, e))?;
        Ok(TimeSeriesWriter {
            path: path.to_path_buf(),
            file: BufWriter::new(file),
            cols,
            rows: n,
        })
    }

    /// Append a row and flush it.
    pub fn write_row(&mut self, row: &TimeSeriesRow) -> Result<(), SolverError> {
        let line = row.cells(&self.cols).join(",");
        writeln!(self.file, "{line}").map_err(|e| io_err(&self.path, e))?;
        self.file.flush().map_err(|e| io_err(&self.path, e))?;
        self.rows += 1;
        Ok(())
    }

    /// Rows written so far (header excluded).
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// A CSV of numbers read back: header and rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Index of a column.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// A column's values.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.column_index(name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
}

/// Read a CSV written by this module (header + numeric rows); errors name
/// the file and line.
pub fn read_csv(path: &Path) -> Result<Table, SolverError> {
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| io_err(path, "empty file, expected a header line"))?
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let row: Result<Vec<f64>, _> = line.split(',').map(|s| s.trim().parse::<f64>()).collect();
        let row = row.map_err(|e| io_err(path, format!("line {}: {e}", k + 2)))?;
        if row.len() != header.len() {
            return Err(io_err(
                path,
                format!(
                    "line {}: {} values, expected {} as in the header",
                    k + 2,
                    row.len(),
                    header.len()
                ),
            ));
        }
        rows.push(row);
    }
    Ok(Table { header, rows })
}

/// How moments are made non-dimensional (written in `run.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MomentScale {
    /// The formula, [`filter::MOMENT_ND_FORMULA`].
    pub formula: String,
    /// Fluid mass (kg).
    pub m_fluid: f64,
    /// Reference length `D` (m).
    pub length: f64,
    /// What `D` is: `diameter` or `height`.
    pub length_is: String,
    /// Reference frequency (Hz).
    pub f_ref: f64,
    /// `m_fluid D^2 (2 pi f_ref)^2` (N m).
    pub scale: f64,
}

impl MomentScale {
    /// The scale for a fluid mass and reference length.
    pub fn new(m_fluid: f64, length: f64, length_is: &str) -> MomentScale {
        MomentScale {
            formula: filter::MOMENT_ND_FORMULA.into(),
            m_fluid,
            length,
            length_is: length_is.into(),
            f_ref: filter::F_REF,
            scale: filter::moment_scale(m_fluid, length),
        }
    }
}

/// Amplitude figures of the filtered moments over a closing window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MomentFigures {
    /// The window `[t_start, t_end]` (s): the last two excitation periods,
    /// or the last 10 % of the series without a periodic excitation.
    pub window: [f64; 2],
    /// Samples in the window.
    pub samples: usize,
    /// max |M| of the filtered tank-frame moment, per component (N m).
    pub max_abs: [f64; 3],
    /// (max - min) / 2 of the filtered tank-frame moment (N m).
    pub amplitude: [f64; 3],
    /// max |M| of the filtered world-frame moment (N m).
    pub max_abs_world: [f64; 3],
    /// `max_abs` over the scale (non-dimensional).
    pub max_abs_nd: [f64; 3],
    /// `amplitude` over the scale (non-dimensional).
    pub amplitude_nd: [f64; 3],
}

/// Filter the moment columns of `timeseries.csv` into
/// `timeseries_filtered.csv` (see the module docs) and compute the
/// amplitude figures over the last `window_s` seconds (`None`: the last
/// 10 %). Returns `None` when the series has no moment columns or no rows.
pub fn write_filtered(
    timeseries: &Path,
    out: &Path,
    cutoff_hz: f64,
    scale: &MomentScale,
    window_s: Option<f64>,
) -> Result<Option<MomentFigures>, SolverError> {
    let table = read_csv(timeseries)?;
    let names = ["Mx", "My", "Mz", "Mx_world", "My_world", "Mz_world"];
    let Some(t) = table.column("t") else {
        return Ok(None);
    };
    let mut cols = Vec::new();
    for n in names {
        match table.column(n) {
            Some(c) => cols.push(c),
            None => return Ok(None),
        }
    }
    if t.is_empty() {
        return Ok(None);
    }
    let taper = filter::default_taper(cutoff_hz);
    let filtered: Vec<Vec<f64>> = cols
        .iter()
        .map(|c| filter::lowpass(&t, c, cutoff_hz, taper))
        .collect();
    let s = scale.scale;
    let mut text = String::from(
        "t,Mx,My,Mz,Mx_world,My_world,Mz_world,Mx_nd,My_nd,Mz_nd,Mx_world_nd,My_world_nd,Mz_world_nd\n",
    );
    for (i, ti) in t.iter().enumerate() {
        let mut cells = vec![fmt_num(*ti)];
        cells.extend(filtered.iter().map(|c| fmt_num(c[i])));
        cells.extend(filtered.iter().map(|c| fmt_num(c[i] / s)));
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    slosh_case::fsutil::write_atomic(out, text.as_bytes()).map_err(|e| io_err(out, e))?;
    let t_last = *t.last().unwrap();
    let t_first = t[0];
    let w = window_s.unwrap_or(0.1 * (t_last - t_first));
    let lo = (t_last - w).max(t_first);
    let idx: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= lo).collect();
    let mut fig = MomentFigures {
        window: [lo, t_last],
        samples: idx.len(),
        max_abs: [0.0; 3],
        amplitude: [0.0; 3],
        max_abs_world: [0.0; 3],
        max_abs_nd: [0.0; 3],
        amplitude_nd: [0.0; 3],
    };
    for k in 0..3 {
        let (mut lo_v, mut hi_v, mut mx, mut mxw) =
            (f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64);
        for &i in &idx {
            let v = filtered[k][i];
            lo_v = lo_v.min(v);
            hi_v = hi_v.max(v);
            mx = mx.max(v.abs());
            mxw = mxw.max(filtered[k + 3][i].abs());
        }
        fig.max_abs[k] = mx;
        fig.amplitude[k] = 0.5 * (hi_v - lo_v);
        fig.max_abs_world[k] = mxw;
        fig.max_abs_nd[k] = mx / s;
        fig.amplitude_nd[k] = fig.amplitude[k] / s;
    }
    Ok(Some(fig))
}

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

/// The run report, `run.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// Always `slosh-run`.
    pub format: String,
    /// Version of the solver that wrote it.
    pub version: String,
    /// Scene name.
    pub scene: String,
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
    /// Notes about outputs that could not be produced as asked.
    pub warnings: Vec<String>,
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

/// A particle field a snapshot can hold (`output.fields`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SnapshotField {
    /// Velocity relative to the tank (m/s).
    Velocity,
    /// Pressure (Pa).
    Pressure,
    /// Density (kg/m^3).
    Density,
    /// Mass (kg).
    Mass,
    /// Free-surface flag.
    FreeSurface,
    /// Surface normal.
    Normal,
    /// Shifting velocity (m/s).
    Shifting,
}

impl SnapshotField {
    /// Every field, in output order.
    pub const ALL: [SnapshotField; 7] = [
        SnapshotField::Velocity,
        SnapshotField::Pressure,
        SnapshotField::Density,
        SnapshotField::Mass,
        SnapshotField::FreeSurface,
        SnapshotField::Normal,
        SnapshotField::Shifting,
    ];

    /// Name as in the scene and the VTU file.
    pub fn name(self) -> &'static str {
        match self {
            SnapshotField::Velocity => "velocity",
            SnapshotField::Pressure => "pressure",
            SnapshotField::Density => "density",
            SnapshotField::Mass => "mass",
            SnapshotField::FreeSurface => "free_surface",
            SnapshotField::Normal => "normal",
            SnapshotField::Shifting => "shifting",
        }
    }

    /// Parse the scene's `output.fields`.
    pub fn parse_list(names: &[String]) -> Result<Vec<SnapshotField>, SolverError> {
        let mut out: Vec<SnapshotField> = Vec::new();
        for n in names {
            let f = SnapshotField::ALL
                .into_iter()
                .find(|f| f.name() == n)
                .ok_or_else(|| {
                    SolverError::InvalidCase(format!(
                        "output.fields: unknown field `{n}`, expected any of {}",
                        SnapshotField::ALL.map(|f| f.name()).join(", ")
                    ))
                })?;
            if !out.contains(&f) {
                out.push(f);
            }
        }
        Ok(out)
    }
}

/// Write one snapshot as VTU with the given fields (positions are always
/// the points). Returns the names of requested fields the snapshot lacks
/// (the plan did not compute them); they are skipped.
pub fn write_snapshot_vtu(
    path: &Path,
    snap: &Snapshot,
    fields: &[SnapshotField],
) -> Result<Vec<&'static str>, SolverError> {
    use slosh_case::vtu::VtuField;
    let mut missing = Vec::new();
    let mut out: Vec<VtuField> = Vec::new();
    for &f in fields {
        match f {
            SnapshotField::Velocity => out.push(VtuField::Vector("velocity", &snap.velocity)),
            SnapshotField::Pressure => out.push(VtuField::Scalar("pressure", &snap.pressure)),
            SnapshotField::Density => out.push(VtuField::Scalar("density", &snap.density)),
            SnapshotField::Mass => out.push(VtuField::Scalar("mass", &snap.mass)),
            SnapshotField::FreeSurface => match &snap.free_surface {
                Some(v) => out.push(VtuField::Int("free_surface", v)),
                None => missing.push(f.name()),
            },
            SnapshotField::Normal => match &snap.normal {
                Some(v) => out.push(VtuField::Vector("normal", v)),
                None => missing.push(f.name()),
            },
            SnapshotField::Shifting => match &snap.shifting {
                Some(v) => out.push(VtuField::Vector("shifting", v)),
                None => missing.push(f.name()),
            },
        }
    }
    slosh_case::vtu::write_points_vtu(path, &snap.position, &out).map_err(|e| io_err(path, e))?;
    Ok(missing)
}

/// Writes numbered snapshots into `snapshots/` of a run folder and keeps
/// `snapshots.pvd` valid after each one (rewritten atomically).
#[derive(Debug, Clone)]
pub struct SnapshotWriter {
    dir: PathBuf,
    fields: Vec<SnapshotField>,
    entries: Vec<(f64, String)>,
    missing: Vec<&'static str>,
}

impl SnapshotWriter {
    /// A writer for run folder `dir`, continuing after `entries` (time,
    /// path relative to `dir`) of earlier snapshots; creates `snapshots/`.
    pub fn new(
        dir: &Path,
        fields: Vec<SnapshotField>,
        entries: Vec<(f64, String)>,
    ) -> Result<SnapshotWriter, SolverError> {
        let sub = dir.join(SNAPSHOTS_DIR);
        std::fs::create_dir_all(&sub).map_err(|e| io_err(&sub, e))?;
        let w = SnapshotWriter {
            dir: dir.to_path_buf(),
            fields,
            entries,
            missing: Vec::new(),
        };
        w.write_pvd()?;
        Ok(w)
    }

    fn write_pvd(&self) -> Result<(), SolverError> {
        let path = self.dir.join(SNAPSHOTS_PVD);
        slosh_case::vtu::write_pvd(&path, &self.entries).map_err(|e| io_err(&path, e))
    }

    /// Write the next snapshot and update the collection; returns its path
    /// relative to the run folder.
    pub fn write(&mut self, snap: &Snapshot) -> Result<String, SolverError> {
        let rel = format!("{SNAPSHOTS_DIR}/snap_{:05}.vtu", self.entries.len() + 1);
        let missing = write_snapshot_vtu(&self.dir.join(&rel), snap, &self.fields)?;
        for m in missing {
            if !self.missing.contains(&m) {
                self.missing.push(m);
            }
        }
        self.entries.push((snap.t, rel.clone()));
        self.write_pvd()?;
        Ok(rel)
    }

    /// Snapshots so far (time, relative path).
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Requested fields the solver did not provide.
    pub fn missing_fields(&self) -> &[&'static str] {
        &self.missing
    }
}
