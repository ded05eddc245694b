//! Signed distance of a tank (negative inside).

/// A signed distance field: negative inside the tank (the fluid region).
pub trait Sdf: Sync {
    /// Signed distance of `p` (m).
    fn signed_distance(&self, p: [f64; 3]) -> f64;
}

/// Signed distance of a closed triangle mesh.
pub struct MeshSdf {}
