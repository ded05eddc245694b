//! Wendland C2 kernel in 3D (method.md, "Kernel").
//!
//! `W(q) = a / h^3 (1 - q/2)^4 (1 + 2q)`, `a = 21 / (16 pi)`, support `2h`;
//! `grad_i W_ij = F(r) r_ij` with `r_ij = r_j - r_i` and
//! `F(r) = 5 a / h^5 (1 - q/2)^3 >= 0`.

use std::f64::consts::PI;

/// Normalisation `a = 21 / (16 pi)` of the 3D Wendland C2 kernel.
pub const WENDLAND_A: f64 = 21.0 / (16.0 * PI);

/// `W(q)` for `h = 1`.
pub fn wendland(q: f64) -> f64 {
    if !(0.0..2.0).contains(&q) {
        return 0.0;
    }
    let t = 1.0 - 0.5 * q;
    WENDLAND_A * t * t * t * t * (1.0 + 2.0 * q)
}

/// `P(q) = (1/q^3) int_0^q t^2 W(t) dt` for `h = 1` (geometric Shepard
/// factor, Calderon-Sanchez et al. 2019); `1 / (4 pi q^3)` for `q >= 2`.
/// In f64 for the references, f32 for the GPU's form.
pub fn shepard_p<T: crate::walls::Real>(q: T) -> T {
    let c = |v: f64| T::from(v).expect("a constant fits");
    let pi = T::PI();
    if q >= c(2.0) {
        return T::one() / (c(4.0) * pi * q * q * q);
    }
    let q2 = q * q;
    c(21.0) / (c(256.0) * pi)
        * (q2 * q2 * q / c(4.0) - c(15.0) * q2 * q2 / c(7.0) + c(20.0) * q2 * q / c(3.0)
            - c(8.0) * q2
            + c(16.0) / c(3.0))
}

/// The kernel at a given smoothing length, in the f32 the passes use.
#[derive(Debug, Clone, Copy)]
pub struct Kernel {
    /// Smoothing length (m).
    pub h: f32,
    /// `1 / h`.
    pub inv_h: f32,
    /// `a / h^3`.
    pub w_scale: f32,
    /// `5 a / h^5`.
    pub f_scale: f32,
    /// Squared support radius `(2h)^2`.
    pub support2: f32,
}

impl Kernel {
    /// Kernel for smoothing length `h`.
    pub fn new(h: f64) -> Kernel {
        Kernel {
            h: h as f32,
            inv_h: (1.0 / h) as f32,
            w_scale: (WENDLAND_A / (h * h * h)) as f32,
            f_scale: (5.0 * WENDLAND_A / (h * h * h * h * h)) as f32,
            support2: (4.0 * h * h) as f32,
        }
    }

    /// `W(r)`.
    #[inline(always)]
    pub fn w(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        let t2 = t * t;
        self.w_scale * t2 * t2 * (1.0 + 2.0 * q)
    }

    /// `F(r)` with `grad_i W_ij = F r_ij`.
    #[inline(always)]
    pub fn f(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        self.f_scale * t * t * t
    }

    /// `(W(r), F(r))` together, for `r < 2h`.
    #[inline(always)]
    pub fn w_f(&self, r: f32) -> (f32, f32) {
        let q = r * self.inv_h;
        let t = (1.0 - 0.5 * q).max(0.0);
        let t3 = t * t * t;
        (self.w_scale * t3 * t * (1.0 + 2.0 * q), self.f_scale * t3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_to_one() {
        // Radial midpoint quadrature of 4 pi r^2 W(r) over [0, 2]; error O(n^-2).
        let n = 20000;
        let dq = 2.0 / n as f64;
        let s: f64 = (0..n)
            .map(|i| {
                let q = (i as f64 + 0.5) * dq;
                4.0 * PI * q * q * wendland(q) * dq
            })
            .sum();
        assert!((s - 1.0).abs() < 1e-8, "integral {s}");
    }

    #[test]
    fn ratio_at_dr() {
        // h = 2 dr -> q = 1/2: (3/4)^4 * 2 = 0.6328125 (method.md).
        let r = wendland(0.5) / wendland(0.0);
        assert!((r - 0.6328).abs() < 1e-4, "{r}");
    }

    #[test]
    fn gradient_matches_finite_difference() {
        let k = Kernel::new(0.1);
        for &r in &[0.01f32, 0.05, 0.12, 0.19] {
            let e = 1e-4f32;
            let dw = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
            // grad_i W = F r_ij and dW/dr along r_i - r_j is -F r.
            let rel = (dw + k.f(r) * r).abs() / (k.f(r) * r);
            assert!(rel < 2e-3, "r {r}: {dw} vs {}", -k.f(r) * r);
        }
    }

    #[test]
    fn p_is_the_moment_integral() {
        // P(q) = q^-3 int_0^q t^2 W(t) dt, checked by quadrature, and
        // continuous with 1/(4 pi q^3) at q = 2.
        for &q in &[0.3f64, 1.0, 1.7, 2.0] {
            let n = 20000;
            let dt = q / n as f64;
            let s: f64 = (0..n)
                .map(|i| {
                    let t = (i as f64 + 0.5) * dt;
                    t * t * wendland(t) * dt
                })
                .sum::<f64>()
                / (q * q * q);
            let pq = if q >= 2.0 {
                shepard_p(q - 1e-12)
            } else {
                shepard_p(q)
            };
            assert!((s - pq).abs() < 1e-8, "q {q}: {s} vs {pq}");
        }
        assert!((shepard_p(2.0f64 - 1e-12) - shepard_p(2.0f64)).abs() < 1e-9);
    }
}
