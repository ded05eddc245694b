//! The few 3-vector and box helpers the seeder's files share.

use slosh_geom::Aabb;

/// Euclidean length of `v`.
pub(crate) fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// `v` in single precision, as the case file stores it.
pub(crate) fn to_f32(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

/// Centre of the box `b`.
pub(crate) fn centre(b: &Aabb) -> [f64; 3] {
    [0, 1, 2].map(|k| 0.5 * (b.min[k] + b.max[k]))
}
