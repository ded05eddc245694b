//! Batches of signed-distance queries: points in Morton (Z-curve) order,
//! in parallel chunks, each query starting from its neighbour's answer.

use super::{MeshSdf, Sdf};
use crate::mesh::Aabb;
use rayon::prelude::*;

/// Spread the low 21 bits of `x` to every third bit.
fn spread3(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | x << 32) & 0x1f_0000_0000_ffff;
    x = (x | x << 16) & 0x1f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

impl MeshSdf {
    /// Signed distance of `p`, starting the search from triangle slot `hint`
    /// (`usize::MAX` for none), and the slot of the closest triangle.
    #[inline]
    pub(super) fn signed_distance_hint(&self, p: [f64; 3], hint: usize) -> (f64, usize) {
        let (slot, q, f, d2) = self.nearest_hint(p, hint);
        let d = d2.sqrt();
        let inside = self.inside_at(p, slot, q, f);
        (if inside { -d } else { d }, slot)
    }

    /// [`Sdf::signed_distance_batch`] of a mesh: the points are sorted along
    /// a Morton curve and queried in chunks of 256, each query hinted by the
    /// previous answer of its chunk.
    pub(super) fn morton_batch(&self, pts: &[[f64; 3]]) -> Vec<f64> {
        let n = pts.len();
        if n < 256 {
            return pts.iter().map(|&p| self.signed_distance(p)).collect();
        }
        let mut bb = Aabb::empty();
        pts.iter().for_each(|&p| bb.grow(p));
        let size = bb.size();
        let inv = size.map(|s| {
            if s > 0.0 && s.is_finite() {
                2097151.0 / s
            } else {
                0.0
            }
        });
        let mut keys: Vec<(u64, u32)> = pts
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                let q = |k: usize| {
                    let x = (p[k] - bb.min[k]) * inv[k];
                    if x.is_finite() {
                        x.clamp(0.0, 2097151.0) as u64
                    } else {
                        0
                    }
                };
                (
                    spread3(q(0)) | spread3(q(1)) << 1 | spread3(q(2)) << 2,
                    i as u32,
                )
            })
            .collect();
        keys.par_sort_unstable();
        // Gather the points in curve order first: a pass of independent
        // loads overlaps its cache misses, where the queries would stall on
        // each one.
        let sorted: Vec<[f64; 3]> = keys.par_iter().map(|&(_, i)| pts[i as usize]).collect();
        let vals: Vec<f64> = sorted
            .par_chunks(256)
            .flat_map_iter(|chunk| {
                let mut hint = usize::MAX;
                chunk.iter().map(move |&p| {
                    let (d, slot) = self.signed_distance_hint(p, hint);
                    hint = slot;
                    d
                })
            })
            .collect();
        let mut out = vec![0.0; n];
        for (k, &(_, i)) in keys.iter().enumerate() {
            out[i as usize] = vals[k];
        }
        out
    }
}
