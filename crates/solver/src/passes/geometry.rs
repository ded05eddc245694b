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
//! - The wall image `A_i` (`wall_image`), see below.
//! - With free-surface detection, the geometric Shepard factor `gamma_i`
//!   (Calderon-Sanchez et al. 2019) and the wall moment `M_i`, the
//!   symmetric part of `sum_b (r_b - r_i) (x) n_b W_ib s_b`; detection uses
//!   `(B_i + M_i) / gamma_i`, the identity next to a wall in the continuum.
//!
//! ## Wall image
//!
//! The walls act on particle `i` as its mirror image, which carries the
//! particle's own pressure (the momentum pass's `2 p_i E_w`): exact for a
//! uniform pressure. A fluid sum truncated by a wall then sees only
//! `B_i grad p` of a pressure gradient (`B_i = sum_j r_ij (x) gradW V_j`,
//! 1/2 on a flat wall), so the liquid next to walls would sink at rest and
//! lag in motion. The image of a linear field `p_i + grad p . (x - r_i)`
//! adds, integrated by parts over the image region,
//!
//! ```text
//! int_image (p - p_i) grad_i W = sum_b (r_b - r_i) . grad p W_ib n_b s_b + grad p int_image W
//!                              = A_i grad p,    A_i = (1 - gamma_i) I + M_i,
//! ```
//!
//! with `int_image W = 1 - gamma_i = -sum_b t_ib` (the elements' terms of
//! the geometric Shepard factor) and `M_i` the wall moment. The image is
//! liquid only below its own free surface, where the pressure extrapolated
//! hydrostatically from the particle, `p_i + rho_i g . (r_b - r_i)` (`g` the
//! frame's body force at rest), is positive; each element's share of `A_i`
//! is weighted by `clamp(p_b / (rho_i |g| dr) + 1/2, 0, 1)`, 1 in the deep
//! liquid. The momentum pass applies it (see [`super::momentum`]).

use super::{Env, FluidView, FrameAcc, Image, Sym, V3};
use crate::params::{Params, GAMMA_FLOOR, SHIFT_R};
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
    /// 1: compute `gamma` and `M` (free-surface detection).
    pub free_surface: u32,
    /// Padding to 16 bytes.
    pub pad: u32,
}

impl Consts {
    /// From the resolved parameters.
    pub fn new(p: &Params, k: &crate::kernel::Kernel) -> Consts {
        Consts {
            inv_w_dr: 1.0 / k.w(p.dr as f32),
            shifting: p.shifting as u32,
            free_surface: p.free_surface as u32,
            pad: 0,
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
    /// The wall image `A_i` and `C_i`.
    pub wall_image: Image,
    /// Shepard factor, floored at [`GAMMA_FLOOR`].
    pub gamma: f32,
    /// Wall moment `M_i` (symmetric part).
    pub wall_moment: Sym,
}

/// Particle `i`.
#[inline]
pub fn particle(env: &Env, c: &Consts, f: &FluidView, fr: &FrameAcc, i: usize) -> GeometryOut {
    let w = env.walls;
    let x = f.pos[i];
    let h = env.k.h as f64;
    let xd = [x[0] as f64, x[1] as f64, x[2] as f64];
    let f64v = |v: V3| [v[0] as f64, v[1] as f64, v[2] as f64];
    let rho_i = env.rho0 + f.rho[i];
    let p_i = env.pressure(f.rho[i]);
    let g = fr.at(x, [0.0; 3]);
    let ramp = 1.0 / (rho_i * super::dot(g, g).sqrt() * env.dr).max(f32::MIN_POSITIVE);
    let mut gamma = 1.0f64;
    let mut eg = [0f32; 3];
    let mut gs = [0f32; 3];
    let mut image = [0f32; 15];
    let mut volume = 0f64;
    let mut m = [0f32; 6];
    super::for_wall_neighbours(env, x, f.cell[i], |b, r, r2| {
        let n = w.normal[b];
        let s = w.area[b];
        let wk = env.k.w(r2.sqrt());
        let ws = wk * s;
        super::axpy(&mut eg, ws, n);
        if c.shifting != 0 {
            let q = wk * c.inv_w_dr;
            let q2 = q * q;
            super::axpy(&mut gs, ws * (1.0 + 0.2 * SHIFT_R * q2 * q2), n);
        }
        let t = shepard_term_fast(
            xd,
            f64v(w.centroid[b]),
            f64v(n),
            f64v(w.tangent[b]),
            s as f64,
            h,
        );
        gamma += t;
        // The image's liquid ends at its own free surface.
        let p_b = p_i + rho_i * super::dot(g, r);
        let wet = (p_b * ramp + 0.5).clamp(0.0, 1.0);
        volume -= wet as f64 * t;
        let wws = wet * ws;
        image[0] += r[0] * n[0] * wws;
        image[1] += r[1] * n[1] * wws;
        image[2] += r[2] * n[2] * wws;
        image[3] += 0.5 * (r[0] * n[1] + r[1] * n[0]) * wws;
        image[4] += 0.5 * (r[0] * n[2] + r[2] * n[0]) * wws;
        image[5] += 0.5 * (r[1] * n[2] + r[2] * n[1]) * wws;
        // A_b n_b = wet [-t n + (r + (r . n) n) W s / 2] (|n| = 1).
        let rn = super::dot(r, n);
        let wt = wet * t as f32;
        let an = [0, 1, 2].map(|k| -wt * n[k] + 0.5 * (r[k] + rn * n[k]) * wws);
        for k in 0..3 {
            for l in 0..3 {
                image[6 + 3 * k + l] += an[k] * n[l];
            }
        }
        if c.free_surface != 0 {
            m[0] += r[0] * n[0] * ws;
            m[1] += r[1] * n[1] * ws;
            m[2] += r[2] * n[2] * ws;
            m[3] += 0.5 * (r[0] * n[1] + r[1] * n[0]) * ws;
            m[4] += 0.5 * (r[0] * n[2] + r[2] * n[0]) * ws;
            m[5] += 0.5 * (r[1] * n[2] + r[2] * n[1]) * ws;
        }
    });
    let vol = volume as f32;
    for v in &mut image[..3] {
        *v += vol;
    }
    GeometryOut {
        wall_gradient: eg,
        shift_wall: gs,
        wall_image: image,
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
    /// Wall image.
    pub wall_image: &'a mut [Image],
    /// Shepard factor (free-surface detection only).
    pub gamma: &'a mut [f32],
    /// Wall moment (free-surface detection only).
    pub wall_moment: &'a mut [Sym],
}

/// All particles: one visit of the elements per particle, its results
/// spread over the buffers the plan has.
pub fn run(env: &Env, c: &Consts, f: &FluidView, fr: &FrameAcc, out: Outputs) {
    let n = f.pos.len();
    let outs: Vec<GeometryOut> = (0..n)
        .into_par_iter()
        .map(|i| particle(env, c, f, fr, i))
        .collect();
    let Outputs {
        wall_gradient,
        shift_wall,
        wall_image,
        gamma,
        wall_moment,
    } = out;
    wall_gradient
        .par_iter_mut()
        .zip(wall_image.par_iter_mut())
        .zip(outs.par_iter())
        .for_each(|((g, a), o)| {
            *g = o.wall_gradient;
            *a = o.wall_image;
        });
    if c.shifting != 0 {
        shift_wall
            .par_iter_mut()
            .zip(outs.par_iter())
            .for_each(|(s, o)| *s = o.shift_wall);
    }
    if c.free_surface != 0 {
        (gamma, wall_moment)
            .into_par_iter()
            .zip(outs.par_iter())
            .for_each(|((a, m), o)| {
                *a = o.gamma;
                *m = o.wall_moment;
            });
    }
}
