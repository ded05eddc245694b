//! Shifting pass (Sun et al. 2019): the shifting velocity of each particle,
//!
//! ```text
//! du~_i = -U_ref 2h [ sum_j (1 + R (W_ij / W(dr))^4) grad_i W_ij V_j
//!                     + sum_b W^_ib n_b s_b ],        R = 0.2, U_ref = Ma c0
//! ```
//!
//! with the wall completion `sum_b W^ n s` of the geometry pass (the same
//! weighting as the fluid sum, see [`super::geometry`]), then the
//! free-surface treatment: zero on free-surface particles, the normal part
//! `(I - n n)` removed on particles with a free-surface neighbour (within
//! `2h` of the surface), and a cap at `U_ref / 2` (method.md). Its transport
//! terms (consistent shifting) are in the momentum and continuity passes.

use super::{Env, FluidView, V3};
use crate::params::{Params, SHIFT_R};
use rayon::prelude::*;

/// Constants of the pass.
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Consts {
    /// `U_ref 2h`.
    pub scale: f32,
    /// `1 / W(dr)`.
    pub inv_w_dr: f32,
    /// Largest shifting speed `U_ref / 2`.
    pub cap: f32,
    /// 1: free-surface treatment (needs the flags and the normals).
    pub surface: u32,
}

impl Consts {
    /// From the resolved parameters.
    pub fn new(p: &Params, k: &crate::kernel::Kernel) -> Consts {
        Consts {
            scale: (p.u_ref * 2.0 * p.h) as f32,
            inv_w_dr: 1.0 / k.w(p.dr as f32),
            cap: (0.5 * p.u_ref) as f32,
            surface: p.normals as u32,
        }
    }
}

/// Inputs of the pass besides the fluid state.
#[derive(Clone, Copy)]
pub struct Inputs<'a> {
    /// Wall completion `sum_b W^ n s` (empty without walls in the plan).
    pub shift_wall: &'a [V3],
    /// Free-surface flags (free-surface treatment only).
    pub free_surface: &'a [u32],
    /// Unit surface normals (free-surface treatment only).
    pub normal: &'a [V3],
}

/// Shifting velocity of particle `i` and whether it was capped.
#[inline]
pub fn particle(env: &Env, c: &Consts, f: &FluidView, inp: &Inputs, i: usize) -> (V3, bool) {
    let mut sum = inp.shift_wall[i];
    let mut near_surface = false;
    let surface = c.surface != 0;
    super::for_fluid_neighbours(env, f, i, |j, r, r2| {
        let (w, fk) = env.k.w_f(r2.sqrt());
        let q = w * c.inv_w_dr;
        let q2 = q * q;
        let fv = fk * f.mass[j] / (env.rho0 + f.rho[j]);
        super::axpy(&mut sum, (1.0 + SHIFT_R * q2 * q2) * fv, r);
        if surface && inp.free_surface[j] != 0 {
            near_surface = true;
        }
    });
    let mut du = super::scale(-c.scale, sum);
    if surface {
        if inp.free_surface[i] != 0 {
            return ([0.0; 3], false);
        }
        if near_surface {
            let n = inp.normal[i];
            let dn = super::dot(du, n);
            du = [du[0] - dn * n[0], du[1] - dn * n[1], du[2] - dn * n[2]];
        }
    }
    let m2 = super::dot(du, du);
    if m2 > c.cap * c.cap {
        return (super::scale(c.cap / m2.sqrt(), du), true);
    }
    (du, false)
}

/// All particles; returns how many shifting velocities were capped.
pub fn run(env: &Env, c: &Consts, f: &FluidView, inp: &Inputs, shift: &mut [V3]) -> u64 {
    shift
        .par_iter_mut()
        .enumerate()
        .map(|(i, s)| {
            let (du, capped) = particle(env, c, f, inp, i);
            *s = du;
            capped as u64
        })
        .sum()
}
