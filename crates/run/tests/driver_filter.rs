//! Tests of the low-pass Fourier filter and the non-dimensional moment scale.

use slosh_run::filter::{lowpass, moment_scale, F_REF};
use std::f64::consts::PI;

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0);
    for x in v {
        s += x * x;
        n += 1;
    }
    (s / n as f64).sqrt()
}

/// RMS of (y - want) over the samples with t in [lo, hi], relative to the RMS of want.
fn rel_err(t: &[f64], y: &[f64], want: &[f64], lo: f64, hi: f64) -> f64 {
    let idx: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= lo && t[i] <= hi).collect();
    rms(idx.iter().map(|&i| y[i] - want[i])) / rms(idx.iter().map(|&i| want[i]))
}

#[test]
fn removes_40hz_keeps_1hz() {
    let dt = 1e-3;
    let t: Vec<f64> = (0..=5000).map(|i| i as f64 * dt).collect();
    let slow: Vec<f64> = t.iter().map(|&t| (2.0 * PI * t + 0.3).sin()).collect();
    let x: Vec<f64> = t
        .iter()
        .zip(&slow)
        .map(|(&t, s)| s + 0.5 * (2.0 * PI * 40.0 * t).sin())
        .collect();
    let y = lowpass(&t, &x, 15.0, 3.0);
    assert_eq!(y.len(), x.len());
    let e = rel_err(&t, &y, &slow, 0.5, 4.5);
    eprintln!("1 Hz + 40 Hz at 15 Hz: relative RMS error {e:.2e}");
    // Brief's criterion: 1 % RMS away from the ends.
    assert!(e < 0.01, "relative RMS error {e}");
    // Without filtering the error would be 0.5/sqrt(2) / (1/sqrt(2)) = 50 %.
    assert!(rel_err(&t, &x, &slow, 0.5, 4.5) > 0.4);
}

#[test]
fn keeps_trend_and_offset() {
    // A line plus a slow sine plus noise-like 60 Hz: the trend is removed
    // before the FFT and restored after, so the line passes untouched.
    let dt = 2e-3;
    let t: Vec<f64> = (0..=3000).map(|i| i as f64 * dt).collect();
    let want: Vec<f64> = t
        .iter()
        .map(|&t| 3.0 - 2.0 * t + 0.2 * (2.0 * PI * 0.57 * t).sin())
        .collect();
    let x: Vec<f64> = t
        .iter()
        .zip(&want)
        .map(|(&t, w)| w + 0.3 * (2.0 * PI * 60.0 * t).cos())
        .collect();
    let y = lowpass(&t, &x, 15.0, 3.0);
    let e = rel_err(&t, &y, &want, 0.5, 5.5);
    assert!(e < 0.005, "relative RMS error {e}");
}

#[test]
fn constant_is_preserved() {
    let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
    let x = vec![-4.25; 1000];
    let y = lowpass(&t, &x, 15.0, 3.0);
    for v in y {
        // FFT rounding: a few ulps of the value times log2(n).
        assert!((v + 4.25).abs() < 1e-12, "{v}");
    }
}

#[test]
fn passband_and_stopband() {
    let dt = 1e-3;
    let t: Vec<f64> = (0..=4000).map(|i| i as f64 * dt).collect();
    let sine = |f: f64| {
        t.iter()
            .map(|&t| (2.0 * PI * f * t).sin())
            .collect::<Vec<_>>()
    };
    // 10 Hz is below cutoff - taper/2 = 13.5 Hz: passes.
    let x = sine(10.0);
    let y = lowpass(&t, &x, 15.0, 3.0);
    assert!(rel_err(&t, &y, &x, 0.5, 3.5) < 0.01);
    // 20 Hz is above cutoff + taper/2 = 16.5 Hz: removed.
    let x = sine(20.0);
    let y = lowpass(&t, &x, 15.0, 3.0);
    let idx = 500..3500;
    let r = rms(idx.clone().map(|i| y[i])) / rms(idx.map(|i| x[i]));
    assert!(r < 0.01, "residual {r}");
    // 15 Hz sits mid-taper: the window halves it (within the leakage of a
    // sine that does not fit the record exactly).
    let x = sine(15.0);
    let y = lowpass(&t, &x, 15.0, 3.0);
    let r = rms((500..3500).map(|i| y[i])) / rms((500..3500).map(|i| x[i]));
    assert!((r - 0.5).abs() < 0.05, "gain at the cut-off {r}");
}

#[test]
fn non_uniform_samples_are_resampled() {
    // Times jittered by up to 30 % of the spacing (deterministic pattern).
    let n = 4001;
    let dt = 1e-3;
    let t: Vec<f64> = (0..n)
        .map(|i| {
            let j = if i == 0 || i == n - 1 {
                0.0
            } else {
                0.3 * ((i * 7919 % 101) as f64 / 101.0 - 0.5)
            };
            (i as f64 + j) * dt
        })
        .collect();
    let slow: Vec<f64> = t.iter().map(|&t| (2.0 * PI * 1.5 * t).cos()).collect();
    let x: Vec<f64> = t
        .iter()
        .zip(&slow)
        .map(|(&t, s)| s + 0.5 * (2.0 * PI * 45.0 * t).sin())
        .collect();
    let y = lowpass(&t, &x, 15.0, 3.0);
    let e = rel_err(&t, &y, &slow, 0.5, 3.5);
    // Linear resampling adds (w dt)^2 / 8 relative error to the 45 Hz part
    // before it is removed; the slow part is recovered within 1 %.
    assert!(e < 0.01, "relative RMS error {e}");
}

#[test]
fn short_or_degenerate_input_is_returned() {
    assert!(lowpass(&[], &[], 15.0, 3.0).is_empty());
    assert_eq!(
        lowpass(&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0], 15.0, 3.0),
        vec![1.0, 2.0, 3.0]
    );
    assert_eq!(
        lowpass(&[1.0; 5], &[1.0, 2.0, 3.0, 4.0, 5.0], 15.0, 3.0),
        vec![1.0, 2.0, 3.0, 4.0, 5.0]
    );
}

#[test]
fn moment_scale_formula() {
    // m D^2 (2 pi 0.5)^2 = m D^2 pi^2.
    assert_eq!(F_REF, 0.5);
    let s = moment_scale(42.8, 0.35);
    assert!((s - 42.8 * 0.35 * 0.35 * PI * PI).abs() < 1e-12 * s);
}
