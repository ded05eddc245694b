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

/// Lateral reach of the wall bounce, in element sides `sqrt(s_b)`: a
/// particle is over an element when its offset along the element's plane
/// is below this (the circumscribed radius of the element's square, so
/// neighbouring elements leave no gap between them).
pub const BOUNCE_LATERAL: f32 = 0.75;

/// What the kick and its wall bounce did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BounceOut {
    /// Particles whose velocity the bounce changed.
    pub fired: u64,
    /// Force of the bounce on the tank, `-sum m du / dt` (N).
    pub force: [f64; 3],
    /// Its moment about the pivot (N m), applied at the particles.
    pub moment: [f64; 3],
    /// Kinetic energy it changed (J; zero but for the shifting velocity
    /// and rounding, since the reflection is elastic).
    pub work: f64,
}

/// Kick, `u_{n+1/2} = u_{n-1/2} + dt a_n`, then the wall bounce, the
/// penetration guard (when `bounce`): a particle over an element (laterally
/// within [`BOUNCE_LATERAL`] sides of its centroid, in front of its plane or
/// less than `dr` behind it) whose step `dt (u + du)` would take it across
/// that plane has its normal velocity reflected, `u - 2 (u . n) n`
/// (elastic: no work), and the normal part of its shifting velocity
/// removed. The velocity change over `dt` is added to `a_n`, so the
/// momentum balance counts it, and its reaction is the bounce's load on the
/// tank.
#[allow(clippy::too_many_arguments)]
pub fn kick_and_bounce(
    grid: &Grid,
    walls: &Walls,
    bounce: bool,
    dt: f64,
    dr: f32,
    pos: &[V3],
    cell: &[u32],
    mass: &[f32],
    pivot: [f64; 3],
    vel: &mut [V3],
    acc: &mut [V3],
    shift: &mut [V3],
) -> BounceOut {
    let dtf = dt as f32;
    let has_s = !shift.is_empty();
    let reach2 = grid.cell * grid.cell;
    let one = |i: usize, u: &mut V3, a: &mut V3, s: &mut V3| -> BounceOut {
        let kicked = [u[0] + dtf * a[0], u[1] + dtf * a[1], u[2] + dtf * a[2]];
        *u = kicked;
        if !bounce {
            return BounceOut::default();
        }
        let x = pos[i];
        let mut fired = false;
        grid.for_ranges(cell[i], &walls.start, |lo, hi| {
            for e in lo..hi {
                let r = crate::passes::sub(walls.centroid[e], x);
                let r2 = dot(r, r);
                if r2 >= reach2 {
                    continue;
                }
                let n = walls.normal[e];
                let d = dot(r, n);
                let side2 = BOUNCE_LATERAL * BOUNCE_LATERAL * walls.area[e];
                if d < -dr || r2 - d * d >= side2 {
                    continue;
                }
                let un = dot(*u, n);
                let sn = dot(*s, n);
                if un + sn <= 0.0 || d - dtf * (un + sn) >= 0.0 {
                    continue;
                }
                if un > 0.0 {
                    for k in 0..3 {
                        u[k] -= 2.0 * un * n[k];
                    }
                }
                if sn > 0.0 {
                    for k in 0..3 {
                        s[k] -= sn * n[k];
                    }
                }
                fired = true;
            }
        });
        if !fired {
            return BounceOut::default();
        }
        let du = crate::passes::sub(*u, kicked);
        for k in 0..3 {
            a[k] += du[k] / dtf;
        }
        let m = mass[i] as f64 / dt;
        let f = [-m * du[0] as f64, -m * du[1] as f64, -m * du[2] as f64];
        let k2 = |v: V3| (dot(v, v) as f64) * 0.5 * mass[i] as f64;
        BounceOut {
            fired: 1,
            force: f,
            moment: crate::passes::loads::moment_of(x, pivot, f),
            work: k2(*u) - k2(kicked),
        }
    };
    let sum = |a: BounceOut, b: BounceOut| {
        let (force, moment) =
            crate::passes::loads::add_pair((a.force, a.moment), (b.force, b.moment));
        BounceOut {
            fired: a.fired + b.fired,
            force,
            moment,
            work: a.work + b.work,
        }
    };
    if has_s {
        (vel, acc, shift)
            .into_par_iter()
            .enumerate()
            .map(|(i, (u, a, s))| one(i, u, a, s))
            .reduce(BounceOut::default, sum)
    } else {
        (vel, acc)
            .into_par_iter()
            .enumerate()
            .map(|(i, (u, a))| one(i, u, a, &mut [0.0; 3]))
            .reduce(BounceOut::default, sum)
    }
}
