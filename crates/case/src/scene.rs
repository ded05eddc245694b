//! The scene schema: what a user writes in `scene.toml`.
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

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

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
}

fn default_name() -> String {
    "slosh".into()
}
fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

/// The tank: an analytic shape or a mesh file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Tank {
    /// A cylinder with heads. `length` is the straight shell (tangent line
    /// to tangent line); heads add to it.
    Cylinder {
        /// Radius of the shell (m).
        radius: f64,
        /// Length of the straight shell (m).
        length: f64,
        /// `x` (horizontal, the default) or `z` (vertical).
        #[serde(default)]
        axis: Axis,
        #[serde(default)]
        /// Head shape at both ends.
        heads: Heads,
        /// Crown radius of torispherical heads (default: the diameter).
        #[serde(default)]
        crown_radius: Option<f64>,
        /// Knuckle radius of torispherical heads (default: 10 % of the diameter).
        #[serde(default)]
        knuckle_radius: Option<f64>,
        /// Internal baffles.
        #[serde(default)]
        baffles: Vec<Baffle>,
    },
    /// A box `size[0] x size[1] x size[2]` centred on the origin.
    Box {
        /// Edge lengths along x, y, z (m).
        size: [f64; 3],
        #[serde(default)]
        /// Internal baffles (plates perpendicular to x).
        baffles: Vec<Baffle>,
    },
    /// A sphere centred on the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A closed triangle mesh from a file (STL, OBJ, gmsh MSH).
    Mesh {
        /// Mesh file (relative paths are taken from the scene file's directory).
        path: PathBuf,
        #[serde(default)]
        /// Length unit of the file's coordinates.
        units: LengthUnit,
        /// Applied after unit conversion: scale, then rotate (degrees about
        /// x, then y, then z), then translate (m).
        #[serde(default)]
        transform: Transform,
        /// Re-orient triangles so normals point out of the fluid.
        #[serde(default = "yes")]
        orient: bool,
        /// Vertex welding tolerance, relative to the bounding-box diagonal.
        #[serde(default = "default_weld")]
        weld_tolerance: f64,
    },
}

fn yes() -> bool {
    true
}
fn default_weld() -> f64 {
    1e-9
}

/// Cylinder axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    #[default]
    /// Horizontal, along x.
    X,
    /// Vertical, along z.
    Z,
}

/// Cylinder heads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Heads {
    #[default]
    /// Flat end plates.
    Flat,
    /// Half spheres.
    Hemispherical,
    /// 2:1 semi-ellipsoidal (depth = radius / 2).
    Ellipsoidal,
    /// Crown and knuckle radii from the tank's fields.
    Torispherical,
}

/// A flat baffle plate perpendicular to the tank's axis (`x` for boxes and
/// horizontal cylinders), optionally with a central circular hole.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Baffle {
    /// Axial position of the plate (m).
    pub position: f64,
    /// Radius of the central hole (m); 0 for none.
    #[serde(default)]
    pub hole_radius: f64,
}

/// Length unit of a mesh file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    #[default]
    /// Metres.
    M,
    /// Centimetres.
    Cm,
    /// Millimetres.
    Mm,
    /// Inches.
    In,
}

/// An affine transform of a mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Transform {
    /// Uniform scale factor.
    pub scale: f64,
    /// Rotation angles about x, y, z (degrees), applied in that order.
    pub rotate_deg: [f64; 3],
    /// Translation (m).
    pub translate: [f64; 3],
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            scale: 1.0,
            rotate_deg: [0.0; 3],
            translate: [0.0; 3],
        }
    }
}

/// The fill: exactly one of `level` and `fraction`; or a `region` box
/// (`region_min` and `region_max`), optionally cut at a `level`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Fill {
    /// Height `z` of the free surface in the tank frame (m).
    pub level: Option<f64>,
    /// Liquid volume over tank volume, in (0, 1).
    pub fraction: Option<f64>,
    /// Lower corner of the box the liquid is restricted to (tank frame, m),
    /// e.g. a dam-break water column. Given together with `region_max`.
    pub region_min: Option<[f64; 3]>,
    /// Upper corner of the liquid box (tank frame, m).
    pub region_max: Option<[f64; 3]>,
}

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

/// Particle spacing: exactly one of `dr` and `particles_across_depth`.
///
/// The two spacing rules take no value from [`Resolution::default`] when
/// the table is written: a table that gives `dr` has no
/// `particles_across_depth`. A table that gives neither keeps the default
/// rule, as an absent table does (see [`Scene::from_toml_str`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Resolution {
    /// Initial particle spacing (m).
    #[serde(default)]
    pub dr: Option<f64>,
    /// Number of particles `n` on the vertical lattice line through the
    /// tank's centre (depth measured vertically from the lowest wall point
    /// below the centre to the fill level): `dr = depth / n` over a flat
    /// bottom, `depth / (n + 1/2)` where only that keeps `n` on the centre
    /// line (curved bottoms); see docs/scene.md.
    #[serde(default)]
    pub particles_across_depth: Option<f64>,
    /// Smoothing length over spacing, `h / dr`.
    pub h_over_dr: f64,
    /// Largest boundary-element edge, as a multiple of `dr`.
    pub element_size: f64,
    /// Refuse cases whose estimated memory exceeds this many MiB.
    pub memory_budget_mib: f64,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution {
            dr: None,
            particles_across_depth: Some(15.0),
            h_over_dr: 2.0,
            element_size: 1.0,
            memory_budget_mib: 8192.0,
        }
    }
}

/// Liquid properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Fluid {
    /// Reference density (kg/m^3).
    pub rho0: f64,
    /// Dynamic viscosity (Pa s).
    pub viscosity: f64,
    /// Surface tension coefficient (N/m); 0 switches the term off.
    pub surface_tension: f64,
    /// Sound speed (m/s); default `10 max(u_max, sqrt(|g| H))`.
    pub sound_speed: Option<f64>,
    /// Expected maximum flow speed (m/s), used for the default sound speed.
    pub u_max: Option<f64>,
    /// Background pressure `p0` of the equation of state (Pa).
    pub background_pressure: f64,
}

impl Default for Fluid {
    fn default() -> Self {
        Fluid {
            rho0: 1000.0,
            viscosity: 1.0e-3,
            surface_tension: 0.0,
            sound_speed: None,
            u_max: None,
            background_pressure: 0.0,
        }
    }
}

/// Diffusive term of the continuity equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Diffusion {
    /// Full renormalised form (Antuono et al. 2012).
    #[default]
    Full,
    /// Molteni-Colagrossi form (no renormalised gradient).
    Simple,
    /// The simple form less the hydrostatic density difference
    /// `rho0 g_frame . (r_j - r_i) / c0^2` (Fourtakas et al. 2019): exact
    /// for the hydrostatic state, with no renormalised gradient.
    Hydrostatic,
    /// No diffusive term.
    None,
}

/// Wall condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallSlip {
    #[default]
    /// Walls exert no tangential stress.
    FreeSlip,
    /// Fluid sticks to the walls.
    NoSlip,
}

/// Form of the pressure gradient in the momentum equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureGradient {
    /// Symmetric form `(p_i + p_j)`, `(p_i + p_b)`, except that away from
    /// the free surface (not on it, not within `2h` of it) its regularising
    /// part `2 p_i E_i` loses its component along the local wall normal
    /// `sum_b W n_b s_b`, where `E_i` is the wall-truncation error of the
    /// lattice rather than disorder. Needs free-surface detection (without
    /// it, the symmetric form).
    #[default]
    WallTangential,
    /// Difference form `(p_j - p_i)`, `(p_b - p_i)` in the bulk and next to
    /// walls, where it is exact for a uniform pressure; the symmetric form on
    /// the free surface and within `2h` of it. Needs free-surface detection
    /// (without it, the symmetric form).
    Hybrid,
    /// Symmetric form `(p_i + p_j)`, `(p_i + p_b)` everywhere.
    Symmetric,
}

/// Whether free-surface detection runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Switch {
    /// On when something needs it (shifting, surface tension, the
    /// wall-tangential or hybrid pressure gradient, an output).
    #[default]
    Auto,
    /// Always on.
    On,
    /// Always off.
    Off,
}

/// Switches and constants of the scheme.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Physics {
    /// Which diffusive term the continuity equation uses.
    pub diffusion: Diffusion,
    /// δ of the diffusive term.
    pub delta: f64,
    /// Artificial viscosity α; the viscosity used is
    /// `max(mu, alpha rho0 h c0 / 10)`.
    pub alpha: f64,
    /// Particle shifting (Sun et al. 2019).
    pub shifting: bool,
    /// Free-surface detection.
    pub free_surface: Switch,
    /// Form of the pressure gradient.
    pub pressure_gradient: PressureGradient,
    /// Wall condition.
    pub wall: WallSlip,
    /// Remove the approaching normal velocity of particles about to cross a wall.
    pub penetration_guard: bool,
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            diffusion: Diffusion::default(),
            delta: 0.1,
            alpha: 0.01,
            shifting: true,
            free_surface: Switch::default(),
            pressure_gradient: PressureGradient::default(),
            wall: WallSlip::default(),
            penetration_guard: true,
        }
    }
}

/// Prescribed motion of the tank. Rotation and translation may be combined;
/// a table replaces both.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Motion {
    /// Point the rotation axis passes through, and about which moments are
    /// reported (tank frame, m).
    pub pivot: [f64; 3],
    /// Harmonic rotation about an axis through the pivot.
    pub rotation: Option<Rotation>,
    /// Harmonic translation.
    pub translation: Option<Translation>,
    /// Motion read from a CSV table (replaces rotation and translation).
    pub table: Option<MotionTable>,
}

/// `theta(t) = A ramp(t) sin(2 pi f (t - t0) + phase)` for `t > t0`, 0 before.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rotation {
    /// Rotation axis (normalised on use).
    #[serde(default = "default_axis_y")]
    pub axis: [f64; 3],
    /// Amplitude `A` (degrees).
    pub amplitude_deg: f64,
    /// Frequency `f` (Hz).
    pub frequency: f64,
    /// Static start `t0` (s).
    #[serde(default)]
    pub start: f64,
    /// Amplitude ramp length in periods (smooth, from 0 to 1).
    #[serde(default)]
    pub ramp_periods: f64,
    /// Phase (degrees).
    #[serde(default)]
    pub phase_deg: f64,
}

fn default_axis_y() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

/// `x(t) = a ramp(t) sin(2 pi f (t - t0) + phase)` for `t > t0`, per component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Translation {
    /// Displacement amplitude per world axis (m).
    pub amplitude: [f64; 3],
    /// Frequency (Hz).
    pub frequency: f64,
    #[serde(default)]
    /// Static start `t0` (s).
    pub start: f64,
    #[serde(default)]
    /// Amplitude ramp length in periods (smooth, from 0 to 1).
    pub ramp_periods: f64,
    #[serde(default)]
    /// Phase (degrees).
    pub phase_deg: f64,
}

/// A 6-DOF motion table: CSV with a header and columns
/// `t, roll_deg, pitch_deg, yaw_deg, x, y, z` (rotations about x, y, z,
/// applied as R = Rz(yaw) Ry(pitch) Rx(roll) about the pivot),
/// interpolated with cubic splines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionTable {
    /// CSV file (relative paths are taken from the scene file's directory).
    pub path: PathBuf,
}

/// Outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Output {
    /// Time-series sampling interval (s).
    pub timeseries_interval: f64,
    /// Snapshot interval (s); none when absent.
    pub snapshot_interval: Option<f64>,
    /// Particle fields in snapshots: any of `velocity`, `pressure`,
    /// `density`, `mass`, `free_surface`, `normal`, `shifting`.
    pub fields: Vec<String>,
    /// Forces and moments on the tank.
    pub loads: bool,
    /// Kinetic and potential energy of the fluid.
    pub energies: bool,
    /// Low-pass cut-off of the filtered moment series (Hz).
    pub filter_cutoff: f64,
    /// Wall-clock seconds between checkpoints.
    pub checkpoint_interval: f64,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            timeseries_interval: 0.01,
            snapshot_interval: None,
            fields: vec!["velocity".into(), "pressure".into(), "density".into()],
            loads: true,
            energies: true,
            filter_cutoff: 15.0,
            checkpoint_interval: 300.0,
        }
    }
}

/// Run length and time stepping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Time {
    /// End time (s); default: the motion's start, ramp and 20 periods, or
    /// 1 s without motion.
    pub end: Option<f64>,
    /// Courant number `C` of `dt = C h / (c0 + U_max)`.
    pub cfl: f64,
    /// Fixed time step (s), overriding the adaptive one (for studies).
    pub fixed_dt: Option<f64>,
    /// Largest time step (s).
    pub max_dt: Option<f64>,
}

impl Default for Time {
    fn default() -> Self {
        Time {
            end: None,
            cfl: 0.25,
            fixed_dt: None,
            max_dt: None,
        }
    }
}

/// Stability guards: a run stops with status `failed` when one trips.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Guards {
    /// Largest `|rho - rho0| / rho0`.
    pub max_density_deviation: f64,
    /// Smallest time step (s).
    pub min_dt: f64,
    /// Largest number of fluid neighbours of one particle.
    pub max_neighbours: usize,
}

impl Default for Guards {
    fn default() -> Self {
        Guards {
            max_density_deviation: 0.05,
            min_dt: 1e-8,
            max_neighbours: 400,
        }
    }
}
