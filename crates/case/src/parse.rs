//! Reading, checking and writing scenes.
//!
//! [`Scene::from_toml_str`] is strict: an unknown key, a wrong type or a
//! missing required field is an error naming the file, line and column.
//! [`Scene::validate`] then checks the values that can be checked without
//! building the geometry (ranges, exclusive options, files that must exist).

use crate::scene::{
    Axis, Baffle, Fill, Fluid, Heads, MotionTable, Obstacle, Output, Physics, Resolution, Rotation,
    Scene, Tank, Time, Translation,
};
use std::path::{Path, PathBuf};

/// Particle fields a snapshot may contain (`output.fields`).
pub const SNAPSHOT_FIELDS: &[&str] = &[
    "velocity",
    "pressure",
    "density",
    "mass",
    "free_surface",
    "normal",
    "shifting",
];

/// Errors of reading, checking or writing a scene or a motion table.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// A file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The TOML text is malformed, or does not fit the schema.
    #[error("{origin}:{line}:{column}: {message}")]
    Syntax {
        /// The file name (or other label) the text came from.
        origin: String,
        /// Line, from 1.
        line: usize,
        /// Column (in characters), from 1.
        column: usize,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// A value is out of range or options conflict.
    #[error("{field}: {message}")]
    Invalid {
        /// Dotted path of the offending field, e.g. `resolution.dr`.
        field: String,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// A motion table is malformed.
    #[error("{}:{line}: {message}", path.display())]
    Table {
        /// The CSV file.
        path: PathBuf,
        /// Line, from 1 (0 when the file as a whole is at fault).
        line: usize,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// The scene could not be written as TOML.
    #[error("cannot write the scene as TOML: {0}")]
    Serialize(String),
}

fn invalid(field: impl Into<String>, message: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        field: field.into(),
        message: message.into(),
    }
}

/// 1-based line and character column of byte offset `pos` in `text`.
pub fn line_column(text: &str, pos: usize) -> (usize, usize) {
    let pos = pos.min(text.len());
    let before = &text[..floor_char_boundary(text, pos)];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

fn floor_char_boundary(text: &str, mut pos: usize) -> usize {
    while !text.is_char_boundary(pos) {
        pos -= 1;
    }
    pos
}

/// For an "unknown field `key`" error whose span covers a whole table (serde
/// reports errors of internally tagged enums that way), find the key itself
/// inside the span so the position points at the offending line.
fn refine_unknown_key(text: &str, span: std::ops::Range<usize>, message: &str) -> usize {
    let Some(rest) = message.strip_prefix("unknown field `") else {
        return span.start;
    };
    let Some(key) = rest.split('`').next() else {
        return span.start;
    };
    let start = floor_char_boundary(text, span.start.min(text.len()));
    let end = floor_char_boundary(text, span.end.clamp(start, text.len()));
    // A span on a `[table]` header stands for the whole table: search on to
    // the next header.
    let header = text[start..].trim_start().starts_with('[');
    let region = if header {
        &text[start..]
    } else {
        &text[start..end]
    };
    let mut offset = 0;
    for (k, line) in region.split_inclusive('\n').enumerate() {
        let trimmed = line.trim_start();
        if header && k > 0 && trimmed.starts_with('[') {
            break;
        }
        let indent = line.len() - trimmed.len();
        let bare = trimmed.strip_prefix(key).is_some_and(|after| {
            after.trim_start().starts_with('=') || after.trim_start().starts_with('.')
        });
        let quoted = trimmed.starts_with(&format!("\"{key}\""));
        if bare || quoted {
            return start + offset + indent;
        }
        offset += line.len();
    }
    span.start
}

fn finite(field: &str, x: f64) -> Result<(), SceneError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, format!("must be a finite number (got {x})")))
    }
}

fn positive(field: &str, x: f64) -> Result<(), SceneError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("must be > 0 (got {x})")))
    }
}

fn non_negative(field: &str, x: f64) -> Result<(), SceneError> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("must be >= 0 (got {x})")))
    }
}

fn finite3(field: &str, v: [f64; 3]) -> Result<(), SceneError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(invalid(field, format!("must be finite (got {v:?})")))
    }
}

fn non_zero3(field: &str, v: [f64; 3]) -> Result<(), SceneError> {
    finite3(field, v)?;
    if v.iter().map(|x| x * x).sum::<f64>() > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, "must not be the zero vector"))
    }
}

fn resolve(path: &mut PathBuf, dir: &Path) {
    if path.is_relative() {
        *path = dir.join(&*path);
    }
}

impl Scene {
    /// Parse a scene from TOML text. `origin` labels error messages (usually
    /// the file the text came from); relative paths in the scene are kept as
    /// written (see [`Scene::resolve_paths`]).
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Scene, SceneError> {
        let mut scene = toml::from_str::<Scene>(text).map_err(|e| {
            let message = e.message().trim().to_string();
            let (line, column) = match e.span() {
                Some(span) => line_column(text, refine_unknown_key(text, span, &message)),
                None => (1, 1),
            };
            SceneError::Syntax {
                origin: origin.display().to_string(),
                line,
                column,
                message,
            }
        })?;
        // A `[resolution]` table that gives neither spacing rule keeps the
        // default rule, as an absent table does.
        let r = &mut scene.resolution;
        if r.dr.is_none() && r.particles_across_depth.is_none() {
            r.particles_across_depth = Resolution::default().particles_across_depth;
        }
        Ok(scene)
    }

    /// Read and parse a scene file, then resolve its relative paths against
    /// the file's directory. Does not [`validate`](Scene::validate).
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut scene = Scene::from_toml_str(&text, path)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        scene.resolve_paths(dir);
        Ok(scene)
    }

    /// Make every relative file path of the scene (`tank.path`,
    /// `motion.table.path`) relative to `scene_dir` instead of the working
    /// directory. Absolute paths are kept.
    pub fn resolve_paths(&mut self, scene_dir: &Path) {
        if let Tank::Mesh { path, .. } = &mut self.tank {
            resolve(path, scene_dir);
        }
        if let Some(table) = &mut self.motion.table {
            resolve(&mut table.path, scene_dir);
        }
    }

    /// The scene as TOML text that [`Scene::from_toml_str`] reads back to an
    /// equal scene.
    pub fn to_toml_string(&self) -> Result<String, SceneError> {
        toml::to_string(self).map_err(|e| SceneError::Serialize(e.to_string()))
    }

    /// The end time of the run (s): `time.end` when given, else the latest
    /// end of the motion laws (start, ramp and 20 periods), else the last
    /// time of the motion table, else 1 s.
    pub fn end_time(&self) -> Result<f64, SceneError> {
        if let Some(end) = self.time.end {
            return Ok(end);
        }
        let mut end: Option<f64> = None;
        let mut take = |t: f64| end = Some(end.map_or(t, |e: f64| e.max(t)));
        if let Some(r) = &self.motion.rotation {
            take(r.start + (r.ramp_periods + 20.0) / r.frequency);
        }
        if let Some(tr) = &self.motion.translation {
            take(tr.start + (tr.ramp_periods + 20.0) / tr.frequency);
        }
        if let Some(table) = &self.motion.table {
            let data = MotionTable::load(&table.path)?;
            take(*data.t.last().expect("a loaded table has rows"));
        }
        Ok(end.unwrap_or(1.0))
    }

    /// Check every value that can be checked without the geometry. Relative
    /// paths are taken from the working directory: call
    /// [`Scene::resolve_paths`] first ([`Scene::from_file`] does).
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.name.is_empty() {
            return Err(invalid("name", "must not be empty"));
        }
        if let Some(c) = self
            .name
            .chars()
            .find(|c| matches!(c, '/' | '\\' | ':') || c.is_control())
        {
            return Err(invalid(
                "name",
                format!("is used as a folder name and must not contain {c:?}"),
            ));
        }
        validate_tank(&self.tank)?;
        validate_fill(&self.fill)?;
        validate_resolution(&self.resolution)?;
        validate_fluid(&self.fluid)?;
        finite3("gravity", self.gravity)?;
        validate_physics(&self.physics)?;
        finite3("motion.pivot", self.motion.pivot)?;
        if let Some(r) = &self.motion.rotation {
            validate_rotation(r)?;
        }
        if let Some(t) = &self.motion.translation {
            validate_translation(t)?;
        }
        if let Some(table) = &self.motion.table {
            if self.motion.rotation.is_some() || self.motion.translation.is_some() {
                return Err(invalid(
                    "motion.table",
                    "replaces motion.rotation and motion.translation: give either the table or the laws",
                ));
            }
            MotionTable::load(&table.path)?;
        }
        validate_output(&self.output)?;
        validate_time(&self.time)?;
        let g = &self.guards;
        let d = g.max_density_deviation;
        if !(d.is_finite() && d > 0.0 && d < 1.0) {
            return Err(invalid(
                "guards.max_density_deviation",
                format!("must be in (0, 1) (got {d})"),
            ));
        }
        positive("guards.min_dt", g.min_dt)?;
        if g.max_neighbours == 0 {
            return Err(invalid("guards.max_neighbours", "must be > 0"));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            validate_obstacle(i, o)?;
        }
        if let Some((lo, hi)) = self.tank.analytic_bounds() {
            validate_against_bounds(self, lo, hi)?;
        }
        Ok(())
    }
}

fn validate_baffles(baffles: &[Baffle], half_extent: f64, max_hole: f64) -> Result<(), SceneError> {
    for (i, b) in baffles.iter().enumerate() {
        let field = format!("tank.baffles[{i}].position");
        finite(&field, b.position)?;
        if b.position.abs() >= half_extent {
            return Err(invalid(
                field,
                format!(
                    "must lie inside the straight part of the tank, |position| < {half_extent} (got {})",
                    b.position
                ),
            ));
        }
        let field = format!("tank.baffles[{i}].hole_radius");
        non_negative(&field, b.hole_radius)?;
        if b.hole_radius >= max_hole {
            return Err(invalid(
                field,
                format!(
                    "must be smaller than the tank's half width {max_hole} (got {})",
                    b.hole_radius
                ),
            ));
        }
    }
    Ok(())
}

/// Crown and knuckle radii of torispherical heads: the given ones, else the
/// defaults `2 radius` and `0.2 radius`. The same as
/// `slosh_geom::Heads::torispherical_radii`, which this crate cannot call (it
/// does not depend on the geometry); a test of `slosh-seed` keeps the
/// defaults, the head depth and the validity rule of the two equal.
fn torispherical_radii(radius: f64, crown: Option<f64>, knuckle: Option<f64>) -> (f64, f64) {
    (
        crown.unwrap_or(2.0 * radius),
        knuckle.unwrap_or(0.2 * radius),
    )
}

fn validate_tank(tank: &Tank) -> Result<(), SceneError> {
    match tank {
        Tank::Cylinder {
            radius,
            length,
            axis: _,
            heads,
            crown_radius,
            knuckle_radius,
            baffles,
        } => {
            positive("tank.radius", *radius)?;
            if *heads == Heads::Flat {
                positive("tank.length", *length)?;
            } else {
                non_negative("tank.length", *length)?;
            }
            if *heads == Heads::Torispherical {
                // The rule of `slosh_geom::Heads::validate`: 0 < knuckle < radius <= crown.
                let (crown, knuckle) = torispherical_radii(*radius, *crown_radius, *knuckle_radius);
                positive("tank.crown_radius", crown)?;
                positive("tank.knuckle_radius", knuckle)?;
                if crown < *radius {
                    return Err(invalid(
                        "tank.crown_radius",
                        format!("must be >= the radius {radius} (got {crown})"),
                    ));
                }
                if knuckle >= *radius {
                    return Err(invalid(
                        "tank.knuckle_radius",
                        format!("must be < the radius {radius} (got {knuckle})"),
                    ));
                }
            } else {
                for (name, v) in [
                    ("crown_radius", crown_radius),
                    ("knuckle_radius", knuckle_radius),
                ] {
                    if v.is_some() {
                        return Err(invalid(
                            format!("tank.{name}"),
                            "is only used with heads = \"torispherical\"",
                        ));
                    }
                }
            }
            validate_baffles(baffles, 0.5 * length, *radius)?;
        }
        Tank::Box { size, baffles } => {
            for (k, s) in size.iter().enumerate() {
                positive(&format!("tank.size[{k}]"), *s)?;
            }
            validate_baffles(baffles, 0.5 * size[0], 0.5 * size[1].min(size[2]))?;
        }
        Tank::Sphere { radius } => positive("tank.radius", *radius)?,
        Tank::Mesh {
            path,
            units: _,
            transform,
            orient: _,
            weld_tolerance,
        } => {
            if path.as_os_str().is_empty() {
                return Err(invalid("tank.path", "must name a mesh file"));
            }
            if !path.is_file() {
                return Err(invalid(
                    "tank.path",
                    format!("no such file: {}", path.display()),
                ));
            }
            positive("tank.transform.scale", transform.scale)?;
            finite3("tank.transform.rotate_deg", transform.rotate_deg)?;
            finite3("tank.transform.translate", transform.translate)?;
            let w = *weld_tolerance;
            if !(w.is_finite() && (0.0..0.1).contains(&w)) {
                return Err(invalid(
                    "tank.weld_tolerance",
                    format!("must be in [0, 0.1) of the bounding-box diagonal (got {w})"),
                ));
            }
        }
    }
    Ok(())
}

/// Checks of an analytic tank's fill and obstacles against its bounding box.
fn validate_against_bounds(s: &Scene, lo: [f64; 3], hi: [f64; 3]) -> Result<(), SceneError> {
    if let Some(level) = s.fill.level {
        if level <= lo[2] || level >= hi[2] {
            return Err(invalid(
                "fill.level",
                format!(
                    "must lie strictly between the tank's bottom z = {} and top z = {} (got {level})",
                    lo[2], hi[2]
                ),
            ));
        }
    }
    if let (Some(rlo), Some(rhi)) = (s.fill.region_min, s.fill.region_max) {
        if (0..3).any(|k| rhi[k] <= lo[k] || rlo[k] >= hi[k]) {
            return Err(invalid(
                "fill.region_min",
                format!(
                    "the fill region {rlo:?} .. {rhi:?} misses the tank's box {lo:?} .. {hi:?}"
                ),
            ));
        }
        if let Some(level) = s.fill.level {
            if level <= rlo[2].max(lo[2]) {
                return Err(invalid(
                    "fill.level",
                    format!("{level} leaves no liquid in the fill region"),
                ));
            }
        }
    }
    // Rounding slack for boxes written in decimal (1e-9 of the tank size).
    let eps = 1e-9 * (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    for (i, o) in s.obstacles.iter().enumerate() {
        if (0..3).any(|k| o.min[k] < lo[k] - eps || o.max[k] > hi[k] + eps) {
            return Err(invalid(
                format!("obstacles[{i}]"),
                format!(
                    "{:?} .. {:?} reaches outside the tank's box {lo:?} .. {hi:?}",
                    o.min, o.max
                ),
            ));
        }
    }
    Ok(())
}

impl Tank {
    /// Axial depth of one head of a cylinder of radius `radius` (m): 0 for
    /// flat heads, `radius` for hemispheres, `radius / 2` for 2:1
    /// ellipsoids, and `Rc - sqrt((Rc - rk)^2 - (R - rk)^2)` for
    /// torispherical heads (crown `Rc`, knuckle `rk`, with the defaults
    /// `2 R` and `0.2 R`). `None` for other shapes.
    pub fn head_depth(&self) -> Option<f64> {
        let Tank::Cylinder {
            radius,
            heads,
            crown_radius,
            knuckle_radius,
            ..
        } = self
        else {
            return None;
        };
        let r = *radius;
        Some(match heads {
            Heads::Flat => 0.0,
            Heads::Hemispherical => r,
            Heads::Ellipsoidal => 0.5 * r,
            Heads::Torispherical => {
                let (rc, rk) = torispherical_radii(r, *crown_radius, *knuckle_radius);
                rc - ((rc - rk).powi(2) - (r - rk).powi(2)).max(0.0).sqrt()
            }
        })
    }

    /// Bounding box `(min, max)` of an analytic tank in the tank frame (m);
    /// `None` for a mesh, whose extent is known only once it is read.
    pub fn analytic_bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        match self {
            Tank::Cylinder {
                radius,
                length,
                axis,
                ..
            } => {
                let half = 0.5 * length + self.head_depth().unwrap_or(0.0);
                let r = *radius;
                Some(match axis {
                    Axis::X => ([-half, -r, -r], [half, r, r]),
                    Axis::Z => ([-r, -r, -half], [r, r, half]),
                })
            }
            Tank::Box { size, .. } => Some((size.map(|x| -0.5 * x), size.map(|x| 0.5 * x))),
            Tank::Sphere { radius } => Some(([-radius; 3], [*radius; 3])),
            Tank::Mesh { .. } => None,
        }
    }
}

fn validate_fill(fill: &Fill) -> Result<(), SceneError> {
    if let Some(level) = fill.level {
        finite("fill.level", level)?;
    }
    if let Some(f) = fill.fraction {
        if !(f.is_finite() && f > 0.0 && f < 1.0) {
            return Err(invalid(
                "fill.fraction",
                format!("must be in (0, 1) (got {f})"),
            ));
        }
    }
    match (fill.region_min, fill.region_max) {
        (None, None) => {
            if fill.level.is_some() == fill.fraction.is_some() {
                return Err(invalid(
                    "fill",
                    "give exactly one of `level` and `fraction`",
                ));
            }
        }
        (Some(lo), Some(hi)) => {
            finite3("fill.region_min", lo)?;
            finite3("fill.region_max", hi)?;
            if (0..3).any(|k| lo[k] >= hi[k]) {
                return Err(invalid(
                    "fill.region_max",
                    format!("must exceed fill.region_min in every component ({lo:?} .. {hi:?})"),
                ));
            }
            if fill.fraction.is_some() {
                return Err(invalid(
                    "fill.fraction",
                    "cannot be combined with a fill region (use `level` to cut the region)",
                ));
            }
        }
        _ => {
            return Err(invalid(
                "fill",
                "give both `region_min` and `region_max`, or neither",
            ))
        }
    }
    Ok(())
}

fn validate_resolution(r: &Resolution) -> Result<(), SceneError> {
    match (r.dr, r.particles_across_depth) {
        (Some(dr), None) => positive("resolution.dr", dr)?,
        (None, Some(n)) => {
            if !(n.is_finite() && n >= 1.0) {
                return Err(invalid(
                    "resolution.particles_across_depth",
                    format!("must be >= 1 (got {n})"),
                ));
            }
        }
        _ => {
            return Err(invalid(
                "resolution",
                "give exactly one of `dr` and `particles_across_depth`",
            ))
        }
    }
    let k = r.h_over_dr;
    if !(k.is_finite() && (1.0..=4.0).contains(&k)) {
        return Err(invalid(
            "resolution.h_over_dr",
            format!("must be in [1, 4] (got {k})"),
        ));
    }
    positive("resolution.element_size", r.element_size)?;
    positive("resolution.memory_budget_mib", r.memory_budget_mib)?;
    Ok(())
}

fn validate_fluid(f: &Fluid) -> Result<(), SceneError> {
    positive("fluid.rho0", f.rho0)?;
    non_negative("fluid.viscosity", f.viscosity)?;
    non_negative("fluid.surface_tension", f.surface_tension)?;
    if let Some(c) = f.sound_speed {
        positive("fluid.sound_speed", c)?;
    }
    if let Some(u) = f.u_max {
        positive("fluid.u_max", u)?;
    }
    non_negative("fluid.background_pressure", f.background_pressure)?;
    Ok(())
}

fn validate_physics(p: &Physics) -> Result<(), SceneError> {
    non_negative("physics.delta", p.delta)?;
    non_negative("physics.alpha", p.alpha)?;
    Ok(())
}

fn validate_rotation(r: &Rotation) -> Result<(), SceneError> {
    non_zero3("motion.rotation.axis", r.axis)?;
    finite("motion.rotation.amplitude_deg", r.amplitude_deg)?;
    positive("motion.rotation.frequency", r.frequency)?;
    non_negative("motion.rotation.start", r.start)?;
    non_negative("motion.rotation.ramp_periods", r.ramp_periods)?;
    finite("motion.rotation.phase_deg", r.phase_deg)?;
    Ok(())
}

fn validate_translation(t: &Translation) -> Result<(), SceneError> {
    finite3("motion.translation.amplitude", t.amplitude)?;
    positive("motion.translation.frequency", t.frequency)?;
    non_negative("motion.translation.start", t.start)?;
    non_negative("motion.translation.ramp_periods", t.ramp_periods)?;
    finite("motion.translation.phase_deg", t.phase_deg)?;
    Ok(())
}

fn validate_output(o: &Output) -> Result<(), SceneError> {
    positive("output.timeseries_interval", o.timeseries_interval)?;
    if let Some(s) = o.snapshot_interval {
        positive("output.snapshot_interval", s)?;
    }
    for (i, f) in o.fields.iter().enumerate() {
        if !SNAPSHOT_FIELDS.contains(&f.as_str()) {
            return Err(invalid(
                format!("output.fields[{i}]"),
                format!(
                    "unknown field {f:?}, expected one of {}",
                    SNAPSHOT_FIELDS.join(", ")
                ),
            ));
        }
        if o.fields[..i].contains(f) {
            return Err(invalid(
                format!("output.fields[{i}]"),
                format!("{f:?} is listed twice"),
            ));
        }
    }
    positive("output.filter_cutoff", o.filter_cutoff)?;
    positive("output.checkpoint_interval", o.checkpoint_interval)?;
    Ok(())
}

fn validate_time(t: &Time) -> Result<(), SceneError> {
    if let Some(end) = t.end {
        positive("time.end", end)?;
    }
    if !(t.cfl.is_finite() && t.cfl > 0.0 && t.cfl <= 1.0) {
        return Err(invalid(
            "time.cfl",
            format!("must be in (0, 1] (got {})", t.cfl),
        ));
    }
    if let Some(dt) = t.fixed_dt {
        positive("time.fixed_dt", dt)?;
    }
    if let Some(dt) = t.max_dt {
        positive("time.max_dt", dt)?;
    }
    Ok(())
}

fn validate_obstacle(i: usize, o: &Obstacle) -> Result<(), SceneError> {
    finite3(&format!("obstacles[{i}].min"), o.min)?;
    finite3(&format!("obstacles[{i}].max"), o.max)?;
    if (0..3).any(|k| o.min[k] >= o.max[k]) {
        return Err(invalid(
            format!("obstacles[{i}].max"),
            format!(
                "must exceed min in every component ({:?} .. {:?})",
                o.min, o.max
            ),
        ));
    }
    if let Some(name) = &o.name {
        if name.is_empty() {
            return Err(invalid(format!("obstacles[{i}].name"), "must not be empty"));
        }
    }
    Ok(())
}

/// A motion table read from CSV: one entry per row, SI units except angles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TableData {
    /// Time (s), strictly increasing.
    pub t: Vec<f64>,
    /// Rotation about x (degrees).
    pub roll_deg: Vec<f64>,
    /// Rotation about y (degrees).
    pub pitch_deg: Vec<f64>,
    /// Rotation about z (degrees).
    pub yaw_deg: Vec<f64>,
    /// Displacement along world x (m).
    pub x: Vec<f64>,
    /// Displacement along world y (m).
    pub y: Vec<f64>,
    /// Displacement along world z (m).
    pub z: Vec<f64>,
}

/// Column names of a motion table, in [`TableData`] order.
pub const TABLE_COLUMNS: [&str; 7] = ["t", "roll_deg", "pitch_deg", "yaw_deg", "x", "y", "z"];

impl TableData {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the table has no rows (never true for a loaded table).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn column_mut(&mut self, k: usize) -> &mut Vec<f64> {
        match k {
            0 => &mut self.t,
            1 => &mut self.roll_deg,
            2 => &mut self.pitch_deg,
            3 => &mut self.yaw_deg,
            4 => &mut self.x,
            5 => &mut self.y,
            _ => &mut self.z,
        }
    }
}

impl MotionTable {
    /// Read a motion table (CSV). The first non-blank, non-`#` line is the
    /// header naming the seven columns of [`TABLE_COLUMNS`] in any order;
    /// every further line holds seven finite numbers; at least two rows;
    /// times strictly increasing. Blank lines and lines starting with `#`
    /// are skipped.
    pub fn load(path: &Path) -> Result<TableData, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        parse_table(&text, path)
    }

    /// [`MotionTable::load`] of this table's `path`.
    pub fn read(&self) -> Result<TableData, SceneError> {
        MotionTable::load(&self.path)
    }
}

fn parse_table(text: &str, path: &Path) -> Result<TableData, SceneError> {
    let err = |line: usize, message: String| SceneError::Table {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut order: Option<[usize; 7]> = None;
    let mut data = TableData::default();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        match order {
            None => {
                let mut map = [usize::MAX; 7];
                for (c, name) in cells.iter().enumerate() {
                    let Some(k) = TABLE_COLUMNS.iter().position(|n| n == name) else {
                        return Err(err(
                            line_no,
                            format!(
                                "unknown column {name:?} in the header, expected {}",
                                TABLE_COLUMNS.join(", ")
                            ),
                        ));
                    };
                    if map[k] != usize::MAX {
                        return Err(err(line_no, format!("column {name:?} appears twice")));
                    }
                    map[k] = c;
                }
                if let Some(k) = map.iter().position(|&c| c == usize::MAX) {
                    return Err(err(
                        line_no,
                        format!(
                            "the header lacks column {:?} (expected {})",
                            TABLE_COLUMNS[k],
                            TABLE_COLUMNS.join(", ")
                        ),
                    ));
                }
                order = Some(map);
            }
            Some(map) => {
                if cells.len() != 7 {
                    return Err(err(
                        line_no,
                        format!("expected 7 comma-separated values, found {}", cells.len()),
                    ));
                }
                for (k, &c) in map.iter().enumerate() {
                    let v: f64 = cells[c].parse().map_err(|_| {
                        err(
                            line_no,
                            format!(
                                "column {}: {:?} is not a number",
                                TABLE_COLUMNS[k], cells[c]
                            ),
                        )
                    })?;
                    if !v.is_finite() {
                        return Err(err(
                            line_no,
                            format!("column {}: {v} is not finite", TABLE_COLUMNS[k]),
                        ));
                    }
                    data.column_mut(k).push(v);
                }
                let n = data.t.len();
                if n >= 2 && data.t[n - 1] <= data.t[n - 2] {
                    return Err(err(
                        line_no,
                        format!(
                            "times must increase strictly ({} after {})",
                            data.t[n - 1],
                            data.t[n - 2]
                        ),
                    ));
                }
            }
        }
    }
    if order.is_none() {
        return Err(err(
            0,
            format!("empty table: expected a header {}", TABLE_COLUMNS.join(",")),
        ));
    }
    if data.len() < 2 {
        return Err(err(
            0,
            format!("needs at least 2 rows, found {}", data.len()),
        ));
    }
    Ok(data)
}

impl Scene {
    /// The example scene shipped as `assets/default.toml`: the seed's
    /// horizontal cylinder (R = 0.175 m, L = 0.89 m, flat heads) half full of
    /// water, pitched 3 degrees about `y` at 0.57 Hz, coarse enough
    /// (8 particles across the depth) for a short CPU run.
    pub fn default_scene() -> Scene {
        Scene {
            name: "default".into(),
            description: "Seed tank half full of water, pitched 3 deg at 0.57 Hz (coarse)".into(),
            tank: Tank::Cylinder {
                radius: 0.175,
                length: 0.89,
                axis: Axis::X,
                heads: Heads::Flat,
                crown_radius: None,
                knuckle_radius: None,
                baffles: Vec::new(),
            },
            fill: Fill {
                level: Some(0.0),
                ..Fill::default()
            },
            resolution: Resolution {
                particles_across_depth: Some(8.0),
                ..Resolution::default()
            },
            fluid: Fluid::default(),
            gravity: [0.0, 0.0, -9.81],
            // The upper end of method.md's artificial-viscosity range: at
            // 8 particles across the depth the start-up transient of the
            // seeded lattice needs it (see assets/default.toml).
            physics: Physics {
                alpha: 0.05,
                ..Physics::default()
            },
            motion: crate::scene::Motion {
                pivot: [0.0; 3],
                rotation: Some(Rotation {
                    axis: [0.0, 1.0, 0.0],
                    amplitude_deg: 3.0,
                    frequency: 0.57,
                    start: 0.5,
                    ramp_periods: 1.0,
                    phase_deg: 0.0,
                }),
                translation: None,
                table: None,
            },
            output: Output {
                snapshot_interval: Some(0.05),
                ..Output::default()
            },
            time: Time {
                end: Some(1.5),
                ..Time::default()
            },
            guards: crate::scene::Guards::default(),
            obstacles: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scene, SceneError> {
        Scene::from_toml_str(text, Path::new("scene.toml"))
    }

    const MINIMAL: &str = "[tank]\nshape = \"sphere\"\nradius = 0.5\n\n[fill]\nlevel = 0.0\n";

    #[test]
    fn minimal_scene_takes_defaults() {
        let s = parse(MINIMAL).unwrap();
        assert_eq!(s.tank, Tank::Sphere { radius: 0.5 });
        assert_eq!(s.fill.level, Some(0.0));
        assert_eq!(s.resolution, Resolution::default());
        assert_eq!(s.gravity, [0.0, 0.0, -9.81]);
        s.validate().unwrap();
    }

    fn syntax_at(text: &str) -> (usize, usize, String) {
        match parse(text) {
            Err(SceneError::Syntax {
                line,
                column,
                message,
                ..
            }) => (line, column, message),
            other => panic!("expected a syntax error, got {other:?}"),
        }
    }

    #[test]
    fn unknown_top_level_key_names_line_and_column() {
        let (line, column, message) =
            syntax_at(&format!("{MINIMAL}\n[fluid]\nrho0 = 1.0\n  foo = 2\n"));
        assert_eq!((line, column), (10, 3), "{message}");
        assert!(
            message.starts_with("unknown field `foo`, expected one of"),
            "{message}"
        );
        let e = parse(&format!("{MINIMAL}\n[fluid]\nrho0 = 1.0\n  foo = 2\n")).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("scene.toml:10:3: unknown field `foo`"),
            "{e}"
        );
    }

    #[test]
    fn unknown_key_in_tagged_tank_is_rejected() {
        for shape in [
            "shape = \"sphere\"\nradius = 0.5",
            "shape = \"box\"\nsize = [1, 1, 1]",
            "shape = \"cylinder\"\nradius = 0.5\nlength = 1.0",
            "shape = \"mesh\"\npath = \"t.stl\"",
        ] {
            let text = format!("[fill]\nlevel = 0.0\n\n[tank]\n{shape}\nbogus = 1\n");
            let (line, column, message) = syntax_at(&text);
            assert!(message.contains("unknown field `bogus`"), "{message}");
            let expected_line = 5 + shape.matches('\n').count() + 1;
            assert_eq!((line, column), (expected_line, 1), "{shape}: {message}");
        }
        // A field of another variant is unknown too.
        let (_, _, m) =
            syntax_at("[tank]\nshape = \"sphere\"\nradius = 1\nlength = 2\n[fill]\nlevel = 0\n");
        assert!(m.contains("unknown field `length`"), "{m}");
        let (_, _, m) = syntax_at("[tank]\nshape = \"cone\"\n[fill]\nlevel = 0\n");
        assert!(m.contains("cone"), "{m}");
        let (_, _, m) = syntax_at("[fill]\nlevel = 0\n[tank]\nradius = 1\n");
        assert!(m.contains("shape"), "{m}");
    }

    #[test]
    fn unknown_key_in_nested_tables_and_arrays() {
        let (line, _, m) = syntax_at(&format!(
            "{MINIMAL}[motion.rotation]\namplitude_deg = 3\nfrequency = 1\nfreq = 2\n"
        ));
        assert!(m.contains("unknown field `freq`"), "{m}");
        assert_eq!(line, 10);
        let (_, _, m) = syntax_at(&format!(
            "{MINIMAL}[[obstacles]]\nmin = [0,0,0]\nmax = [1,1,1]\nmid = 3\n"
        ));
        assert!(m.contains("unknown field `mid`"), "{m}");
        let (_, _, m) = syntax_at(
            "[tank]\nshape = \"box\"\nsize = [1,1,1]\nbaffles = [{ position = 0.0, hole = 1 }]\n[fill]\nlevel = 0\n",
        );
        assert!(m.contains("unknown field `hole`"), "{m}");
    }

    #[test]
    fn wrong_type_and_missing_field() {
        let (line, _, m) =
            syntax_at("[tank]\nshape = \"sphere\"\nradius = \"big\"\n[fill]\nlevel = 0\n");
        assert!(m.contains("invalid type"), "{m}");
        assert!(line <= 3, "{line}");
        let (_, _, m) = syntax_at("[tank]\nshape = \"sphere\"\nradius = 1\n");
        assert!(m.contains("missing field `fill`"), "{m}");
        let (line, column, _) = syntax_at("[tank\n");
        assert_eq!((line, column), (1, 6));
    }

    fn invalid_field(s: &Scene) -> String {
        match s.validate() {
            Err(SceneError::Invalid { field, .. }) => field,
            other => panic!("expected a validation error, got {other:?}"),
        }
    }

    #[test]
    fn validation_names_the_field() {
        let base = Scene::default_scene();
        base.validate().unwrap();
        let mut cases: Vec<(Scene, &str)> = Vec::new();
        let mut s = base.clone();
        s.fill.fraction = Some(0.5);
        cases.push((s, "fill"));
        let mut s = base.clone();
        s.fill.level = None;
        cases.push((s, "fill"));
        let mut s = base.clone();
        s.fill.level = None;
        s.fill.fraction = Some(1.0);
        cases.push((s, "fill.fraction"));
        let mut s = base.clone();
        s.resolution.particles_across_depth = None;
        s.resolution.dr = Some(-1.0);
        cases.push((s, "resolution.dr"));
        let mut s = base.clone();
        s.resolution.dr = Some(0.01);
        cases.push((s, "resolution"));
        let mut s = base.clone();
        s.fluid.rho0 = 0.0;
        cases.push((s, "fluid.rho0"));
        let mut s = base.clone();
        s.fluid.viscosity = f64::NAN;
        cases.push((s, "fluid.viscosity"));
        let mut s = base.clone();
        s.motion.rotation.as_mut().unwrap().frequency = 0.0;
        cases.push((s, "motion.rotation.frequency"));
        let mut s = base.clone();
        s.motion.rotation.as_mut().unwrap().axis = [0.0; 3];
        cases.push((s, "motion.rotation.axis"));
        let mut s = base.clone();
        s.time.cfl = 1.5;
        cases.push((s, "time.cfl"));
        let mut s = base.clone();
        s.time.cfl = 0.0;
        cases.push((s, "time.cfl"));
        let mut s = base.clone();
        s.output.timeseries_interval = 0.0;
        cases.push((s, "output.timeseries_interval"));
        let mut s = base.clone();
        s.output.snapshot_interval = Some(-1.0);
        cases.push((s, "output.snapshot_interval"));
        let mut s = base.clone();
        s.output.fields.push("vorticity".into());
        cases.push((s, "output.fields[3]"));
        let mut s = base.clone();
        s.output.fields.push("density".into());
        cases.push((s, "output.fields[3]"));
        let mut s = base.clone();
        s.tank = Tank::Mesh {
            path: "/nonexistent/tank.stl".into(),
            units: Default::default(),
            transform: Default::default(),
            orient: true,
            weld_tolerance: 1e-9,
        };
        cases.push((s, "tank.path"));
        let mut s = base.clone();
        s.motion.table = Some(MotionTable {
            path: "/nonexistent/motion.csv".into(),
        });
        s.motion.rotation = None;
        let e = s.validate().unwrap_err();
        assert!(matches!(e, SceneError::Io { .. }), "{e}");
        let mut s = base.clone();
        s.motion.table = Some(MotionTable {
            path: "/nonexistent/motion.csv".into(),
        });
        cases.push((s, "motion.table"));
        let mut s = base.clone();
        s.tank = Tank::Box {
            size: [1.0, 0.0, 1.0],
            baffles: vec![],
        };
        cases.push((s, "tank.size[1]"));
        let mut s = base.clone();
        s.tank = Tank::Box {
            size: [1.0, 1.0, 1.0],
            baffles: vec![Baffle {
                position: 0.6,
                hole_radius: 0.0,
            }],
        };
        cases.push((s, "tank.baffles[0].position"));
        let mut s = base.clone();
        if let Tank::Cylinder { crown_radius, .. } = &mut s.tank {
            *crown_radius = Some(0.3);
        }
        cases.push((s, "tank.crown_radius"));
        let mut s = base.clone();
        s.fill.region_min = Some([0.0; 3]);
        cases.push((s, "fill"));
        let mut s = base.clone();
        s.fill.region_min = Some([0.0; 3]);
        s.fill.region_max = Some([1.0, 0.0, 1.0]);
        cases.push((s, "fill.region_max"));
        let mut s = base.clone();
        s.obstacles.push(Obstacle {
            name: None,
            min: [0.0; 3],
            max: [0.1, 0.1, -0.1],
        });
        cases.push((s, "obstacles[0].max"));
        let mut s = base.clone();
        s.guards.max_density_deviation = 1.0;
        cases.push((s, "guards.max_density_deviation"));
        let mut s = base.clone();
        s.name = "a/b".into();
        cases.push((s, "name"));
        for (s, field) in cases {
            assert_eq!(invalid_field(&s), field);
        }
    }

    #[test]
    fn integers_are_accepted_for_floats_inside_the_tank() {
        let s = parse("[tank]\nshape = \"box\"\nsize = [1, 2, 3]\nbaffles = [{ position = 0 }]\n[fill]\nlevel = 0\n").unwrap();
        assert_eq!(
            s.tank,
            Tank::Box {
                size: [1.0, 2.0, 3.0],
                baffles: vec![Baffle {
                    position: 0.0,
                    hole_radius: 0.0
                }]
            }
        );
    }

    #[test]
    fn a_resolution_table_without_a_rule_keeps_the_default_rule() {
        let s = parse(&format!("{MINIMAL}[resolution]\nh_over_dr = 1.5\n")).unwrap();
        assert_eq!(s.resolution.particles_across_depth, Some(15.0));
        assert_eq!(s.resolution.h_over_dr, 1.5);
        let s = parse(&format!("{MINIMAL}[resolution]\ndr = 0.01\n")).unwrap();
        assert_eq!(
            (s.resolution.dr, s.resolution.particles_across_depth),
            (Some(0.01), None)
        );
        s.validate().unwrap();
    }

    #[test]
    fn from_file_names_a_missing_file() {
        let e = Scene::from_file(Path::new("/nonexistent/scene.toml")).unwrap_err();
        assert!(matches!(e, SceneError::Io { .. }), "{e}");
        assert!(
            e.to_string().starts_with("/nonexistent/scene.toml: "),
            "{e}"
        );
    }

    #[test]
    fn head_depths_and_bounds_of_analytic_tanks() {
        let cyl = |heads, crown: Option<f64>, knuckle: Option<f64>, axis| Tank::Cylinder {
            radius: 0.5,
            length: 2.0,
            axis,
            heads,
            crown_radius: crown,
            knuckle_radius: knuckle,
            baffles: vec![],
        };
        assert_eq!(
            cyl(Heads::Flat, None, None, Axis::X).head_depth(),
            Some(0.0)
        );
        assert_eq!(
            cyl(Heads::Hemispherical, None, None, Axis::X).head_depth(),
            Some(0.5)
        );
        assert_eq!(
            cyl(Heads::Ellipsoidal, None, None, Axis::X).head_depth(),
            Some(0.25)
        );
        // The standard 10 % torispherical (Kloepper) head, crown = D and
        // knuckle = 0.1 D, is quoted as 0.1935 D deep (handbook figure,
        // rounded); the zero-thickness geometry gives (2 - sqrt(2.6)) R.
        let d = cyl(Heads::Torispherical, None, None, Axis::X)
            .head_depth()
            .unwrap();
        assert!((d / 1.0 - 0.1935).abs() < 5e-4, "{d}");
        assert!((d - (2.0 - 2.6f64.sqrt()) * 0.5).abs() < 1e-12, "{d}");
        // A crown equal to the radius makes a hemisphere whatever the knuckle.
        let d = cyl(Heads::Torispherical, Some(0.5), Some(0.1), Axis::X)
            .head_depth()
            .unwrap();
        assert!((d - 0.5).abs() < 1e-12, "{d}");
        assert_eq!(
            cyl(Heads::Hemispherical, None, None, Axis::Z).analytic_bounds(),
            Some(([-0.5, -0.5, -1.5], [0.5, 0.5, 1.5]))
        );
        assert_eq!(
            cyl(Heads::Flat, None, None, Axis::X).analytic_bounds(),
            Some(([-1.0, -0.5, -0.5], [1.0, 0.5, 0.5]))
        );
        assert_eq!(
            Tank::Box {
                size: [1.0, 2.0, 4.0],
                baffles: vec![]
            }
            .analytic_bounds(),
            Some(([-0.5, -1.0, -2.0], [0.5, 1.0, 2.0]))
        );
        assert_eq!(
            Tank::Sphere { radius: 2.0 }.analytic_bounds(),
            Some(([-2.0; 3], [2.0; 3]))
        );
    }

    #[test]
    fn fill_and_obstacles_are_checked_against_analytic_bounds() {
        let base = Scene::default_scene(); // cylinder R = 0.175 along x, L = 0.89
        let mut s = base.clone();
        s.fill.level = Some(0.175);
        assert_eq!(invalid_field(&s), "fill.level");
        s.fill.level = Some(0.17);
        s.validate().unwrap();
        let mut s = base.clone();
        s.obstacles.push(Obstacle {
            name: None,
            min: [0.0, -0.05, -0.175],
            max: [0.1, 0.05, -0.1],
        });
        s.validate().unwrap();
        s.obstacles[0].max[0] = 0.5;
        assert_eq!(invalid_field(&s), "obstacles[0]");
        let mut s = base.clone();
        s.fill = Fill {
            region_min: Some([1.0, -1.0, -1.0]),
            region_max: Some([2.0, 1.0, 1.0]),
            ..Fill::default()
        };
        assert_eq!(invalid_field(&s), "fill.region_min");
        s.fill.region_min = Some([0.0, -1.0, -1.0]);
        s.validate().unwrap();
        s.fill.level = Some(-0.2);
        assert_eq!(invalid_field(&s), "fill.level");
    }

    #[test]
    fn a_region_without_level_is_a_valid_fill() {
        let mut s = Scene::default_scene();
        s.fill = Fill {
            region_min: Some([-0.1, -0.1, -0.1]),
            region_max: Some([0.1, 0.1, 0.0]),
            ..Fill::default()
        };
        s.validate().unwrap();
        s.fill.level = Some(-0.05);
        s.validate().unwrap();
    }

    #[test]
    fn validation_message_reads_well() {
        let mut s = Scene::default_scene();
        s.fill.fraction = Some(0.5);
        assert_eq!(
            s.validate().unwrap_err().to_string(),
            "fill: give exactly one of `level` and `fraction`"
        );
        let mut s = Scene::default_scene();
        s.fluid.rho0 = -1.0;
        assert_eq!(
            s.validate().unwrap_err().to_string(),
            "fluid.rho0: must be > 0 (got -1)"
        );
    }

    #[test]
    fn toml_round_trip() {
        let mut s = Scene::default_scene();
        s.motion.translation = Some(Translation {
            amplitude: [0.01, 0.0, 0.002],
            frequency: 0.3,
            start: 1.0,
            ramp_periods: 0.5,
            phase_deg: 90.0,
        });
        s.fluid.sound_speed = Some(12.5);
        s.obstacles.push(Obstacle {
            name: Some("box".into()),
            min: [0.1, -0.05, -0.175],
            max: [0.2, 0.05, -0.1],
        });
        s.fill.region_min = Some([-0.4, -0.2, -0.2]);
        s.fill.region_max = Some([0.1, 0.2, 0.1]);
        let text = s.to_toml_string().unwrap();
        assert_eq!(parse(&text).unwrap(), s, "{text}");
        for tank in [
            Tank::Box {
                size: [0.9, 0.062, 0.508],
                baffles: vec![Baffle {
                    position: 0.1,
                    hole_radius: 0.01,
                }],
            },
            Tank::Sphere { radius: 0.25 },
            Tank::Mesh {
                path: "meshes/tank.stl".into(),
                units: crate::scene::LengthUnit::Mm,
                transform: crate::scene::Transform {
                    scale: 2.0,
                    rotate_deg: [0.0, 90.0, 0.0],
                    translate: [0.1, 0.2, 0.3],
                },
                orient: false,
                weld_tolerance: 1e-6,
            },
            Tank::Cylinder {
                radius: 1.0,
                length: 3.0,
                axis: Axis::Z,
                heads: Heads::Torispherical,
                crown_radius: Some(2.0),
                knuckle_radius: Some(0.2),
                baffles: vec![],
            },
        ] {
            let mut s = Scene::default_scene();
            s.tank = tank;
            s.motion = Default::default();
            s.motion.table = Some(MotionTable {
                path: "motion.csv".into(),
            });
            let text = s.to_toml_string().unwrap();
            assert_eq!(parse(&text).unwrap(), s, "{text}");
        }
    }

    #[test]
    fn resolve_paths_joins_relative_only() {
        let mut s = Scene::default_scene();
        s.tank = Tank::Mesh {
            path: "meshes/t.stl".into(),
            units: Default::default(),
            transform: Default::default(),
            orient: true,
            weld_tolerance: 1e-9,
        };
        s.motion.table = Some(MotionTable {
            path: "/abs/m.csv".into(),
        });
        s.resolve_paths(Path::new("/cases/a"));
        match &s.tank {
            Tank::Mesh { path, .. } => assert_eq!(path, Path::new("/cases/a/meshes/t.stl")),
            _ => unreachable!(),
        }
        assert_eq!(s.motion.table.unwrap().path, Path::new("/abs/m.csv"));
    }

    #[test]
    fn end_time_defaults() {
        let mut s = Scene::default_scene();
        assert_eq!(s.end_time().unwrap(), 1.5);
        s.time.end = None;
        // start 0.5 s + (1 ramp + 20) periods of 1/0.57 s.
        assert!((s.end_time().unwrap() - (0.5 + 21.0 / 0.57)).abs() < 1e-12);
        s.motion = Default::default();
        assert_eq!(s.end_time().unwrap(), 1.0);
    }

    fn table_err(text: &str) -> (usize, String) {
        match parse_table(text, Path::new("m.csv")) {
            Err(SceneError::Table { line, message, .. }) => (line, message),
            other => panic!("expected a table error, got {other:?}"),
        }
    }

    #[test]
    fn motion_table_parses_and_reorders_columns() {
        let text = "# header follows\nt, x, y, z, roll_deg, pitch_deg, yaw_deg\n0, 0, 0, 0, 0, 0, 0\n\n0.5, 0.1, 0.2, 0.3, 1, 2, 3\n";
        let d = parse_table(text, Path::new("m.csv")).unwrap();
        assert_eq!(d.t, vec![0.0, 0.5]);
        assert_eq!(d.x, vec![0.0, 0.1]);
        assert_eq!(d.z, vec![0.0, 0.3]);
        assert_eq!(d.roll_deg, vec![0.0, 1.0]);
        assert_eq!(d.yaw_deg, vec![0.0, 3.0]);
    }

    #[test]
    fn motion_table_errors_carry_line_numbers() {
        let h = "t,roll_deg,pitch_deg,yaw_deg,x,y,z\n";
        assert_eq!(table_err("0,0,0,0,0,0,0\n1,0,0,0,0,0,0\n").0, 1);
        let (line, m) = table_err("t,roll,pitch_deg,yaw_deg,x,y,z\n");
        assert_eq!(line, 1);
        assert!(m.contains("\"roll\""), "{m}");
        let (line, m) = table_err("t,roll_deg,pitch_deg,yaw_deg,x,y\n");
        assert_eq!(line, 1);
        assert!(m.contains("\"z\""), "{m}");
        let (line, m) = table_err(&format!("{h}0,0,0,0,0,0,0\n1,0,0,0,0,0\n"));
        assert_eq!(line, 3);
        assert!(m.contains("found 6"), "{m}");
        let (line, m) = table_err(&format!("{h}0,0,0,0,0,0,0\n1,0,0,abc,0,0,0\n"));
        assert_eq!(line, 3);
        assert!(m.contains("yaw_deg"), "{m}");
        let (line, m) = table_err(&format!("{h}0,0,0,0,0,0,0\n\n0,0,0,0,0,0,0\n"));
        assert_eq!(line, 4);
        assert!(m.contains("increase"), "{m}");
        let (line, _) = table_err(&format!("{h}0,0,0,0,0,0,0\n1,0,0,0,0,NaN,0\n"));
        assert_eq!(line, 3);
        assert_eq!(table_err(&format!("{h}0,0,0,0,0,0,0\n")).0, 0);
        assert_eq!(table_err("# nothing\n").0, 0);
    }

    #[test]
    fn line_column_counts_characters() {
        let t = "ab\nçd = 1\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 3), (2, 1));
        assert_eq!(line_column(t, 5), (2, 2));
    }
}
