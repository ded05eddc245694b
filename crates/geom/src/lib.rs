//! Tank geometry for slosh.
//!
//! Everything that turns a tank description (a mesh file or an analytic
//! shape) into what the SPH layers need: a closed, outward-oriented triangle
//! mesh with named groups, boundary elements (centroid, area, outward normal,
//! tangent, group) at a target size, and the tank's signed distance.
//!
//! Conventions (the whole project follows them):
//! - SI units inside; files are converted on read ([`Units`]).
//! - Tank frame: analytic tanks are centred on the origin; horizontal
//!   cylinders have their axis along `x`; `z` is up (gravity is `-z` at rest).
//! - Triangles of a closed tank are wound counter-clockwise seen from outside,
//!   so the right-hand normal points **out of the fluid** (into the wall).
//! - Signed distance is negative inside the tank (in the fluid region).
//! - Library functions return [`GeomError`]; nothing panics on user input.

#![warn(missing_docs)]

pub mod check;
pub mod clip;
pub mod elements;
pub mod error;
pub mod io;
pub mod mesh;
pub mod prepare;
pub mod sdf;
pub mod shapes;
pub(crate) mod topology;
pub(crate) mod vec3;

pub use elements::BoundaryElements;
pub use error::{GeomError, Result};
pub use mesh::{Aabb, Mesh, Units};
pub use sdf::{MeshSdf, Sdf};
pub use shapes::{CylinderAxis, Heads, Shape};
