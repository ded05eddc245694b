//! Low-pass Fourier filter of time series, and the non-dimensional moment.
//!
//! The filter follows the seed's post-processing (a Fourier low-pass at
//! 15 Hz with a tapered cut-off to avoid ringing):
//!
//! 1. resample to uniform spacing (linear interpolation) when the samples
//!    are not uniform to 1e-6 of the mean spacing;
//! 2. remove the least-squares linear trend;
//! 3. extend the signal by its mirror image (`x_0 .. x_{n-1}, x_{n-1} .. x_0`),
//!    which makes the periodic extension continuous and avoids the jump a
//!    plain FFT sees between the two ends;
//! 4. real FFT, multiply by a window that is 1 below `cutoff - taper / 2`,
//!    0 above `cutoff + taper / 2` and a half cosine in between;
//! 5. inverse FFT, drop the mirror half, add the trend back, and
//!    interpolate back to the input times when resampled.

use realfft::RealFftPlanner;
use std::f64::consts::PI;

/// Reference frequency of the non-dimensional moment (Hz), as in the seed.
pub const F_REF: f64 = 0.5;

/// The formula of the non-dimensional moment, as written in `run.json`.
pub const MOMENT_ND_FORMULA: &str =
    "M* = M / (m_fluid * D^2 * (2 pi f_ref)^2), f_ref = 0.5 Hz, D = tank diameter (cylinders, spheres) or height (other tanks), m_fluid = total particle mass";

/// Scale `m_fluid D^2 (2 pi f_ref)^2` (N m) dividing a moment into `M*`
/// (see [`MOMENT_ND_FORMULA`]).
pub fn moment_scale(m_fluid: f64, d: f64) -> f64 {
    let w = 2.0 * PI * F_REF;
    m_fluid * d * d * w * w
}

/// Default taper width for a cut-off: 20 % of it (3 Hz at 15 Hz).
pub fn default_taper(cutoff_hz: f64) -> f64 {
    0.2 * cutoff_hz
}

/// Window value at frequency `f`.
fn window(f: f64, cutoff: f64, taper: f64) -> f64 {
    let lo = cutoff - 0.5 * taper;
    let hi = cutoff + 0.5 * taper;
    if f <= lo {
        1.0
    } else if f >= hi {
        0.0
    } else {
        0.5 * (1.0 + (PI * (f - lo) / taper).cos())
    }
}

/// Linear interpolation of `(t, x)` at `tq` (t increasing; held beyond the ends).
fn interp(t: &[f64], x: &[f64], tq: f64) -> f64 {
    let n = t.len();
    if tq <= t[0] {
        return x[0];
    }
    if tq >= t[n - 1] {
        return x[n - 1];
    }
    let i = t.partition_point(|&v| v <= tq).clamp(1, n - 1);
    let (t0, t1) = (t[i - 1], t[i]);
    let w = if t1 > t0 { (tq - t0) / (t1 - t0) } else { 0.0 };
    x[i - 1] + w * (x[i] - x[i - 1])
}

/// Low-pass filter `x(t)` at `cutoff_hz` with a cosine taper `taper_hz`
/// wide (see the module docs). `t` must be non-decreasing and as long as
/// `x`; fewer than 4 samples, a zero time span or a non-positive cut-off
/// return `x` unchanged. Non-finite samples make the output non-finite.
pub fn lowpass(t: &[f64], x: &[f64], cutoff_hz: f64, taper_hz: f64) -> Vec<f64> {
    let n = x.len().min(t.len());
    if n < 4 || cutoff_hz.is_nan() || cutoff_hz <= 0.0 || t[n - 1] <= t[0] || t[0].is_nan() {
        return x[..n].to_vec();
    }
    let (t, x) = (&t[..n], &x[..n]);
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    let uniform = t
        .iter()
        .enumerate()
        .all(|(i, &ti)| (ti - (t[0] + i as f64 * dt)).abs() <= 1e-6 * dt);
    let tu: Vec<f64> = (0..n).map(|i| t[0] + i as f64 * dt).collect();
    let xu: Vec<f64> = if uniform {
        x.to_vec()
    } else {
        tu.iter().map(|&tq| interp(t, x, tq)).collect()
    };
    // Least-squares line a + b (t - tm).
    let tm = tu.iter().sum::<f64>() / n as f64;
    let xm = xu.iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (&ti, &xi) in tu.iter().zip(&xu) {
        sxy += (ti - tm) * (xi - xm);
        sxx += (ti - tm) * (ti - tm);
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let trend = |ti: f64| xm + slope * (ti - tm);
    // Mirror extension.
    let len = 2 * n;
    let mut buf = Vec::with_capacity(len);
    buf.extend(tu.iter().zip(&xu).map(|(&ti, &xi)| xi - trend(ti)));
    for i in (0..n).rev() {
        buf.push(buf[i]);
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(len);
    let inv = planner.plan_fft_inverse(len);
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut buf, &mut spec)
        .expect("buffer lengths come from the plan");
    let df = 1.0 / (len as f64 * dt);
    for (k, c) in spec.iter_mut().enumerate() {
        *c *= window(k as f64 * df, cutoff_hz, taper_hz);
    }
    // The inverse of a real signal's spectrum: imaginary parts of the DC and
    // Nyquist bins must be zero (they are, up to rounding).
    spec[0].im = 0.0;
    if let Some(last) = spec.last_mut() {
        last.im = 0.0;
    }
    let mut out = inv.make_output_vec();
    inv.process(&mut spec, &mut out)
        .expect("buffer lengths come from the plan");
    let scale = 1.0 / len as f64;
    let yu: Vec<f64> = (0..n).map(|i| out[i] * scale + trend(tu[i])).collect();
    if uniform {
        yu
    } else {
        t.iter().map(|&tq| interp(&tu, &yu, tq)).collect()
    }
}
