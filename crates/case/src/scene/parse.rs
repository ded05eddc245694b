//! Reading and writing scene TOML.
//!
//! [`Scene::from_toml_str`] is strict: an unknown key, a wrong type or a
//! missing required field is an error naming the file, line and column.
//! [`Scene::validate`] then checks the values that can be checked without
//! building the geometry (ranges, exclusive options, files that must exist).

use super::error::read_text;
use super::{Resolution, Scene, SceneError, Tank};
use std::path::{Path, PathBuf};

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
        let text = read_text(path)?;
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Axis, Baffle, Heads, MotionTable, Obstacle, Translation};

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

    #[test]
    fn an_empty_table_is_an_absent_table() {
        let empty = "[resolution]\n[fluid]\n[physics]\n[motion]\n[output]\n[time]\n[guards]\n";
        assert_eq!(
            parse(&format!("{MINIMAL}{empty}")).unwrap(),
            parse(MINIMAL).unwrap()
        );
        let mesh = "[tank]\nshape = \"mesh\"\npath = \"t.stl\"\n[fill]\nlevel = 0\n";
        let s = parse(mesh).unwrap();
        let t = parse(&mesh.replace("t.stl\"", "t.stl\"\ntransform = {}")).unwrap();
        assert_eq!(s, t);
        // A key left out of a written table takes the section's default.
        let s = parse(&format!("{MINIMAL}[fluid]\nrho0 = 800\n")).unwrap();
        assert_eq!(
            s.fluid,
            crate::scene::Fluid {
                rho0: 800.0,
                ..Default::default()
            }
        );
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
    fn line_column_counts_characters() {
        let t = "ab\nçd = 1\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 3), (2, 1));
        assert_eq!(line_column(t, 5), (2, 2));
    }
}
