//! Scheme parameters resolved from a case: every constant a pass needs.

use crate::types::SolverError;
use slosh_case::scene::{Diffusion, Switch, WallSlip};
use slosh_case::Case;

/// `K = 2 (d + 2)` of the viscous term in 3D.
pub const VISCOUS_K: f64 = 10.0;
/// Mach number of the shifting reference speed, `U_ref = MA_SHIFT c0`.
pub const MA_SHIFT: f64 = 0.1;
/// `R` of the shifting weight `1 + R (W / W(dr))^4` (Sun et al. 2019).
pub const SHIFT_R: f32 = 0.2;
/// Smallest Shepard factor used as a divisor (our choice: corners give 1/8,
/// so the floor only acts on particles that have left the fluid).
pub const GAMMA_FLOOR: f32 = 0.05;

/// Resolved constants of the scheme (tank frame, SI).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Params {
    /// Initial particle spacing (m).
    pub dr: f64,
    /// Smoothing length (m).
    pub h: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Reference density (kg/m^3).
    pub rho0: f64,
    /// Background pressure (Pa).
    pub p0: f64,
    /// Effective dynamic viscosity `max(mu, alpha rho0 h c0 / K)` (Pa s).
    pub mu: f64,
    /// Kinematic viscosity `mu / rho0` (m^2/s).
    pub nu: f64,
    /// δ of the diffusive term.
    pub delta: f64,
    /// Diffusive term variant.
    pub diffusion: Diffusion,
    /// Particle shifting on.
    pub shifting: bool,
    /// Shifting reference speed `U_ref = 0.1 c0` (m/s).
    pub u_ref: f64,
    /// Free-surface detection on.
    pub free_surface: bool,
    /// Surface normals computed (surface tension, shifting or an output).
    pub normals: bool,
    /// Surface tension coefficient (N/m).
    pub sigma: f64,
    /// Wall condition.
    pub wall: WallSlip,
    /// Penetration guard on.
    pub penetration_guard: bool,
    /// Particles keep their positions (an experiment switch).
    pub freeze_positions: bool,
    /// Energy audit on (per-term work in the time series).
    pub energy_audit: bool,
    /// The scene has probes.
    pub probes: bool,
    /// Largest `|rho - rho0| / rho0`.
    pub max_density_deviation: f64,
    /// Smallest time step (s).
    pub min_dt: f64,
    /// Largest number of fluid neighbours.
    pub max_neighbours: usize,
    /// Fewest fluid neighbours a particle has for the density guard to judge
    /// it: an eighth of a full support of the lattice ([`guard_support`]).
    pub guard_support: u32,
    /// Courant number.
    pub cfl: f64,
    /// Fixed time step (s), when set.
    pub fixed_dt: Option<f64>,
    /// Largest time step (s), when set.
    pub max_dt: Option<f64>,
    /// Gravity, world frame (m/s^2).
    pub gravity: [f64; 3],
    /// Pivot of the motion and of the moments (tank frame, m).
    pub pivot: [f64; 3],
    /// Tank bounding box (tank frame, m).
    pub tank_min: [f64; 3],
    /// Tank bounding box (tank frame, m).
    pub tank_max: [f64; 3],
    /// Baffle plates of the tank (analytic tanks; none otherwise).
    pub plates: Vec<crate::plates::Plate>,
}

/// Fewest fluid neighbours for the density guard to judge a particle: an
/// eighth of the neighbours a particle has inside a cubic lattice of
/// spacing `dr` (the lattice points within `2h`, itself left out), the
/// share a particle keeps at a convex corner of the liquid.
///
/// A particle with fewer is spray, and its density is not a compression
/// of the liquid: driven at a wall with no liquid around it, the density
/// equation reduces to `d ln rho / dt = 2 u . E_w` with `E_w` (nearly) the
/// gradient of the kernel mass `Psi` beyond the wall, so its density is
/// `rho0 exp(2 Psi)` of where it is (at most `e rho0` at a flat wall),
/// whatever its speed, and falls back as it leaves the wall. The guard,
/// there to stop a blow-up of the liquid, would stop the run on it
/// (docs/solver.md, the wall bounce and the guard).
pub fn guard_support(h_over_dr: f64) -> u32 {
    lattice_neighbours(2.0 * h_over_dr).div_ceil(8)
}

/// Neighbours of a point of a full cubic lattice within `support_over_dr`
/// spacings (the lattice points closer than that, the point itself left
/// out).
pub fn lattice_neighbours(support_over_dr: f64) -> u32 {
    let q = support_over_dr;
    let m = q.floor() as i64;
    let mut n = 0u32;
    for a in -m..=m {
        for b in -m..=m {
            for c in -m..=m {
                let d2 = (a * a + b * b + c * c) as f64;
                if d2 > 0.0 && d2 < q * q {
                    n += 1;
                }
            }
        }
    }
    n
}

fn positive(name: &str, v: f64) -> Result<f64, SolverError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SolverError::InvalidCase(format!(
            "meta.{name} = {v}: expected a finite positive number"
        )))
    }
}

impl Params {
    /// Resolve the parameters of a case, checking they are usable.
    pub fn from_case(case: &Case) -> Result<Params, SolverError> {
        let m = &case.meta;
        let s = &m.scene;
        let dr = positive("dr", m.dr)?;
        let h = positive("h", m.h)?;
        let c0 = positive("c0", m.c0)?;
        let rho0 = positive("rho0", m.rho0)?;
        let ph = &s.physics;
        if !(ph.alpha.is_finite() && ph.alpha >= 0.0) {
            return Err(SolverError::InvalidCase(format!(
                "scene.physics.alpha = {}: expected a finite number >= 0",
                ph.alpha
            )));
        }
        if !(ph.delta.is_finite() && ph.delta >= 0.0) {
            return Err(SolverError::InvalidCase(format!(
                "scene.physics.delta = {}: expected a finite number >= 0",
                ph.delta
            )));
        }
        let mu_phys = s.fluid.viscosity.max(0.0);
        let mu = mu_phys.max(ph.alpha * rho0 * h * c0 / VISCOUS_K);
        let sigma = s.fluid.surface_tension.max(0.0);
        let wants = |f: &str| s.output.fields.iter().any(|x| x == f);
        let free_surface = match ph.free_surface {
            Switch::On => true,
            Switch::Off => false,
            Switch::Auto => ph.shifting || sigma > 0.0 || wants("free_surface") || wants("normal"),
        };
        let normals = free_surface && (ph.shifting || sigma > 0.0 || wants("normal"));
        if sigma > 0.0 && !free_surface {
            return Err(SolverError::InvalidCase(format!(
                "scene.physics.free_surface = \"off\" with fluid.surface_tension = {sigma}: \
                 surface tension acts on the free surface and needs its detection \
                 (set free_surface to \"auto\" or \"on\", or surface_tension to 0)"
            )));
        }
        let cfl = positive("scene.time.cfl", s.time.cfl)?;
        if let Some(dt) = s.time.fixed_dt {
            positive("scene.time.fixed_dt", dt)?;
        }
        if let Some(dt) = s.time.max_dt {
            positive("scene.time.max_dt", dt)?;
        }
        for k in 0..3 {
            if !(m.tank_min[k].is_finite()
                && m.tank_max[k].is_finite()
                && m.tank_max[k] > m.tank_min[k])
            {
                return Err(SolverError::InvalidCase(format!(
                    "meta.tank_min/tank_max: empty or non-finite box on axis {k}"
                )));
            }
        }
        Ok(Params {
            plates: crate::plates::of_tank(&s.tank),
            dr,
            h,
            c0,
            rho0,
            p0: s.fluid.background_pressure,
            mu,
            nu: mu / rho0,
            delta: ph.delta,
            diffusion: ph.diffusion,
            shifting: ph.shifting,
            u_ref: MA_SHIFT * c0,
            free_surface,
            normals,
            sigma,
            wall: ph.wall,
            penetration_guard: ph.penetration_guard,
            freeze_positions: ph.freeze_positions,
            energy_audit: s.output.energy_audit,
            probes: !s.probes.is_empty(),
            max_density_deviation: positive(
                "scene.guards.max_density_deviation",
                s.guards.max_density_deviation,
            )?,
            min_dt: s.guards.min_dt.max(0.0),
            max_neighbours: s.guards.max_neighbours,
            guard_support: guard_support(h / dr),
            cfl,
            fixed_dt: s.time.fixed_dt,
            max_dt: s.time.max_dt,
            gravity: s.gravity,
            pivot: s.motion.pivot,
            tank_min: m.tank_min,
            tank_max: m.tank_max,
        })
    }
}
