//! Continuity pass, with the δ term, divided by `gamma_i` (boundary-integral
//! renormalisation, Ferrand et al. 2013):
//!
//! ```text
//! drho/dt = [ -rho_i (sum_j (u_j - u_i).gradW V_j + sum_b (u_b - u_i).n_b W_ib s_b)
//!             + delta h c0 sum_j psi_ij.gradW V_j ] / gamma_i,     u_b = 0 (tank frame)
//! ```
//!
//! `psi_ij . grad_i W_ij = 2 F [(rho_j - rho_i) - (G_i + G_j).r_ij / 2]`
//! (full form), without `G` (simple), or with `rho0 g_frame,i . r_ij / c0^2`
//! in place of `(G_i + G_j).r_ij / 2` (hydrostatic, Fourtakas et al. 2019;
//! `g_frame` taken at `r_i` with `u = 0`). No wall term for the diffusion (our
//! choice: homogeneous Neumann for the non-hydrostatic part; the full form
//! subtracts the linear part, so the truncated sum stays consistent). Wall
//! elements are weighted by their wetness. Run with the half-step velocity
//! of the leapfrog (see `integrate`).

use super::{Env, FluidView, FrameAcc, V3};
use crate::audit::{RateTerm, RateTerms};
use rayon::prelude::*;

/// Constants of the pass.
#[derive(Debug, Clone, Copy)]
pub struct Consts {
    /// `delta h c0` (0 without diffusion).
    pub delta_h_c0: f32,
    /// Full (renormalised) δ form.
    pub full_diffusion: bool,
    /// `rho0 / c0^2` for the hydrostatic form (0 otherwise).
    pub hydrostatic_scale: f32,
}

/// One particle.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn particle(
    env: &Env,
    c: &Consts,
    f: &FluidView,
    gamma: &[f32],
    wet: &[f32],
    grad_rho: &[V3],
    fr: &FrameAcc,
    i: usize,
    audit: Option<&mut RateTerms>,
) -> f32 {
    let xi = f.pos[i];
    // `rho0 g_frame / c0^2`: the hydrostatic density gradient (zero unless
    // the hydrostatic form is on).
    let gh = if c.hydrostatic_scale > 0.0 {
        super::scale(c.hydrostatic_scale, fr.at(xi, [0.0; 3]))
    } else {
        [0.0; 3]
    };
    let ui = f.vel[i];
    let drho_i = f.rho[i];
    let gi = if c.full_diffusion {
        grad_rho[i]
    } else {
        [0.0; 3]
    };
    let mut div = 0f32;
    let mut divw = 0f32;
    let mut dif = 0f32;
    env.grid.for_ranges(f.cell[i], f.start, |s, e| {
        for j in s..e {
            let r = super::sub(f.pos[j], xi);
            let r2 = super::dot(r, r);
            if r2 >= env.k.support2 || j == i {
                continue;
            }
            let fv = env.k.f(r2.sqrt()) * f.mass[j] / (env.rho0 + f.rho[j]);
            div += super::dot(super::sub(f.vel[j], ui), r) * fv;
            let mut d = f.rho[j] - drho_i;
            if c.full_diffusion {
                let gj = grad_rho[j];
                d -= 0.5
                    * ((gi[0] + gj[0]) * r[0] + (gi[1] + gj[1]) * r[1] + (gi[2] + gj[2]) * r[2]);
            } else if c.hydrostatic_scale > 0.0 {
                d -= super::dot(gh, r);
            }
            dif += 2.0 * d * fv;
        }
    });
    let w = env.walls;
    env.grid.for_ranges(f.cell[i], &w.start, |s, e| {
        for b in s..e {
            let r = super::sub(w.centroid[b], xi);
            let r2 = super::dot(r, r);
            if r2 >= env.k.support2 {
                continue;
            }
            divw -= super::dot(ui, w.normal[b]) * env.k.w(r2.sqrt()) * w.area[b] * wet[b];
        }
    });
    let rho_i = env.rho0 + drho_i;
    if let Some(t) = audit {
        *t = [0.0; crate::audit::N_RATE];
        t[RateTerm::CompressionFluid as usize] = -rho_i * div / gamma[i];
        t[RateTerm::CompressionWall as usize] = -rho_i * divw / gamma[i];
        t[RateTerm::Diffusion as usize] = c.delta_h_c0 * dif / gamma[i];
    }
    (-rho_i * (div + divw) + c.delta_h_c0 * dif) / gamma[i]
}

/// All particles.
#[allow(clippy::too_many_arguments)]
pub fn run(
    env: &Env,
    c: &Consts,
    f: &FluidView,
    gamma: &[f32],
    wet: &[f32],
    grad_rho: &[V3],
    fr: &FrameAcc,
    drho: &mut [f32],
    audit: &mut [RateTerms],
) {
    if audit.is_empty() {
        drho.par_iter_mut()
            .enumerate()
            .for_each(|(i, d)| *d = particle(env, c, f, gamma, wet, grad_rho, fr, i, None));
    } else {
        (drho, audit)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (d, t))| *d = particle(env, c, f, gamma, wet, grad_rho, fr, i, Some(t)));
    }
}
