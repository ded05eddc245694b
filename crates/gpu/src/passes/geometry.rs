//! Geometry pass on the device (`geometry.wgsl`), the twin of
//! `slosh_solver::passes::geometry`: the wall sums of each particle (wall
//! gradient, wall image, with shifting its wall completion, with
//! free-surface detection the Shepard factor and the wall moment).
//!
//! The one difference from the CPU pass is the precision of the Shepard
//! term: the CPU computes it (and sums it into `gamma` and the image's
//! wetted volume) in f64, the device in f32, the generic f32 form of
//! `slosh_solver::walls::shepard_term_fast`. Everything that does not use
//! the Shepard term is the CPU's f32 arithmetic in the CPU's order.

use super::Pass;
use slosh_solver::kernel::Kernel;
use slosh_solver::params::Params;
use slosh_solver::passes::geometry::Consts;

/// The WGSL module.
pub const WGSL: &str = include_str!("geometry.wgsl");

/// The pass's source and constants for these parameters.
pub fn pass(p: &Params) -> Pass {
    let c = Consts::new(p, &Kernel::new(p.h));
    let mut defines = Vec::new();
    if c.shifting != 0 {
        defines.push("SHIFTING");
    }
    if c.free_surface != 0 {
        defines.push("FREE_SURFACE");
    }
    Pass {
        kind: slosh_solver::plan::PassKind::Geometry,
        wgsl: WGSL,
        file: "passes/geometry.wgsl",
        consts_wgsl: "struct Consts { inv_w_dr: f32, shifting: u32, free_surface: u32, pad: u32 }",
        consts: bytemuck::bytes_of(&c).to_vec(),
        defines,
    }
}

#[cfg(test)]
mod tests {
    use super::WGSL;

    /// The value of `const NAME: f32 = VALUE;` in the module.
    fn wgsl_const(name: &str) -> f64 {
        let key = format!("const {name}: f32 = ");
        let line = WGSL
            .lines()
            .find_map(|l| l.trim().strip_prefix(key.as_str()))
            .unwrap_or_else(|| panic!("geometry.wgsl declares no {name}"));
        line.trim_end_matches(';').trim().parse().unwrap()
    }

    #[test]
    fn constants_are_the_solvers() {
        use slosh_solver::params::{GAMMA_FLOOR, SHIFT_R};
        assert_eq!(wgsl_const("SHIFT_R") as f32, SHIFT_R);
        assert_eq!(wgsl_const("GAMMA_FLOOR") as f32, GAMMA_FLOOR);
        assert_eq!(
            wgsl_const("POINT_ELEMENT_SIDES"),
            slosh_solver::walls::POINT_ELEMENT_SIDES
        );
    }
}
