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
//! | `dx, dy, dz` | displacement of the pivot, world frame (m) — only when the motion translates (`motion.translation` or `motion.table`) |
//! | `Fx, Fy, Fz` | fluid force on the tank, tank frame (N) — `output.loads` |
//! | `Mx, My, Mz` | moment about the pivot, tank frame (N m) — `output.loads` |
//! | `Fx_world, Fy_world, Fz_world` | the force, world frame (N) — `output.loads` |
//! | `Mx_world, My_world, Mz_world` | the moment about the pivot, world frame (N m) — `output.loads` |
//! | `Fx_fluid ... Mz_fluid` | the load from the fluid's momentum balance, tank frame — `output.loads` |
//! | `Ekin, Epot` | kinetic (tank frame) and potential energy (J) — `output.energies` |
//! | `Eint, W_...` | internal energy and the work of each term (J), [`slosh_solver::audit::COLUMNS`] — `output.energy_audit` |
//! | `probe_<name>` | each `[[probes]]` entry: height (m) or pressure (Pa) |
//! | `dt` | last time step (s; 0 for the initial row) |
//! | `u_max` | largest particle speed (m/s) |
//! | `penetration, shifting_capped, spray_clamped` | guard counters so far (`penetration`: wall bounces) |
//!
//! ## `timeseries_filtered.csv` (only with `output.loads`)
//!
//! `t, Mx, My, Mz, Mx_world, My_world, Mz_world` low-pass filtered at
//! `output.filter_cutoff` (taper: [`filter::default_taper`]), then
//! `Mx_nd, My_nd, Mz_nd, Mx_world_nd, My_world_nd, Mz_world_nd`, the
//! filtered moments over [`filter::moment_scale`] (formula:
//! [`filter::MOMENT_ND_FORMULA`], also written in `run.json`).

use crate::filter;
use serde::{Deserialize, Serialize};
use slosh_solver::{Energies, GuardCounters, GuardTrip, Loads, Snapshot, SolverError, StepLimit};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub mod errors;
mod filtered;
pub mod heads;
mod report;
mod snapshots;
pub use filtered::*;
pub use report::*;
pub use snapshots::*;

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
    /// The pivot's displacement (a motion that translates:
    /// `motion.translation` or `motion.table`).
    pub displacement: bool,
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
            displacement: scene.motion.translation.is_some() || scene.motion.table.is_some(),
            probes: scene.probes.iter().map(|p| p.name.clone()).collect(),
        }
    }
}

/// Header of `timeseries.csv` for the given column groups.
pub fn timeseries_header(cols: &Columns) -> Vec<String> {
    let mut h = vec!["t", "angle_deg"];
    if cols.displacement {
        h.extend(["dx", "dy", "dz"]);
    }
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
        h.extend(slosh_solver::audit::COLUMNS);
    }
    let mut h: Vec<String> = h.into_iter().map(String::from).collect();
    h.extend(cols.probes.iter().map(|p| format!("probe_{p}")));
    h.extend(
        [
            "dt",
            "u_max",
            "penetration",
            "shifting_capped",
            "spray_clamped",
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
    /// Displacement of the pivot, world frame (m).
    pub displacement: [f64; 3],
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
    pub audit: Option<slosh_solver::audit::EnergyAudit>,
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
        if cols.displacement {
            c.extend(self.displacement.iter().map(|&v| fmt_num(v)));
        }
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
        c.push(self.counters.spray_clamped.to_string());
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
