//! Every pass of the plan composes (bindings from its plan entry, the
//! switches, the neighbour-loop directives) and validates with naga, for
//! the default physics and with every switch flipped: no device needed.

use slosh_case::Scene;
use slosh_gpu::pipeline::naga_check;
use slosh_gpu::shader::{bindings, compose};
use slosh_solver::Simulation;
use std::path::Path;

fn check(scene: &Scene) {
    let (case, _) = slosh_seed::seed(scene, Path::new(".")).expect("the scene seeds");
    let sim = Simulation::new(&case).unwrap();
    let (p, plan) = (sim.params(), sim.plan());
    let mut passes = vec![
        slosh_gpu::passes::geometry::pass(p),
        slosh_gpu::passes::renorm::pass(p),
        slosh_gpu::passes::gradients::pass(p),
        slosh_gpu::passes::momentum::pass(p).unwrap(),
        slosh_gpu::passes::continuity::pass(p).unwrap(),
        slosh_gpu::passes::integrate::pass(p),
    ];
    if p.shifting {
        passes.push(slosh_gpu::passes::shifting::pass(p));
    }
    for pass in passes {
        let spec = plan.pass(pass.kind).unwrap();
        let b = bindings(&spec.inputs, &spec.outputs);
        let mut defines = pass.defines.clone();
        if b.iter().any(|x| x.name == "cell_start") {
            defines.push("CELLS");
        }
        if b.iter().any(|x| x.name == "element_start") {
            defines.push("ELEMENTS");
        }
        let code = compose(pass.wgsl, pass.file, pass.consts_wgsl, &b, &defines).unwrap();
        naga_check(&code, pass.file).unwrap_or_else(|e| panic!("{}: {e}", pass.file));
        assert!(
            !code.contains("#fluid")
                && !code.contains("#wall")
                && !code.contains("#end_")
                && !code.contains("#entry")
        );
    }
}

#[test]
fn every_pass_composes_and_validates() {
    let mut scene = Scene::default_scene();
    scene.resolution.particles_across_depth = Some(5.0);
    check(&scene);
    scene.physics.shifting = false;
    scene.physics.wall = slosh_case::scene::WallSlip::NoSlip;
    scene.physics.diffusion = slosh_case::scene::Diffusion::Hydrostatic;
    scene.physics.free_surface = slosh_case::scene::Switch::Off;
    scene.physics.penetration_guard = false;
    check(&scene);
    scene.fluid.surface_tension = 0.07;
    scene.physics.free_surface = slosh_case::scene::Switch::On;
    scene.physics.shifting = true;
    scene.physics.diffusion = slosh_case::scene::Diffusion::Simple;
    check(&scene);
}
