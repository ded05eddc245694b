//! The Cartesian grid over the liquid: node planes on the walls of the
//! bounding box, on the free surface and on every baffle plate.

use crate::error::{ModesError, Result};
use crate::Liquid;

/// Cells above this count are refused (memory: about 1 kB per cut cell
/// and 100 B per node; a few GiB at the limit).
pub const MAX_CELLS: usize = 4_000_000;

/// A tensor-product grid: node coordinates along each axis.
#[derive(Debug, Clone)]
pub struct Grid {
    /// Node coordinates along x, y, z (increasing); the last z is the level.
    pub nodes: [Vec<f64>; 3],
}

/// Nodes from `lo` to `hi` through every point of `cuts` strictly inside,
/// each piece split into equal cells no longer than `h`.
fn axis_nodes(lo: f64, hi: f64, cuts: &[f64], h: f64) -> Vec<f64> {
    let mut breaks = vec![lo];
    let mut inner: Vec<f64> = cuts.iter().copied().filter(|&c| c > lo && c < hi).collect();
    inner.sort_by(|a, b| a.total_cmp(b));
    inner.dedup();
    breaks.extend(inner);
    breaks.push(hi);
    let mut nodes = vec![lo];
    for w in breaks.windows(2) {
        let n = ((w[1] - w[0]) / h).ceil().max(1.0) as usize;
        for i in 1..=n {
            nodes.push(if i == n {
                w[1]
            } else {
                w[0] + (w[1] - w[0]) * i as f64 / n as f64
            });
        }
    }
    nodes
}

impl Grid {
    /// The grid of `liquid` with cells of about `h` (m): the tank's box,
    /// cut at `z = level`, with node planes on the baffles.
    pub fn new(liquid: &Liquid, h: f64) -> Result<Grid> {
        let b = &liquid.bbox;
        let mut cuts: [Vec<f64>; 3] = Default::default();
        for p in &liquid.plates {
            cuts[p.axis].push(p.position);
        }
        let top = liquid.level;
        let nodes = [
            axis_nodes(b.min[0], b.max[0], &cuts[0], h),
            axis_nodes(b.min[1], b.max[1], &cuts[1], h),
            axis_nodes(b.min[2], top, &cuts[2], h),
        ];
        let cells: usize = nodes.iter().map(|n| n.len() - 1).product();
        if cells > MAX_CELLS {
            return Err(ModesError::invalid(
                "resolution",
                format!(
                    "{cells} cells of {h:.3e} m exceed the limit of {MAX_CELLS}; use fewer cells \
                     across the depth"
                ),
            ));
        }
        Ok(Grid { nodes })
    }

    /// Cells along each axis.
    pub fn cells(&self) -> [usize; 3] {
        [0, 1, 2].map(|a| self.nodes[a].len() - 1)
    }

    /// Nodes along each axis.
    pub fn node_counts(&self) -> [usize; 3] {
        [0, 1, 2].map(|a| self.nodes[a].len())
    }

    /// Linear index of node `(i, j, k)`.
    pub fn node_index(&self, n: [usize; 3]) -> usize {
        let c = self.node_counts();
        n[0] + c[0] * (n[1] + c[1] * n[2])
    }

    /// Position of node `(i, j, k)`.
    pub fn node_position(&self, n: [usize; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| self.nodes[a][n[a]])
    }

    /// Lower corner and sides of cell `(i, j, k)`.
    pub fn cell_box(&self, c: [usize; 3]) -> ([f64; 3], [f64; 3]) {
        let lo = [0, 1, 2].map(|a| self.nodes[a][c[a]]);
        let size = [0, 1, 2].map(|a| self.nodes[a][c[a] + 1] - self.nodes[a][c[a]]);
        (lo, size)
    }

    /// Cell `(i, j, k)` of a linear cell index.
    pub fn cell_of(&self, idx: usize) -> [usize; 3] {
        let c = self.cells();
        [idx % c[0], (idx / c[0]) % c[1], idx / (c[0] * c[1])]
    }

    /// The largest cell side (m).
    pub fn max_side(&self) -> f64 {
        self.nodes
            .iter()
            .flat_map(|n| n.windows(2).map(|w| w[1] - w[0]))
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_nodes_hit_the_ends_and_the_cuts() {
        let n = axis_nodes(-1.0, 1.0, &[0.25, 5.0], 0.3);
        assert_eq!(n[0], -1.0);
        assert_eq!(*n.last().unwrap(), 1.0);
        assert!(n.contains(&0.25));
        assert!(n
            .windows(2)
            .all(|w| w[1] > w[0] && w[1] - w[0] <= 0.3 + 1e-15));
        // [-1, 0.25]: 1.25 / 0.3 -> 5 cells; [0.25, 1]: 0.75 / 0.3 -> 3 cells.
        assert_eq!(n.len(), 9);
    }
}
