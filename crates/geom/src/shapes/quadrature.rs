//! Adaptive Gauss-Kronrod (7-15) quadrature and bisection of monotone
//! functions, for the liquid volume of torispherical heads and fill levels.

const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Gauss-Kronrod 7-15 on `[a, b]`: (Kronrod estimate, |K - G|).
pub(super) fn gk15(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut k = WGK[7] * fc;
    let mut g = WG[3] * fc;
    for j in 0..7 {
        let x = h * XGK[j];
        let s = f(c - x) + f(c + x);
        k += WGK[j] * s;
        if j % 2 == 1 {
            g += WG[j / 2] * s;
        }
    }
    (k * h, ((k - g) * h).abs())
}

/// Adaptive Gauss-Kronrod with absolute tolerance `tol`.
pub(super) fn integrate(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    fn rec(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64, depth: u32) -> f64 {
        let (k, e) = gk15(f, a, b);
        if e <= tol || depth == 0 || b - a <= 1e-15 * (a.abs() + b.abs()) {
            k
        } else {
            let m = 0.5 * (a + b);
            rec(f, a, m, 0.5 * tol, depth - 1) + rec(f, m, b, 0.5 * tol, depth - 1)
        }
    }
    if b <= a {
        0.0
    } else {
        rec(f, a, b, tol, 40)
    }
}

/// Smallest `x` in `[lo, hi]` with `f(x) >= target` for a non-decreasing
/// `f`, to the last bit (bisection), returned with `f` there.
pub(super) fn bisect_increasing(
    f: &dyn Fn(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
    target: f64,
) -> f64 {
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if m <= lo || m >= hi {
            break;
        }
        if f(m) < target {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn gauss_kronrod_integrates_polynomials_and_sqrt() {
        // K15 is exact for degree 22 polynomials.
        let (k, _) = gk15(&|x: f64| x.powi(10) + 3.0 * x * x, 0.0, 2.0);
        assert!((k - (2f64.powi(11) / 11.0 + 8.0)).abs() < 1e-11);
        // Quarter-circle area (sqrt endpoint singularity): pi/4.
        let v = integrate(&|x: f64| (1.0 - x * x).max(0.0).sqrt(), 0.0, 1.0, 1e-13);
        assert!((v - PI / 4.0).abs() < 1e-10, "{v}");
    }
}
