//! Mesh triangles as the element builder sees them, and their split into
//! smooth regions: triangles of one group joined across shared edges where
//! the normals turn by less than the crease angle.
//!
//! Edges are matched by the coordinates of their end points (bit for bit),
//! not by vertex indices, so a welded mesh and its triangle soup give the
//! same regions.

use super::patch::find;
use crate::mesh::Mesh;
use crate::vec3::{cross, dot, norm, scale, sub};
use rayon::prelude::*;

/// A non-degenerate mesh triangle.
#[derive(Debug, Clone)]
pub(super) struct Tri {
    /// Corners, in the mesh's winding.
    pub v: [[f64; 3]; 3],
    /// Unit right-hand normal.
    pub n: [f64; 3],
    /// Area (m^2).
    pub area: f64,
    /// Group index.
    pub group: u32,
    /// Mesh vertex indices of the corners.
    pub ids: [u32; 3],
}

impl Tri {
    /// Centroid.
    pub fn centroid(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| (self.v[0][k] + self.v[1][k] + self.v[2][k]) / 3.0)
    }

    /// Longest edge (m).
    pub fn longest_edge(&self) -> f64 {
        (0..3)
            .map(|k| norm(sub(self.v[(k + 1) % 3], self.v[k])))
            .fold(0.0, f64::max)
    }
}

/// Smooth regions: each a list of indices into the triangle list, in
/// increasing order; regions are ordered by their first triangle.
#[derive(Debug, Clone, Default)]
pub(super) struct Regions {
    pub list: Vec<Vec<u32>>,
    /// Per triangle, bit `k` set when edge `v_k -> v_(k+1)` is not joined to
    /// another triangle of its region (a boundary or crease edge).
    pub open: Vec<u8>,
}

/// The non-degenerate triangles of `mesh` (a repeated vertex, a non-finite
/// corner, or twice the area at most `8 eps` times the squared longest
/// edge makes a triangle degenerate), and how many were skipped.
pub(super) fn triangles(mesh: &Mesh) -> (Vec<Tri>, usize) {
    let has_groups = mesh.group.len() == mesh.triangles.len();
    let tris: Vec<Option<Tri>> = (0..mesh.triangles.len())
        .into_par_iter()
        .map(|t| {
            let ids = mesh.triangles[t];
            if ids[0] == ids[1] || ids[1] == ids[2] || ids[0] == ids[2] {
                return None;
            }
            let v = mesh.corners(t);
            let nrm = cross(sub(v[1], v[0]), sub(v[2], v[0]));
            let twice = norm(nrm);
            let longest = (0..3)
                .map(|k| norm(sub(v[(k + 1) % 3], v[k])))
                .fold(0.0, f64::max);
            if !(twice.is_finite() && longest.is_finite())
                || twice <= 8.0 * f64::EPSILON * longest * longest
            {
                return None;
            }
            Some(Tri {
                v,
                n: scale(nrm, 1.0 / twice),
                area: 0.5 * twice,
                group: if has_groups { mesh.group[t] } else { 0 },
                ids,
            })
        })
        .collect();
    let skipped = tris.iter().filter(|t| t.is_none()).count();
    (tris.into_iter().flatten().collect(), skipped)
}

/// Canonical id of every mesh vertex: equal coordinates, equal id.
fn canonical_ids(vertices: &[[f64; 3]]) -> Vec<u32> {
    // -0.0 and 0.0 are the same point.
    let key = |p: &[f64; 3]| p.map(|x| if x == 0.0 { 0 } else { x.to_bits() });
    let mut order: Vec<u32> = (0..vertices.len() as u32).collect();
    order.par_sort_unstable_by_key(|&i| (key(&vertices[i as usize]), i));
    let mut id = vec![0u32; vertices.len()];
    let mut next = 0u32;
    for (k, &i) in order.iter().enumerate() {
        if k > 0 && key(&vertices[i as usize]) != key(&vertices[order[k - 1] as usize]) {
            next += 1;
        }
        id[i as usize] = next;
    }
    id
}

/// Split `tris` into smooth regions: two triangles sharing an edge join
/// when they are in the same group and their normals make an angle whose
/// cosine is at least `cos_crease`.
pub(super) fn segment(mesh: &Mesh, tris: &[Tri], cos_crease: f64) -> Regions {
    let id = canonical_ids(&mesh.vertices);
    let mut edges: Vec<(u64, u32, u8)> = tris
        .par_iter()
        .enumerate()
        .flat_map_iter(|(t, tri)| {
            let id = &id;
            (0..3u8).map(move |k| {
                let a = id[tri.ids[k as usize] as usize] as u64;
                let b = id[tri.ids[(k as usize + 1) % 3] as usize] as u64;
                ((a.min(b) << 32) | a.max(b), t as u32, k)
            })
        })
        .collect();
    edges.par_sort_unstable();
    let mut parent: Vec<usize> = (0..tris.len()).collect();
    let mut joined = vec![0u8; tris.len()];
    let mut start = 0;
    while start < edges.len() {
        let mut end = start + 1;
        while end < edges.len() && edges[end].0 == edges[start].0 {
            end += 1;
        }
        for x in start..end {
            for y in x + 1..end {
                let (p, kp) = (edges[x].1 as usize, edges[x].2);
                let (q, kq) = (edges[y].1 as usize, edges[y].2);
                if tris[p].group != tris[q].group || dot(tris[p].n, tris[q].n) < cos_crease {
                    continue;
                }
                joined[p] |= 1 << kp;
                joined[q] |= 1 << kq;
                let (rp, rq) = (find(&mut parent, p), find(&mut parent, q));
                let (lo, hi) = (rp.min(rq), rp.max(rq));
                parent[hi] = lo;
            }
        }
        start = end;
    }
    let mut index = vec![usize::MAX; tris.len()];
    let mut list: Vec<Vec<u32>> = Vec::new();
    for t in 0..tris.len() {
        let r = find(&mut parent, t);
        if index[r] == usize::MAX {
            index[r] = list.len();
            list.push(Vec::new());
        }
        list[index[r]].push(t as u32);
    }
    Regions {
        list,
        open: joined.iter().map(|&j| !j & 0b111).collect(),
    }
}
