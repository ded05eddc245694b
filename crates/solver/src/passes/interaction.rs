//! Interaction pass: the rates of one particle.
//!
//! (continuity and the δ term are in [`super::continuity`]).
//! - momentum: `du/dt = g_frame - [sum_j (p_i+p_j) gradW V_j + sum_b (p_i+p_b) W n_b s_b]
//!   / (rho_i gamma_i) + mu K sum_j pi_ij gradW V_j / (rho_i gamma_i)`
//!   (+ no-slip wall shear `2 mu (u_b - u_i)_t / (rho_i max(d, dr)) W s_b / gamma_i`,
//!   + surface tension).
//! - shifting (Sun et al. 2019), completed at walls by `+ sum_b W n_b s_b`,
//!   zero on the free surface, tangential within `2h` of it, capped at
//!   `U_ref / 2`.
//! - surface tension (when `sigma > 0`, our scaling, continuum surface force
//!   as in Morris 2000): `a_ST = -(sigma / rho_i) (div n)_i |c_i| n_i`, with
//!   `(div n)_i = sum_j (n_j - n_i).(L_i gradW) V_j` and the wall-completed
//!   colour gradient `c_i = sum_j gradW V_j + sum_b W n_b s_b` as the surface
//!   delta.

use super::{Env, FluidView, FrameAcc, Sym, V3};
use crate::params::VISCOUS_K;
use rayon::prelude::*;

/// Whether the wall consistency correction of the pressure force is applied.
pub const WALL_CORRECTION: bool = true;

/// Whether the pressure gradient is renormalised by the completed moment matrix.
pub const RENORMALISE_PRESSURE: bool = true;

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
    // Completed moment matrix A = sum_j r (x) grad W V_j + sum_b n (x) (r_b - r_i) W s_b,
    // row-major; the fluid part is symmetric and kept apart.
    let mut am = [0f32; 9];
    let mut bf = [0f32; 6];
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
            bf[0] += r[0] * r[0] * fv;
            bf[1] += r[1] * r[1] * fv;
            bf[2] += r[2] * r[2] * fv;
            bf[3] += r[0] * r[1] * fv;
            bf[4] += r[0] * r[2] * fv;
            bf[5] += r[1] * r[2] * fv;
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
    let mut nn = [0f32; 6];
    env.grid.for_ranges(f.cell[i], &w.start, |s, e| {
        for b in s..e {
            let r = super::sub(w.centroid[b], xi);
            let r2 = super::dot(r, r);
            if r2 >= env.k.support2 {
                continue;
            }
            let n = w.normal[b];
            let ws = env.k.w(r2.sqrt()) * w.area[b] * inp.wet[b];
            super::axpy(&mut accp, (p_i + inp.p_b[b]) * ws, n);
            let un = super::dot(ui, n);
            for a in 0..3 {
                for b2 in 0..3 {
                    am[3 * a + b2] += n[a] * r[b2] * ws;
                }
            }
            nn[0] += n[0] * n[0] * ws;
            nn[1] += n[1] * n[1] * ws;
            nn[2] += n[2] * n[2] * ws;
            nn[3] += n[0] * n[1] * ws;
            nn[4] += n[0] * n[2] * ws;
            nn[5] += n[1] * n[2] * ws;
            if c.shifting {
                super::axpy(&mut sh, ws, n);
            }
            if c.mu_wall > 0.0 {
                let d = super::dot(r, n).abs().max(env.dr);
                let ut = [ui[0] - un * n[0], ui[1] - un * n[1], ui[2] - un * n[2]];
                super::axpy(&mut wall_shear, -2.0 * c.mu_wall * ws / d, ut);
            }
        }
    });
    // Wall consistency correction (our choice): next to a wall the discrete
    // fluid sum of grad W misses -sum_b W n s by a few per cent, and the
    // symmetric pressure form turns that into a force 2 p_i E_i, E_i = sum_j
    // grad W V_j + sum_b W n s, that pulls particles into the wall. Remove
    // the part of E_i along the wall normals in reach (projector
    // A (A + mu I)^-1, A = sum_b W s n n^T, mu = tr(A) / 20), so a uniform
    // pressure exerts no normal force on wall particles while the free
    // surface and the bulk keep the symmetric form.
    //
    // The projector is invariant under a scaling of A, so it is formed from
    // A / tr(A): with only an element at the edge of the support in reach,
    // tr(A) ~ 1e-14 and the unscaled det(A + mu I) underflows f32, so 1/det
    // was infinite and the product NaN (the non-finite trips of the seeded
    // cylinder). Scaled, det >= (1/20)^3. Walls with tr(A) below 1e-20 of
    // the flat-wall value (W at dr / 2 times dr^2) are ignored: 1/tr would
    // overflow and they carry no weight.
    let tr = nn[0] + nn[1] + nn[2];
    //
    // Not on free-surface particles nor within 2h of one: there E_i holds
    // the void part of the truncated support, and where a wall is inclined
    // (the upper shell of a horizontal cylinder) the projector removed part
    // of it, driving a growing mode that left the wall upwards (seeded
    // default tank: KE 0.06 -> 35 J in 0.1 s at alpha = 0.05, density trip
    // at t = 0.053 s at alpha = 0.01; without it the scene runs).
    let at_surface = has_fs && (inp.free_surface[i] != 0 || near_surface);
    if WALL_CORRECTION && !at_surface && tr > 1e-20 * env.k.w(0.5 * env.dr) * env.dr * env.dr {
        let wg = inp.wall_gradient[i];
        let e = [col[0] + wg[0], col[1] + wg[1], col[2] + wg[2]];
        let inv_tr = 1.0 / tr;
        let nn = [
            nn[0] * inv_tr,
            nn[1] * inv_tr,
            nn[2] * inv_tr,
            nn[3] * inv_tr,
            nn[4] * inv_tr,
            nn[5] * inv_tr,
        ];
        let mu = 0.05;
        let reg = [nn[0] + mu, nn[1] + mu, nn[2] + mu, nn[3], nn[4], nn[5]];
        let inv = super::sym_inverse_or_identity(&reg, 0.0);
        let pe = super::sym_mul(&nn, super::sym_mul(&inv, e));
        super::axpy(&mut accp, -2.0 * p_i, pe);
        if c.shifting {
            // Same reason for shifting: the discrete wall completion does not
            // balance the fluid sum, so keep only the part tangent to the
            // walls (the wall keeps the normal spacing by itself).
            let ps = super::sym_mul(&nn, super::sym_mul(&inv, sh));
            sh = [sh[0] - ps[0], sh[1] - ps[1], sh[2] - ps[2]];
        }
    }
    let gamma = inp.gamma[i];
    let inv_rg = 1.0 / (rho_i * gamma);
    let g = fr.at(xi, ui);
    // Pressure gradient renormalised by A^-1 (our choice) rather than
    // 1/gamma_i: A = gamma_i I in the continuum, and with A the operator is
    // exact for a linear pressure field whatever the truncation (walls,
    // edges, corners), so the hydrostatic state is in balance to round-off.
    // Falls back to 1/gamma_i when A is ill-conditioned.
    let grad_p = if RENORMALISE_PRESSURE {
        let mut a = am;
        a[0] += bf[0];
        a[4] += bf[1];
        a[8] += bf[2];
        a[1] += bf[3];
        a[3] += bf[3];
        a[2] += bf[4];
        a[6] += bf[4];
        a[5] += bf[5];
        a[7] += bf[5];
        // Blend towards gamma I where A is ill-conditioned (free surface,
        // splashes), where the renormalised form is unstable: weight 1 when
        // the smallest eigenvalue of sym(A) / gamma exceeds 0.9, 0 below 0.6.
        let sa = [
            a[0],
            a[4],
            a[8],
            0.5 * (a[1] + a[3]),
            0.5 * (a[2] + a[6]),
            0.5 * (a[5] + a[7]),
        ];
        let wgt = ((super::sym_min_eigenvalue(&sa) / gamma - 0.6) / 0.3).clamp(0.0, 1.0);
        for k in 0..9 {
            let id = if k % 4 == 0 { gamma } else { 0.0 };
            a[k] = id + wgt * (a[k] - id);
        }
        match inverse3(&a, 0.05 * gamma * gamma * gamma) {
            Some(l) => [
                (l[0] * accp[0] + l[1] * accp[1] + l[2] * accp[2]) / rho_i,
                (l[3] * accp[0] + l[4] * accp[1] + l[5] * accp[2]) / rho_i,
                (l[6] * accp[0] + l[7] * accp[1] + l[8] * accp[2]) / rho_i,
            ],
            None => super::scale(inv_rg, accp),
        }
    } else {
        super::scale(inv_rg, accp)
    };
    let mut acc = [0f32; 3];
    for k in 0..3 {
        acc[k] = g[k] - grad_p[k] + (c.mu_k * vis[k] + wall_shear[k]) * inv_rg;
    }
    if st {
        let cw = inp.wall_gradient[i];
        let cc = [col[0] + cw[0], col[1] + cw[1], col[2] + cw[2]];
        let delta_s = super::dot(cc, cc).sqrt();
        super::axpy(&mut acc, -c.sigma / rho_i * divn * delta_s, ni);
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

/// Inverse of a general 3x3 (row-major), `None` when `det <= min_det`.
#[inline(always)]
fn inverse3(a: &[f32; 9], min_det: f32) -> Option<[f32; 9]> {
    let c00 = a[4] * a[8] - a[5] * a[7];
    let c01 = a[5] * a[6] - a[3] * a[8];
    let c02 = a[3] * a[7] - a[4] * a[6];
    let det = a[0] * c00 + a[1] * c01 + a[2] * c02;
    if det.is_nan() || det <= min_det {
        return None;
    }
    let d = 1.0 / det;
    Some([
        c00 * d,
        (a[2] * a[7] - a[1] * a[8]) * d,
        (a[1] * a[5] - a[2] * a[4]) * d,
        c01 * d,
        (a[0] * a[8] - a[2] * a[6]) * d,
        (a[2] * a[3] - a[0] * a[5]) * d,
        c02 * d,
        (a[1] * a[6] - a[0] * a[7]) * d,
        (a[0] * a[4] - a[1] * a[3]) * d,
    ])
}

/// Output buffers of the pass.
pub struct Outputs<'a> {
    /// `du/dt`.
    pub acc: &'a mut [V3],
    /// Shifting velocity (empty when off).
    pub shift: &'a mut [V3],
    /// Neighbour counts.
    pub neighbours: &'a mut [u32],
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
    let one = |i: usize| particle(env, c, f, inp, fr, i);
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
