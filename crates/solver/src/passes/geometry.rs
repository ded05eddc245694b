//! Geometry pass: the wall sums of each particle over the boundary
//! elements in reach. Walls only; recomputed every step since particles
//! move.
//!
//! - `E_w,i = sum_b W_ib n_b s_b` (`wall_gradient`): the wall part of the
//!   boundary-integral operators (pressure gradient, velocity divergence,
//!   colour gradient). In the continuum it equals `-grad gamma_i`.
//! - With shifting, `sum_b W^_ib n_b s_b` (`shift_wall`), the wall
//!   completion of the shifting sum. The fluid sum weights each kernel
//!   gradient by `1 + R (W / W(dr))^4`, which is the gradient of
//!   `W^ = W (1 + (R / 5) (W / W(dr))^4)`; the boundary integral of that
//!   gradient over the fluid is `-sum_b W^ n_b s_b`, so this sum completes
//!   the fluid sum exactly as `E_w` completes the plain one.
//! - The geometric Shepard factor `gamma_i` (Calderon-Sanchez et al. 2019)
//!   and the wall moment `M_i`, the symmetric part of
//!   `sum_b (r_b - r_i) (x) n_b W_ib s_b`: the wall support of the momentum
//!   pass and free-surface detection (`(B_i + M_i) / gamma_i`, the
//!   identity next to a wall in the continuum) use them.

use super::{Env, FluidView, Sym, V3};
use crate::params::{GAMMA_FLOOR, SHIFT_R};
use crate::walls::shepard_term_fast;
use rayon::prelude::*;

/// Constants of the pass.
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Consts {
    /// `1 / W(dr)`.
    pub inv_w_dr: f32,
    /// 1: compute the shifting wall completion.
    pub shifting: u32,
    /// Padding to 16 bytes.
    pub pad: [u32; 2],
}

impl Consts {
    /// From the resolved parameters.
    pub fn new(p: &crate::params::Params, k: &crate::kernel::Kernel) -> Consts {
        Consts {
            inv_w_dr: 1.0 / k.w(p.dr as f32),
            shifting: p.shifting as u32,
            pad: [0; 2],
        }
    }
}

/// Outputs of one particle.
#[derive(Debug, Clone, Copy, Default)]
pub struct GeometryOut {
    /// `sum_b W_ib n_b s_b`.
    pub wall_gradient: V3,
    /// `sum_b W^_ib n_b s_b` (shifting only).
    pub shift_wall: V3,
    /// Shepard factor, floored at [`GAMMA_FLOOR`].
    pub gamma: f32,
    /// Wall moment `M_i` (symmetric part).
    pub wall_moment: Sym,
}

/// One particle at `x` in grid cell `cell`.
#[inline]
pub fn particle(env: &Env, c: &Consts, x: V3, cell: u32) -> GeometryOut {
    let w = env.walls;
    let h = env.k.h as f64;
    let xd = [x[0] as f64, x[1] as f64, x[2] as f64];
    let f64v = |v: V3| [v[0] as f64, v[1] as f64, v[2] as f64];
    let mut gamma = 1.0f64;
    let mut g = [0f32; 3];
    let mut gs = [0f32; 3];
    let mut m = [0f32; 6];
    super::for_wall_neighbours(env, x, cell, |b, r, r2| {
        let n = w.normal[b];
        let s = w.area[b];
        let wk = env.k.w(r2.sqrt());
        let ws = wk * s;
        super::axpy(&mut g, ws, n);
        if c.shifting != 0 {
            let q = wk * c.inv_w_dr;
            let q2 = q * q;
            super::axpy(&mut gs, ws * (1.0 + 0.2 * SHIFT_R * q2 * q2), n);
        }
        {
            gamma += shepard_term_fast(
                xd,
                f64v(w.centroid[b]),
                f64v(n),
                f64v(w.tangent[b]),
                s as f64,
                h,
            );
            m[0] += r[0] * n[0] * ws;
            m[1] += r[1] * n[1] * ws;
            m[2] += r[2] * n[2] * ws;
            m[3] += 0.5 * (r[0] * n[1] + r[1] * n[0]) * ws;
            m[4] += 0.5 * (r[0] * n[2] + r[2] * n[0]) * ws;
            m[5] += 0.5 * (r[1] * n[2] + r[2] * n[1]) * ws;
        }
    });
    GeometryOut {
        wall_gradient: g,
        shift_wall: gs,
        gamma: (gamma as f32).max(GAMMA_FLOOR),
        wall_moment: m,
    }
}

/// Output buffers of the pass (empty when the plan does not compute them).
pub struct Outputs<'a> {
    /// `sum_b W n s`.
    pub wall_gradient: &'a mut [V3],
    /// Shifting completion (shifting only).
    pub shift_wall: &'a mut [V3],
    /// Shepard factor.
    pub gamma: &'a mut [f32],
    /// Wall moment.
    pub wall_moment: &'a mut [Sym],
}

/// All particles.
pub fn run(env: &Env, c: &Consts, f: &FluidView, out: Outputs) {
    let one = |i: usize| particle(env, c, f.pos[i], f.cell[i]);
    let Outputs {
        wall_gradient: wg,
        shift_wall: sw,
        gamma: ga,
        wall_moment: wm,
    } = out;
    if c.shifting != 0 {
        (wg, sw, ga, wm)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (g, s, a, m))| {
                let o = one(i);
                *g = o.wall_gradient;
                *s = o.shift_wall;
                *a = o.gamma;
                *m = o.wall_moment;
            })
    } else {
        (wg, ga, wm)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (g, a, m))| {
                let o = one(i);
                *g = o.wall_gradient;
                *a = o.gamma;
                *m = o.wall_moment;
            })
    }
}
