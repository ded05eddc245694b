//! The scene schema: what a user writes in `scene.toml`, and how it is
//! read, checked and written.
//!
//! Every struct denies unknown keys. Every field has a default unless the
//! doc says "required". The reference page `docs/scene.md` documents each
//! field once; keep the two in step (a test checks that every field named
//! here appears there).
//!
//! A section whose every field is optional carries `#[serde(default)]`, so
//! its `impl Default` is the one place its default values are written: an
//! absent table and an absent key take the same value.
//!
//! Frame: the tank frame. Analytic tanks are centred on the origin,
//! horizontal cylinders lie along `x`, `z` is up. Motion rotates and
//! translates the tank frame relative to the world; at `t = 0` the two
//! coincide.
//!
//! One file per concern:
//! - the sections of the schema: [`Scene`] itself here, then `tank`
//!   ([`Tank`] with its heads, baffles, units and transform), `fill`,
//!   `resolution`, `fluid`, `physics` (the scheme's switches), `motion`,
//!   `table` (reading the motion table's CSV), `output`, `time` (with
//!   [`Scene::end_time`]), `guards`, `obstacle`;
//! - `parse`: [`Scene::from_toml_str`] and [`Scene::from_file`], strict,
//!   with the file, line and column of an unknown key, a wrong type or a
//!   missing required field; [`Scene::to_toml_string`];
//! - `validate`: [`Scene::validate`], the checks that need no geometry
//!   (ranges, exclusive options, files that must exist);
//! - `example`: [`Scene::default_scene`], the scene of `assets/default.toml`;
//! - `error`: [`SceneError`].

mod error;
mod example;
mod fill;
mod fluid;
mod guards;
mod motion;
mod obstacle;
mod output;
mod parse;
mod physics;
mod resolution;
mod table;
mod tank;
mod time;
mod validate;

pub use error::SceneError;
pub use fill::Fill;
pub use fluid::Fluid;
pub use guards::Guards;
pub use motion::{Motion, MotionTable, Rotation, Translation};
pub use obstacle::Obstacle;
pub use output::{Output, SNAPSHOT_FIELDS};
pub use parse::line_column;
pub use physics::{Diffusion, Physics, Switch, WallSlip};
pub use resolution::Resolution;
pub use table::{TableData, TABLE_COLUMNS};
pub use tank::{Axis, Baffle, Heads, LengthUnit, Tank, Transform};
pub use time::Time;

use serde::{Deserialize, Serialize};

/// A whole scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short name, used for run folders and plot titles.
    #[serde(default = "default_name")]
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The tank (required).
    pub tank: Tank,
    /// The liquid fill (required).
    pub fill: Fill,
    /// Particle spacing.
    #[serde(default)]
    pub resolution: Resolution,
    /// Liquid properties.
    #[serde(default)]
    pub fluid: Fluid,
    /// Gravity in the world frame (m/s^2).
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// Switches and constants of the SPH scheme.
    #[serde(default)]
    pub physics: Physics,
    /// Prescribed tank motion; none by default (still tank).
    #[serde(default)]
    pub motion: Motion,
    /// What is written, and how often.
    #[serde(default)]
    pub output: Output,
    /// Run length and time stepping.
    #[serde(default)]
    pub time: Time,
    /// Stability guards.
    #[serde(default)]
    pub guards: Guards,
    /// Fixed box obstacles inside the tank (`[[obstacles]]`): removed from
    /// the fluid domain and added as extra closed wall surfaces.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Water-height gauges and wall pressure sensors (`[[probes]]`).
    #[serde(default)]
    pub probes: Vec<crate::probes::Probe>,
}

fn default_name() -> String {
    "slosh".into()
}
fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}
