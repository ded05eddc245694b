//! Energy audit: where the scheme's energy comes from and goes to.
//!
//! The liquid's energy in the tank frame is `E = K + U + P`: kinetic
//! `K = sum m u^2 / 2`, internal `U = sum m e(rho)` with `de/drho = p / rho^2`
//! (the equation of state's elastic energy), and the potential of the
//! frame's body force. Each step changes `K` by the kick `dt a` (and the
//! penetration guard), `U` by the continuity rate `dt D`, and the
//! potential by the drift. The audit splits `a` and `D` into the terms of
//! the scheme and accumulates the work each one does over the step:
//!
//! - a momentum term `a_k` does `dt sum m u_mid . a_k`, with `u_mid` the
//!   mean of the velocities before and after the kick (exactly the change
//!   of `K` the kick makes);
//! - a continuity term `D_k` does `dt sum m (p / rho^2)(rho_mid) D_k`, with
//!   `rho_mid = rho + dt D / 2` (the change of `U` to second order);
//! - the guard's work is the change of `K` it makes;
//! - shifting moves particles through the body force field:
//!   `-dt sum m g_frame . du` (its transport terms, when on, are momentum
//!   and continuity terms of their own).
//!
//! A pair of operators conserves energy when the sum of its momentum and
//! continuity work vanishes (pressure gradient and velocity divergence,
//! fluid part and wall part); the diffusive and viscous terms must do
//! negative work. [`EnergyAudit`] holds the cumulative work since the
//! start of the run; `timeseries.csv` writes it with `output.energy_audit`.

use serde::{Deserialize, Serialize};

/// Momentum terms the audit tells apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AccTerm {
    /// Pressure gradient, fluid pairs.
    PressureFluid = 0,
    /// Pressure gradient, wall elements.
    PressureWall = 1,
    /// Wall image: the linear part of the walls' mirror image.
    WallImage = 2,
    /// Viscous terms (fluid pairs and wall shear).
    Viscous = 3,
    /// Surface tension.
    SurfaceTension = 4,
    /// Body force of the frame (gravity and frame accelerations).
    Frame = 5,
    /// Transport terms of consistent shifting.
    Shifting = 6,
}

/// Number of [`AccTerm`]s.
pub const N_ACC: usize = 7;

/// Continuity terms the audit tells apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RateTerm {
    /// Velocity divergence, fluid pairs.
    CompressionFluid = 0,
    /// Velocity divergence, wall elements.
    CompressionWall = 1,
    /// Diffusive term.
    Diffusion = 2,
    /// Transport terms of consistent shifting.
    Shifting = 3,
}

/// Number of [`RateTerm`]s.
pub const N_RATE: usize = 4;

/// Per-particle term accelerations of one evaluation.
pub type AccTerms = [[f32; 3]; N_ACC];
/// Per-particle term density rates of one evaluation.
pub type RateTerms = [f32; N_RATE];

/// Cumulative work of each term since the start of the run (J).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergyAudit {
    /// Internal (elastic) energy `sum m e(rho)` of the current state (J).
    pub internal: f64,
    /// Work of the momentum terms, in [`AccTerm`] order.
    pub momentum: [f64; N_ACC],
    /// Work of the continuity terms, in [`RateTerm`] order.
    pub continuity: [f64; N_RATE],
    /// Kinetic energy changed by the penetration guard.
    pub guard: f64,
    /// Work of the body force on the shifting displacement.
    pub shifting_drift: f64,
}

/// Column names of the audit in `timeseries.csv`, in [`EnergyAudit::values`]
/// order.
pub const COLUMNS: [&str; 14] = [
    "Eint",
    "W_pressure_fluid",
    "W_pressure_wall",
    "W_wall_image",
    "W_viscous",
    "W_surface_tension",
    "W_frame",
    "W_shifting_momentum",
    "W_compression_fluid",
    "W_compression_wall",
    "W_diffusion",
    "W_shifting_continuity",
    "W_guard",
    "W_shifting_drift",
];

impl EnergyAudit {
    /// The figures in [`COLUMNS`] order.
    pub fn values(&self) -> [f64; 14] {
        let mut v = [0.0; 14];
        v[0] = self.internal;
        v[1..1 + N_ACC].copy_from_slice(&self.momentum);
        v[1 + N_ACC..1 + N_ACC + N_RATE].copy_from_slice(&self.continuity);
        v[12] = self.guard;
        v[13] = self.shifting_drift;
        v
    }

    /// Work of the pressure-gradient/velocity-divergence pair, fluid and
    /// wall parts together: zero for an energy-conserving pair (the wall
    /// image's work, `W_wall_image`, is apart).
    pub fn pressure_pair(&self) -> f64 {
        self.momentum[AccTerm::PressureFluid as usize]
            + self.momentum[AccTerm::PressureWall as usize]
            + self.continuity[RateTerm::CompressionFluid as usize]
            + self.continuity[RateTerm::CompressionWall as usize]
    }
}

/// Specific internal energy `e(rho) = int_{rho0}^{rho} p / r^2 dr` of the
/// linear equation of state `p = p0 + c0^2 (rho - rho0)`, from the density
/// excess `drho = rho - rho0`:
/// `c0^2 (ln(rho / rho0) - drho / rho) + p0 drho / (rho0 rho)`.
pub fn specific_internal(drho: f64, rho0: f64, c2: f64, p0: f64) -> f64 {
    let x = drho / rho0;
    let rho = rho0 + drho;
    c2 * (x.ln_1p() - drho / rho) + p0 * drho / (rho0 * rho)
}

type V3 = [f32; 3];

#[inline]
fn dot(a: V3, b: V3) -> f64 {
    (a[0] as f64) * (b[0] as f64) + (a[1] as f64) * (b[1] as f64) + (a[2] as f64) * (b[2] as f64)
}

/// Work of each momentum term over a kick `u_new = u_old + dt a`:
/// `dt sum m (u_old + dt a / 2) . a_k`.
pub fn kick_work(
    dt: f64,
    mass: &[f32],
    u_old: &[V3],
    acc: &[V3],
    terms: &[AccTerms],
) -> [f64; N_ACC] {
    use rayon::prelude::*;
    let h = 0.5 * dt as f32;
    let items = (0..mass.len()).into_par_iter().map(|i| {
        let u = u_old[i];
        let a = acc[i];
        let um = [u[0] + h * a[0], u[1] + h * a[1], u[2] + h * a[2]];
        let m = mass[i] as f64 * dt;
        let mut w = [0.0; N_ACC];
        for (k, wk) in w.iter_mut().enumerate() {
            *wk = m * dot(um, terms[i][k]);
        }
        w
    });
    crate::reduce::ordered(items, [0.0; N_ACC], add_arrays)
}

/// Work of each continuity term over `rho_new = rho + dt D`:
/// `dt sum m (p / rho^2)(rho + dt D / 2) D_k`, densities as excesses.
pub fn continuity_work(
    dt: f64,
    mass: &[f32],
    drho: &[f32],
    rate: &[f32],
    terms: &[RateTerms],
    eos: (f64, f64, f64),
) -> [f64; N_RATE] {
    use rayon::prelude::*;
    let (rho0, c2, p0) = eos;
    let items = (0..mass.len()).into_par_iter().map(|i| {
        let d = drho[i] as f64 + 0.5 * dt * rate[i] as f64;
        let rho = rho0 + d;
        let e1 = (p0 + c2 * d) / (rho * rho) * mass[i] as f64 * dt;
        let mut w = [0.0; N_RATE];
        for (k, wk) in w.iter_mut().enumerate() {
            *wk = e1 * terms[i][k] as f64;
        }
        w
    });
    crate::reduce::ordered(items, [0.0; N_RATE], add_arrays)
}

/// Internal energy `sum m e(rho)` of densities given as excesses.
pub fn internal_energy(mass: &[f32], drho: &[f32], eos: (f64, f64, f64)) -> f64 {
    let (rho0, c2, p0) = eos;
    crate::reduce::sum(mass.len(), |i| {
        mass[i] as f64 * specific_internal(drho[i] as f64, rho0, c2, p0)
    })
}

fn add_arrays<const N: usize>(mut a: [f64; N], b: [f64; N]) -> [f64; N] {
    for k in 0..N {
        a[k] += b[k];
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn internal_energy_is_the_integral_of_p_over_rho_squared() {
        // Midpoint quadrature of p / rho^2 from rho0 to rho0 + drho.
        let (rho0, c2, p0) = (1000.0, 400.0, 1.0e5);
        for drho in [-30.0, -1.0, 0.5, 20.0] {
            let n = 20000;
            let h = drho / n as f64;
            let q: f64 = (0..n)
                .map(|k| {
                    let r = rho0 + (k as f64 + 0.5) * h;
                    (p0 + c2 * (r - rho0)) / (r * r) * h
                })
                .sum();
            let e = specific_internal(drho, rho0, c2, p0);
            assert!((e - q).abs() < 1e-9 * (1.0 + q.abs()), "{drho}: {e} vs {q}");
        }
    }
}
