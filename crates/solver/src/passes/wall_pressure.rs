//! Wall pressure per element (Neumann condition extrapolated from the
//! fluid, method.md):
//! `p_b = (1/gamma_b) sum_j [p_j + rho_j (g_frame - a_b).(r_b - r_j)] W_bj V_j`,
//! `gamma_b = sum_j W_bj V_j` floored at 1e-6. In the tank frame the wall is
//! at rest, so `a_b = 0` and `g_frame` is taken at `r_b` with `u = 0`
//! (rotated gravity, frame translation, Euler and centrifugal terms).

use super::{Env, FluidView, FrameAcc};
use rayon::prelude::*;

/// Fluid Shepard sum, as a fraction of the wetted value, at which an
/// element starts to act on the fluid...
pub const WET_LO: f32 = 0.2;
/// ... and at which it acts fully.
pub const WET_HI: f32 = 0.8;
/// The same two fractions for the loads on the tank (see [`load_wetness`]).
pub const LOAD_WET_LO: f32 = 0.1;
/// See [`LOAD_WET_LO`].
pub const LOAD_WET_HI: f32 = 0.4;

/// Wetness from the fill fraction `gamma_b / gamma_wet,b`: a ramp from
/// `lo` to `hi`.
#[inline]
pub fn wetness(fill: f32, lo: f32, hi: f32) -> f32 {
    ((fill - lo) / (hi - lo)).clamp(0.0, 1.0)
}

/// Wetness of an element for the loads on the tank. Lower than the one the
/// fluid sees: where the lattice leaves a gap to a curved wall the fluid
/// sum under the liquid falls well short of the wetted value, and the
/// ramp of the dynamics (20 % to 80 %) left the bottom of the seeded
/// cylinder 13 % dry and its vertical load 12.8 % short of the weight at
/// t = 0 (0.9 % with this one). In the dynamics the lower ramp moved the
/// sloshing frequency of the short box from 0.77 % to 3.35 % off, so it
/// stays there.
#[inline]
pub fn load_wetness(fill: f32) -> f32 {
    wetness(fill, LOAD_WET_LO, LOAD_WET_HI)
}

/// Floor of the wall Shepard sum.
pub const GAMMA_B_FLOOR: f32 = 1e-6;

/// One element: `(p_b, fill)`, the fill `gamma_b / gamma_wet,b` giving the
/// wetness `omega_b = clamp((fill - WET_LO) / (WET_HI - WET_LO), 0, 1)`. It compares the fluid Shepard sum with what a fully wetted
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
    (p, den / w.gamma_wet[e])
}

/// All elements.
pub fn run(env: &Env, f: &FluidView, fr: &FrameAcc, p_b: &mut [f32], wet: &mut [f32]) {
    (p_b, wet)
        .into_par_iter()
        .enumerate()
        .for_each(|(e, (p, w))| {
            let (pp, fill) = element(env, f, fr, e);
            *p = pp;
            *w = wetness(fill, WET_LO, WET_HI);
        });
}
