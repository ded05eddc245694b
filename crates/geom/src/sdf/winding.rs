//! Generalised winding number: exact (brute force) and hierarchical, with
//! a second-order far-field expansion per subtree (Barill et al. 2018).

use super::{MeshSdf, STACK};
use crate::vec3::{add, cross, dot, norm, scale, solid_angle, sub};

/// Far-field acceptance of the hierarchical winding number: a subtree is
/// expanded when the point is farther than `BETA` times its radius.
const BETA: f64 = 3.0;

/// Far-field data of a subtree for the winding number.
#[derive(Clone, Copy, Default)]
pub(super) struct Far {
    /// Area-weighted centroid.
    c: [f64; 3],
    /// Sum of area vectors.
    n: [f64; 3],
    /// Second moment `sum N_t (x) (centroid_t - c)`, row i = N_i.
    m: [[f64; 3]; 3],
    /// Total area.
    w: f64,
    /// Radius of a ball around `c` containing the subtree.
    r: f64,
}

impl MeshSdf {
    /// Far-field data of every child subtree (post-order over the nodes).
    pub(super) fn build_far(&mut self) {
        let mut far = vec![Far::default(); 2 * self.nodes.len()];
        // Children have larger indices than their parent (pre-order build).
        for ni in (0..self.nodes.len()).rev() {
            let node = self.nodes[ni];
            for c in 0..2 {
                if node.child[c] == u32::MAX {
                    continue;
                }
                let f = if node.count[c] > 0 {
                    let s = node.child[c] as usize;
                    let e = s + node.count[c] as usize;
                    let parts: Vec<([f64; 3], [f64; 3])> = (s..e)
                        .map(|i| {
                            let [a, ab, ac, _] = self.slot_tri[i];
                            let n = scale(cross(ab, ac), 0.5);
                            let cen = add(a, scale(add(ab, ac), 1.0 / 3.0));
                            (cen, n)
                        })
                        .collect();
                    combine(&parts, &[])
                } else {
                    let k = node.child[c] as usize;
                    let parts: Vec<Far> = (0..2)
                        .filter(|&j| self.nodes[k].child[j] != u32::MAX)
                        .map(|j| far[2 * k + j])
                        .collect();
                    combine(&[], &parts)
                };
                // Radius: farthest box corner from the centre.
                let (lo, hi) = node.aabb(c);
                let mut r2 = 0.0f64;
                for corner in 0..8 {
                    let q = [
                        if corner & 1 == 0 { lo[0] } else { hi[0] },
                        if corner & 2 == 0 { lo[1] } else { hi[1] },
                        if corner & 4 == 0 { lo[2] } else { hi[2] },
                    ];
                    let d = sub(q, f.c);
                    r2 = r2.max(dot(d, d));
                }
                far[2 * ni + c] = Far { r: r2.sqrt(), ..f };
            }
        }
        self.far = far;
    }

    /// triangles' solid angles over `4 pi`; brute force, O(triangles)):
    /// 1 inside and 0 outside a closed outward mesh.
    pub fn winding_number(&self, p: [f64; 3]) -> f64 {
        let s: f64 = self
            .triangles
            .iter()
            .map(|tri| {
                solid_angle(
                    [
                        self.vertices[tri[0] as usize],
                        self.vertices[tri[1] as usize],
                        self.vertices[tri[2] as usize],
                    ],
                    p,
                )
            })
            .sum();
        s / (4.0 * std::f64::consts::PI)
    }

    /// Hierarchical winding number: subtrees farther than `BETA` times their
    /// radius use their second-order far-field expansion; near leaves are
    /// summed exactly. Used for the sign of open meshes.
    pub fn winding_number_fast(&self, p: [f64; 3]) -> f64 {
        if self.far.is_empty() {
            return self.winding_number(p);
        }
        let mut sum = 0.0;
        let mut stack = [0u32; STACK];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let ni = stack[sp] as usize;
            let n = &self.nodes[ni];
            for c in 0..2 {
                if n.child[c] == u32::MAX {
                    continue;
                }
                let f = &self.far[2 * ni + c];
                let d = sub(f.c, p);
                let r2 = dot(d, d);
                if r2 > (BETA * f.r) * (BETA * f.r) {
                    sum += far_solid_angle(f, d, r2);
                } else if n.count[c] > 0 {
                    let s = n.child[c] as usize;
                    for i in s..s + n.count[c] as usize {
                        let [a, ab, ac, _] = self.slot_tri[i];
                        sum += solid_angle([a, add(a, ab), add(a, ac)], p);
                    }
                } else {
                    stack[sp] = n.child[c];
                    sp += 1;
                }
            }
        }
        sum / (4.0 * std::f64::consts::PI)
    }
}

/// Combine triangles `(centroid, area vector)` and child subtrees into one
/// far-field record (radius left at 0).
fn combine(tris: &[([f64; 3], [f64; 3])], kids: &[Far]) -> Far {
    let mut wsum = 0.0;
    let mut c = [0.0; 3];
    let mut n = [0.0; 3];
    for &(x, a) in tris {
        let w = norm(a);
        wsum += w;
        c = add(c, scale(x, w));
        n = add(n, a);
    }
    for k in kids {
        wsum += k.w;
        c = add(c, scale(k.c, k.w));
        n = add(n, k.n);
    }
    if wsum > 0.0 {
        c = scale(c, 1.0 / wsum);
    } else if let Some(&(x, _)) = tris.first() {
        c = x;
    } else if let Some(k) = kids.first() {
        c = k.c;
    }
    let mut m = [[0.0; 3]; 3];
    for &(x, a) in tris {
        let d = sub(x, c);
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += a[i] * d[j];
            }
        }
    }
    // Shift each child's moment from its centre to `c`.
    for k in kids {
        let d = sub(k.c, c);
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += k.m[i][j] + k.n[i] * d[j];
            }
        }
    }
    Far {
        c,
        n,
        m,
        w: wsum,
        r: 0.0,
    }
}

/// Far-field solid angle of a subtree seen from `p`, with `d = c - p` and
/// `r2 = |d|^2`: `N . g(c) + sum_ij M_ij dg_i/dx_j` with `g(x) = (x - p) / |x - p|^3`.
#[inline]
fn far_solid_angle(f: &Far, d: [f64; 3], r2: f64) -> f64 {
    let r = r2.sqrt();
    let inv3 = 1.0 / (r2 * r);
    let inv5 = inv3 / r2;
    let mut s = dot(f.n, d) * inv3;
    let mut tr = 0.0;
    let mut q = 0.0;
    for i in 0..3 {
        tr += f.m[i][i];
        for j in 0..3 {
            q += f.m[i][j] * d[i] * d[j];
        }
    }
    s += tr * inv3 - 3.0 * q * inv5;
    s
}
