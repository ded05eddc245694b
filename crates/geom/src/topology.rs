//! Edge topology of triangle meshes, shared by the checks and the signed
//! distance: half-edges sorted by undirected edge, how each edge is used,
//! and a union-find for connected components.
//!
//! Edges are found by sorting half-edges (no hash maps), so a 1M-triangle
//! mesh is analysed in a fraction of a second.

use rayon::prelude::*;

/// Union-find with path halving; the root of a set is its smallest member.
pub(crate) struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    /// `n` singleton sets.
    pub(crate) fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }
    /// Root (smallest member) of the set of `i`.
    pub(crate) fn find(&mut self, mut i: u32) -> u32 {
        while self.parent[i as usize] != i {
            let g = self.parent[self.parent[i as usize] as usize];
            self.parent[i as usize] = g;
            i = g;
        }
        i
    }
    /// Merge the sets of `a` and `b`; the smaller root wins.
    pub(crate) fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra < rb {
            self.parent[rb as usize] = ra;
        } else if rb < ra {
            self.parent[ra as usize] = rb;
        }
    }
}

/// One undirected edge of the mesh and the triangles that use it.
pub(crate) struct EdgeRun {
    /// Smaller vertex index.
    pub(crate) a: u32,
    /// Larger vertex index.
    pub(crate) b: u32,
    /// Range into [`EdgeTable::half`].
    pub(crate) start: usize,
    /// Number of triangles using the edge.
    pub(crate) count: usize,
}

/// How many triangles use an edge, and for two, whether they agree on
/// its direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum EdgeUse {
    /// Used by one triangle (the mesh is open there).
    Boundary,
    /// Shared by two triangles; `consistent` when they traverse it in
    /// opposite directions (compatible windings).
    Manifold {
        /// The two windings agree.
        consistent: bool,
    },
    /// Used by more than two triangles.
    NonManifold,
}

/// Edge counts by [`EdgeUse`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct EdgeCounts {
    /// Edges used by one triangle.
    pub(crate) boundary: usize,
    /// Edges used by more than two triangles.
    pub(crate) non_manifold: usize,
    /// Edges shared by two triangles that traverse them in the same direction.
    pub(crate) inconsistent: usize,
}

/// Half-edges of a mesh sorted by undirected edge.
pub(crate) struct EdgeTable {
    /// `(edge key, 3 * triangle + slot)`, sorted by key; slot `k` is the edge
    /// from corner `k` to corner `(k + 1) % 3`.
    pub(crate) half: Vec<(u64, u32)>,
    /// Runs of equal keys: one per undirected edge.
    pub(crate) runs: Vec<EdgeRun>,
}

impl EdgeTable {
    /// Build the table; half-edges whose two ends are the same vertex are
    /// left out (they belong to degenerate triangles and bound nothing).
    pub(crate) fn new(triangles: &[[u32; 3]]) -> Self {
        // Three entries per triangle (an indexed collect); half-edges with
        // equal ends get the key u64::MAX, sort last and are cut off.
        let mut half: Vec<(u64, u32)> = vec![(0, 0); 3 * triangles.len()];
        half.par_chunks_mut(3)
            .zip(triangles.par_iter())
            .enumerate()
            .for_each(|(t, (h, tri))| {
                for k in 0..3 {
                    let (u, v) = (tri[k], tri[(k + 1) % 3]);
                    let (a, b) = if u < v { (u, v) } else { (v, u) };
                    let key = if u == v {
                        u64::MAX
                    } else {
                        ((a as u64) << 32) | b as u64
                    };
                    h[k] = (key, (3 * t + k) as u32);
                }
            });
        half.par_sort_unstable();
        while half.last().is_some_and(|h| h.0 == u64::MAX) {
            half.pop();
        }
        let mut runs = Vec::with_capacity(half.len() / 2 + 1);
        let mut i = 0;
        while i < half.len() {
            let key = half[i].0;
            let mut j = i + 1;
            while j < half.len() && half[j].0 == key {
                j += 1;
            }
            runs.push(EdgeRun {
                a: (key >> 32) as u32,
                b: key as u32,
                start: i,
                count: j - i,
            });
            i = j;
        }
        EdgeTable { half, runs }
    }

    /// True when half-edge `h` (a `3 * t + slot` code) runs from the smaller
    /// to the larger vertex index.
    pub(crate) fn forward(triangles: &[[u32; 3]], h: u32) -> bool {
        let (t, k) = ((h / 3) as usize, (h % 3) as usize);
        triangles[t][k] < triangles[t][(k + 1) % 3]
    }

    /// The half-edges (`(key, 3 * triangle + slot)`) of edge `run`.
    pub(crate) fn halves(&self, run: &EdgeRun) -> &[(u64, u32)] {
        &self.half[run.start..run.start + run.count]
    }

    /// How edge `run` is used by `triangles` (the triangles the table was
    /// built from).
    pub(crate) fn usage(&self, run: &EdgeRun, triangles: &[[u32; 3]]) -> EdgeUse {
        match run.count {
            1 => EdgeUse::Boundary,
            2 => {
                let h = self.halves(run);
                EdgeUse::Manifold {
                    consistent: Self::forward(triangles, h[0].1)
                        != Self::forward(triangles, h[1].1),
                }
            }
            _ => EdgeUse::NonManifold,
        }
    }

    /// Edge counts by use over the whole table.
    pub(crate) fn counts(&self, triangles: &[[u32; 3]]) -> EdgeCounts {
        let mut c = EdgeCounts::default();
        for run in &self.runs {
            match self.usage(run, triangles) {
                EdgeUse::Boundary => c.boundary += 1,
                EdgeUse::Manifold { consistent } => c.inconsistent += usize::from(!consistent),
                EdgeUse::NonManifold => c.non_manifold += 1,
            }
        }
        c
    }
}
