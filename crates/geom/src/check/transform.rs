//! Scaling, affine transforms and unit conversion, keeping normals outward.

use crate::mesh::{Mesh, Units};
use crate::vec3::{cross, dot};
use rayon::prelude::*;

impl Mesh {
    /// Multiply every coordinate by `s`. A negative `s` mirrors the mesh;
    /// the winding is then reversed so that normals keep pointing outwards.
    pub fn scale(&mut self, s: f64) {
        self.vertices.par_iter_mut().for_each(|p| {
            for x in p.iter_mut() {
                *x *= s;
            }
        });
        if s < 0.0 {
            self.flip_all();
        }
    }

    /// Apply `p -> m p + t` to every vertex (`m` row-major). When `det m < 0`
    /// (a reflection) every triangle's winding is reversed so normals stay
    /// outward.
    pub fn transform(&mut self, m: [[f64; 3]; 3], t: [f64; 3]) {
        self.vertices.par_iter_mut().for_each(|p| {
            let q = *p;
            for (r, x) in p.iter_mut().enumerate() {
                *x = m[r][0] * q[0] + m[r][1] * q[1] + m[r][2] * q[2] + t[r];
            }
        });
        let det = dot(m[0], cross(m[1], m[2]));
        if det < 0.0 {
            self.flip_all();
        }
    }

    /// Convert coordinates given in `units` to metres.
    pub fn convert_units(&mut self, units: Units) {
        let s = units.to_metres();
        if s != 1.0 {
            self.scale(s);
        }
    }

    /// Reverse the winding of every triangle.
    pub fn flip_all(&mut self) {
        self.triangles.par_iter_mut().for_each(|tri| tri.swap(1, 2));
    }
}
