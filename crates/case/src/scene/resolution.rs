//! `[resolution]`: particle spacing and the sizes that follow from it.

use serde::{Deserialize, Serialize};

/// Particle spacing: exactly one of `dr` and `particles_across_depth`.
///
/// The two spacing rules take no value from [`Resolution::default`] when
/// the table is written: a table that gives `dr` has no
/// `particles_across_depth`. A table that gives neither keeps the default
/// rule, as an absent table does (see
/// [`Scene::from_toml_str`](super::Scene::from_toml_str)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Resolution {
    /// Initial particle spacing (m).
    #[serde(default)]
    pub dr: Option<f64>,
    /// Number of particles `n` on the vertical lattice line through the
    /// tank's centre (depth measured vertically from the lowest wall point
    /// below the centre to the fill level): `dr = depth / n` over a flat
    /// bottom, `depth / (n + 1/2)` where only that keeps `n` on the centre
    /// line (curved bottoms); see docs/scene.md.
    #[serde(default)]
    pub particles_across_depth: Option<f64>,
    /// Smoothing length over spacing, `h / dr`.
    pub h_over_dr: f64,
    /// Largest boundary-element edge, as a multiple of `dr`.
    pub element_size: f64,
    /// Refuse cases whose estimated memory exceeds this many MiB.
    pub memory_budget_mib: f64,
    /// Relax the lattice particles into the liquid region before the
    /// hydrostatic state is set (equal particle volumes).
    pub relax: bool,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution {
            dr: None,
            particles_across_depth: Some(15.0),
            h_over_dr: 2.0,
            element_size: 1.0,
            memory_budget_mib: 8192.0,
            relax: true,
        }
    }
}
