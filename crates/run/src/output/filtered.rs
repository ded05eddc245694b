//! `timeseries_filtered.csv`: the moments low-pass filtered, and their
//! non-dimensional scale and amplitudes for `run.json`.

use super::*;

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
