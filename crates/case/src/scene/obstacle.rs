//! `[[obstacles]]`: fixed boxes inside the tank.

use serde::{Deserialize, Serialize};

/// A fixed axis-aligned box inside the tank (tank frame). The liquid is not
/// seeded inside it and its six faces are walls whose normals point out of
/// the fluid, i.e. into the box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Boundary group name of its faces (default `obstacle<i>`, `i` from 0
    /// in file order).
    #[serde(default)]
    pub name: Option<String>,
    /// Lower corner (m).
    pub min: [f64; 3],
    /// Upper corner (m).
    pub max: [f64; 3],
}
