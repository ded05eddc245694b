//! Checks of a scene that need no geometry: ranges, exclusive options,
//! files that must exist, and an analytic tank's fill and obstacles
//! against its bounding box.

use super::{
    Baffle, Fill, Fluid, Heads, MotionTable, Obstacle, Output, Physics, Resolution, Rotation,
    Scene, SceneError, Tank, Time, Translation, SNAPSHOT_FIELDS,
};

fn invalid(field: impl Into<String>, message: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        field: field.into(),
        message: message.into(),
    }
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

impl Scene {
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
        crate::probes::check(&self.probes).map_err(|(f, m)| invalid(f, m))?;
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
                let (crown, knuckle) =
                    super::tank::torispherical_radii(*radius, *crown_radius, *knuckle_radius);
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
