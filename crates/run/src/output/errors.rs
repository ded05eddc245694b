//! Error figures of a run against the references its scene has, for
//! `run.json` (`errors`), computed from `timeseries.csv` at the end:
//!
//! - **at rest** (a still tank whose liquid starts level): the wall load and the momentum-balance
//!   load along gravity against the liquid's weight, pressure sensors
//!   against `rho0 g (level - z)` and height gauges against the fill
//!   level, each as a mean over the run's second half;
//! - **free sloshing** (the motion ending in a held pose before the end):
//!   the frequency of the horizontal wall force after the motion has
//!   stopped, along the axis the motion pushed the liquid along, against
//!   the linear mode that sways the liquid along it: for a box without baffles
//!   the first mode `omega^2 = g k tanh(k h)`, `k = pi / L`; for any other
//!   tank the lowest swaying mode that `slosh modes` found for run.json's
//!   `linear_modes` (`along`), when the caller computed them;
//! - **probes with a `reference`**: the RMS difference of the probe from
//!   the reference series (linearly interpolated at the probe's samples)
//!   over the times both cover.
//!
//! A figure is a signed or unsigned relative error (`value`) with what it
//! compares (`measured`, `reference`) and where (`window`).

use super::{read_csv, Table};
use serde::{Deserialize, Serialize};
use slosh_case::scene::Tank;
use slosh_case::Case;
use slosh_solver::motion::MotionLaw;
use std::path::Path;

/// One error figure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorFigure {
    /// Its name, e.g. `rest.wall_load`, `slosh.frequency`, `probe.H2.rms`.
    pub name: String,
    /// The error: relative (a fraction) unless `unit` says otherwise.
    pub value: f64,
    /// The unit of `value`: `relative` or the probe's unit.
    pub unit: String,
    /// The measured figure it comes from.
    pub measured: f64,
    /// The reference figure (analytic or from the reference series).
    pub reference: f64,
    /// Times it covers `[t0, t1]` (s).
    pub window: [f64; 2],
    /// What it compares, in words.
    pub what: String,
}

/// The figures of a run whose time series is `table`; problems with a
/// reference (a missing file, an unknown column) come back as notes.
pub fn figures(
    table: &Table,
    case: &Case,
    law: &MotionLaw,
    scene_dir: &Path,
    modes: Option<&super::LinearModes>,
) -> (Vec<ErrorFigure>, Vec<String>) {
    let mut out = Vec::new();
    let mut notes = Vec::new();
    let Some(t) = table.column("t") else {
        return (out, notes);
    };
    if t.len() < 2 {
        return (out, notes);
    }
    if law.is_still() && starts_level(case) {
        rest_figures(table, &t, case, &mut out);
    }
    match frequency_figure(table, &t, case, law, modes) {
        Some(Ok(f)) => out.push(f),
        Some(Err(note)) => notes.push(note),
        None => {}
    }
    for p in &case.meta.scene.probes {
        let Some(r) = &p.reference else { continue };
        let Some(y) = table.column(&format!("probe_{}", p.name)) else {
            continue;
        };
        let path = if r.path.is_relative() && !scene_dir.join(&r.path).exists() {
            r.path.clone()
        } else {
            scene_dir.join(&r.path)
        };
        match reference_series(&path, &r.column) {
            Ok((rt, ry)) => out.extend(rms_figures(&p.name, &t, &y, &rt, &ry, r.scale)),
            Err(e) => notes.push(format!("probe {}: reference not compared: {e}", p.name)),
        }
    }
    (out, notes)
}

/// [`figures`] from the run folder's `timeseries.csv`, the references
/// relative to `case_dir` (else to the working directory).
pub fn figures_of_run(
    timeseries: &Path,
    case: &Case,
    case_dir: &Path,
    law: &MotionLaw,
    modes: Option<&super::LinearModes>,
) -> (Vec<ErrorFigure>, Vec<String>) {
    match read_csv(timeseries) {
        Ok(table) => figures(&table, case, law, case_dir, modes),
        Err(e) => (Vec::new(), vec![format!("error figures not computed: {e}")]),
    }
}

/// The liquid starts level: no fill region, or one that spans the tank
/// across (a region short of a wall, as a dam-break column, is not at
/// rest).
fn starts_level(case: &Case) -> bool {
    let f = &case.meta.scene.fill;
    let (lo, hi) = (case.meta.tank_min, case.meta.tank_max);
    match (f.region_min, f.region_max) {
        (Some(a), Some(b)) => (0..2).all(|k| a[k] <= lo[k] && b[k] >= hi[k]),
        _ => true,
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Mean of `y` over the samples with `t >= t0`, and the window.
fn mean_after(t: &[f64], y: &[f64], t0: f64) -> (f64, [f64; 2]) {
    let v: Vec<f64> = t
        .iter()
        .zip(y)
        .filter(|(ti, _)| **ti >= t0)
        .map(|(_, v)| *v)
        .collect();
    let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
    (mean, [t0, *t.last().unwrap()])
}

fn rest_figures(table: &Table, t: &[f64], case: &Case, out: &mut Vec<ErrorFigure>) {
    let scene = &case.meta.scene;
    let g = scene.gravity;
    let gn = norm(g);
    if gn == 0.0 {
        return;
    }
    let mass: f64 = case.fluid.mass.iter().map(|&m| m as f64).sum();
    let weight = mass * gn;
    let t_half = 0.5 * (t[0] + t.last().unwrap());
    for (name, cols, what) in [
        (
            "rest.wall_load",
            ["Fx", "Fy", "Fz"],
            "wall-pressure load along gravity against the weight",
        ),
        (
            "rest.momentum_load",
            ["Fx_fluid", "Fy_fluid", "Fz_fluid"],
            "momentum-balance load along gravity against the weight",
        ),
    ] {
        let c: Vec<Vec<f64>> = cols.iter().filter_map(|n| table.column(n)).collect();
        if c.len() != 3 {
            continue;
        }
        let along: Vec<f64> = (0..t.len())
            .map(|i| (c[0][i] * g[0] + c[1][i] * g[1] + c[2][i] * g[2]) / gn)
            .collect();
        let (m, window) = mean_after(t, &along, t_half);
        out.push(ErrorFigure {
            name: name.into(),
            value: (m - weight) / weight,
            unit: "relative".into(),
            measured: m,
            reference: weight,
            window,
            what: format!("{what} (mean over the second half)"),
        });
    }
    // Hydrostatic probes, for gravity along -z of the tank.
    if g[0] != 0.0 || g[1] != 0.0 || g[2] >= 0.0 {
        return;
    }
    let level = case.meta.fill_level;
    let depth = level - case.meta.tank_min[2];
    let rho0 = case.meta.rho0;
    for p in &scene.probes {
        let Some(y) = table.column(&format!("probe_{}", p.name)) else {
            continue;
        };
        let z = p.point[2];
        let (name, reference, scale, what) = match p.kind {
            slosh_case::probes::ProbeKind::Pressure if z < level => (
                format!("rest.probe_{}", p.name),
                rho0 * gn * (level - z),
                rho0 * gn * depth,
                "pressure sensor against rho0 g (level - z), over rho0 g H",
            ),
            slosh_case::probes::ProbeKind::Height if z < level => (
                format!("rest.probe_{}", p.name),
                level - z,
                depth,
                "height gauge against the fill level, over the depth H",
            ),
            _ => continue,
        };
        let (m, window) = mean_after(t, &y, t_half);
        out.push(ErrorFigure {
            name,
            value: (m - reference) / scale,
            unit: "relative".into(),
            measured: m,
            reference,
            window,
            what: format!("{what} (mean over the second half)"),
        });
    }
}

/// The last time the motion changes (the frame differs from the one at
/// the end by more than 1e-9), on a 1 ms grid; `None` if it never holds.
fn motion_stops(law: &MotionLaw, t0: f64, t1: f64) -> Option<f64> {
    let end = law.frame(t1);
    let same = |a: &slosh_solver::FrameState| {
        let dr = (0..3)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .map(|(i, j)| (a.rotation[i][j] - end.rotation[i][j]).abs())
            .fold(0.0, f64::max);
        let dd = (0..3)
            .map(|k| (a.displacement[k] - end.displacement[k]).abs())
            .fold(0.0, f64::max);
        dr < 1e-9 && dd < 1e-9
    };
    let n = ((t1 - t0) / 1e-3).ceil() as usize;
    let mut last_moving = None;
    for k in 0..=n {
        let t = t0 + (t1 - t0) * k as f64 / n.max(1) as f64;
        if !same(&law.frame(t)) {
            last_moving = Some(t);
        }
    }
    match last_moving {
        None => None,
        Some(t) if t < t1 => Some(t),
        Some(_) => None,
    }
}

/// The reference of the free-sloshing frequency along `axis` (0: x,
/// 1: y): `omega` (rad/s) and what it is, in words.
fn reference_omega(
    case: &Case,
    axis: usize,
    modes: Option<&super::LinearModes>,
) -> Option<(f64, String)> {
    let scene = &case.meta.scene;
    let axis_name = ["x", "y"][axis];
    match (&scene.tank, modes) {
        (Tank::Box { size, baffles }, _) if baffles.is_empty() => {
            let gn = norm(scene.gravity);
            let depth = case.meta.fill_level - case.meta.tank_min[2];
            if gn == 0.0 || depth <= 0.0 {
                return None;
            }
            let l = size[axis];
            let k = std::f64::consts::PI / l;
            Some((
                (gn * k * (k * depth).tanh()).sqrt(),
                format!(
                    "frequency (Hz) of the wall force along {axis_name} after the motion stops against the linear first mode, L = {l} m, h = {depth:.4} m"
                ),
            ))
        }
        (_, Some(m)) => {
            let a = m.along.iter().find(|a| a.axis == axis_name)?;
            Some((
                2.0 * std::f64::consts::PI * a.frequency_hz,
                format!(
                    "frequency (Hz) of the wall force along {axis_name} after the motion stops against the tank's linear mode {} (slosh modes, {} cells across the depth)",
                    a.mode, m.cells_across_depth
                ),
            ))
        }
        _ => None,
    }
}

/// Variance of `y` after a moving average over `width` (s): the part of
/// the signal slower than the acoustic noise of the wall force.
fn smooth_variance(t: &[f64], y: &[f64], width: f64) -> f64 {
    let n = y.len();
    if n < 2 {
        return 0.0;
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    let k = ((width / dt).round() as usize).clamp(1, n);
    let mut sums = vec![0.0; n + 1];
    for i in 0..n {
        sums[i + 1] = sums[i] + y[i];
    }
    let m: Vec<f64> = (0..=n - k)
        .map(|i| (sums[i + k] - sums[i]) / k as f64)
        .collect();
    let mean = m.iter().sum::<f64>() / m.len() as f64;
    m.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / m.len() as f64
}

/// The horizontal tank-frame axis (0: x, 1: y) the motion pushed the
/// liquid along: the larger swing, over the motion up to `stop`, of the
/// body force per unit mass at the pivot, `R^T g - a` (gravity seen from
/// the tilted tank less the pivot's acceleration), from its value at the
/// start. A pitch about `y` pushes along `x`, a roll about `x` or a sway
/// along `y`. `None` when neither moves (a motion about `z` only).
fn excited_axis(law: &MotionLaw, g: [f64; 3], t0: f64, stop: f64) -> Option<usize> {
    let force = |t: f64| {
        let f = law.frame(t);
        let r = f.rotation;
        [0, 1].map(|k| r[0][k] * g[0] + r[1][k] * g[1] + r[2][k] * g[2] - f.accel[k])
    };
    let f0 = force(t0);
    let n = ((stop - t0) / 1e-3).ceil().max(1.0) as usize;
    let mut swing = [0.0f64; 2];
    for i in 0..=n {
        let f = force(t0 + (stop - t0) * i as f64 / n as f64);
        for k in 0..2 {
            swing[k] = swing[k].max((f[k] - f0[k]).abs());
        }
    }
    let big = swing[0].max(swing[1]);
    (big > 1e-9 * norm(g).max(1.0)).then(|| usize::from(swing[1] > swing[0]))
}

/// The free-sloshing figure: `None` where it does not apply, `Some(Err)`
/// with a note where it applies but the fit found no sloshing peak.
fn frequency_figure(
    table: &Table,
    t: &[f64],
    case: &Case,
    law: &MotionLaw,
    modes: Option<&super::LinearModes>,
) -> Option<Result<ErrorFigure, String>> {
    if law.is_still() {
        return None;
    }
    let stop = motion_stops(law, t[0], *t.last()?)?;
    let idx: Vec<usize> = (0..t.len()).filter(|&i| t[i] > stop).collect();
    let tw: Vec<f64> = idx.iter().map(|&i| t[i]).collect();
    // The axis the motion pushed the liquid along; else (a motion that
    // pushes along neither) the one whose force swings more at the sloshing
    // frequencies: each force smoothed over a quarter of its axis's linear
    // period first, since the acoustic noise of a weak axis can outweigh
    // the sloshing of the other. Not the larger response alone: where the
    // two axes' modes are close (a tank about as wide as long), the lattice
    // can ring the mode across as much as the one the motion drove.
    let excited = excited_axis(law, case.meta.scene.gravity, t[0], stop);
    let mut best: Option<(usize, Vec<f64>, f64, f64, String)> = None;
    for (axis, name) in [(0usize, "Fx"), (1, "Fy")] {
        if excited.is_some_and(|e| e != axis) {
            continue;
        }
        let (Some(c), Some((omega, what))) =
            (table.column(name), reference_omega(case, axis, modes))
        else {
            continue;
        };
        let y: Vec<f64> = idx.iter().map(|&i| c[i]).collect();
        let var = smooth_variance(&tw, &y, 0.25 * 2.0 * std::f64::consts::PI / omega);
        if best.as_ref().is_none_or(|b| var > b.2) {
            best = Some((axis, y, var, omega, what));
        }
    }
    let (axis, y, _, omega, what) = best?;
    let period = 2.0 * std::f64::consts::PI / omega;
    if tw.len() < 16 || tw.last()? - tw[0] < 1.5 * period {
        return None;
    }
    let (lo, hi) = (0.5 * omega, 1.5 * omega);
    let w = slosh_solver::signal::fitted_omega(&tw, &y, lo, hi);
    if (w - lo).min(hi - w) < 1e-6 * (hi - lo) {
        return Some(Err(format!(
            "slosh.frequency: the wall force along {} after t = {:.3} s has no peak between 0.5 and 1.5 times the linear {:.4} Hz (the fit ends at the range's edge): no figure",
            ["x", "y"][axis],
            tw[0],
            omega / (2.0 * std::f64::consts::PI)
        )));
    }
    Some(Ok(ErrorFigure {
        name: "slosh.frequency".into(),
        value: (w - omega) / omega,
        unit: "relative".into(),
        measured: w / (2.0 * std::f64::consts::PI),
        reference: omega / (2.0 * std::f64::consts::PI),
        window: [tw[0], *tw.last()?],
        what,
    }))
}

/// Read column `column` of a reference table (see
/// [`slosh_case::probes::ProbeReference`]): the times and the values.
pub fn reference_series(path: &Path, column: &str) -> Result<(Vec<f64>, Vec<f64>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines
        .next()
        .ok_or_else(|| format!("{}: no header line", path.display()))?;
    let split = |l: &str| -> Vec<String> {
        if l.contains(',') {
            l.split(',').map(|s| s.trim().to_string()).collect()
        } else {
            l.split_whitespace().map(str::to_string).collect()
        }
    };
    // Header names, their "(unit)" parts dropped: "Time (s) H2 (m)" has
    // the names Time and H2.
    let names: Vec<String> = split(header)
        .into_iter()
        .filter(|n| !(n.starts_with('(') && n.ends_with(')')))
        .map(|n| n.split('(').next().unwrap_or("").trim().to_string())
        .collect();
    let col = names.iter().position(|n| n == column).ok_or_else(|| {
        format!(
            "{}: no column {column:?} in the header (columns: {})",
            path.display(),
            names.join(", ")
        )
    })?;
    let tcol = names
        .iter()
        .position(|n| matches!(n.as_str(), "t" | "time" | "Time"))
        .unwrap_or(0);
    let (mut t, mut y) = (Vec::new(), Vec::new());
    for (k, line) in lines {
        let cells = split(line);
        let num = |i: usize| -> Result<f64, String> {
            cells
                .get(i)
                .ok_or_else(|| {
                    format!(
                        "{}:{}: expected {} values",
                        path.display(),
                        k + 1,
                        names.len()
                    )
                })?
                .parse::<f64>()
                .map_err(|e| format!("{}:{}: {e}", path.display(), k + 1))
        };
        t.push(num(tcol)?);
        y.push(num(col)?);
    }
    if t.len() < 2 || t.windows(2).any(|w| w[1] <= w[0]) {
        return Err(format!(
            "{}: expected at least two rows with increasing times",
            path.display()
        ));
    }
    Ok((t, y))
}

/// Linear interpolation of `(rt, ry)` at `t` (inside its range).
fn interp(rt: &[f64], ry: &[f64], t: f64) -> f64 {
    let k = rt.partition_point(|&x| x <= t).clamp(1, rt.len() - 1);
    let (t0, t1) = (rt[k - 1], rt[k]);
    let s = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    ry[k - 1] + s * (ry[k] - ry[k - 1])
}

fn rms_figures(
    name: &str,
    t: &[f64],
    y: &[f64],
    rt: &[f64],
    ry: &[f64],
    scale: Option<f64>,
) -> Vec<ErrorFigure> {
    let (lo, hi) = (rt[0], *rt.last().unwrap());
    let pairs: Vec<(f64, f64, f64)> = t
        .iter()
        .zip(y)
        .filter(|(ti, yi)| **ti >= lo && **ti <= hi && yi.is_finite())
        .map(|(ti, yi)| (*ti, *yi, interp(rt, ry, *ti)))
        .collect();
    if pairs.is_empty() {
        return Vec::new();
    }
    let n = pairs.len() as f64;
    let rms = (pairs.iter().map(|p| (p.1 - p.2).powi(2)).sum::<f64>() / n).sqrt();
    let rms_ref = (pairs.iter().map(|p| p.2 * p.2).sum::<f64>() / n).sqrt();
    let window = [pairs[0].0, pairs.last().unwrap().0];
    let mut v = vec![ErrorFigure {
        name: format!("probe.{name}.rms"),
        value: rms,
        unit: "probe".into(),
        measured: rms,
        reference: rms_ref,
        window,
        what: "RMS of the probe minus the reference series (reference: its RMS)".into(),
    }];
    if let Some(s) = scale {
        v.push(ErrorFigure {
            name: format!("probe.{name}.rms_scaled"),
            value: rms / s,
            unit: "relative".into(),
            measured: rms,
            reference: s,
            window,
            what: "RMS of the probe minus the reference series over the reference's scale".into(),
        });
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_tables_parse_with_units_and_either_separator() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("exp.dat");
        std::fs::write(
            &p,
            "Time (s) H2 (m) P1 (Pa)\n0.0 0.1 5\n0.5 0.3 7\n1.0 0.2 9\n",
        )
        .unwrap();
        let (t, y) = reference_series(&p, "H2").unwrap();
        assert_eq!(t, vec![0.0, 0.5, 1.0]);
        assert_eq!(y, vec![0.1, 0.3, 0.2]);
        let q = dir.path().join("ref.csv");
        std::fs::write(&q, "# computed\nt,h\n0,1\n2,3\n").unwrap();
        assert_eq!(reference_series(&q, "h").unwrap().1, vec![1.0, 3.0]);
        let e = reference_series(&p, "H9").unwrap_err();
        assert!(e.contains("no column \"H9\"") && e.contains("H2"), "{e}");
        std::fs::write(&q, "t,h\n0,1\n0,3\n").unwrap();
        assert!(reference_series(&q, "h")
            .unwrap_err()
            .contains("increasing"));
    }

    #[test]
    fn smoothing_keeps_the_sloshing_and_drops_the_acoustic_swing() {
        // A weak 2.5 Hz slosh against a stronger 33 Hz ringing, sampled at
        // 2 ms over 1 s: raw, the ringing has nine times the variance;
        // smoothed over a quarter of the slosh's period (0.1 s, 3.3 periods
        // of the ringing), the slosh keeps sinc(1/4)^2 = 0.81 of its
        // variance and the ringing drops below a tenth of it.
        let t: Vec<f64> = (0..=500).map(|k| k as f64 * 0.002).collect();
        let w = |f: f64| 2.0 * std::f64::consts::PI * f;
        let slosh: Vec<f64> = t.iter().map(|x| 0.1 * (w(2.5) * x).sin()).collect();
        let ring: Vec<f64> = t.iter().map(|x| 0.3 * (w(33.0) * x).sin()).collect();
        let (vs, vr) = (
            smooth_variance(&t, &slosh, 0.1),
            smooth_variance(&t, &ring, 0.1),
        );
        assert!(
            (vs / 0.005 - 0.81).abs() < 0.08,
            "slosh keeps {}",
            vs / 0.005
        );
        assert!(vr < 0.1 * vs, "ringing {vr} against {vs}");
        assert!((smooth_variance(&t, &ring, 0.002) / 0.045 - 1.0).abs() < 0.01);
    }

    #[test]
    fn rms_of_a_known_offset() {
        // A probe 0.01 above a linear reference, sampled inside and outside
        // the reference's range: RMS 0.01 over the overlap only.
        let rt = [0.0, 1.0];
        let ry = [0.0, 1.0];
        let t: Vec<f64> = (0..=30).map(|k| k as f64 * 0.05).collect();
        let y: Vec<f64> = t.iter().map(|x| x + 0.01).collect();
        let f = rms_figures("H", &t, &y, &rt, &ry, Some(0.5));
        assert!((f[0].value - 0.01).abs() < 1e-12, "{:?}", f[0]);
        assert!((f[1].value - 0.02).abs() < 1e-12);
        assert_eq!(f[0].window, [0.0, 1.0]);
    }
}
