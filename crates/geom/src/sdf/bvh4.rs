//! The four-wide hierarchy of the closest-point queries, collapsed from two
//! levels of the binary one, and its traversal.

use super::bvh::{f32_up, Node, STACK};
use super::triangle::{closest_on_triangle, FACE};
use super::MeshSdf;
use crate::vec3::{cross, dot, sub};

/// Stack of the four-wide traversal (three entries per level of at most
/// `STACK / 2 + 1` levels).
const STACK4: usize = 3 * (STACK / 2 + 1);

/// A four-wide node of the closest-point hierarchy, collapsed from two
/// levels of the binary one: the oriented boxes of up to four children in
/// f32 lanes (`c[k][i]`: coordinate `k` of child `i`), so that all four
/// bounds are computed in one pass of four-wide vector code. `count[i] > 0`:
/// child `i` is a leaf of `count[i]` triangles from slot `child[i]`;
/// `count[i] == 0`: node `child[i]` (or nothing when `u32::MAX`).
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Node4 {
    c: [[f32; 4]; 3],
    u: [[f32; 4]; 3],
    v: [[f32; 4]; 3],
    w: [[f32; 4]; 3],
    e: [[f32; 4]; 3],
    /// `|c|_1` of each child's centre (for the rounding margin).
    cn: [f32; 4],
    child: [u32; 4],
    count: [u32; 4],
}

impl Node4 {
    /// Lower bounds of the squared distance from `p` (in f32, `p32`) to the
    /// four children (infinite for an empty child). The f32 arithmetic
    /// errs by a few 1e-7 of `|p| + |p - c|`; each bound is lowered by 1e-6
    /// of `2 |p| + |c|`, at least that, so it stays a lower bound.
    #[inline(always)]
    fn bound2(&self, p32: [f32; 3], pn: f32) -> [f32; 4] {
        let mut d = [[0.0f32; 4]; 3];
        for k in 0..3 {
            for i in 0..4 {
                d[k][i] = p32[k] - self.c[k][i];
            }
        }
        // `|p - c|_1 <= |p|_1 + |c|_1`.
        let m = [0, 1, 2, 3].map(|i| 2.0 * pn + self.cn[i]);
        let mut r = [0.0f32; 4];
        for (a, e) in [(&self.u, 0), (&self.v, 1), (&self.w, 2)] {
            for i in 0..4 {
                let t = d[0][i] * a[0][i] + d[1][i] * a[1][i] + d[2][i] * a[2][i];
                let o = t.abs() - self.e[e][i] - 1e-6 * m[i];
                let o = if o > 0.0 { o } else { 0.0 };
                r[i] += o * o;
            }
        }
        r
    }
}

/// Collapse the binary hierarchy into four-wide nodes (root first).
pub(super) fn collapse(nodes: &[Node]) -> Vec<Node4> {
    let mut out: Vec<Node4> = Vec::with_capacity(nodes.len() / 2 + 1);
    fn go(nodes: &[Node], n: usize, out: &mut Vec<Node4>) -> u32 {
        let me = out.len();
        out.push(Node4 {
            c: [[1e30; 4]; 3],
            u: [[1.0; 4], [0.0; 4], [0.0; 4]],
            v: [[0.0; 4], [1.0; 4], [0.0; 4]],
            w: [[0.0; 4], [0.0; 4], [1.0; 4]],
            e: [[0.0; 4]; 3],
            cn: [0.0; 4],
            child: [u32::MAX; 4],
            count: [0; 4],
        });
        // Entries: (binary node, child slot) whose box becomes a lane.
        let mut lanes: Vec<(usize, usize)> = Vec::with_capacity(4);
        for c in 0..2 {
            let b = &nodes[n];
            if b.child[c] == u32::MAX {
                continue;
            }
            if b.count[c] > 0 {
                lanes.push((n, c));
            } else {
                let k = b.child[c] as usize;
                for j in 0..2 {
                    if nodes[k].child[j] != u32::MAX {
                        lanes.push((k, j));
                    }
                }
            }
        }
        for (i, &(bn, bc)) in lanes.iter().enumerate() {
            let b = &nodes[bn];
            let w = cross(Node::col(&b.u, bc), Node::col(&b.v, bc));
            for k in 0..3 {
                out[me].c[k][i] = b.c[k][bc];
                out[me].u[k][i] = b.u[k][bc];
                out[me].v[k][i] = b.v[k][bc];
                out[me].w[k][i] = w[k] as f32;
                out[me].e[k][i] = b.e[k][bc];
            }
            let c = Node::col(&b.c, bc);
            out[me].cn[i] = f32_up(c[0].abs() + c[1].abs() + c[2].abs());
            let (child, count) = if b.count[bc] > 0 {
                (b.child[bc], b.count[bc])
            } else {
                (go(nodes, b.child[bc] as usize, out), 0)
            };
            out[me].child[i] = child;
            out[me].count[i] = count;
        }
        me as u32
    }
    go(nodes, 0, &mut out);
    out
}

impl MeshSdf {
    /// Nearest triangle slot, closest point, feature and squared distance.
    #[inline]
    pub(super) fn nearest(&self, p: [f64; 3]) -> (usize, [f64; 3], u8, f64) {
        self.nearest_hint(p, usize::MAX)
    }

    /// [`MeshSdf::nearest`] starting from the distance to triangle slot
    /// `hint` (e.g. the answer for a nearby point), which prunes the
    /// traversal from the start; `usize::MAX` for no hint.
    #[inline]
    pub(super) fn nearest_hint(&self, p: [f64; 3], hint: usize) -> (usize, [f64; 3], u8, f64) {
        self.nearest_impl::<false>(p, hint, &mut [0; 2])
    }

    /// Nodes and triangles visited by the closest-point search for `p`
    /// started from the answer for `hint` (a triangle index of the mesh, or
    /// `None`): a diagnostic of the hierarchy's quality.
    pub fn traversal_cost(&self, p: [f64; 3], hint: Option<usize>) -> (usize, usize) {
        let slot = hint
            .and_then(|t| self.slot_index.iter().position(|&s| s as usize == t))
            .unwrap_or(usize::MAX);
        let mut c = [0; 2];
        self.nearest_impl::<true>(p, slot, &mut c);
        (c[0], c[1])
    }

    #[inline(always)]
    fn nearest_impl<const COUNT: bool>(
        &self,
        p: [f64; 3],
        hint: usize,
        cost: &mut [usize; 2],
    ) -> (usize, [f64; 3], u8, f64) {
        let mut best = Best {
            d2: f64::INFINITY,
            slot: 0,
            q: p,
            f: FACE,
        };
        if let Some(&[a, ab, ac, _]) = self.slot_tri.get(hint) {
            let (q, f) = closest_on_triangle(p, a, ab, ac);
            let dq = sub(p, q);
            // Slightly above, so that the traversal still finds a tie.
            best = Best {
                d2: dot(dq, dq) * (1.0 + 1e-12) + f64::MIN_POSITIVE,
                slot: hint,
                q,
                f,
            };
        }
        let p32 = p.map(|x| x as f32);
        let pn = p32[0].abs() + p32[1].abs() + p32[2].abs();
        let mut stack = [(0u32, 0.0f64); STACK4];
        let mut sp = 0usize;
        let mut cur = 0u32;
        loop {
            let n = &self.nodes4[cur as usize];
            if COUNT {
                cost[0] += 1;
            }
            let mut inner = [(0u32, 0.0f64); 4];
            let mut ni = 0usize;
            for (c, d) in by_bound(n.bound2(p32, pn)) {
                if d >= best.d2 {
                    break;
                }
                let cnt = n.count[c] as usize;
                if cnt > 0 {
                    if COUNT {
                        cost[1] += cnt;
                    }
                    self.scan_leaf(p, n.child[c] as usize, cnt, &mut best);
                } else {
                    inner[ni] = (n.child[c], d);
                    ni += 1;
                }
            }
            // Push the farther inner children (farthest first), descend
            // into the nearest.
            let mut next = u32::MAX;
            let mut next_d = 0.0;
            for k in (0..ni).rev() {
                if inner[k].1 >= best.d2 {
                    continue;
                }
                if next != u32::MAX {
                    stack[sp] = (next, next_d);
                    sp += 1;
                }
                (next, next_d) = inner[k];
            }
            if next != u32::MAX {
                cur = next;
                continue;
            }
            loop {
                if sp == 0 {
                    let dq = sub(p, best.q);
                    return (best.slot, best.q, best.f, dot(dq, dq));
                }
                sp -= 1;
                if stack[sp].1 < best.d2 {
                    cur = stack[sp].0;
                    break;
                }
            }
        }
    }

    /// Update `best` with the triangles in slots `s..s + cnt` nearer to `p`
    /// (a triangle whose plane is farther than `best` is passed over).
    #[inline(always)]
    fn scan_leaf(&self, p: [f64; 3], s: usize, cnt: usize, best: &mut Best) {
        for i in s..s + cnt {
            let [a, ab, ac, nrm] = self.slot_tri[i];
            let h = dot(sub(p, a), nrm);
            if h * h >= best.d2 {
                continue;
            }
            let (q, f) = closest_on_triangle(p, a, ab, ac);
            let dq = sub(p, q);
            let d2 = dot(dq, dq);
            if d2 < best.d2 {
                *best = Best { d2, slot: i, q, f };
            }
        }
    }
}

/// The answer so far of a closest-point search: squared distance, slot,
/// closest point and its feature.
#[derive(Clone, Copy)]
struct Best {
    d2: f64,
    slot: usize,
    q: [f64; 3],
    f: u8,
}

/// The four lanes of a node with their bounds, by increasing bound
/// (insertion sort of four).
#[inline(always)]
fn by_bound(b: [f32; 4]) -> [(usize, f64); 4] {
    let mut ord = [
        (0usize, b[0] as f64),
        (1, b[1] as f64),
        (2, b[2] as f64),
        (3, b[3] as f64),
    ];
    for a in 1..4 {
        let mut k = a;
        while k > 0 && ord[k].1 < ord[k - 1].1 {
            ord.swap(k, k - 1);
            k -= 1;
        }
    }
    ord
}
