//! Continuity pass: the density rate of each particle, with the δ term and
//! energy-conserving boundary integrals (the counterpart of the momentum
//! pass's `2 p_i E_w`, see [`super::momentum`]):
//!
//! ```text
//! drho_i/dt = -rho_i [ sum_j (u_j - u_i) . gradW V_j + 2 (u_b - u_i) . E_w,i ]
//!             + delta h c0 sum_j psi_ij . gradW V_j  (+ consistent shifting),   u_b = 0
//! ```
//!
//! `psi_ij . grad_i W_ij = 2 F [(rho_j - rho_i) - (G_i + G_j).r_ij / 2]`
//! (full form, Antuono et al. 2012), without `G` (simple), or with
//! `rho0 g_frame,i . r_ij / c0^2` in place of `(G_i + G_j).r_ij / 2`
//! (hydrostatic, Fourtakas et al. 2019; `g_frame` at `r_i` with `u = 0`).
//! The mirror image has the particle's own density and a mirrored density
//! gradient, so the walls add no diffusion.
//!
//! Consistent shifting (Sun et al. 2019) transports the density with the
//! particle velocity `u + du`: `-rho div(du) + div(rho du) = du . grad rho`,
//! written `du_i . G_i` with the renormalised density gradient (exact for a
//! linear field, the hydrostatic one among them). Sun's symmetric sum for
//! `div(rho du)` carries the arrangement's zero-order error
//! `2 rho_i du_i . E_i`, which in a relaxed arrangement is six times the
//! hydrostatic `du . grad rho` (docs/solver.md).
//!
//! The momentum pass's wall image (`-A_i grad p_i / rho_i`, the linear part
//! of the mirror's pressure) has no counterpart here: its adjoint, the image
//! velocity's divergence, conserves the pair's energy exactly for the linear
//! equation of state but raised the first sloshing frequency by 8 %, since it
//! stiffens the layer next to the wall against tangential flow
//! (docs/solver.md). The image's work is small and is written by the audit.
//!
//! Run with the half-step velocity of the leapfrog (see `integrate`).

use super::{Env, FluidView, FrameAcc, V3};
use crate::audit::{RateTerm, RateTerms};
use crate::params::Params;
use rayon::prelude::*;
use slosh_case::scene::Diffusion;

/// [`Consts::diffusion`] code: no diffusive term.
pub const DIFFUSION_NONE: u32 = 0;
/// [`Consts::diffusion`] code: Molteni-Colagrossi form.
pub const DIFFUSION_SIMPLE: u32 = 1;
/// [`Consts::diffusion`] code: full renormalised form.
pub const DIFFUSION_FULL: u32 = 2;
/// [`Consts::diffusion`] code: hydrostatic form.
pub const DIFFUSION_HYDROSTATIC: u32 = 3;

/// Constants of the pass.
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Consts {
    /// `delta h c0`.
    pub delta_h_c0: f32,
    /// `rho0 / c0^2` (hydrostatic form).
    pub hydrostatic_scale: f32,
    /// Diffusive term: one of the `DIFFUSION_*` codes.
    pub diffusion: u32,
    /// 1: consistent-shifting transport terms (reads the shifting velocity).
    pub shifting: u32,
    /// 1: write each term's rate (the energy audit).
    pub audit: u32,
    /// Padding to 16 bytes.
    pub pad: [u32; 3],
}

impl Consts {
    /// From the resolved parameters.
    pub fn new(p: &Params) -> Consts {
        let diffusion = match p.diffusion {
            Diffusion::None => DIFFUSION_NONE,
            Diffusion::Simple => DIFFUSION_SIMPLE,
            Diffusion::Full => DIFFUSION_FULL,
            Diffusion::Hydrostatic => DIFFUSION_HYDROSTATIC,
        };
        Consts {
            delta_h_c0: (p.delta * p.h * p.c0) as f32,
            hydrostatic_scale: (p.rho0 / (p.c0 * p.c0)) as f32,
            diffusion,
            shifting: p.shifting as u32,
            audit: p.energy_audit as u32,
            pad: [0; 3],
        }
    }
}

/// Per-particle inputs besides the fluid state.
#[derive(Clone, Copy)]
pub struct Inputs<'a> {
    /// `E_w = sum_b W n s`.
    pub wall_gradient: &'a [V3],
    /// Renormalised density gradients (full form only).
    pub grad_rho: &'a [V3],
    /// Shifting velocities (consistent shifting only).
    pub shift: &'a [V3],
}

/// Density rate of particle `i`; with `audit`, also its terms.
#[inline]
pub fn particle(
    env: &Env,
    c: &Consts,
    f: &FluidView,
    inp: &Inputs,
    fr: &FrameAcc,
    i: usize,
    audit: Option<&mut RateTerms>,
) -> f32 {
    let xi = f.pos[i];
    let ui = f.vel[i];
    let drho_i = f.rho[i];
    let rho_i = env.rho0 + drho_i;
    let full = c.diffusion == DIFFUSION_FULL;
    let hydro = c.diffusion == DIFFUSION_HYDROSTATIC;
    let shifting = c.shifting != 0;
    // `rho0 g_frame / c0^2`: the hydrostatic density gradient.
    let gh = if hydro {
        super::scale(c.hydrostatic_scale, fr.at(xi, [0.0; 3]))
    } else {
        [0.0; 3]
    };
    let gi = if full { inp.grad_rho[i] } else { [0.0; 3] };
    let mut div = 0f32;
    let mut dif = 0f32;

    super::for_fluid_neighbours(env, f, i, |j, r, r2| {
        let rho_j = env.rho0 + f.rho[j];
        let fv = env.k.f(r2.sqrt()) * f.mass[j] / rho_j;
        div += super::dot(super::sub(f.vel[j], ui), r) * fv;
        let mut d = f.rho[j] - drho_i;
        if full {
            let gj = inp.grad_rho[j];
            d -= 0.5 * ((gi[0] + gj[0]) * r[0] + (gi[1] + gj[1]) * r[1] + (gi[2] + gj[2]) * r[2]);
        } else if hydro {
            d -= super::dot(gh, r);
        }
        dif += 2.0 * d * fv;
    });
    let ew = inp.wall_gradient[i];
    let compression = -rho_i * div;
    let compression_wall = 2.0 * rho_i * super::dot(ui, ew);
    let diffusion = if c.diffusion == DIFFUSION_NONE {
        0.0
    } else {
        c.delta_h_c0 * dif
    };
    let transport = if shifting {
        super::dot(inp.shift[i], inp.grad_rho[i])
    } else {
        0.0
    };
    if let Some(t) = audit {
        t[RateTerm::CompressionFluid as usize] = compression;
        t[RateTerm::CompressionWall as usize] = compression_wall;
        t[RateTerm::Diffusion as usize] = diffusion;
        t[RateTerm::Shifting as usize] = transport;
    }
    compression + compression_wall + diffusion + transport
}

/// All particles. `audit` empty: no audit.
pub fn run(
    env: &Env,
    c: &Consts,
    f: &FluidView,
    inp: &Inputs,
    fr: &FrameAcc,
    drho: &mut [f32],
    audit: &mut [RateTerms],
) {
    if c.audit == 0 {
        drho.par_iter_mut()
            .enumerate()
            .for_each(|(i, d)| *d = particle(env, c, f, inp, fr, i, None));
    } else {
        (drho, audit)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (d, t))| *d = particle(env, c, f, inp, fr, i, Some(t)));
    }
}
