//! `[physics]`: switches and constants of the SPH scheme.

use serde::{Deserialize, Serialize};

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

/// Whether free-surface detection runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Switch {
    /// On when something needs it (shifting, surface tension, an output).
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
    /// Wall condition.
    pub wall: WallSlip,
    /// Wall bounce: reflect the normal velocity of a particle whose step
    /// would take it across a wall element.
    pub penetration_guard: bool,
    /// Experiment switch: particles keep their positions (velocities and
    /// densities still evolve), for studying the scheme's acoustics on a
    /// fixed particle arrangement.
    pub freeze_positions: bool,
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            diffusion: Diffusion::default(),
            delta: 0.1,
            alpha: 0.01,
            shifting: true,
            free_surface: Switch::default(),
            wall: WallSlip::default(),
            penetration_guard: true,
            freeze_positions: false,
        }
    }
}
