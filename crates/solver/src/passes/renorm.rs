//! Renormalisation pass: `B_i = sum_j r_ij (x) grad_i W_ij V_j` (fluid),
//! `L_i = B_i^-1` (identity where ill-conditioned) for the renormalised
//! gradients; with free-surface detection also `lambda_i`, the smallest
//! eigenvalue of the wall-completed `(B_i + B_wall,i) / gamma_i` (our
//! choice, method.md), and Marrone's candidate normal
//! `-nu / |nu|`, `nu = L~_i (sum_j grad_i W_ij V_j + sum_b W_ib n_b s_b)`
//! with `L~` the inverse of the wall-completed matrix.

use super::{sym_inverse_or_identity, sym_min_eigenvalue, Env, FluidView, Sym, V3};
use crate::params::Params;
use rayon::prelude::*;

/// Constants of the pass.
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Consts {
    /// 1: `lambda` and the candidate normals (free-surface detection;
    /// reads the wall parts).
    pub free_surface: u32,
    /// Padding to 16 bytes.
    pub pad: [u32; 3],
}

impl Consts {
    /// From the resolved parameters.
    pub fn new(p: &Params) -> Consts {
        Consts {
            free_surface: p.free_surface as u32,
            pad: [0; 3],
        }
    }
}

/// Smallest `det B / (tr B / 3)^3` for which `B` is inverted (1 for an
/// isotropic `B`).
pub const MIN_DET: f32 = 0.05;

/// Inputs of the free-surface part, per particle (read only with
/// [`Consts::free_surface`]).
#[derive(Clone, Copy)]
pub struct WallParts<'a> {
    /// Shepard factors.
    pub gamma: &'a [f32],
    /// `sum_b W n s`.
    pub wall_gradient: &'a [V3],
    /// Wall part of `B`.
    pub wall_moment: &'a [Sym],
}

/// Outputs of one particle.
#[derive(Debug, Clone, Copy)]
pub struct RenormOut {
    /// `L_i` from the fluid sum.
    pub l: Sym,
    /// `lambda_i`.
    pub lambda: f32,
    /// Candidate normal (unit, or zero).
    pub cand: V3,
}

/// One particle; returns also its fluid pair count.
#[inline]
pub fn particle(
    env: &Env,
    c: &Consts,
    f: &FluidView,
    i: usize,
    wp: &WallParts,
) -> (RenormOut, u32) {
    let mut b = [0f32; 6];
    let mut nu = [0f32; 3];
    let mut pairs = 0u32;
    super::for_fluid_neighbours(env, f, i, |j, r, r2| {
        pairs += 1;
        let v = f.mass[j] / (env.rho0 + f.rho[j]);
        let fv = env.k.f(r2.sqrt()) * v;
        b[0] += r[0] * r[0] * fv;
        b[1] += r[1] * r[1] * fv;
        b[2] += r[2] * r[2] * fv;
        b[3] += r[0] * r[1] * fv;
        b[4] += r[0] * r[2] * fv;
        b[5] += r[1] * r[2] * fv;
        super::axpy(&mut nu, fv, r);
    });
    // B ~ gamma I next to walls, with gamma ~ tr(B) / 3: the conditioning
    // threshold is relative to that scale.
    let t = (b[0] + b[1] + b[2]) / 3.0;
    let l = sym_inverse_or_identity(&b, MIN_DET * t * t * t);
    let (lambda, cand) = match c.free_surface != 0 {
        true => {
            let w = wp;
            let g = w.gamma[i];
            let m = w.wall_moment[i];
            let mut bc = [0f32; 6];
            for k in 0..6 {
                bc[k] = (b[k] + m[k]) / g;
            }
            let lambda = sym_min_eigenvalue(&bc);
            let lc = sym_inverse_or_identity(&bc, MIN_DET);
            let wg = w.wall_gradient[i];
            let v = super::sym_mul(&lc, [nu[0] + wg[0], nu[1] + wg[1], nu[2] + wg[2]]);
            let n = super::dot(v, v).sqrt();
            let cand = if n > 1e-12 {
                super::scale(-1.0 / n, v)
            } else {
                [0.0; 3]
            };
            (lambda, cand)
        }
        false => (1.0, [0.0; 3]),
    };
    (RenormOut { l, lambda, cand }, pairs)
}

/// All particles; returns the number of fluid pairs visited. `lambda` and
/// `cand` are written with [`Consts::free_surface`] only.
pub fn run(
    env: &Env,
    c: &Consts,
    f: &FluidView,
    wp: &WallParts,
    l: &mut [Sym],
    lambda: &mut [f32],
    cand: &mut [V3],
) -> u64 {
    if c.free_surface != 0 {
        (l, lambda, cand)
            .into_par_iter()
            .enumerate()
            .map(|(i, (l, la, cn))| {
                let (o, n) = particle(env, c, f, i, wp);
                *l = o.l;
                *la = o.lambda;
                *cn = o.cand;
                n as u64
            })
            .sum()
    } else {
        l.par_iter_mut()
            .enumerate()
            .map(|(i, l)| {
                let (o, n) = particle(env, c, f, i, wp);
                *l = o.l;
                n as u64
            })
            .sum()
    }
}
