//! Diffusive term on the hydrostatic state: with the fluid at rest in its
//! seeded hydrostatic equilibrium the velocity divergence is zero, so the
//! density rate is the diffusive term alone. The hydrostatic form subtracts
//! exactly the pair's hydrostatic density difference and must vanish there,
//! under upright and under tilted frame gravity; the simple form diffuses
//! the hydrostatic gradient and must not (it sets the scale of the check).

mod common;
use common::*;
use slosh_solver::{FrameState, Simulation};

/// Largest `|drho/dt|` of the seeded box at rest, in units of
/// `delta rho0 g / c0` (the simple form's rate where the surface or the
/// bottom truncates a linear density profile, up to a factor of order 1).
fn largest_rate(diffusion: &str, theta_deg: f64) -> f64 {
    let theta = theta_deg.to_radians();
    let mut spec = BoxSpec::new([0.2, 0.05, 0.15], 0.0125, 0.075);
    spec.g_frame = tilted_gravity(theta, 9.81);
    spec.extra_toml = format!("[physics]\ndiffusion = \"{diffusion}\"\nshifting = false");
    let case = box_case(&spec);
    let mut sim = Simulation::new(&case).unwrap();
    let p = sim.params().clone();
    let frame = if theta_deg == 0.0 {
        FrameState::at_rest(0.0)
    } else {
        tilted_frame(theta)(0.0)
    };
    let rate = sim.density_rate(&frame).unwrap();
    let scale = p.delta * p.rho0 * 9.81 / p.c0;
    rate.iter().map(|r| (*r as f64).abs()).fold(0.0, f64::max) / scale
}

#[test]
fn hydrostatic_diffusion_vanishes_on_the_hydrostatic_state() {
    for theta in [0.0, 5.0] {
        let simple = largest_rate("simple", theta);
        let full = largest_rate("full", theta);
        let hydro = largest_rate("hydrostatic", theta);
        eprintln!(
            "tilt {theta} deg: largest |drho/dt| / (delta rho0 g / c0): simple {simple:.3e}, full {full:.3e}, hydrostatic {hydro:.3e}"
        );
        // f32 densities stored as rho - rho0 (about 1e-3 rho0 here) leave a
        // relative rounding near 1e-7 per pair; 1e-3 of the simple form's
        // rate is far above that and far below any real diffusion.
        assert!(
            simple > 0.1,
            "simple form rate {simple}: the check has no scale"
        );
        assert!(hydro < 1e-3 * simple, "hydrostatic form rate {hydro}");
    }
}
