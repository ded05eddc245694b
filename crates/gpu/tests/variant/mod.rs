//! The second case of the momentum and continuity parity tests: the seeded
//! cylinder with no-slip walls, surface tension and the hydrostatic δ
//! term, so that every switch of the two shaders is on.

use slosh_case::scene::{Diffusion, WallSlip};
use slosh_case::{Case, Scene};
use std::path::Path;

pub fn seeded_variant() -> Case {
    let mut scene = Scene::default_scene();
    scene.physics.wall = WallSlip::NoSlip;
    scene.fluid.surface_tension = 0.07;
    scene.physics.diffusion = Diffusion::Hydrostatic;
    slosh_seed::seed(&scene, Path::new("."))
        .expect("the variant scene seeds")
        .0
}
