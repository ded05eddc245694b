//! Signed distance of a tank (negative inside).
//!
//! [`MeshSdf`] answers distance, closest-point, inside/outside, winding
//! number and vertical ray queries against a triangle mesh through a
//! bounding volume hierarchy (binned SAH, leaves of at most 4 triangles,
//! flattened nodes that hold the boxes of both children; closest-point
//! queries walk a copy collapsed to four-wide nodes with f32 bounds).
//!
//! The sign comes from angle-weighted pseudo-normals (Baerentzen & Aanaes
//! 2005) when the mesh is closed and consistently oriented, which is exact
//! for any point; otherwise from the generalised winding number (Jacobson
//! et al. 2013), evaluated hierarchically with a second-order far-field
//! expansion per BVH node (Barill et al. 2018; accurate to a few 1e-2,
//! ample to tell 1 from 0).
//!
//! One concern per file: `triangle` (closest point on a triangle),
//! `bvh` (the binary hierarchy and its build), `bvh4` (the four-wide
//! copy and the closest-point traversal), `sign` (pseudo-normals),
//! `winding` (winding numbers), `ray` (vertical rays), `batch`
//! (batched queries).

// Index loops over small fixed arrays and parallel arrays read best as such.
#![allow(clippy::needless_range_loop)]

mod batch;
mod bvh;
mod bvh4;
mod ray;
mod sign;
mod triangle;
mod winding;

use self::bvh::{Node, STACK};
use self::bvh4::{collapse, Node4};
use self::sign::SignData;
use self::winding::Far;
use crate::error::{GeomError, Result};
use crate::mesh::{Aabb, Mesh};
use crate::vec3::sub;
use rayon::prelude::*;

/// A signed distance field: negative inside the tank (the fluid region).
pub trait Sdf: Sync {
    /// Signed distance of `p` (m).
    fn signed_distance(&self, p: [f64; 3]) -> f64;

    /// Signed distances of many points, evaluated in parallel (rayon).
    fn signed_distance_batch(&self, pts: &[[f64; 3]]) -> Vec<f64> {
        pts.par_iter().map(|&p| self.signed_distance(p)).collect()
    }
}

/// How a [`MeshSdf`] decides inside from outside.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum SignMethod {
    /// Angle-weighted pseudo-normals (closed, consistently oriented mesh).
    PseudoNormal,
    /// Generalised winding number > 1/2 (open or inconsistent mesh).
    WindingNumber,
}

/// Signed distance of a triangle mesh, with closest-point, inside/outside,
/// winding-number and vertical ray queries.
pub struct MeshSdf {
    nodes: Vec<Node>,
    /// The hierarchy collapsed to four-wide nodes (closest-point queries).
    nodes4: Vec<Node4>,
    /// Per BVH slot: corner a, b - a, c - a and the unit face normal (zero
    /// for a degenerate triangle; its plane distance is a cheap lower bound
    /// of the distance to the triangle).
    slot_tri: Vec<[[f64; 3]; 4]>,
    /// Per BVH slot: the mesh triangle.
    slot_index: Vec<u32>,
    /// Mesh triangles (vertex indices) and their corners.
    triangles: Vec<[u32; 3]>,
    vertices: Vec<[f64; 3]>,
    /// Per BVH slot: unit face normal (zero for a degenerate triangle).
    slot_normal: Vec<[f64; 3]>,
    /// Angle-weighted vertex pseudo-normals.
    vertex_normal: Vec<[f64; 3]>,
    /// Per BVH slot: the three vertex indices, then the three edge indices
    /// (into `edge_normal`) of the triangle; kept in slot order so the sign
    /// of a query reads one nearby record.
    slot_feat: Vec<[u32; 6]>,
    /// Edge pseudo-normals (sum of the adjacent unit face normals).
    edge_normal: Vec<[f64; 3]>,
    /// Far-field data per `2 * node + child` (winding-number sign only).
    far: Vec<Far>,
    method: SignMethod,
    /// +1, or -1 for a closed consistent mesh oriented inwards.
    sign_flip: f64,
    bbox: Aabb,
    warnings: Vec<String>,
}

/// Check that `mesh` can be queried: triangles, at most `u32::MAX / 3` of
/// them, every corner an existing vertex with finite coordinates.
fn check_mesh(mesh: &Mesh) -> Result<()> {
    let nt = mesh.triangles.len();
    if nt == 0 {
        return Err(GeomError::InvalidMesh(
            "the signed distance needs at least one triangle".into(),
        ));
    }
    if nt >= u32::MAX as usize / 3 {
        return Err(GeomError::InvalidMesh(format!("too many triangles ({nt})")));
    }
    let nv = mesh.vertices.len();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for &v in tri {
            let Some(p) = mesh.vertices.get(v as usize) else {
                return Err(GeomError::InvalidMesh(format!(
                    "triangle {t} refers to vertex {v}, but there are {nv} vertices"
                )));
            };
            if !p.iter().all(|x| x.is_finite()) {
                return Err(GeomError::InvalidMesh(format!(
                    "vertex {v} (of triangle {t}) has a non-finite coordinate {p:?}"
                )));
            }
        }
    }
    Ok(())
}

impl MeshSdf {
    /// Build the hierarchy and the sign data for `mesh`.
    ///
    /// Errors with [`GeomError::InvalidMesh`] when the mesh has no triangles,
    /// a triangle refers to a missing vertex, or a used vertex has a
    /// non-finite coordinate.
    pub fn new(mesh: &Mesh) -> Result<MeshSdf> {
        check_mesh(mesh)?;
        let nt = mesh.triangles.len();
        let corners: Vec<[[f64; 3]; 3]> =
            (0..nt).into_par_iter().map(|t| mesh.corners(t)).collect();
        let (idx, nodes) = bvh::build(&corners);
        let sign = SignData::new(mesh, &corners);
        let face_normal = &sign.face_normal;
        let slot_normal: Vec<[f64; 3]> = idx.iter().map(|&t| face_normal[t as usize]).collect();
        let slot_tri: Vec<[[f64; 3]; 4]> = idx
            .par_iter()
            .map(|&t| {
                let c = corners[t as usize];
                [
                    c[0],
                    sub(c[1], c[0]),
                    sub(c[2], c[0]),
                    face_normal[t as usize],
                ]
            })
            .collect();
        let slot_feat: Vec<[u32; 6]> = idx
            .iter()
            .map(|&t| {
                let (v, e) = (mesh.triangles[t as usize], sign.edge_of[t as usize]);
                [v[0], v[1], v[2], e[0], e[1], e[2]]
            })
            .collect();
        let nodes4 = collapse(&nodes);
        let mut sdf = MeshSdf {
            nodes,
            nodes4,
            slot_tri,
            slot_index: idx,
            triangles: mesh.triangles.clone(),
            vertices: mesh.vertices.clone(),
            slot_normal,
            vertex_normal: sign.vertex_normal,
            slot_feat,
            edge_normal: sign.edge_normal,
            far: Vec::new(),
            method: sign.method,
            sign_flip: sign.sign_flip,
            bbox: mesh.bbox(),
            warnings: sign.warnings,
        };
        if sdf.method == SignMethod::WindingNumber {
            sdf.build_far();
        }
        Ok(sdf)
    }

    /// How inside is told from outside.
    pub fn sign_method(&self) -> SignMethod {
        self.method
    }

    /// Findings made while building (open or inconsistent mesh, inward
    /// orientation).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Bounding box of the mesh.
    pub fn bbox(&self) -> Aabb {
        self.bbox
    }
    /// Distance from `p` to the mesh (m).
    pub fn unsigned_distance(&self, p: [f64; 3]) -> f64 {
        self.nearest(p).3.sqrt()
    }

    /// Closest point of the mesh to `p` and the index of the triangle it
    /// lies on.
    pub fn closest_point(&self, p: [f64; 3]) -> ([f64; 3], usize) {
        let (slot, q, _, _) = self.nearest(p);
        (q, self.slot_index[slot] as usize)
    }
}

impl Sdf for MeshSdf {
    /// Batches are processed in Morton (Z-curve) order of the points, in
    /// parallel chunks; each query starts from the previous answer of its
    /// chunk, and neighbouring queries share cached parts of the hierarchy.
    /// The results are those of [`Sdf::signed_distance`] (the distance is
    /// the same; on an exact tie the closest triangle may differ, which
    /// does not change the sign).
    fn signed_distance_batch(&self, pts: &[[f64; 3]]) -> Vec<f64> {
        self.morton_batch(pts)
    }

    fn signed_distance(&self, p: [f64; 3]) -> f64 {
        self.signed_distance_hint(p, usize::MAX).0
    }
}
