//! Geometry pass: Shepard factor `gamma_i` (geometric formula), the wall
//! sum `sum_b W_ib n_b s_b` and, with free-surface detection, the wall part
//! of `B_i` (symmetric part of `sum_b (r_b - r_i) (x) n_b W_ib s_b`).
//! Walls only; recomputed every step since particles move. Each element
//! is weighted by its wetness (1 under the liquid, 0 when dry).

use super::{Env, FluidView, Sym, V3};
use crate::params::GAMMA_FLOOR;
use crate::walls::shepard_term_fast;
use rayon::prelude::*;

/// Outputs of one particle.
#[derive(Debug, Clone, Copy, Default)]
pub struct GeometryOut {
    /// Shepard factor (floored at [`GAMMA_FLOOR`]).
    pub gamma: f32,
    /// `sum_b W_ib n_b s_b`.
    pub wall_gradient: V3,
    /// Symmetric wall part of `B_i`.
    pub wall_moment: Sym,
}

/// One particle.
#[inline]
pub fn particle(env: &Env, wet: &[f32], x: V3, cell: u32) -> GeometryOut {
    let w = env.walls;
    let h = env.k.h as f64;
    let xd = [x[0] as f64, x[1] as f64, x[2] as f64];
    let mut gamma = 1.0f64;
    let mut g = [0f32; 3];
    let mut m = [0f32; 6];
    env.grid.for_ranges(cell, &w.start, |a, b| {
        for e in a..b {
            let c = w.centroid[e];
            let r = super::sub(c, x);
            let r2 = super::dot(r, r);
            if r2 >= env.k.support2 {
                continue;
            }
            let n = w.normal[e];
            let s = w.area[e];
            let f64v = |v: V3| [v[0] as f64, v[1] as f64, v[2] as f64];
            let om = wet[e];
            if om <= 0.0 {
                continue;
            }
            gamma += om as f64
                * shepard_term_fast(xd, f64v(c), f64v(n), f64v(w.tangent[e]), s as f64, h);
            let ws = env.k.w(r2.sqrt()) * s * om;
            super::axpy(&mut g, ws, n);
            m[0] += r[0] * n[0] * ws;
            m[1] += r[1] * n[1] * ws;
            m[2] += r[2] * n[2] * ws;
            m[3] += 0.5 * (r[0] * n[1] + r[1] * n[0]) * ws;
            m[4] += 0.5 * (r[0] * n[2] + r[2] * n[0]) * ws;
            m[5] += 0.5 * (r[1] * n[2] + r[2] * n[1]) * ws;
        }
    });
    GeometryOut {
        gamma: (gamma as f32).max(GAMMA_FLOOR),
        wall_gradient: g,
        wall_moment: m,
    }
}

/// All particles.
pub fn run(
    env: &Env,
    f: &FluidView,
    wet: &[f32],
    gamma: &mut [f32],
    wall_gradient: &mut [V3],
    wall_moment: Option<&mut [Sym]>,
) {
    match wall_moment {
        Some(wm) => (gamma, wall_gradient, wm)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (ga, wg, m))| {
                let o = particle(env, wet, f.pos[i], f.cell[i]);
                *ga = o.gamma;
                *wg = o.wall_gradient;
                *m = o.wall_moment;
            }),
        None => (gamma, wall_gradient)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (ga, wg))| {
                let o = particle(env, wet, f.pos[i], f.cell[i]);
                *ga = o.gamma;
                *wg = o.wall_gradient;
            }),
    }
}
