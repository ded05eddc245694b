//! `[fluid]`: liquid properties.

use serde::{Deserialize, Serialize};

/// Liquid properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Fluid {
    /// Reference density (kg/m^3).
    pub rho0: f64,
    /// Dynamic viscosity (Pa s).
    pub viscosity: f64,
    /// Surface tension coefficient (N/m); 0 switches the term off.
    pub surface_tension: f64,
    /// Sound speed (m/s); default `10 max(u_max, sqrt(|g| H))`.
    pub sound_speed: Option<f64>,
    /// Expected maximum flow speed (m/s), used for the default sound speed.
    pub u_max: Option<f64>,
    /// Background pressure `p0` of the equation of state (Pa).
    pub background_pressure: f64,
}

impl Default for Fluid {
    fn default() -> Self {
        Fluid {
            rho0: 1000.0,
            viscosity: 1.0e-3,
            surface_tension: 0.0,
            sound_speed: None,
            u_max: None,
            background_pressure: 0.0,
        }
    }
}
