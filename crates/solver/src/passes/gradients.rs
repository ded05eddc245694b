//! Gradients pass (needs `L_i`): the renormalised density gradient
//! `G_i = L_i sum_j (rho_j - rho_i) grad_i W_ij V_j` (full δ-SPH), the
//! free-surface flag (Marrone et al. 2010) and the unit normal
//! `n_i = <grad lambda>_i / |.|` with
//! `<grad lambda>_i = -sum_j (lambda_j - lambda_i) L_i grad_i W_ij V_j`
//! (points out of the fluid: lambda falls towards the surface).

use super::{Env, FluidView, Sym, V3};
use crate::params::Params;
use rayon::prelude::*;

/// Constants of the pass.
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Consts {
    /// 1: free-surface flags (reads `lambda`, the candidate normals and the
    /// wall sums).
    pub free_surface: u32,
    /// 1: unit surface normals (with `free_surface`).
    pub normals: u32,
    /// Padding to 16 bytes.
    pub pad: [u32; 2],
}

impl Consts {
    /// From the resolved parameters.
    pub fn new(p: &Params) -> Consts {
        Consts {
            free_surface: p.free_surface as u32,
            normals: (p.free_surface && p.normals) as u32,
            pad: [0; 2],
        }
    }
}

/// `lambda` at or below which a particle is on the free surface.
pub const LAMBDA_SURFACE: f32 = 0.2;
/// `lambda` above which a particle is interior.
pub const LAMBDA_INTERIOR: f32 = 0.75;

/// Free-surface inputs (read only with [`Consts::free_surface`]).
#[derive(Clone, Copy)]
pub struct SurfaceIn<'a> {
    /// `lambda` of each particle.
    pub lambda: &'a [f32],
    /// Candidate normals.
    pub cand: &'a [V3],
    /// `sum_b W n_b s_b` (points into the walls in reach).
    pub wall_gradient: &'a [V3],
}

/// Outputs of one particle.
#[derive(Debug, Clone, Copy, Default)]
pub struct GradOut {
    /// `G_i`.
    pub grad_rho: V3,
    /// 1 on the free surface.
    pub free_surface: u32,
    /// Unit normal (zero where `lambda` is flat).
    pub normal: V3,
}

/// One particle.
#[inline]
pub fn particle(
    env: &Env,
    c: &Consts,
    f: &FluidView,
    l: &[Sym],
    i: usize,
    sf: &SurfaceIn,
) -> GradOut {
    let fs = (c.free_surface != 0).then_some(sf);
    let xi = f.pos[i];
    let rhoi = f.rho[i];
    let h = env.k.h;
    let mut gsum = [0f32; 3];
    let mut lsum = [0f32; 3];
    let (lam_i, n_c, candidate) = match fs {
        Some(s) => {
            let la = s.lambda[i];
            (la, s.cand[i], la > LAMBDA_SURFACE && la <= LAMBDA_INTERIOR)
        }
        None => (1.0, [0.0; 3], false),
    };
    let target = [xi[0] + h * n_c[0], xi[1] + h * n_c[1], xi[2] + h * n_c[2]];
    let two_h2 = 2.0 * h * h;
    let h2 = h * h;
    let mut occupied = false;
    super::for_fluid_neighbours(env, f, i, |j, r, r2| {
        let v = f.mass[j] / (env.rho0 + f.rho[j]);
        let fv = env.k.f(r2.sqrt()) * v;
        super::axpy(&mut gsum, (f.rho[j] - rhoi) * fv, r);
        if let Some(sf) = fs {
            super::axpy(&mut lsum, -(sf.lambda[j] - lam_i) * fv, r);
            if candidate && !occupied {
                if r2 >= two_h2 {
                    let d = super::sub(f.pos[j], target);
                    occupied = super::dot(d, d) < h2;
                } else {
                    // angle(r, n) < pi/4  <=>  r.n > |r| cos(pi/4)
                    let rn = super::dot(r, n_c);
                    occupied = rn > 0.0 && rn * rn > 0.5 * r2;
                }
            }
        }
    });
    let li = &l[i];
    let mut out = GradOut {
        grad_rho: super::sym_mul(li, gsum),
        ..Default::default()
    };
    if fs.is_some() {
        // Interior above 0.75, free surface at or below 0.2; candidates in
        // between are interior when the umbrella region holds a neighbour
        // (or when no normal could be formed).
        // A candidate whose normal points into a wall (within 45 degrees of
        // the wall sum's direction) faces the wall, not a void: a gap the
        // lattice left between the fluid and a curved wall is not a free
        // surface (our choice; Marrone's test knows no walls).
        let faces_wall = || {
            fs.is_some_and(|s| {
                let w = s.wall_gradient[i];
                let wn = super::dot(w, n_c);
                wn > 0.0 && wn * wn > 0.5 * super::dot(w, w)
            })
        };
        let candidate_free = lam_i > LAMBDA_SURFACE
            && lam_i <= LAMBDA_INTERIOR
            && n_c != [0.0; 3]
            && !occupied
            && !faces_wall();
        out.free_surface = (lam_i <= LAMBDA_SURFACE || candidate_free) as u32;
        let g = super::sym_mul(li, lsum);
        let gn = super::dot(g, g).sqrt();
        // lambda varies by O(1) across the surface layer, |grad lambda| ~ 1/h;
        // below 1e-3 / h the direction is noise.
        if gn * h > 1e-3 {
            out.normal = super::scale(1.0 / gn, g);
        }
    }
    out
}

/// Output buffers of the pass.
pub struct Outputs<'a> {
    /// `G`.
    pub grad_rho: &'a mut [V3],
    /// Free-surface flags (with [`Consts::free_surface`]).
    pub free_surface: &'a mut [u32],
    /// Unit normals (with [`Consts::normals`]).
    pub normal: &'a mut [V3],
}

/// All particles: `G` always, the flags and the normals as
/// [`Consts`] says.
pub fn run(env: &Env, c: &Consts, f: &FluidView, l: &[Sym], sf: &SurfaceIn, out: Outputs) {
    let Outputs {
        grad_rho,
        free_surface,
        normal,
    } = out;
    let one = |i: usize| particle(env, c, f, l, i, sf);
    match (c.free_surface != 0, c.normals != 0) {
        (false, _) => grad_rho
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, g)| *g = one(i).grad_rho),
        (true, true) => (grad_rho, free_surface, normal)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (g, s, nn))| {
                let o = one(i);
                *g = o.grad_rho;
                *s = o.free_surface;
                *nn = o.normal;
            }),
        (true, false) => (grad_rho, free_surface)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (g, s))| {
                let o = one(i);
                *g = o.grad_rho;
                *s = o.free_surface;
            }),
    }
}
