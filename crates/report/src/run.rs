//! `slosh report run/`: the plots of a run folder (docs/report.md).

use crate::chart::{write_figure, Figure, Panel, Series};
use crate::error::{ReportError, Result};
use slosh_run::output::{read_csv, RunReport, Table, RUN_JSON, TIMESERIES, TIMESERIES_FILTERED};
use std::path::{Path, PathBuf};

/// Folder of the plots inside a run folder.
pub const PLOTS_DIR: &str = "plots";

/// File stems of the plots (each written as `.png` and `.svg`).
pub const MOTION: &str = "motion_moment";
/// See [`MOTION`].
pub const ENERGY: &str = "energy";
/// See [`MOTION`].
pub const GUARDS: &str = "guards";

/// The guard counter columns of `timeseries.csv`.
const GUARD_COLUMNS: [&str; 3] = ["penetration", "shifting_capped", "spray_clamped"];

fn read(path: &Path) -> Result<Table> {
    read_csv(path).map_err(|e| ReportError::Read {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

fn column(t: &Table, name: &str, path: &Path) -> Result<Vec<f64>> {
    t.column(name).ok_or_else(|| ReportError::Missing {
        path: path.display().to_string(),
        message: format!("no column `{name}`"),
    })
}

/// `x` with four significant figures, in plain notation when it reads so.
fn number(x: f64) -> String {
    if (1e-3..1e4).contains(&x.abs()) {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

fn series(name: &str, x: &[f64], y: Vec<f64>) -> Series {
    Series::line(name, x.to_vec(), y)
}

/// Draw the plots of the run in `dir` into `dir/plots/`: the motion angle
/// and the filtered non-dimensional moment, the energies, the guard
/// counters. Returns the files written (PNG and SVG of each).
pub fn run_report(dir: &Path) -> Result<Vec<PathBuf>> {
    let json = dir.join(RUN_JSON);
    let report = RunReport::read(&json).map_err(|e| ReportError::Read {
        path: json.display().to_string(),
        message: e.to_string(),
    })?;
    let ts_path = dir.join(TIMESERIES);
    let ts = read(&ts_path)?;
    let t = column(&ts, "t", &ts_path)?;
    let out = dir.join(PLOTS_DIR);
    let title = |what: &str| {
        format!(
            "{}: {what} ({}, t = {:.3} s)",
            report.scene,
            report.status.as_str(),
            report.t
        )
    };
    let mut written = Vec::new();

    // Motion and moment, as the seed's figures 3 and 4: the rotation angle
    // unless the motion only translates, the pivot's displacement when it
    // translates.
    let angle = column(&ts, "angle_deg", &ts_path)?;
    let translates = ts.column_index("dx").is_some();
    let mut panels = Vec::new();
    if !translates || angle.iter().any(|&a| a != 0.0) {
        panels.push(Panel {
            x_label: "t (s)".into(),
            y_label: "motion angle (deg)".into(),
            series: vec![series("rotation angle", &t, angle)],
            ..Default::default()
        });
    }
    if translates {
        let mut s = Vec::new();
        for c in ["dx", "dy", "dz"] {
            let mm = column(&ts, c, &ts_path)?.iter().map(|v| 1e3 * v).collect();
            s.push(series(&format!("{c} (world frame)"), &t, mm));
        }
        panels.push(Panel {
            x_label: "t (s)".into(),
            y_label: "pivot displacement (mm)".into(),
            series: s,
            ..Default::default()
        });
    }
    let filtered = dir.join(TIMESERIES_FILTERED);
    if filtered.is_file() {
        let tf = read(&filtered)?;
        let tt = column(&tf, "t", &filtered)?;
        let y_label = match &report.moment_scale {
            Some(m) => format!("filtered moment M* = M / {} N m (-)", number(m.scale)),
            None => "filtered moment M* (-)".into(),
        };
        let mut s = Vec::new();
        for c in ["Mx", "My", "Mz"] {
            s.push(series(
                &format!("{c}* (tank frame)"),
                &tt,
                column(&tf, &format!("{c}_nd"), &filtered)?,
            ));
        }
        panels.push(Panel {
            x_label: "t (s)".into(),
            y_label,
            series: s,
            ..Default::default()
        });
    } else if ts.column_index("My").is_some() {
        let s = ["Mx", "My", "Mz"]
            .iter()
            .map(|c| {
                Ok(series(
                    &format!("{c} (tank frame)"),
                    &t,
                    column(&ts, c, &ts_path)?,
                ))
            })
            .collect::<Result<Vec<_>>>()?;
        panels.push(Panel {
            x_label: "t (s)".into(),
            y_label: "moment about the pivot (N m)".into(),
            series: s,
            ..Default::default()
        });
    }
    let height = 450 * panels.len() as u32;
    let fig = Figure {
        title: title("motion and moment"),
        panels,
        size: (1200, height.max(450)),
    };
    written.extend(write_figure(&fig, &out.join(MOTION))?);

    // Energies, from their values at the start.
    if ts.column_index("Ekin").is_some() {
        let mut s = Vec::new();
        let mut total = vec![0.0; t.len()];
        for (c, name) in [
            ("Ekin", "Ekin"),
            ("Epot", "Epot - Epot(0)"),
            ("Eint", "Eint - Eint(0)"),
        ] {
            let Some(v) = ts.column(c) else { continue };
            let v0 = if c == "Ekin" {
                0.0
            } else {
                v.first().copied().unwrap_or(0.0)
            };
            let d: Vec<f64> = v.iter().map(|x| x - v0).collect();
            for (a, b) in total.iter_mut().zip(&d) {
                *a += b;
            }
            s.push(series(name, &t, d));
        }
        let ekin0 = ts
            .column("Ekin")
            .and_then(|v| v.first().copied())
            .unwrap_or(0.0);
        s.push(series(
            "total change",
            &t,
            total.iter().map(|x| x - ekin0).collect(),
        ));
        let fig = Figure {
            title: title("energies"),
            panels: vec![Panel {
                x_label: "t (s)".into(),
                y_label: "energy change (J)".into(),
                series: s,
                ..Default::default()
            }],
            size: (1200, 700),
        };
        written.extend(write_figure(&fig, &out.join(ENERGY))?);
    }

    // Guard counters.
    let s = GUARD_COLUMNS
        .iter()
        .filter_map(|c| ts.column(c).map(|v| series(c, &t, v)))
        .collect::<Vec<_>>();
    if !s.is_empty() {
        let fig = Figure {
            title: title("guard counters"),
            panels: vec![Panel {
                x_label: "t (s)".into(),
                y_label: "events so far (count)".into(),
                series: s,
                ..Default::default()
            }],
            size: (1200, 700),
        };
        written.extend(write_figure(&fig, &out.join(GUARDS))?);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_read_plainly() {
        assert_eq!(super::number(3.55312), "3.553");
        assert_eq!(super::number(0.0123456), "0.01235");
        assert_eq!(super::number(1234.4), "1234");
        assert_eq!(super::number(1.5e6), "1.500e6");
    }
}
