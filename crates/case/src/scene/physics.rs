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

/// Form of the pressure gradient in the momentum equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureGradient {
    /// Symmetric form `(p_i + p_j)`, `(p_i + p_b)`, except that away from
    /// the free surface (not on it, not within `2h` of it) its regularising
    /// part `2 p_i E_i` loses its component along the local wall normal
    /// `sum_b W n_b s_b`, where `E_i` is the wall-truncation error of the
    /// lattice rather than disorder. Needs free-surface detection (without
    /// it, the symmetric form).
    #[default]
    WallTangential,
    /// Difference form `(p_j - p_i)`, `(p_b - p_i)` in the bulk and next to
    /// walls, where it is exact for a uniform pressure; the symmetric form on
    /// the free surface and within `2h` of it. Needs free-surface detection
    /// (without it, the symmetric form).
    Hybrid,
    /// Symmetric form `(p_i + p_j)`, `(p_i + p_b)` everywhere.
    Symmetric,
}

/// Whether free-surface detection runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Switch {
    /// On when something needs it (shifting, surface tension, the
    /// wall-tangential or hybrid pressure gradient, an output).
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
    /// Form of the pressure gradient.
    pub pressure_gradient: PressureGradient,
    /// Wall condition.
    pub wall: WallSlip,
    /// Remove the approaching normal velocity of particles about to cross a wall.
    pub penetration_guard: bool,
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            diffusion: Diffusion::default(),
            delta: 0.1,
            alpha: 0.01,
            shifting: true,
            free_surface: Switch::default(),
            pressure_gradient: PressureGradient::default(),
            wall: WallSlip::default(),
            penetration_guard: true,
        }
    }
}
