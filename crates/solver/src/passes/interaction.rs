//! Interaction pass: the rates of one particle.
//!
//! (continuity and the δ term are in [`super::continuity`]).
//! - momentum: `du/dt = g_frame - [sum_j (p_i+p_j) gradW V_j + sum_b (p_i+p_b) W n_b s_b]
//!   / (rho_i gamma_i) + mu K sum_j pi_ij gradW V_j / (rho_i gamma_i)`
//!   (+ no-slip wall shear `2 mu (u_b - u_i)_t / (rho_i max(d, dr)) W s_b / gamma_i`,
//!   + surface tension).
//! - wall-tangential form (`pressure_gradient = "wall_tangential"`, the
//!   default; away from the free surface): the symmetric bracket less
//!   `2 p_i (E_i . n) n`, with `E_i = sum_j gradW V_j + sum_b W n_b s_b` and
//!   `n` the unit `sum_b W n_b s_b` (nothing removed where no wall is in
//!   reach).
//! - difference form (`pressure_gradient = "hybrid"`, away from the free
//!   surface): the bracket loses all of `2 p_i E_i` and becomes
//!   `sum_j (p_j - p_i) gradW V_j + sum_b (p_b - p_i) W n_b s_b`.
//! - shifting (Sun et al. 2019), completed at walls by `+ sum_b W n_b s_b`,
//!   zero on the free surface, tangential within `2h` of it, capped at
//!   `U_ref / 2`.
//! - surface tension (when `sigma > 0`, our scaling, continuum surface force
//!   as in Morris 2000): `a_ST = -(sigma / rho_i) (div n)_i |c_i| n_i`, with
//!   `(div n)_i = sum_j (n_j - n_i).(L_i gradW) V_j` and the wall-completed
//!   colour gradient `c_i = sum_j gradW V_j + sum_b W n_b s_b` as the surface
//!   delta.
//!
//! Why not the symmetric form next to walls: `E_i` vanishes in the continuum
//! but not on a lattice cut by a wall (for a particle `dr/2` from a flat
//! wall, `h = 2 dr`, the fluid sum exceeds the wall integral by 2.8 %,
//! `E_i = 0.0095 / dr` into the fluid, along the wall normal), and the
//! symmetric form turns it into `2 p_i E_i / rho_i`, an acceleration towards
//! the wall that grows with the hydrostatic pressure: `0.15 g` at the bottom
//! of a tank 8 dr deep, and more at finer resolution. Why not the
//! difference form: its pair forces are not antisymmetric and it has no
//! `2 p_i E_i` to even out the spacing, so the still box gains kinetic
//! energy over seconds. The wall-tangential form drops only the part of
//! `E_i` the wall truncation makes and keeps the rest, and the still box's
//! energy decays (docs/solver.md). The free surface keeps the symmetric
//! form, whose `2 p_i E_i` there is what holds it at `p = 0` (the
//! difference form there too blew the still box up within 54 to 325 steps;
//! dropping the wall-normal part there too cost the still box 1.7 % of its
//! load).

use super::{Env, FluidView, FrameAcc, Sym, V3};
use crate::audit::{AccTerm, AccTerms};
use crate::params::VISCOUS_K;
use rayon::prelude::*;
use slosh_case::scene::PressureGradient;

/// Scheme constants of the pass.
#[derive(Debug, Clone, Copy)]
pub struct Consts {
    /// `mu K`.
    pub mu_k: f32,
    /// `mu` (for the no-slip wall term; 0 when free-slip).
    pub mu_wall: f32,
    /// Shifting on.
    pub shifting: bool,
    /// `U_ref 2h`.
    pub shift_scale: f32,
    /// `1 / W(dr)`.
    pub inv_w_dr: f32,
    /// Cap of the shifting speed.
    pub shift_cap: f32,
    /// Surface tension coefficient.
    pub sigma: f32,
    /// Form of the pressure gradient (away from the free surface).
    pub pressure_gradient: PressureGradient,
}

/// Optional per-particle inputs.
#[derive(Clone, Copy, Default)]
pub struct Inputs<'a> {
    /// Shepard factor.
    pub gamma: &'a [f32],
    /// `sum_b W n s`.
    pub wall_gradient: &'a [V3],
    /// Wall pressure per element.
    pub p_b: &'a [f32],
    /// Wetness per element.
    pub wet: &'a [f32],
    /// Free-surface flags (empty: no treatment).
    pub free_surface: &'a [u32],
    /// Normals (empty: none).
    pub normal: &'a [V3],
    /// `L` (surface tension).
    pub l: &'a [Sym],
}

/// Rates of one particle.
#[derive(Debug, Clone, Copy, Default)]
pub struct Rates {
    /// `du/dt`.
    pub acc: V3,
    /// Shifting velocity.
    pub shift: V3,
    /// Fluid neighbours.
    pub neighbours: u32,
    /// Whether the shifting velocity was capped.
    pub capped: bool,
}

/// One particle.
#[inline]
pub fn particle(
    env: &Env,
    c: &Consts,
    f: &FluidView,
    inp: &Inputs,
    fr: &FrameAcc,
    i: usize,
    audit: Option<&mut AccTerms>,
) -> Rates {
    let xi = f.pos[i];
    let ui = f.vel[i];
    let drho_i = f.rho[i];
    let rho_i = env.rho0 + drho_i;
    let p_i = env.pressure(drho_i);
    let has_fs = !inp.free_surface.is_empty();
    let has_n = !inp.normal.is_empty();
    let ni = if has_n { inp.normal[i] } else { [0.0; 3] };
    let st = c.sigma > 0.0;
    let h2_eps = 0.01 * env.k.h * env.k.h;
    let mut accp = [0f32; 3];
    let mut accw = [0f32; 3];
    let mut vis = [0f32; 3];
    let mut sh = [0f32; 3];
    let mut col = [0f32; 3];
    let mut nb = 0u32;
    let mut near_surface = false;
    env.grid.for_ranges(f.cell[i], f.start, |s, e| {
        for j in s..e {
            let r = super::sub(f.pos[j], xi);
            let r2 = super::dot(r, r);
            if r2 >= env.k.support2 || j == i {
                continue;
            }
            nb += 1;
            let rl = r2.sqrt();
            let (w, fk) = env.k.w_f(rl);
            let rho_j = env.rho0 + f.rho[j];
            let fv = fk * f.mass[j] / rho_j;
            let p_j = env.pressure(f.rho[j]);
            super::axpy(&mut accp, (p_i + p_j) * fv, r);
            let du = super::sub(f.vel[j], ui);
            let dur = super::dot(du, r);
            super::axpy(&mut vis, dur / (r2 + h2_eps) * fv, r);
            if c.shifting {
                let q = w * c.inv_w_dr;
                let q2 = q * q;
                super::axpy(&mut sh, (1.0 + 0.2 * q2 * q2) * fv, r);
            }
            if has_fs && inp.free_surface[j] != 0 {
                near_surface = true;
            }
            super::axpy(&mut col, fv, r);
        }
    });
    // The renormalised divergence of n in a second loop, only when sigma > 0,
    // to keep the main loop lean.
    let mut divn = 0f32;
    if st {
        let li = &inp.l[i];
        env.grid.for_ranges(f.cell[i], f.start, |s, e| {
            for j in s..e {
                let r = super::sub(f.pos[j], xi);
                let r2 = super::dot(r, r);
                if r2 >= env.k.support2 || j == i {
                    continue;
                }
                let fv = env.k.f(r2.sqrt()) * f.mass[j] / (env.rho0 + f.rho[j]);
                let lr = super::sym_mul(li, r);
                divn += super::dot(super::sub(inp.normal[j], ni), lr) * fv;
            }
        });
    }
    // Wall sums.
    let w = env.walls;
    let mut wall_shear = [0f32; 3];
    env.grid.for_ranges(f.cell[i], &w.start, |s, e| {
        for b in s..e {
            let r = super::sub(w.centroid[b], xi);
            let r2 = super::dot(r, r);
            if r2 >= env.k.support2 {
                continue;
            }
            let n = w.normal[b];
            let ws = env.k.w(r2.sqrt()) * w.area[b] * inp.wet[b];
            super::axpy(&mut accw, (p_i + inp.p_b[b]) * ws, n);
            if c.shifting {
                super::axpy(&mut sh, ws, n);
            }
            if c.mu_wall > 0.0 {
                let un = super::dot(ui, n);
                let d = super::dot(r, n).abs().max(env.dr);
                let ut = [ui[0] - un * n[0], ui[1] - un * n[1], ui[2] - un * n[2]];
                super::axpy(&mut wall_shear, -2.0 * c.mu_wall * ws / d, ut);
            }
        }
    });
    let at_surface = has_fs && (inp.free_surface[i] != 0 || near_surface);
    let mut corr = [0f32; 3];
    if !at_surface && c.pressure_gradient != PressureGradient::Symmetric {
        let wg = inp.wall_gradient[i];
        let e = [col[0] + wg[0], col[1] + wg[1], col[2] + wg[2]];
        if c.pressure_gradient == PressureGradient::Hybrid {
            super::axpy(&mut corr, -2.0 * p_i, e);
        } else {
            // Drop `2 p_i (E_i . n) n`, `n = wg / |wg|`, where a wall is in
            // reach; the bulk keeps the symmetric form.
            let wg2 = super::dot(wg, wg);
            if wg2 > 0.0 {
                super::axpy(&mut corr, -2.0 * p_i * super::dot(e, wg) / wg2, wg);
            }
        }
    }
    let inv_rg = 1.0 / (rho_i * inp.gamma[i]);
    let g = fr.at(xi, ui);
    let mut acc = [0f32; 3];
    for k in 0..3 {
        acc[k] = g[k] - (accp[k] + accw[k] + corr[k]) * inv_rg
            + (c.mu_k * vis[k] + wall_shear[k]) * inv_rg;
    }
    let mut a_st = [0f32; 3];
    if st {
        let cw = inp.wall_gradient[i];
        let cc = [col[0] + cw[0], col[1] + cw[1], col[2] + cw[2]];
        let delta_s = super::dot(cc, cc).sqrt();
        a_st = super::scale(-c.sigma / rho_i * divn * delta_s, ni);
        super::axpy(&mut acc, 1.0, a_st);
    }
    if let Some(t) = audit {
        *t = [[0.0; 3]; crate::audit::N_ACC];
        t[AccTerm::PressureFluid as usize] = super::scale(-inv_rg, accp);
        t[AccTerm::PressureWall as usize] = super::scale(-inv_rg, accw);
        t[AccTerm::PressureCorrection as usize] = super::scale(-inv_rg, corr);
        for k in 0..3 {
            t[AccTerm::Viscous as usize][k] = (c.mu_k * vis[k] + wall_shear[k]) * inv_rg;
        }
        t[AccTerm::SurfaceTension as usize] = a_st;
        t[AccTerm::Frame as usize] = g;
    }
    let mut shift = [0f32; 3];
    let mut capped = false;
    if c.shifting {
        shift = super::scale(-c.shift_scale, sh);
        if has_fs {
            if inp.free_surface[i] != 0 {
                shift = [0.0; 3];
            } else if near_surface && has_n {
                let sn = super::dot(shift, ni);
                shift = [
                    shift[0] - sn * ni[0],
                    shift[1] - sn * ni[1],
                    shift[2] - sn * ni[2],
                ];
            }
        }
        let m2 = super::dot(shift, shift);
        if m2 > c.shift_cap * c.shift_cap {
            shift = super::scale(c.shift_cap / m2.sqrt(), shift);
            capped = true;
        }
    }
    Rates {
        acc,
        shift,
        neighbours: nb,
        capped,
    }
}

/// Output buffers of the pass.
pub struct Outputs<'a> {
    /// `du/dt`.
    pub acc: &'a mut [V3],
    /// Shifting velocity (empty when off).
    pub shift: &'a mut [V3],
    /// Neighbour counts.
    pub neighbours: &'a mut [u32],
    /// Term accelerations for the energy audit (empty when off).
    pub audit: &'a mut [AccTerms],
}

/// All particles; returns (fluid pairs, shifting caps).
pub fn run(
    env: &Env,
    c: &Consts,
    f: &FluidView,
    inp: &Inputs,
    fr: &FrameAcc,
    out: Outputs,
) -> (u64, u64) {
    if !out.audit.is_empty() {
        let audited = |i: usize, t: &mut AccTerms| particle(env, c, f, inp, fr, i, Some(t));
        return if c.shifting {
            (out.acc, out.shift, out.neighbours, out.audit)
                .into_par_iter()
                .enumerate()
                .map(|(i, (a, s, n, t))| {
                    let r = audited(i, t);
                    *a = r.acc;
                    *s = r.shift;
                    *n = r.neighbours;
                    (r.neighbours as u64, r.capped as u64)
                })
                .reduce(|| (0, 0), |x, y| (x.0 + y.0, x.1 + y.1))
        } else {
            (out.acc, out.neighbours, out.audit)
                .into_par_iter()
                .enumerate()
                .map(|(i, (a, n, t))| {
                    let r = audited(i, t);
                    *a = r.acc;
                    *n = r.neighbours;
                    (r.neighbours as u64, 0)
                })
                .reduce(|| (0, 0), |x, y| (x.0 + y.0, x.1 + y.1))
        };
    }
    let one = |i: usize| particle(env, c, f, inp, fr, i, None);
    if c.shifting {
        (out.acc, out.shift, out.neighbours)
            .into_par_iter()
            .enumerate()
            .map(|(i, (a, s, n))| {
                let r = one(i);
                *a = r.acc;
                *s = r.shift;
                *n = r.neighbours;
                (r.neighbours as u64, r.capped as u64)
            })
            .reduce(|| (0, 0), |x, y| (x.0 + y.0, x.1 + y.1))
    } else {
        (out.acc, out.neighbours)
            .into_par_iter()
            .enumerate()
            .map(|(i, (a, n))| {
                let r = one(i);
                *a = r.acc;
                *n = r.neighbours;
                (r.neighbours as u64, 0)
            })
            .reduce(|| (0, 0), |x, y| (x.0 + y.0, x.1 + y.1))
    }
}

/// `mu K` from the effective viscosity.
pub fn mu_k(mu: f64) -> f32 {
    (mu * VISCOUS_K) as f32
}
