//! Time-step pass: the step size from the largest speed and acceleration
//! (a reduction over the particles) and the limits of the scheme.

use super::{dot, V3};
use crate::params::Params;
use crate::types::StepLimit;
use rayon::prelude::*;

/// The capillary limit `0.25 sqrt(rho0 h^3 / (2 pi sigma))` (Morris,
/// Int. J. Numer. Meth. Fluids 33, 2000: capillary waves of the shortest
/// resolved wavelength must not outrun the step), `None` without surface
/// tension.
pub fn capillary_limit(p: &Params) -> Option<f64> {
    (p.sigma > 0.0)
        .then(|| 0.25 * (p.rho0 * p.h.powi(3) / (2.0 * std::f64::consts::PI * p.sigma)).sqrt())
}

/// The limits that do not depend on the state: the viscous `0.125 h^2 /
/// nu` and the capillary [`capillary_limit`], the smaller of those that
/// apply, with which it is.
pub fn constant_limit(p: &Params) -> Option<(f64, StepLimit)> {
    let visc = (p.nu > 0.0).then(|| (0.125 * p.h * p.h / p.nu, StepLimit::Viscous));
    let cap = capillary_limit(p).map(|dt| (dt, StepLimit::Capillary));
    match (visc, cap) {
        (Some(v), Some(c)) => Some(if c.0 < v.0 { c } else { v }),
        (v, c) => v.or(c),
    }
}

/// `dt = min(C h / (c0 + U_max), 0.25 sqrt(h / |a|max), 0.125 h^2 / nu,
/// 0.25 sqrt(rho0 h^3 / (2 pi sigma)))`, or the fixed step; capped by
/// `max_dt`. The limit that set it is the first of that order reaching the
/// minimum.
pub fn time_step_limit(p: &Params, u_max: f64, a_max: f64) -> (f64, StepLimit) {
    if let Some(dt) = p.fixed_dt {
        return (dt, StepLimit::Fixed);
    }
    let mut best = (p.cfl * p.h / (p.c0 + u_max), StepLimit::Cfl);
    let mut lower = |dt: f64, limit: StepLimit| {
        if dt < best.0 {
            best = (dt, limit);
        }
    };
    if a_max > 0.0 {
        lower(0.25 * (p.h / a_max).sqrt(), StepLimit::Force);
    }
    if let Some((dt, limit)) = constant_limit(p) {
        lower(dt, limit);
    }
    if let Some(m) = p.max_dt {
        lower(m, StepLimit::MaxDt);
    }
    best
}

/// The step size of [`time_step_limit`].
pub fn time_step(p: &Params, u_max: f64, a_max: f64) -> f64 {
    time_step_limit(p, u_max, a_max).0
}

/// Largest `|v|` over a buffer.
pub fn max_norm(v: &[V3]) -> f64 {
    v.par_iter()
        .map(|x| dot(*x, *x))
        .reduce(|| 0.0, f32::max)
        .sqrt() as f64
}
