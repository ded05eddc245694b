//! Reference kernels for benchmarks.
//!
//! The bare Wendland neighbour sum (W and grad W over the cell-sorted
//! particles, nothing else) is the practical ceiling of a fluid pass: a pass
//! that reads more per pair or does more arithmetic runs at some fraction of
//! its pair rate. `slosh bench step` and `benches/step.rs` report against it.

use crate::kernel::Kernel;
use crate::neighbours::{permute, CellSort, Grid};
use crate::SolverError;
use rayon::prelude::*;
use slosh_case::Case;
use std::time::Instant;

/// The case's particles sorted by cell, ready for neighbour sums.
pub struct SortedParticles {
    /// Grid of cell size 2h over the tank.
    pub grid: Grid,
    /// Cell sort of the particles.
    pub sort: CellSort,
    /// Positions in cell order.
    pub pos: Vec<[f32; 3]>,
    /// The kernel.
    pub kernel: Kernel,
}

impl SortedParticles {
    /// Sort the fluid particles of `case` by cell.
    pub fn new(case: &Case) -> Result<SortedParticles, SolverError> {
        let h = case.meta.h;
        let grid = Grid::new(case.meta.tank_min, case.meta.tank_max, h)?;
        let mut pos = case.fluid.position.clone();
        let mut sort = CellSort::new(&grid, pos.len());
        sort.sort(&grid, &pos);
        let mut scratch = Vec::new();
        permute(&mut pos, &mut scratch, &sort.perm);
        Ok(SortedParticles {
            grid,
            sort,
            pos,
            kernel: Kernel::new(h),
        })
    }

    /// Bare Wendland sum: for each particle `sum_j W` and `sum_j grad W`
    /// into `out` (`[W, gx, gy, gz]`); returns the number of pairs within
    /// the support.
    pub fn bare_sum(&self, out: &mut [[f32; 4]]) -> u64 {
        let (pos, k) = (&self.pos, &self.kernel);
        out.par_iter_mut()
            .enumerate()
            .map(|(i, o)| {
                let xi = pos[i];
                let mut acc = [0f32; 4];
                let mut pairs = 0u64;
                self.grid
                    .for_ranges(self.sort.cell[i], &self.sort.start, |s, e| {
                        for x in &pos[s..e] {
                            let r = [x[0] - xi[0], x[1] - xi[1], x[2] - xi[2]];
                            let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                            if r2 >= k.support2 {
                                continue;
                            }
                            let (w, f) = k.w_f(r2.sqrt());
                            acc[0] += w;
                            acc[1] += f * r[0];
                            acc[2] += f * r[1];
                            acc[3] += f * r[2];
                            pairs += 1;
                        }
                    });
                *o = acc;
                pairs
            })
            .sum()
    }
}

/// Pair interactions per second of the bare Wendland sum over `case`'s
/// particles, best of `reps` repetitions after one warm-up.
pub fn bare_kernel_pair_rate(case: &Case, reps: usize) -> Result<f64, SolverError> {
    let sp = SortedParticles::new(case)?;
    let mut out = vec![[0f32; 4]; sp.pos.len()];
    sp.bare_sum(&mut out);
    let mut best = 0f64;
    for _ in 0..reps.max(1) {
        let t0 = Instant::now();
        let pairs = sp.bare_sum(&mut out);
        best = best.max(pairs as f64 / t0.elapsed().as_secs_f64());
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bare_sum_of_a_lattice_interior_matches_the_kernel_integral() {
        // Sum_j W V_j over a cubic lattice approximates the integral of W
        // (= 1) for an interior particle; with h = 2 dr the lattice sum is
        // within 1 % of it and the gradient sum vanishes by symmetry.
        let dr = 0.01f32;
        let n = 20;
        let pos: Vec<[f32; 3]> = (0..n * n * n)
            .map(|i| {
                let (x, y, z) = (i % n, (i / n) % n, i / (n * n));
                [
                    (x as f32 + 0.5) * dr,
                    (y as f32 + 0.5) * dr,
                    (z as f32 + 0.5) * dr,
                ]
            })
            .collect();
        let h = 2.0 * dr as f64;
        let grid = Grid::new([0.0; 3], [n as f64 * dr as f64; 3], h).unwrap();
        let mut p = pos.clone();
        let mut sort = CellSort::new(&grid, p.len());
        sort.sort(&grid, &p);
        let mut scratch = Vec::new();
        permute(&mut p, &mut scratch, &sort.perm);
        let sp = SortedParticles {
            grid,
            sort,
            pos: p,
            kernel: Kernel::new(h),
        };
        let mut out = vec![[0f32; 4]; sp.pos.len()];
        let pairs = sp.bare_sum(&mut out);
        assert!(pairs > 0);
        let centre = [10.5 * dr; 3];
        let i = sp
            .pos
            .iter()
            .position(|x| (0..3).all(|k| (x[k] - centre[k]).abs() < 1e-6))
            .unwrap();
        let v = (dr as f64).powi(3);
        // The sum excludes nothing (j = i included at W(0)).
        let sum_w = out[i][0] as f64 * v;
        assert!((sum_w - 1.0).abs() < 0.01, "lattice sum of W V = {sum_w}");
        let g = (out[i][1].powi(2) + out[i][2].powi(2) + out[i][3].powi(2)).sqrt() as f64 * v;
        assert!(g < 1e-3, "gradient sum {g}");
    }
}
