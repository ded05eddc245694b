//! Particle relaxation: the lattice particles moved, before any physics,
//! until the zero-order consistency error of the kernel sums vanishes,
//!
//! ```text
//! E_i = sum_j grad_i W_ij V + sum_b W_ib n_b s_b  ~  0
//! ```
//!
//! the discrete form of `grad 1 = 0` over the liquid region: the tank's
//! boundary elements inside the region the liquid fills (below the level,
//! and inside the fill region when there is one), and elements on that
//! region's faces inside the tank (its free boundaries: the level plane,
//! the face where a dam-break column stands free), squares of side about
//! `dr` carrying the area of them inside the tank (sampled 4 x 4), normals
//! out of the liquid. `V` is the liquid volume over the number of
//! particles.
//!
//! Why: a lattice cut by a curved wall leaves gaps of up to 1.4 dr next to
//! it, where `E_i` is large. The solver's energy-conserving walls act on the
//! fluid through `2 p_i E_i` (docs/solver.md): at rest they would push the
//! particles into the gaps with accelerations of the order of `g`, and the
//! liquid would start with a violent transient. Relaxed, the liquid starts
//! near the scheme's own equilibrium, with equal particle volumes.
//!
//! Each iteration moves every particle by `-C h^2 E_i` (at most
//! [`MAX_STEP`] `dr`), the kernel-gradient form of particle relaxation
//! (as in SPHinXsys): a gradient descent of `sum_ij W_ij V / 2` with the
//! walls and the level as boundaries. It keeps each particle [`CLEARANCE`]
//! `dr` inside the walls and below the level. `C = 0.5` is the largest
//! step found stable (1.0 does not converge).

use crate::error::Result;
use rayon::prelude::*;
use slosh_geom::{Aabb, BoundaryElements, Sdf};

/// Step factor `C` of `-C h^2 E_i`.
pub const STEP: f64 = 0.5;
/// Largest move of one particle in one iteration, in `dr`.
pub const MAX_STEP: f64 = 0.2;
/// Distance in `dr` a relaxed particle keeps from the walls and the level.
pub const CLEARANCE: f64 = 0.2;
/// Residual `rms |E| dr` at which the relaxation stops.
pub const TOLERANCE: f64 = 1e-3;
/// Most iterations.
pub const MAX_ITERATIONS: usize = 300;
/// The relaxation also stops when [`STALL_WINDOW`] iterations have not
/// brought the residual below [`STALL_GAIN`] of what it was (the particles
/// then rattle in a disordered arrangement whose residual, about 4e-3 / dr
/// in the seeded cylinder, no longer falls; a lattice next to a flat wall
/// has 9.5e-3 / dr).
pub const STALL_WINDOW: usize = 25;
/// See [`STALL_WINDOW`].
pub const STALL_GAIN: f64 = 0.95;

/// What the relaxation did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Relaxation {
    /// Iterations run.
    pub iterations: usize,
    /// `rms |E_i| dr` of the lattice.
    pub residual_before: f64,
    /// `rms |E_i| dr` after the relaxation.
    pub residual_after: f64,
    /// Largest `|E_i| dr` after the relaxation.
    pub residual_max: f64,
    /// Largest distance a particle moved, in `dr`.
    pub max_displacement: f64,
}

/// Wendland C2 (3D) with support `2h`.
#[derive(Clone, Copy)]
struct Kernel {
    h: f64,
    a: f64,
}

impl Kernel {
    fn new(h: f64) -> Kernel {
        Kernel {
            h,
            a: 21.0 / (16.0 * std::f64::consts::PI * h * h * h),
        }
    }
    fn w(&self, r: f64) -> f64 {
        let q = r / self.h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        self.a * t * t * t * t * (1.0 + 2.0 * q)
    }
    /// `F` with `grad_i W_ij = F (r_j - r_i)`.
    fn f(&self, r: f64) -> f64 {
        let q = r / self.h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        5.0 * self.a / (self.h * self.h) * t * t * t
    }
}

/// Uniform grid of cell `2h` over a box, items counting-sorted by cell.
struct Grid {
    origin: [f64; 3],
    inv: f64,
    dims: [usize; 3],
    start: Vec<usize>,
    items: Vec<usize>,
}

impl Grid {
    fn new(points: &[[f64; 3]], lo: [f64; 3], hi: [f64; 3], cell: f64) -> Grid {
        let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / cell).floor() as usize + 1).max(1));
        let mut g = Grid {
            origin: lo,
            inv: 1.0 / cell,
            dims,
            start: vec![0; dims[0] * dims[1] * dims[2] + 1],
            items: vec![0; points.len()],
        };
        let cells: Vec<usize> = points.iter().map(|p| g.cell(*p)).collect();
        for &c in &cells {
            g.start[c + 1] += 1;
        }
        for c in 1..g.start.len() {
            g.start[c] += g.start[c - 1];
        }
        let mut next = g.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            g.items[next[c]] = i;
            next[c] += 1;
        }
        g
    }

    fn coord(&self, p: [f64; 3], k: usize) -> usize {
        (((p[k] - self.origin[k]) * self.inv).floor().max(0.0) as usize).min(self.dims[k] - 1)
    }

    fn cell(&self, p: [f64; 3]) -> usize {
        let c = [0, 1, 2].map(|k| self.coord(p, k));
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Items in the 27 cells around `p`.
    fn around(&self, p: [f64; 3], mut f: impl FnMut(usize)) {
        let c = [0, 1, 2].map(|k| self.coord(p, k));
        for z in c[2].saturating_sub(1)..=(c[2] + 1).min(self.dims[2] - 1) {
            for y in c[1].saturating_sub(1)..=(c[1] + 1).min(self.dims[1] - 1) {
                let x0 = c[0].saturating_sub(1);
                let x1 = (c[0] + 1).min(self.dims[0] - 1);
                let base = self.dims[0] * (y + self.dims[1] * z);
                for &i in &self.items[self.start[base + x0]..self.start[base + x1 + 1]] {
                    f(i);
                }
            }
        }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The boundary of the liquid region: the walls' elements below the
/// level and the lid, binned.
struct Bounds {
    centroid: Vec<[f64; 3]>,
    normal: Vec<[f64; 3]>,
    area: Vec<f64>,
    grid: Grid,
}

impl Bounds {
    /// `region` is the box the liquid fills (the tank's box or the fill
    /// region, topped by the level): its faces inside the tank are the
    /// liquid's free boundaries.
    fn new(
        el: &BoundaryElements,
        sdf: &dyn Sdf,
        region: &Aabb,
        dr: f64,
        lo: [f64; 3],
        hi: [f64; 3],
        cell: f64,
    ) -> Bounds {
        let mut centroid = Vec::new();
        let mut normal = Vec::new();
        let mut area = Vec::new();
        // Walls on the region's faces belong to it (the tolerance); the
        // level is its top.
        let tol = 0.25 * dr;
        let inside = |p: [f64; 3]| {
            p[2] < region.max[2]
                && (0..3).all(|k| p[k] > region.min[k] - tol && p[k] < region.max[k] + tol)
        };
        for b in 0..el.len() {
            if inside(el.centroid[b]) {
                centroid.push(el.centroid[b]);
                normal.push(el.normal[b]);
                area.push(el.area[b]);
            }
        }
        // Each face of the region: squares of side about dr carrying the
        // area of them that lies inside the tank, at least dr/4 from its
        // walls (4 x 4 samples), normals out of the region.
        for axis in 0..3 {
            let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
            let n1 = ((region.max[a1] - region.min[a1]) / dr).ceil().max(1.0) as usize;
            let n2 = ((region.max[a2] - region.min[a2]) / dr).ceil().max(1.0) as usize;
            let d1 = (region.max[a1] - region.min[a1]) / n1 as f64;
            let d2 = (region.max[a2] - region.min[a2]) / n2 as f64;
            for (side, pos) in [(-1.0, region.min[axis]), (1.0, region.max[axis])] {
                for i in 0..n1 {
                    for j in 0..n2 {
                        let mut c = [0.0; 3];
                        c[axis] = pos;
                        let count = (0..16)
                            .filter(|s| {
                                c[a1] = region.min[a1]
                                    + (i as f64 + ((s % 4) as f64 + 0.5) * 0.25) * d1;
                                c[a2] = region.min[a2]
                                    + (j as f64 + ((s / 4) as f64 + 0.5) * 0.25) * d2;
                                sdf.signed_distance(c) < -0.25 * dr
                            })
                            .count();
                        if count > 0 {
                            c[a1] = region.min[a1] + (i as f64 + 0.5) * d1;
                            c[a2] = region.min[a2] + (j as f64 + 0.5) * d2;
                            let mut n = [0.0; 3];
                            n[axis] = side;
                            centroid.push(c);
                            normal.push(n);
                            area.push(d1 * d2 * count as f64 / 16.0);
                        }
                    }
                }
            }
        }
        let grid = Grid::new(&centroid, lo, hi, cell);
        Bounds {
            centroid,
            normal,
            area,
            grid,
        }
    }
}

/// The consistency error `E_i` of every particle.
fn residuals(
    points: &[[f64; 3]],
    bounds: &Bounds,
    k: Kernel,
    volume: f64,
    lo: [f64; 3],
    hi: [f64; 3],
) -> Vec<[f64; 3]> {
    let fluid = Grid::new(points, lo, hi, 2.0 * k.h);
    let r2max = 4.0 * k.h * k.h;
    points
        .par_iter()
        .enumerate()
        .map(|(i, &x)| {
            let mut e = [0.0; 3];
            fluid.around(x, |j| {
                let r = sub(points[j], x);
                let r2 = dot(r, r);
                if j != i && r2 < r2max {
                    let f = k.f(r2.sqrt()) * volume;
                    for c in 0..3 {
                        e[c] += f * r[c];
                    }
                }
            });
            bounds.grid.around(x, |b| {
                let r = sub(bounds.centroid[b], x);
                let r2 = dot(r, r);
                if r2 < r2max {
                    let ws = k.w(r2.sqrt()) * bounds.area[b];
                    for (ec, nc) in e.iter_mut().zip(bounds.normal[b]) {
                        *ec += ws * nc;
                    }
                }
            });
            e
        })
        .collect()
}

fn rms_and_max(e: &[[f64; 3]], dr: f64) -> (f64, f64) {
    let (s, m) = e.iter().fold((0.0, 0.0f64), |(s, m), v| {
        let n2 = dot(*v, *v);
        (s + n2, m.max(n2))
    });
    ((s / e.len().max(1) as f64).sqrt() * dr, m.sqrt() * dr)
}

/// Keeps `p` [`CLEARANCE`] `dr` inside the liquid region.
fn contain(p: &mut [f64; 3], sdf: &dyn Sdf, region: &Aabb, dr: f64) {
    let c = CLEARANCE * dr;
    for (k, pk) in p.iter_mut().enumerate() {
        *pk = pk.clamp(region.min[k] + c, region.max[k] - c);
    }
    for _ in 0..3 {
        let d = sdf.signed_distance(*p);
        if d <= -c {
            return;
        }
        let e = 1e-3 * dr;
        let mut g = [0.0; 3];
        for k in 0..3 {
            let mut a = *p;
            let mut b = *p;
            a[k] += e;
            b[k] -= e;
            g[k] = (sdf.signed_distance(a) - sdf.signed_distance(b)) / (2.0 * e);
        }
        let gn = dot(g, g).sqrt();
        if gn.is_nan() || gn <= 0.0 {
            return;
        }
        for k in 0..3 {
            p[k] -= (d + c) * g[k] / gn;
        }
    }
}

/// Relax `points` (see the module docs): `el` holds the walls (its
/// elements outside `region` are left out), `sdf` the signed distance of
/// the tank and its obstacles, `region` the box the liquid fills (the
/// tank's box or the fill region, topped by the level), `volume` the
/// liquid volume of one particle.
#[allow(clippy::too_many_arguments)]
pub fn relax(
    points: &mut [[f64; 3]],
    el: &BoundaryElements,
    sdf: &dyn Sdf,
    region: &Aabb,
    dr: f64,
    h: f64,
    volume: f64,
) -> Result<Relaxation> {
    let k = Kernel::new(h);
    let pad = 2.0 * h;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points.iter().chain(el.centroid.iter()) {
        for c in 0..3 {
            lo[c] = lo[c].min(p[c] - pad);
            hi[c] = hi[c].max(p[c] + pad);
        }
    }
    let bounds = Bounds::new(el, sdf, region, dr, lo, hi, 2.0 * h);
    let start: Vec<[f64; 3]> = points.to_vec();
    points
        .par_iter_mut()
        .for_each(|p| contain(p, sdf, region, dr));
    let mut e = residuals(points, &bounds, k, volume, lo, hi);
    let (before, _) = rms_and_max(&e, dr);
    let mut iterations = 0;
    let mut res = before;
    let mut checkpoint = before;
    while iterations < MAX_ITERATIONS && res > TOLERANCE {
        if iterations > 0 && iterations % STALL_WINDOW == 0 {
            if res > STALL_GAIN * checkpoint {
                break;
            }
            checkpoint = res;
        }
        let max = MAX_STEP * dr;
        points.par_iter_mut().zip(e.par_iter()).for_each(|(p, ei)| {
            let mut d = [0.0; 3];
            for c in 0..3 {
                d[c] = -STEP * h * h * ei[c];
            }
            let n = dot(d, d).sqrt();
            let s = if n > max { max / n } else { 1.0 };
            for c in 0..3 {
                p[c] += s * d[c];
            }
            contain(p, sdf, region, dr);
        });
        iterations += 1;
        e = residuals(points, &bounds, k, volume, lo, hi);
        res = rms_and_max(&e, dr).0;
    }
    let (after, max) = rms_and_max(&e, dr);
    let moved = points
        .iter()
        .zip(&start)
        .map(|(a, b)| dot(sub(*a, *b), sub(*a, *b)).sqrt())
        .fold(0.0f64, f64::max);
    Ok(Relaxation {
        iterations,
        residual_before: before,
        residual_after: after,
        residual_max: max,
        max_displacement: moved / dr,
    })
}

/// A stage of [`crate::seed`] (with `resolution.relax`): the kept points
/// relaxed into the liquid among the walls' `elements`, each standing for
/// the same share of the exact liquid volume.
pub(crate) fn relaxed_volumes(
    liquid: &crate::liquid::Liquid,
    fill: &crate::liquid::FillLevel,
    h: f64,
    elements: &BoundaryElements,
    points: &mut crate::lattice::LiquidPoints,
) -> Result<(crate::volumes::ParticleVolumes, Relaxation)> {
    let dr = points.lattice.dr;
    let pts = &mut points.filled.points;
    let n = pts.len();
    let v = fill.volume / n as f64;
    let mut region = liquid.region.unwrap_or(liquid.tank.bbox);
    region.max[2] = region.max[2].min(fill.level);
    let r = relax(pts, elements, &liquid.sdf(), &region, dr, h, v)?;
    let lattice_volume = n as f64 * dr.powi(3);
    let share = v / dr.powi(3);
    Ok((
        crate::volumes::ParticleVolumes {
            volume: vec![v; n],
            lattice_volume,
            lattice_volume_error: (lattice_volume - fill.volume) / fill.volume,
            range: [share, share],
            sampled_cells: 0,
            sampled_volume: fill.volume,
            sdf_queries: 0,
        },
        r,
    ))
}
