//! The scene as seeding takes it: checked with its input paths resolved,
//! gravity along `-z`, and the hashes of the files it reads.

use crate::error::{Result, SeedError};
use crate::tank::{self, TankGeometry};
use crate::vec3::norm;
use slosh_case::Scene;
use std::collections::BTreeMap;
use std::path::Path;

/// The scene with relative input paths resolved the way [`crate::build_tank`]
/// does, for `Scene::validate`.
fn resolved_for_validation(scene: &Scene, scene_dir: &Path) -> Scene {
    let mut s = scene.clone();
    if let slosh_case::scene::Tank::Mesh { path, .. } = &mut s.tank {
        *path = tank::resolve_input(path, scene_dir);
    }
    if let Some(t) = &mut s.motion.table {
        t.path = tank::resolve_input(&t.path, scene_dir);
    }
    s
}

/// A stage of [`crate::seed`]: validate the scene (input paths resolved
/// against `scene_dir`) and refuse gravity that is not along `-z` of the
/// tank frame. Returns `|g|`.
pub(crate) fn check_scene(scene: &Scene, scene_dir: &Path) -> Result<f64> {
    let checked = resolved_for_validation(scene, scene_dir);
    checked.validate()?;
    let g = scene.gravity;
    let gn = norm(g);
    if gn > 0.0 && (g[0].abs() > 1e-12 * gn || g[1].abs() > 1e-12 * gn || g[2] >= 0.0) {
        return Err(SeedError::invalid(
            "gravity",
            format!(
                "{g:?} is not along -z: the tank frame at t = 0 must have gravity along -z \
                 (the fill plane is z = level); rotate the tank instead"
            ),
        ));
    }
    Ok(gn)
}

/// SHA-256 of every input file: the tank's (mesh) and the motion table's,
/// by path as written in the scene.
pub(crate) fn input_hashes(
    scene: &Scene,
    scene_dir: &Path,
    tank: &TankGeometry,
) -> Result<BTreeMap<String, String>> {
    let mut input_hashes = tank.input_hashes.clone();
    if let Some(t) = &scene.motion.table {
        let file = tank::resolve_input(&t.path, scene_dir);
        let hash = slosh_case::fsutil::sha256_file(&file).map_err(|e| {
            SeedError::invalid(
                "motion.table.path",
                format!("cannot hash {}: {e}", file.display()),
            )
        })?;
        input_hashes.insert(t.path.display().to_string(), hash);
    }
    Ok(input_hashes)
}
