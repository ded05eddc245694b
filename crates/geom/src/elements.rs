//! Boundary elements for the boundary-integral walls.

/// Boundary elements, structure of arrays. Normals point out of the fluid.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BoundaryElements {
    /// Element centroids (m).
    pub centroid: Vec<[f64; 3]>,
    /// Element areas (m^2).
    pub area: Vec<f64>,
    /// Outward (out of the fluid) unit normals.
    pub normal: Vec<[f64; 3]>,
    /// Unit tangents, orthogonal to the normal (along the first edge).
    pub tangent: Vec<[f64; 3]>,
    /// Group index of each element into `group_names`.
    pub group: Vec<u32>,
    /// Group names, as in the source mesh.
    pub group_names: Vec<String>,
}
