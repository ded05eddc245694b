//! Momentum pass: the acceleration of each particle, with energy-conserving
//! boundary integrals (the wall as a mirror image of the particle, as in
//! Cercos-Pita's conservative BI; docs/solver.md):
//!
//! ```text
//! du_i/dt = g_frame - [ sum_j (p_i + p_j) gradW V_j + 2 p_i E_w,i ] / rho_i
//!           + mu K sum_j pi_ij gradW V_j / rho_i        pi_ij = u_ij . r_ij / (r^2 + 0.01 h^2)
//!           + a_wall shear (no-slip) + a_ST + a_shift
//! ```
//!
//! `E_w,i = sum_b W_ib n_b s_b` comes from the geometry pass. The pair
//! `2 p_i E_w` here and `2 rho_i u_i . E_w` in the continuity pass are the
//! mirror image's `(p_i + p_i')` and `(u_i' - u_i)` with `p_i' = p_i`:
//! their work cancels exactly, as the fluid pairs' does, so the pressure
//! and density exchange no energy with the walls. The force the walls
//! exert, `-2 p_i E_w,i V_i`, is exactly what the loads integrate.
//!
//! - Wall image: the linear part of the mirror image's pressure, which
//!   `2 p_i E_w` lacks, `a_A = -A_i grad p^_i / rho_i` with the wall image
//!   `A_i` of the geometry pass ([`wall_image`]). The image's pressure
//!   gradient continues the liquid's along the wall, `c0^2 (I - n n) G_i`
//!   with the renormalised density gradient
//!   `G_i = L_i sum_j (rho_j - rho_i) gradW V_j` (exact for a linear field)
//!   and `n` the unit `E_w`, and takes its normal part from the walls'
//!   Neumann condition, `rho_i (n n) g`. At rest it holds up the liquid
//!   next to the walls; in motion it gives it the acceleration of the bulk.
//!   It has no adjoint in the continuity pass (which raised the sloshing
//!   frequency by 8 %, see [`super::continuity`]); the audit writes its
//!   work, `W_wall_image`. Its reaction is part of the loads.
//! - No-slip walls add `sum_b 2 mu (u_b - u_i)_t W_ib s_b / (rho_i max(|r_ib . n_b|, dr))`
//!   ([`wall_shear`]); free-slip walls exert no tangential stress.
//! - Surface tension (when `sigma > 0`): the free surface as a mirror
//!   image at the Young-Laplace pressure `sigma kappa`, as the symmetric
//!   gradient takes `p = 0` there. The image's pressure `2 sigma kappa -
//!   p_i` on the missing part of the support, `-c_i`, with the colour
//!   gradient `c_i = sum_j gradW V_j + E_w,i`, gives
//!   `a_ST = 2 sigma kappa_i c_i / rho_i`, applied along the unit normal
//!   as `-(2 sigma / rho_i) kappa_i |c_i| n_i`: twice Morris's continuum
//!   surface force, because `|c|` integrates to 1/2 across a free surface,
//!   there being no liquid outside, so Morris's form tends to half of
//!   Laplace's jump. `kappa_i = (div n)_i =
//!   sum_j (n_j - n_i).(L_i gradW) V_j`, the curvature through the
//!   particle itself, which reads high by about `D / R` at a depth `D`
//!   below a surface of radius `R` (docs/solver.md).
//! - Consistent shifting (Sun et al. 2019): the particle moves at
//!   `u + du`, so its velocity is transported by `div(u (x) du) - u div(du)
//!   = (du . grad) u`, written `sum_j (u_j - u_i) ((L_i du_i) . gradW) V_j`:
//!   exact for a linear velocity field and zero for a uniform one. (Sun's
//!   symmetric sums `sum_j (u_j du_j + u_i du_i) . gradW V_j` carry the
//!   arrangement's zero-order error `2 u_i (du_i . E_i)`; the density
//!   counterpart of that error, `2 rho_i du_i . E_i`, outweighs the
//!   hydrostatic `du . grad rho` it is meant to give by a factor of six in
//!   a relaxed arrangement, docs/solver.md.) The mirror image adds nothing:
//!   its velocity gradient is the liquid's.

use super::{Env, FluidView, FrameAcc, Sym, V3};
use crate::audit::{AccTerm, AccTerms};
use crate::params::{Params, VISCOUS_K};
use rayon::prelude::*;
use slosh_case::scene::WallSlip;

/// Constants of the pass.
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Consts {
    /// `mu K`.
    pub mu_k: f32,
    /// `mu` of the no-slip wall shear.
    pub mu_wall: f32,
    /// Surface tension coefficient.
    pub sigma: f32,
    /// 1: consistent-shifting transport terms (reads the shifting velocity).
    pub shifting: u32,
    /// 1: no-slip walls (reads the elements).
    pub no_slip: u32,
    /// 1: surface tension (reads the normals and `L`).
    pub surface_tension: u32,
    /// 1: write each term's acceleration (the energy audit).
    pub audit: u32,
    /// Padding to 16 bytes.
    pub pad: u32,
}

impl Consts {
    /// From the resolved parameters.
    pub fn new(p: &Params) -> Consts {
        Consts {
            mu_k: (p.mu * VISCOUS_K) as f32,
            mu_wall: p.mu as f32,
            sigma: p.sigma as f32,
            shifting: p.shifting as u32,
            no_slip: (p.wall == WallSlip::NoSlip) as u32,
            surface_tension: (p.sigma > 0.0) as u32,
            audit: p.energy_audit as u32,
            pad: 0,
        }
    }
}

/// Per-particle inputs besides the fluid state.
#[derive(Clone, Copy)]
pub struct Inputs<'a> {
    /// `E_w = sum_b W n s`.
    pub wall_gradient: &'a [V3],
    /// Wall images `A`.
    pub wall_image: &'a [super::Image],
    /// Renormalised density gradients `G`.
    pub grad_rho: &'a [V3],
    /// Shifting velocities (consistent shifting only).
    pub shift: &'a [V3],
    /// Unit surface normals (surface tension only).
    pub normal: &'a [V3],
    /// Renormalisation matrices `L` (surface tension and consistent shifting).
    pub l: &'a [Sym],
}

/// Tangential wall shear of a no-slip element on a particle moving at `u`
/// relative to the wall: the acceleration times `rho_i`,
/// `-2 mu u_t W s / max(|r . n|, dr)`, with `ws = W_ib s_b`, `r = r_b - r_i`.
/// The loads take its reaction from here too.
#[inline(always)]
pub fn wall_shear(mu: f32, u: V3, n: V3, r: V3, ws: f32, dr: f32) -> V3 {
    let un = super::dot(u, n);
    let d = super::dot(r, n).abs().max(dr);
    let k = -2.0 * mu * ws / d;
    [
        k * (u[0] - un * n[0]),
        k * (u[1] - un * n[1]),
        k * (u[2] - un * n[2]),
    ]
}

/// The wall image's acceleration
/// `-sum_b A_b [c0^2 (I - n_b n_b) G + rho (n_b n_b) g] / rho = -[c0^2 A G + C (rho g - c0^2 G)] / rho`
/// of a particle of density `rho`, with `g` the frame's body force at rest:
/// each element's share of the image continues the liquid's pressure
/// gradient along the element and takes the normal part from its Neumann
/// condition, `dp/dn = rho g . n_b`. One formula for a flat wall, an edge
/// and a corner. The tank feels `-m` times it.
#[inline(always)]
pub fn wall_image(c2: f32, rho: f32, a: &super::Image, grad_rho: V3, g: V3) -> V3 {
    let sym: Sym = [a[0], a[1], a[2], a[3], a[4], a[5]];
    let ag = super::sym_mul(&sym, grad_rho);
    let v = [0, 1, 2].map(|k| rho * g[k] - c2 * grad_rho[k]);
    let cv = [0, 1, 2].map(|k| a[6 + 3 * k] * v[0] + a[7 + 3 * k] * v[1] + a[8 + 3 * k] * v[2]);
    [0, 1, 2].map(|k| -(c2 * ag[k] + cv[k]) / rho)
}

/// Acceleration and fluid-neighbour count of particle `i`; with `audit`,
/// also the term accelerations.
#[inline]
pub fn particle(
    env: &Env,
    c: &Consts,
    f: &FluidView,
    inp: &Inputs,
    fr: &FrameAcc,
    i: usize,
    audit: Option<&mut AccTerms>,
) -> (V3, u32) {
    let xi = f.pos[i];
    let ui = f.vel[i];
    let rho_i = env.rho0 + f.rho[i];
    let p_i = env.pressure(f.rho[i]);
    let st = c.surface_tension != 0;
    let shifting = c.shifting != 0;
    let dui = if shifting { inp.shift[i] } else { [0.0; 3] };
    let ni = if st { inp.normal[i] } else { [0.0; 3] };
    let li = if st { inp.l[i] } else { super::SYM_I };
    let h2_eps = 0.01 * env.k.h * env.k.h;
    let mut accp = [0f32; 3];
    let mut vis = [0f32; 3];
    let mut col = [0f32; 3];
    let mut divn = 0f32;
    let mut tr = [0f32; 3];
    let ldu = if shifting {
        super::sym_mul(&inp.l[i], dui)
    } else {
        [0.0; 3]
    };
    let mut nb = 0u32;
    super::for_fluid_neighbours(env, f, i, |j, r, r2| {
        nb += 1;
        let fv = env.k.f(r2.sqrt()) * f.mass[j] / (env.rho0 + f.rho[j]);
        let p_j = env.pressure(f.rho[j]);
        super::axpy(&mut accp, (p_i + p_j) * fv, r);
        let du = super::sub(f.vel[j], ui);
        super::axpy(&mut vis, super::dot(du, r) / (r2 + h2_eps) * fv, r);
        if st {
            super::axpy(&mut col, fv, r);
            let lr = super::sym_mul(&li, r);
            divn += super::dot(super::sub(inp.normal[j], ni), lr) * fv;
        }
        if shifting {
            let a = super::dot(ldu, r) * fv;
            let uj = f.vel[j];
            for k in 0..3 {
                tr[k] += (uj[k] - ui[k]) * a;
            }
        }
    });
    let ew = inp.wall_gradient[i];
    let accw = super::scale(2.0 * p_i, ew);
    let mut shear = [0f32; 3];
    if c.no_slip != 0 {
        let w = env.walls;
        super::for_wall_neighbours(env, xi, f.cell[i], |b, r, r2| {
            let ws = env.k.w(r2.sqrt()) * w.area[b];
            let s = wall_shear(c.mu_wall, ui, w.normal[b], r, ws, env.dr);
            super::axpy(&mut shear, 1.0, s);
        });
    }
    let inv_rho = 1.0 / rho_i;
    let g = fr.at(xi, ui);
    let a_w = wall_image(
        env.c2,
        rho_i,
        &inp.wall_image[i],
        inp.grad_rho[i],
        fr.at(xi, [0.0; 3]),
    );
    let mut acc = [0f32; 3];
    let mut a_vis = [0f32; 3];
    for k in 0..3 {
        a_vis[k] = (c.mu_k * vis[k] + shear[k]) * inv_rho;
        acc[k] = g[k] - (accp[k] + accw[k]) * inv_rho + a_w[k] + a_vis[k];
    }
    let mut a_st = [0f32; 3];
    if st {
        let cc = [col[0] + ew[0], col[1] + ew[1], col[2] + ew[2]];
        a_st = super::scale(
            -2.0 * c.sigma * inv_rho * divn * super::dot(cc, cc).sqrt(),
            ni,
        );
        super::axpy(&mut acc, 1.0, a_st);
    }
    let mut a_sh = [0f32; 3];
    if shifting {
        a_sh = tr;
        super::axpy(&mut acc, 1.0, a_sh);
    }
    if let Some(t) = audit {
        *t = [[0.0; 3]; crate::audit::N_ACC];
        t[AccTerm::PressureFluid as usize] = super::scale(-inv_rho, accp);
        t[AccTerm::PressureWall as usize] = super::scale(-inv_rho, accw);
        t[AccTerm::WallImage as usize] = a_w;
        t[AccTerm::Viscous as usize] = a_vis;
        t[AccTerm::SurfaceTension as usize] = a_st;
        t[AccTerm::Frame as usize] = g;
        t[AccTerm::Shifting as usize] = a_sh;
    }
    (acc, nb)
}

/// Output buffers of the pass.
pub struct Outputs<'a> {
    /// Accelerations.
    pub acc: &'a mut [V3],
    /// Fluid-neighbour counts.
    pub neighbours: &'a mut [u32],
    /// Term accelerations of the audit; empty: no audit.
    pub audit: &'a mut [AccTerms],
}

/// All particles; returns the fluid pairs visited.
pub fn run(env: &Env, c: &Consts, f: &FluidView, inp: &Inputs, fr: &FrameAcc, out: Outputs) -> u64 {
    let Outputs {
        acc,
        neighbours,
        audit,
    } = out;
    if c.audit == 0 {
        (acc, neighbours)
            .into_par_iter()
            .enumerate()
            .map(|(i, (a, n))| {
                (*a, *n) = particle(env, c, f, inp, fr, i, None);
                *n as u64
            })
            .sum()
    } else {
        (acc, neighbours, audit)
            .into_par_iter()
            .enumerate()
            .map(|(i, (a, n, t))| {
                (*a, *n) = particle(env, c, f, inp, fr, i, Some(t));
                *n as u64
            })
            .sum()
    }
}
