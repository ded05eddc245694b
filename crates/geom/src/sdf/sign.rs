//! Inside or outside: angle-weighted pseudo-normals (Baerentzen & Aanaes
//! 2005) of the faces, edges and vertices of a closed, consistently oriented
//! mesh; the winding number ([`super::winding`]) for any other mesh.

use super::triangle::{corner_angle, EDGE_AB, FACE, VERT_A, VERT_B, VERT_C};
use super::{MeshSdf, SignMethod};
use crate::mesh::Mesh;
use crate::topology::{EdgeCounts, EdgeTable};
use crate::vec3::{add, cross, dot, norm, scale, sub};
use rayon::prelude::*;

/// The sign data of a mesh, per triangle of the mesh.
pub(super) struct SignData {
    /// Unit face normals (zero for a degenerate triangle).
    pub(super) face_normal: Vec<[f64; 3]>,
    /// Edge indices (into `edge_normal`) of each triangle's three edges
    /// (`u32::MAX` for an edge with repeated ends).
    pub(super) edge_of: Vec<[u32; 3]>,
    /// Edge pseudo-normals (sum of the adjacent unit face normals).
    pub(super) edge_normal: Vec<[f64; 3]>,
    /// Angle-weighted vertex pseudo-normals.
    pub(super) vertex_normal: Vec<[f64; 3]>,
    /// How inside is told from outside.
    pub(super) method: SignMethod,
    /// +1, or -1 for a closed consistent mesh oriented inwards.
    pub(super) sign_flip: f64,
    /// Why the winding number is used, or that the sign was reversed.
    pub(super) warnings: Vec<String>,
}

impl SignData {
    /// The sign data of `mesh`, whose triangles have `corners`.
    pub(super) fn new(mesh: &Mesh, corners: &[[[f64; 3]; 3]]) -> SignData {
        let nt = mesh.triangles.len();
        let face_normal: Vec<[f64; 3]> = corners
            .par_iter()
            .map(|c| {
                let n = cross(sub(c[1], c[0]), sub(c[2], c[0]));
                let l = norm(n);
                if l > 0.0 && l.is_finite() {
                    scale(n, 1.0 / l)
                } else {
                    [0.0; 3]
                }
            })
            .collect();
        let edges = EdgeTable::new(&mesh.triangles);
        let mut edge_of = vec![[u32::MAX; 3]; nt];
        let mut edge_normal = vec![[0.0; 3]; edges.runs.len()];
        let counts = edges.counts(&mesh.triangles);
        for (e, run) in edges.runs.iter().enumerate() {
            for h in edges.halves(run) {
                let (t, k) = ((h.1 / 3) as usize, (h.1 % 3) as usize);
                edge_of[t][k] = e as u32;
                edge_normal[e] = add(edge_normal[e], face_normal[t]);
            }
        }
        drop(edges);
        let mut vertex_normal = vec![[0.0; 3]; mesh.vertices.len()];
        for (t, c) in corners.iter().enumerate() {
            let tri = mesh.triangles[t];
            for k in 0..3 {
                let ang = corner_angle(c[k], c[(k + 1) % 3], c[(k + 2) % 3]);
                let v = tri[k] as usize;
                vertex_normal[v] = add(vertex_normal[v], scale(face_normal[t], ang));
            }
        }
        let mut warnings = Vec::new();
        let (method, sign_flip) = choose_method(mesh, counts, &mut warnings);
        SignData {
            face_normal,
            edge_of,
            edge_normal,
            vertex_normal,
            method,
            sign_flip,
            warnings,
        }
    }
}

/// Pseudo-normals for a closed, consistently oriented mesh (sign reversed
/// when it is oriented inwards), else the winding number; with a warning
/// for either finding.
fn choose_method(mesh: &Mesh, counts: EdgeCounts, warnings: &mut Vec<String>) -> (SignMethod, f64) {
    let EdgeCounts {
        boundary,
        non_manifold,
        inconsistent,
    } = counts;
    let closed = boundary == 0 && non_manifold == 0;
    if closed && inconsistent == 0 {
        let vol = mesh.volume();
        let mut sign_flip = 1.0;
        if vol < 0.0 {
            sign_flip = -1.0;
            warnings.push(format!(
                "mesh is oriented inwards (volume {vol:.6e} m^3); the sign was reversed"
            ));
        }
        return (SignMethod::PseudoNormal, sign_flip);
    }
    let mut why = Vec::new();
    if boundary > 0 {
        why.push(format!("{boundary} boundary edges"));
    }
    if non_manifold > 0 {
        why.push(format!("{non_manifold} non-manifold edges"));
    }
    if inconsistent > 0 {
        why.push(format!("{inconsistent} inconsistently oriented edges"));
    }
    warnings.push(format!(
        "mesh is not closed and consistently oriented ({}); inside/outside is decided \
         by the generalised winding number{}",
        why.join(", "),
        if inconsistent > 0 {
            ", which is unreliable until the mesh is oriented"
        } else {
            ""
        }
    ));
    (SignMethod::WindingNumber, 1.0)
}

impl MeshSdf {
    /// Pseudo-normal of the feature `f` of the triangle in `slot`.
    fn pseudo_normal(&self, slot: usize, f: u8) -> [f64; 3] {
        match f {
            FACE => self.slot_tri[slot][3],
            VERT_A | VERT_B | VERT_C => {
                self.vertex_normal[self.slot_feat[slot][(f - VERT_A) as usize] as usize]
            }
            _ => {
                let e = self.slot_feat[slot][3 + (f - EDGE_AB) as usize];
                if e == u32::MAX {
                    self.slot_normal[slot]
                } else {
                    self.edge_normal[e as usize]
                }
            }
        }
    }

    /// True when `p`, whose closest point `q` lies on feature `f` of the
    /// triangle in `slot`, is inside.
    #[inline]
    pub(super) fn inside_at(&self, p: [f64; 3], slot: usize, q: [f64; 3], f: u8) -> bool {
        match self.method {
            SignMethod::PseudoNormal => {
                self.sign_flip * dot(sub(p, q), self.pseudo_normal(slot, f)) < 0.0
            }
            SignMethod::WindingNumber => self.winding_number_fast(p) > 0.5,
        }
    }

    /// True when `p` is inside the tank (in the fluid region).
    pub fn is_inside(&self, p: [f64; 3]) -> bool {
        match self.method {
            SignMethod::PseudoNormal => {
                let (slot, q, f, _) = self.nearest(p);
                self.inside_at(p, slot, q, f)
            }
            SignMethod::WindingNumber => self.winding_number_fast(p) > 0.5,
        }
    }
}
