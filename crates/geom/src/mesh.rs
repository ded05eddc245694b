//! The triangle mesh model shared by readers, checks, shapes and elements.

use crate::vec3::{cross, dot, norm, sub};
use serde::{Deserialize, Serialize};

/// Axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Smallest corner (m).
    pub min: [f64; 3],
    /// Largest corner (m).
    pub max: [f64; 3],
}

impl Aabb {
    /// The empty box (min = +inf, max = -inf); grows with [`Aabb::grow`].
    pub fn empty() -> Self {
        Aabb {
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
        }
    }
    /// Extend the box to contain `p`.
    pub fn grow(&mut self, p: [f64; 3]) {
        for (k, &x) in p.iter().enumerate() {
            self.min[k] = self.min[k].min(x);
            self.max[k] = self.max[k].max(x);
        }
    }
    /// Edge lengths.
    pub fn size(&self) -> [f64; 3] {
        [
            self.max[0] - self.min[0],
            self.max[1] - self.min[1],
            self.max[2] - self.min[2],
        ]
    }
    /// True when `p` lies inside or on the box.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        (0..3).all(|k| p[k] >= self.min[k] && p[k] <= self.max[k])
    }
}

/// Length unit of a mesh file; coordinates are multiplied by
/// [`Units::to_metres`] on conversion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Metres.
    #[default]
    M,
    /// Centimetres.
    Cm,
    /// Millimetres.
    Mm,
    /// Inches.
    In,
}

impl Units {
    /// Metres per unit.
    pub fn to_metres(self) -> f64 {
        match self {
            Units::M => 1.0,
            Units::Cm => 0.01,
            Units::Mm => 0.001,
            Units::In => 0.0254,
        }
    }
}

impl std::str::FromStr for Units {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "m" => Ok(Units::M),
            "cm" => Ok(Units::Cm),
            "mm" => Ok(Units::Mm),
            "in" | "inch" => Ok(Units::In),
            other => Err(format!("unknown unit `{other}`: expected m, cm, mm or in")),
        }
    }
}

/// A triangle mesh with optional named groups.
///
/// `group[t]` indexes `group_names` for triangle `t`; a mesh without groups
/// has one group (named after the file or shape) and every `group[t] == 0`.
/// Quadrangles of the input are split into two triangles on read.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions (metres once converted).
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Group index of each triangle (same length as `triangles`).
    pub group: Vec<u32>,
    /// Group names (physical names of gmsh, object/group names of OBJ,
    /// `solid` names of ASCII STL).
    pub group_names: Vec<String>,
}

impl Mesh {
    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }
    /// True when the mesh has no triangles.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }
    /// The three corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [[f64; 3]; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.vertices[a as usize],
            self.vertices[b as usize],
            self.vertices[c as usize],
        ]
    }
    /// Twice-area vector (right-hand normal times twice the area) of triangle `t`.
    pub fn area_vector2(&self, t: usize) -> [f64; 3] {
        let [a, b, c] = self.corners(t);
        cross(sub(b, a), sub(c, a))
    }
    /// Area of triangle `t`.
    pub fn triangle_area(&self, t: usize) -> f64 {
        0.5 * norm(self.area_vector2(t))
    }
    /// Total surface area (sum over triangles).
    pub fn area(&self) -> f64 {
        (0..self.len()).map(|t| self.triangle_area(t)).sum()
    }
    /// Enclosed volume by the divergence theorem, `sum a . (b x c) / 6`
    /// (positive for a closed, outward-oriented mesh). Corners are taken
    /// relative to the bounding-box centre to limit round-off.
    pub fn volume(&self) -> f64 {
        let bb = self.bbox();
        let o = [
            0.5 * (bb.min[0] + bb.max[0]),
            0.5 * (bb.min[1] + bb.max[1]),
            0.5 * (bb.min[2] + bb.max[2]),
        ];
        (0..self.len())
            .map(|t| {
                let [a, b, c] = self.corners(t);
                let (a, b, c) = (sub(a, o), sub(b, o), sub(c, o));
                dot(a, cross(b, c)) / 6.0
            })
            .sum()
    }
    /// Bounding box of the vertices used by triangles.
    pub fn bbox(&self) -> Aabb {
        let mut bb = Aabb::empty();
        for tri in &self.triangles {
            for &v in tri {
                bb.grow(self.vertices[v as usize]);
            }
        }
        bb
    }
}
