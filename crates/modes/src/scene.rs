//! A scene's tank, fill and forcing as the modes computation takes them.

use crate::error::{ModesError, Result};
use crate::{compute, Liquid, Modes, Options, Plate};
use serde::Serialize;
use slosh_case::Scene;
use slosh_geom::{CylinderAxis, Sdf, Shape};
use slosh_seed::FluidSdf;
use std::path::Path;

/// A periodic forcing of the scene and how close it is to the first mode.
#[derive(Debug, Clone, Serialize)]
pub struct Forcing {
    /// `motion.rotation` or `motion.translation`.
    pub motion: String,
    /// Its frequency (Hz).
    pub frequency_hz: f64,
    /// Its frequency over the first mode's.
    pub ratio_to_first_mode: f64,
}

/// The modes of a scene.
#[derive(Debug, Clone)]
pub struct SceneModes {
    /// The modes.
    pub modes: Modes,
    /// Free-surface level at rest (m).
    pub level: f64,
    /// Exact liquid volume (m^3).
    pub volume: f64,
    /// `|g|` (m/s^2).
    pub gravity: f64,
    /// The scene's periodic forcings.
    pub forcing: Vec<Forcing>,
}

/// The scene's periodic motions (`rotation`, `translation`) as forcings
/// against the first mode frequency `f1` (Hz).
pub fn forcings(scene: &Scene, f1: f64) -> Vec<Forcing> {
    let mut out = Vec::new();
    if let Some(r) = &scene.motion.rotation {
        out.push(("motion.rotation", r.frequency));
    }
    if let Some(t) = &scene.motion.translation {
        out.push(("motion.translation", t.frequency));
    }
    out.into_iter()
        .filter(|(_, f)| *f > 0.0)
        .map(|(m, f)| Forcing {
            motion: m.into(),
            frequency_hz: f,
            ratio_to_first_mode: f / f1,
        })
        .collect()
}

/// The sloshing modes of `scene` at rest (relative paths from
/// `scene_dir`): the seeder's tank, obstacles and fill level
/// ([`slosh_seed::rest_liquid`]).
pub fn scene_modes(scene: &Scene, scene_dir: &Path, opts: &Options) -> Result<SceneModes> {
    let rest = slosh_seed::rest_liquid(scene, scene_dir)?;
    let bbox = rest.tank.bbox;
    let scale = bbox.size().iter().fold(0.0f64, |a, &b| a.max(b));
    if rest.level >= bbox.max[2] - 1e-9 * scale {
        return Err(ModesError::invalid(
            "fill",
            "the liquid fills the tank to its top: there is no free surface to slosh",
        ));
    }
    // The walls without the plates (they are split dofs, not distance).
    let analytic = rest.tank.analytic();
    let walls: &dyn Sdf = match analytic {
        Some(t) => &t.shape,
        None => rest.tank.sdf(),
    };
    let fluid = FluidSdf {
        tank: walls,
        obstacles: &rest.obstacles,
    };
    let mut plates = Vec::new();
    if let Some(t) = analytic {
        let axis = match t.shape {
            Shape::Cylinder {
                axis: CylinderAxis::Z,
                ..
            } => 2,
            _ => 0,
        };
        for (k, b) in t.baffles.iter().enumerate() {
            if axis == 2 && b.position >= rest.level {
                continue;
            }
            plates.push(Plate {
                axis,
                position: b.position,
                solid: Box::new(move |p| t.distance_to_baffle(k, p) <= 1e-12 * scale),
            });
        }
    }
    let axis = match analytic.map(|t| &t.shape) {
        Some(Shape::Cylinder {
            axis: CylinderAxis::X,
            ..
        }) => Some(0),
        _ => None,
    };
    let liquid = Liquid {
        sdf: &fluid,
        bbox,
        level: rest.level,
        plates,
        axis,
    };
    let modes = compute(&liquid, rest.gravity, opts)?;
    let f1 = modes.modes[0].frequency_hz;
    Ok(SceneModes {
        forcing: forcings(scene, f1),
        modes,
        level: rest.level,
        volume: rest.volume,
        gravity: rest.gravity,
    })
}

/// The first mode, cheaply: for the run report.
#[derive(Debug, Clone, Serialize)]
pub struct FirstMode {
    /// Frequency (Hz).
    pub frequency_hz: f64,
    /// Its label (`longitudinal 1`, ...).
    pub label: String,
    /// Cells across the depth it was computed with.
    pub cells_across_depth: usize,
    /// The scene's forcings against it.
    pub forcing: Vec<Forcing>,
    /// The lowest mode that sways the liquid along `x` and the one along
    /// `y` ([`sways_along`]), among the [`QUICK_MODES`] lowest: what a
    /// horizontal force on the tank rings at once the motion stops.
    pub along: Vec<AxisMode>,
}

/// The lowest mode swaying the liquid along a horizontal axis.
#[derive(Debug, Clone, Serialize)]
pub struct AxisMode {
    /// 0: `x`, 1: `y` (tank frame).
    pub axis: usize,
    /// Frequency (Hz).
    pub frequency_hz: f64,
    /// Its label (`longitudinal 1`, `azimuthal 1`, ...).
    pub label: String,
}

/// Whether a mode sways the liquid along `axis` (0: `x`, 1: `y`): one
/// half-wave along it and none across (a rectangular outline's `(1, 0)`
/// or `(0, 1)`), or a round outline's `azimuthal 1`, which does either.
/// Those are the modes whose free surface has a first moment along the
/// axis, so the horizontal force on the tank follows them.
pub fn sways_along(label: &crate::Label, axis: usize) -> bool {
    match label.kind.as_str() {
        "azimuthal" => label.m == 1,
        "axisymmetric" => false,
        _ => (label.m, label.n) == if axis == 0 { (1, 0) } else { (0, 1) },
    }
}

/// Modes [`first_mode`] computes: enough to hold the lowest swaying mode
/// of each horizontal axis in the tanks of docs/modes.md (the seed tank's
/// transverse 1 is its third).
pub const QUICK_MODES: usize = 6;

/// Cells across the depth of [`first_mode`]: the seed tank's first mode
/// is then within 1 % of the fine-grid value (docs/modes.md).
pub const QUICK_CELLS_ACROSS_DEPTH: usize = 8;

/// The scene's first sloshing mode on a coarse grid
/// ([`QUICK_CELLS_ACROSS_DEPTH`], cut cells split twice), and the lowest
/// swaying mode of each horizontal axis among the [`QUICK_MODES`] lowest.
pub fn first_mode(scene: &Scene, scene_dir: &Path) -> Result<FirstMode> {
    let opts = Options {
        cells_across_depth: QUICK_CELLS_ACROSS_DEPTH,
        modes: QUICK_MODES,
        refine: 2,
        ..Options::default()
    };
    let m = scene_modes(scene, scene_dir, &opts)?;
    let first = &m.modes.modes[0];
    let along = (0..2)
        .filter_map(|axis| {
            let md = m
                .modes
                .modes
                .iter()
                .find(|md| sways_along(&md.label, axis))?;
            Some(AxisMode {
                axis,
                frequency_hz: md.frequency_hz,
                label: md.label.text.clone(),
            })
        })
        .collect();
    Ok(FirstMode {
        frequency_hz: first.frequency_hz,
        label: first.label.text.clone(),
        cells_across_depth: opts.cells_across_depth,
        forcing: m.forcing,
        along,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn label(kind: &str, m: u32, n: u32) -> crate::Label {
        crate::Label {
            kind: kind.into(),
            m,
            n,
            fit: 1.0,
            text: String::new(),
        }
    }

    #[test]
    fn a_mode_sways_along_an_axis_with_one_half_wave_along_it_only() {
        assert!(sways_along(&label("longitudinal", 1, 0), 0));
        assert!(!sways_along(&label("longitudinal", 1, 0), 1));
        assert!(sways_along(&label("transverse", 0, 1), 1));
        // Along a tank whose axis is y the same pattern is named
        // longitudinal: the half-waves decide, not the name.
        assert!(sways_along(&label("longitudinal", 0, 1), 1));
        assert!(!sways_along(&label("longitudinal", 2, 0), 0));
        assert!(!sways_along(&label("mixed", 1, 1), 0));
        assert!(
            sways_along(&label("azimuthal", 1, 0), 0) && sways_along(&label("azimuthal", 1, 0), 1)
        );
        assert!(!sways_along(&label("azimuthal", 2, 0), 0));
        assert!(!sways_along(&label("axisymmetric", 0, 0), 1));
    }
}
