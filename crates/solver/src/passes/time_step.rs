//! Time-step pass: the step size from the largest speed and acceleration
//! (a reduction over the particles) and the limits of the scheme.

use super::{dot, V3};
use crate::params::Params;
use rayon::prelude::*;

/// `dt = min(C h / (c0 + U_max), 0.25 sqrt(h / |a|max), 0.125 h^2 / nu)`,
/// or the fixed step; capped by `max_dt`.
pub fn time_step(p: &Params, u_max: f64, a_max: f64) -> f64 {
    if let Some(dt) = p.fixed_dt {
        return dt;
    }
    let mut dt = p.cfl * p.h / (p.c0 + u_max);
    if a_max > 0.0 {
        dt = dt.min(0.25 * (p.h / a_max).sqrt());
    }
    if p.nu > 0.0 {
        dt = dt.min(0.125 * p.h * p.h / p.nu);
    }
    if let Some(m) = p.max_dt {
        dt = dt.min(m);
    }
    dt
}

/// Largest `|v|` over a buffer.
pub fn max_norm(v: &[V3]) -> f64 {
    v.par_iter()
        .map(|x| dot(*x, *x))
        .reduce(|| 0.0, f32::max)
        .sqrt() as f64
}
