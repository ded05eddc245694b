//! Vertical ray queries: where the line through `(x, y)` meets the mesh.

use super::{MeshSdf, STACK};

impl MeshSdf {
    /// All heights `z` where the vertical line through `(x, y)` meets the
    /// mesh, ascending; hits closer than 1e-9 of the box size (a shared edge
    /// or vertex) are reported once.
    pub fn ray_z_hits(&self, x: f64, y: f64) -> Vec<f64> {
        let mut hits = Vec::new();
        let mut stack = [0u32; STACK];
        let mut sp = 1usize;
        let size = self.bbox.size();
        let tol = 1e-9 * (size[0] + size[1] + size[2]).max(f64::MIN_POSITIVE);
        while sp > 0 {
            sp -= 1;
            let n = &self.nodes[stack[sp] as usize];
            for c in 0..2 {
                let (lo, hi) = n.aabb(c);
                if n.child[c] == u32::MAX
                    || x < lo[0] - tol
                    || x > hi[0] + tol
                    || y < lo[1] - tol
                    || y > hi[1] + tol
                {
                    continue;
                }
                if n.count[c] == 0 {
                    stack[sp] = n.child[c];
                    sp += 1;
                    continue;
                }
                let s = n.child[c] as usize;
                for i in s..s + n.count[c] as usize {
                    let [a, ab, ac, _] = self.slot_tri[i];
                    let det = ab[0] * ac[1] - ab[1] * ac[0];
                    if det == 0.0 {
                        continue;
                    }
                    let (px, py) = (x - a[0], y - a[1]);
                    let u = (px * ac[1] - py * ac[0]) / det;
                    let v = (ab[0] * py - ab[1] * px) / det;
                    const EPS: f64 = 1e-12;
                    if u >= -EPS && v >= -EPS && u + v <= 1.0 + EPS {
                        hits.push(a[2] + u * ab[2] + v * ac[2]);
                    }
                }
            }
        }
        hits.sort_by(f64::total_cmp);
        hits.dedup_by(|a, b| (*a - *b).abs() <= tol);
        hits
    }

    /// Height of the lowest mesh point on the vertical line through
    /// `(x, y)` (e.g. the tank bottom under the centre), or `None` when the
    /// line misses the mesh.
    pub fn lowest_z(&self, x: f64, y: f64) -> Option<f64> {
        self.ray_z_hits(x, y).first().copied()
    }
}
