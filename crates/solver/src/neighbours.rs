//! Uniform grid of cell size `2h` over the padded tank box, counting sort of
//! particles by cell, and iteration over the 27 cells around a point as 9
//! contiguous index ranges (cells are numbered with `x` fastest).

use crate::types::SolverError;

/// Largest number of grid cells accepted (memory of the cell-start arrays).
pub const MAX_CELLS: usize = 1 << 27;

/// The grid geometry.
#[derive(Debug, Clone, Copy)]
pub struct Grid {
    /// Corner of cell (0, 0, 0) (m).
    pub origin: [f32; 3],
    /// Cell size `2h` (m).
    pub cell: f32,
    /// `1 / cell`.
    pub inv_cell: f32,
    /// Cells per axis.
    pub dims: [u32; 3],
}

impl Grid {
    /// Grid over `[min - 2h, max + 2h]` with cells of `2h`.
    pub fn new(min: [f64; 3], max: [f64; 3], h: f64) -> Result<Grid, SolverError> {
        let cell = 2.0 * h;
        let mut dims = [0u32; 3];
        let mut origin = [0f32; 3];
        let mut total = 1usize;
        for k in 0..3 {
            let lo = min[k] - 2.0 * h;
            let n = (((max[k] + 2.0 * h) - lo) / cell).ceil().max(1.0) + 1.0;
            if !n.is_finite() || n > MAX_CELLS as f64 {
                return Err(SolverError::InvalidCase(format!(
                    "neighbour grid: {n} cells on axis {k} (tank box / 2h too large)"
                )));
            }
            dims[k] = n as u32;
            origin[k] = lo as f32;
            total = total.saturating_mul(n as usize);
        }
        if total > MAX_CELLS {
            return Err(SolverError::InvalidCase(format!(
                "neighbour grid: {total} cells exceed the budget of {MAX_CELLS} (h too small for the tank)"
            )));
        }
        Ok(Grid {
            origin,
            cell: cell as f32,
            inv_cell: (1.0 / cell) as f32,
            dims,
        })
    }

    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.dims[0] as usize * self.dims[1] as usize * self.dims[2] as usize
    }

    /// Cell holding `x` (points outside are clamped to the border cells).
    #[inline(always)]
    pub fn cell_of(&self, x: [f32; 3]) -> u32 {
        let mut c = [0u32; 3];
        for k in 0..3 {
            let f = ((x[k] - self.origin[k]) * self.inv_cell).floor();
            // NaN maps to 0 through the `as` cast.
            c[k] = (f.max(0.0) as u32).min(self.dims[k] - 1);
        }
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Call `f(start, end)` for the 9 contiguous index ranges covering the
    /// 27 cells around `cell`, with `starts` the cell-start array
    /// (`n_cells + 1` entries) of the sorted items.
    #[inline(always)]
    pub fn for_ranges(&self, cell: u32, starts: &[u32], mut f: impl FnMut(usize, usize)) {
        let [nx, ny, nz] = self.dims;
        let cx = cell % nx;
        let cy = (cell / nx) % ny;
        let cz = cell / (nx * ny);
        let x0 = cx.saturating_sub(1);
        let x1 = (cx + 1).min(nx - 1);
        for z in cz.saturating_sub(1)..=(cz + 1).min(nz - 1) {
            for y in cy.saturating_sub(1)..=(cy + 1).min(ny - 1) {
                let base = nx * (y + ny * z);
                let s = starts[(base + x0) as usize] as usize;
                let e = starts[(base + x1 + 1) as usize] as usize;
                if e > s {
                    f(s, e);
                }
            }
        }
    }
}

/// Counting sort of items by cell.
#[derive(Debug, Clone, Default)]
pub struct CellSort {
    /// Cell of each item, in sorted order.
    pub cell: Vec<u32>,
    /// First sorted index of each cell (`n_cells + 1` entries).
    pub start: Vec<u32>,
    /// `perm[k]` = index before sorting of the item now at `k`.
    pub perm: Vec<u32>,
    old_cell: Vec<u32>,
    next: Vec<u32>,
}

impl CellSort {
    /// Scratch for `n` items on `grid`.
    pub fn new(grid: &Grid, n: usize) -> CellSort {
        CellSort {
            cell: vec![0; n],
            start: vec![0; grid.n_cells() + 1],
            perm: vec![0; n],
            old_cell: vec![0; n],
            next: vec![0; grid.n_cells()],
        }
    }

    /// Sort `pos` by cell (stable): fills `cell`, `start` and `perm`.
    pub fn sort(&mut self, grid: &Grid, pos: &[[f32; 3]]) {
        use rayon::prelude::*;
        self.old_cell
            .par_iter_mut()
            .zip(pos.par_iter())
            .for_each(|(c, x)| *c = grid.cell_of(*x));
        self.next.iter_mut().for_each(|c| *c = 0);
        for &c in &self.old_cell {
            self.next[c as usize] += 1;
        }
        let mut acc = 0u32;
        for (c, n) in self.next.iter_mut().enumerate() {
            self.start[c] = acc;
            acc += *n;
            *n = self.start[c];
        }
        let nc = self.next.len();
        self.start[nc] = acc;
        for (i, &c) in self.old_cell.iter().enumerate() {
            let k = self.next[c as usize] as usize;
            self.next[c as usize] += 1;
            self.perm[k] = i as u32;
            self.cell[k] = c;
        }
    }
}

/// Reorder `data` by `perm` (`data[k] <- data[perm[k]]`) through `scratch`.
pub fn permute<T: Copy + Send + Sync>(data: &mut Vec<T>, scratch: &mut Vec<T>, perm: &[u32]) {
    use rayon::prelude::*;
    if data.is_empty() {
        return;
    }
    scratch.clear();
    scratch.resize(data.len(), data[0]);
    let src: &[T] = data;
    scratch
        .par_iter_mut()
        .zip(perm.par_iter())
        .for_each(|(d, &p)| *d = src[p as usize]);
    std::mem::swap(data, scratch);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_find_every_neighbour() {
        // Brute force against the grid on a pseudo-random cloud.
        let h = 0.05;
        let g = Grid::new([0.0; 3], [0.4, 0.3, 0.2], h).unwrap();
        let mut s = 1u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) as f64 / (1u64 << 31) as f64) as f32
        };
        let mut pos: Vec<[f32; 3]> = (0..2000)
            .map(|_| [0.4 * rnd(), 0.3 * rnd(), 0.2 * rnd()])
            .collect();
        let mut cs = CellSort::new(&g, pos.len());
        cs.sort(&g, &pos);
        let mut scratch = Vec::new();
        permute(&mut pos, &mut scratch, &cs.perm);
        let r2 = (4.0 * h * h) as f32;
        for i in (0..pos.len()).step_by(37) {
            let mut found = 0;
            g.for_ranges(cs.cell[i], &cs.start, |a, b| {
                for j in a..b {
                    let d: f32 = (0..3).map(|k| (pos[j][k] - pos[i][k]).powi(2)).sum();
                    if d < r2 {
                        found += 1;
                    }
                }
            });
            let brute = pos
                .iter()
                .filter(|p| (0..3).map(|k| (p[k] - pos[i][k]).powi(2)).sum::<f32>() < r2)
                .count();
            assert_eq!(found, brute);
        }
    }
}
