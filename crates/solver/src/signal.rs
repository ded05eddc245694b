//! Signal figures of a run's time series: the frequency of an oscillation
//! (sloshing tests, the run's error figures, the GPU parity tests).

/// Frequency of the best least-squares fit `a cos(w t) + b sin(w t) + c + e t`
/// over `[lo, hi]` (a fine DFT with a trend removed; two periods are
/// enough, where an FFT bin would be too coarse): a scan of 4000 steps,
/// then two finer scans of 200 steps around the best, so the result is
/// resolved to about 1e-8 of the range, far below any physical error.
pub fn fitted_omega(t: &[f64], y: &[f64], lo: f64, hi: f64) -> f64 {
    let (mut a, mut b, mut n) = (lo, hi, 4000);
    let mut best = lo;
    for _ in 0..3 {
        best = scan(t, y, a, b, n);
        let step = (b - a) / n as f64;
        (a, b, n) = ((best - step).max(lo), (best + step).min(hi), 200);
    }
    best
}

/// The `w` of `n + 1` evenly spaced in `[lo, hi]` with the least residual.
#[allow(clippy::needless_range_loop)]
fn scan(t: &[f64], y: &[f64], lo: f64, hi: f64, n: usize) -> f64 {
    let mut best = (f64::MAX, lo);
    for k in 0..=n {
        let w = lo + (hi - lo) * k as f64 / n as f64;
        // Normal equations of the 4-parameter linear fit.
        let mut m = [[0.0f64; 5]; 4];
        for (&ti, &yi) in t.iter().zip(y) {
            let f = [(w * ti).cos(), (w * ti).sin(), 1.0, ti];
            for r in 0..4 {
                for c in 0..4 {
                    m[r][c] += f[r] * f[c];
                }
                m[r][4] += f[r] * yi;
            }
        }
        // Gaussian elimination.
        for p in 0..4 {
            let piv = m[p][p];
            for c in p..5 {
                m[p][c] /= piv;
            }
            for r in 0..4 {
                if r != p {
                    let f = m[r][p];
                    for c in p..5 {
                        m[r][c] -= f * m[p][c];
                    }
                }
            }
        }
        let coef = [m[0][4], m[1][4], m[2][4], m[3][4]];
        let res: f64 = t
            .iter()
            .zip(y)
            .map(|(&ti, &yi)| {
                let f =
                    coef[0] * (w * ti).cos() + coef[1] * (w * ti).sin() + coef[2] + coef[3] * ti;
                (yi - f).powi(2)
            })
            .sum();
        if res < best.0 {
            best = (res, w);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    #[test]
    fn recovers_a_sinusoid_over_a_trend() {
        // 2.2 periods of 7.3 rad/s on a linear trend, sampled unevenly:
        // the fit's model holds exactly, so the refined scan finds it to
        // its resolution.
        let w0 = 7.3;
        let t: Vec<f64> = (0..400)
            .map(|k| 0.005 * k as f64 + 1e-4 * (k % 7) as f64)
            .collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 0.3 * (w0 * t + 0.4).sin() + 0.1 * t + 2.0)
            .collect();
        let w = super::fitted_omega(&t, &y, 0.5 * w0, 1.5 * w0);
        assert!((w - w0).abs() / w0 < 1e-6, "{w}");
    }
}
