//! Time integration: a kick-drift leapfrog with one evaluation of the
//! forces per step, plus the time-step limits and the penetration guard.
//!
//! Velocities live at half steps. With the state `(r_n, rho_n, u_{n-1/2})`:
//!
//! ```text
//! a_n, s_n   = momentum and shifting at (r_n, rho_n, u_{n-1/2}, t_n)
//! u_{n+1/2}  = u_{n-1/2} + dt a_n
//! D          = continuity at (r_n, rho_n, u_{n+1/2})
//! rho_{n+1}  = rho_n + dt D
//! r_{n+1}    = r_n + dt (u_{n+1/2} + s_n)
//! ```
//!
//! The density-velocity (acoustic) pair is then a symplectic leapfrog:
//! neutrally stable up to `omega dt < 2`, where the "improved Euler" of
//! AQUAgpusph with lagged rates amplifies undamped oscillations (|g| =
//! 1.0004 per step at omega dt = 0.2), a growth only dissipation can
//! hold back. The viscous and Coriolis terms use `u_{n-1/2}` (first order,
//! dissipative). The state at a step boundary determines the next step, so
//! a checkpoint continues exactly.

use crate::neighbours::Grid;
use crate::params::Params;
use crate::passes::{dot, V3};
use crate::walls::Walls;
use rayon::prelude::*;

/// Fraction of `dr` under which the penetration guard acts (normal distance).
pub const GUARD_NORMAL: f32 = 0.3;
/// Lateral reach of the penetration guard, in `dr`.
pub const GUARD_LATERAL: f32 = 1.5;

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

/// Kick: `u_{n+1/2} = u_{n-1/2} + dt a_n`.
pub fn kick(dt: f64, vel: &mut [V3], acc: &[V3]) {
    let dt = dt as f32;
    vel.par_iter_mut().zip(acc.par_iter()).for_each(|(u, a)| {
        for k in 0..3 {
            u[k] += dt * a[k];
        }
    });
}

/// Drift: `r_{n+1} = r_n + dt (u_{n+1/2} + s_n)` (unless `move_particles`
/// is false: frozen positions), `rho_{n+1} = rho_n + dt D`.
pub fn drift(
    dt: f64,
    pos: &mut [V3],
    rho: &mut [f32],
    vel: &[V3],
    shift: &[V3],
    drho: &[f32],
    move_particles: bool,
) {
    let dt = dt as f32;
    if !move_particles {
        rho.par_iter_mut()
            .zip(drho.par_iter())
            .for_each(|(r, d)| *r += dt * d);
        return;
    }
    let has_s = !shift.is_empty();
    (pos, rho)
        .into_par_iter()
        .enumerate()
        .for_each(|(i, (x, r))| {
            let u = vel[i];
            let s = if has_s { shift[i] } else { [0.0; 3] };
            for k in 0..3 {
                x[k] += dt * (u[k] + s[k]);
            }
            *r += dt * drho[i];
        });
}

/// Penetration guard (method.md): a particle laterally within 1.5 dr of an
/// element whose normal distance after the step would fall below 0.3 dr
/// loses the approaching normal part of its velocity and shifting velocity.
/// Returns how many particles it acted on.
#[allow(clippy::too_many_arguments)]
pub fn penetration_guard(
    grid: &Grid,
    walls: &Walls,
    dr: f32,
    dt: f64,
    pos: &[V3],
    cell: &[u32],
    vel: &mut [V3],
    shift: &mut [V3],
) -> u64 {
    let dt = dt as f32;
    let reach2 = (2.0 * grid.cell * 0.5) * (2.0 * grid.cell * 0.5);
    let lat2 = (GUARD_LATERAL * dr) * (GUARD_LATERAL * dr);
    let dmin = GUARD_NORMAL * dr;
    let has_s = !shift.is_empty();
    let act = |i: usize, u: &mut V3, s: &mut V3| -> u64 {
        let x = pos[i];
        let mut fired = 0u64;
        grid.for_ranges(cell[i], &walls.start, |a, b| {
            for e in a..b {
                let r = crate::passes::sub(walls.centroid[e], x);
                let r2 = dot(r, r);
                if r2 >= reach2 {
                    continue;
                }
                let n = walls.normal[e];
                let d = dot(r, n);
                if r2 - d * d >= lat2 {
                    continue;
                }
                let un = dot(*u, n);
                let sn = dot(*s, n);
                let d_new = d - dt * (un + sn);
                if d_new < dmin && un + sn > 0.0 {
                    if un > 0.0 {
                        for k in 0..3 {
                            u[k] -= un * n[k];
                        }
                    }
                    if sn > 0.0 {
                        for k in 0..3 {
                            s[k] -= sn * n[k];
                        }
                    }
                    fired = 1;
                }
            }
        });
        fired
    };
    if has_s {
        (vel, shift)
            .into_par_iter()
            .enumerate()
            .map(|(i, (u, s))| act(i, u, s))
            .sum()
    } else {
        vel.par_iter_mut()
            .enumerate()
            .map(|(i, u)| {
                let mut s = [0.0; 3];
                act(i, u, &mut s)
            })
            .sum()
    }
}
