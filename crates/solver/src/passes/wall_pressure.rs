//! Wall pressure per element (Neumann condition extrapolated from the
//! fluid, method.md):
//! `p_b = (1/gamma_b) sum_j [p_j + rho_j (g_frame - a_b).(r_b - r_j)] W_bj V_j`,
//! `gamma_b = sum_j W_bj V_j` floored at 1e-6. In the tank frame the wall is
//! at rest, so `a_b = 0` and `g_frame` is taken at `r_b` with `u = 0`
//! (rotated gravity, frame translation, Euler and centrifugal terms).

use super::{Env, FluidView, FrameAcc};
use rayon::prelude::*;

/// Floor of the wall Shepard sum.
pub const GAMMA_B_FLOOR: f32 = 1e-6;

/// One element: `(p_b, wetness)`. The wetness
/// `omega_b = clamp((gamma_b / gamma_wet,b - 0.2) / 0.6, 0, 1)` compares the fluid Shepard sum with what a fully wetted
/// element at that place would see (1/2 on a flat face): 1 under the
/// liquid, 0 on dry walls (our choice; dry walls are then treated like the
/// void above a free surface).
#[inline]
pub fn element(env: &Env, f: &FluidView, fr: &FrameAcc, e: usize) -> (f32, f32) {
    let w = env.walls;
    let xb = w.centroid[e];
    let g = fr.at(xb, [0.0; 3]);
    let mut num = 0f32;
    let mut den = 0f32;
    env.grid.for_ranges(w.cell[e], f.start, |s, t| {
        for j in s..t {
            let r = super::sub(xb, f.pos[j]);
            let r2 = super::dot(r, r);
            if r2 >= env.k.support2 {
                continue;
            }
            let rho = env.rho0 + f.rho[j];
            let wv = env.k.w(r2.sqrt()) * f.mass[j] / rho;
            num += (env.pressure(f.rho[j]) + rho * super::dot(g, r)) * wv;
            den += wv;
        }
    });
    let p = num / den.max(GAMMA_B_FLOOR);
    // Ramp from 0 at 20 % to 1 at 80 % of the wetted value, so that the
    // discrete sum's few-per-cent deficit under the liquid still gives 1.
    (p, ((den / w.gamma_wet[e] - 0.2) / 0.6).clamp(0.0, 1.0))
}

/// All elements.
pub fn run(env: &Env, f: &FluidView, fr: &FrameAcc, p_b: &mut [f32], wet: &mut [f32]) {
    (p_b, wet)
        .into_par_iter()
        .enumerate()
        .for_each(|(e, (p, w))| {
            let (pp, ww) = element(env, f, fr, e);
            *p = pp;
            *w = ww;
        });
}
