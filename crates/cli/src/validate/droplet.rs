//! The zero-gravity droplet: a block of liquid with surface tension and
//! no gravity, inside a box tank four times its size, relaxes towards a
//! sphere. Two figures are measured from its snapshots:
//!
//! - the Laplace pressure jump: the mean pressure of the particles within
//!   `R / 2` of the centre of mass, averaged over the second half of the
//!   run, against `2 sigma / R` (R the radius of the sphere of the liquid's
//!   volume, `sum m / rho0`);
//! - the Rayleigh frequency of the `l = 2` oscillation of a slightly
//!   elongated block: the quadrupole moment `Q = sum m (x^2 - (y^2 + z^2) /
//!   2)` about the centre of mass (at linear order it sees the `l = 2`
//!   part of the shape only), its period from the mean spacing of its
//!   zero crossings, against `omega^2 = 8 sigma / (rho0 R^3)`.

use super::cases::{Bounds, Expect, StressCase};
use anyhow::{bail, Context, Result};
use std::f64::consts::PI;
use std::path::Path;

/// Water's surface tension (N/m) and density (kg/m^3).
const SIGMA: f64 = 0.0728;
const RHO0: f64 = 1000.0;
/// Target radius of the droplet (m).
const R: f64 = 0.01;

/// A figure measured from a case's snapshots, checked against theory.
#[derive(Debug, Clone, Copy)]
pub enum Figure {
    /// Mean interior pressure from time `from` on, against `2 sigma / R`,
    /// within the relative tolerance `tol`.
    LaplaceJump {
        /// Start of the averaging window (s).
        from: f64,
        /// Relative tolerance.
        tol: f64,
    },
    /// Frequency of the quadrupole's oscillation against Rayleigh's
    /// `l = 2` frequency, within the relative tolerance `tol`.
    Rayleigh {
        /// Relative tolerance.
        tol: f64,
    },
}

impl Figure {
    /// The expectation in words (no commas).
    pub fn describe(&self) -> String {
        match self {
            Figure::LaplaceJump { tol, .. } => {
                format!("p_in = 2 sigma/R within {:.0} %", 100.0 * tol)
            }
            Figure::Rayleigh { tol } => {
                format!("omega^2 = 8 sigma/(rho0 R^3) within {:.0} %", 100.0 * tol)
            }
        }
    }
}

/// What a figure came out as.
#[derive(Debug, Clone)]
pub struct Measured {
    /// The measured value (Pa, or rad/s).
    pub value: f64,
    /// The theory's value.
    pub theory: f64,
    /// `value / theory - 1`.
    pub error: f64,
    /// Whether within the tolerance.
    pub pass: bool,
    /// The figure in words, for the table.
    pub text: String,
}

/// The side of the cube of a sphere's volume, `R (4 pi / 3)^(1/3)`.
fn cube_side() -> f64 {
    R * (4.0 * PI / 3.0).powf(1.0 / 3.0)
}

/// The droplet scene: a block of `size` (m) centred in a box four cube
/// sides wide, no gravity, water's surface tension, `dr` the cube's side
/// over `across` (10 across: R / dr = 6.2; 16: 9.9).
fn droplet_scene(
    name: &str,
    size: [f64; 3],
    across: f64,
    fluid: &str,
    end: f64,
    snap: f64,
) -> String {
    let l = cube_side();
    let dr = l / across;
    let tank = 4.0 * l;
    let h = size.map(|s| s / 2.0);
    format!(
        "name = \"{name}\"\ngravity = [0.0, 0.0, 0.0]\n[tank]\nshape = \"box\"\n\
         size = [{tank}, {tank}, {tank}]\n[fill]\nregion_min = [{}, {}, {}]\n\
         region_max = [{}, {}, {}]\n[resolution]\ndr = {dr}\n[fluid]\nrho0 = {RHO0}\n\
         surface_tension = {SIGMA}\n{fluid}\n[time]\nend = {end}\n[output]\n\
         timeseries_interval = 0.002\nsnapshot_interval = {snap}\n\
         fields = [\"velocity\", \"pressure\", \"density\"]\n",
        -h[0], -h[1], -h[2], h[0], h[1], h[2]
    )
}

/// Bounds of a droplet: its kinetic energy cannot exceed the surface
/// energy the block has above the sphere's (24 % of `4 pi R^2 sigma` for
/// the cube, 25 % for the elongated block); no wall is near it.
fn droplet_bounds(dt_floor: f64) -> Expect {
    Expect::Holds(Bounds {
        ekin_max: 0.25,
        dt_floor,
        bounce_max: 1e-4,
    })
}

/// The cube relaxing, its pressure jump: c0 = 2 m/s (Mach 0.04 at the
/// capillary speed sqrt(sigma / (rho0 R)) = 0.085 m/s; 2 sigma / R =
/// 14.6 Pa is a density change of 0.4 %), mu = 0.05 Pa s damps the
/// oscillation in `R^2 / (5 nu)` = 0.4 s (the interior pressure is steady
/// from 0.12 s on); averaged over 0.2 to 0.4 s. CFL step 4.0e-4 s.
pub fn pressure_jump_case() -> StressCase {
    let l = cube_side();
    StressCase {
        name: "droplet_pressure_jump",
        what: "zero gravity: a cube of water (R = 10 mm, R / dr = 6.2) with surface tension \
               relaxes towards a sphere; its interior pressure against Laplace's 2 sigma / R",
        fast: true,
        scene: droplet_scene(
            "droplet_pressure_jump",
            [l, l, l],
            10.0,
            "viscosity = 0.05\nsound_speed = 2.0",
            0.4,
            0.02,
        ),
        files: vec![],
        expect: droplet_bounds(1e-4),
        figure: Some(Figure::LaplaceJump {
            from: 0.2,
            tol: 0.1,
        }),
        wall_limit_s: 120.0,
    }
}

/// A block elongated by 20 % along x (same volume), water's viscosity,
/// c0 = 3 m/s (the acoustic frequency c0 / R = 300 rad/s, 12 times the
/// Rayleigh frequency 24 rad/s, period 0.26 s); three periods sampled every
/// 4 ms, at R / dr = 9.9 (4,096 particles; at 6.2 the support's radius is
/// two thirds of R and the frequency 8 % low, docs/stability.md).
pub fn rayleigh_case() -> StressCase {
    let l = cube_side();
    let e: f64 = 1.2;
    StressCase {
        name: "droplet_rayleigh",
        what: "zero gravity: a block of water (R = 10 mm, R / dr = 9.9) elongated by 20 % \
               oscillates about the sphere; the frequency of its quadrupole against Rayleigh's \
               l = 2 mode",
        fast: false,
        scene: droplet_scene(
            "droplet_rayleigh",
            [l * e, l / e.sqrt(), l / e.sqrt()],
            16.0,
            "viscosity = 1.0e-3\nsound_speed = 3.0",
            0.8,
            0.004,
        ),
        files: vec![],
        expect: droplet_bounds(1e-4),
        figure: Some(Figure::Rayleigh { tol: 0.05 }),
        // 290 s alone on 2 cores, 545 s beside a build: room for a
        // loaded machine, still a bound on a hang.
        wall_limit_s: 1200.0,
    }
}

/// The snapshots of a run folder: (time, file) from `snapshots.pvd`.
pub(super) fn snapshot_list(dir: &Path) -> Result<Vec<(f64, std::path::PathBuf)>> {
    let pvd = dir.join("snapshots.pvd");
    let text = std::fs::read_to_string(&pvd).with_context(|| pvd.display().to_string())?;
    let mut out = Vec::new();
    for line in text.lines().filter(|l| l.contains("<DataSet")) {
        let attr = |name: &str| -> Option<&str> {
            let key = format!("{name}=\"");
            let i = line.find(&key)? + key.len();
            let j = line[i..].find('"')?;
            Some(&line[i..i + j])
        };
        let (Some(t), Some(f)) = (attr("timestep"), attr("file")) else {
            bail!("{}: a DataSet without timestep or file", pvd.display());
        };
        out.push((t.parse::<f64>()?, dir.join(f)));
    }
    Ok(out)
}

/// Per snapshot: time, mean pressure of the particles within `R / 2` of
/// the centre, quadrupole moment (kg m^2). The radius is that of the
/// sphere of volume `sum m / rho0` with unit particle masses replaced by
/// equal ones (all particles carry the same mass after relaxation).
fn series(dir: &Path, radius: f64) -> Result<Vec<[f64; 3]>> {
    let mut out = Vec::new();
    for (t, f) in snapshot_list(dir)? {
        let d = slosh_case::vtu::read_points_vtu(&f)?;
        let p = d
            .scalars
            .iter()
            .find(|(n, _)| n == "pressure")
            .map(|(_, v)| v)
            .context("snapshots without pressure")?;
        let n = d.points.len() as f64;
        let mut c = [0.0; 3];
        for x in &d.points {
            for k in 0..3 {
                c[k] += x[k] as f64 / n;
            }
        }
        let (mut sum, mut count, mut q) = (0.0, 0usize, 0.0);
        for (x, &pi) in d.points.iter().zip(p) {
            let r = [0, 1, 2].map(|k| x[k] as f64 - c[k]);
            if (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt() < radius / 2.0 {
                sum += pi as f64;
                count += 1;
            }
            q += r[0] * r[0] - 0.5 * (r[1] * r[1] + r[2] * r[2]);
        }
        out.push([t, sum / count.max(1) as f64, q]);
    }
    Ok(out)
}

/// Measure `fig` on the run in `dir` whose liquid has volume `volume`
/// (m^3); also writes `droplet.csv` (t, p_interior, quadrupole).
pub fn measure(fig: Figure, dir: &Path, volume: f64) -> Result<Measured> {
    let radius = (3.0 * volume / (4.0 * PI)).powf(1.0 / 3.0);
    let s = series(dir, radius)?;
    let mut csv = String::from("t,p_interior,quadrupole\n");
    for r in &s {
        csv.push_str(&format!("{},{},{}\n", r[0], r[1], r[2]));
    }
    slosh_case::fsutil::write_atomic(&dir.join("droplet.csv"), csv.as_bytes())?;
    Ok(match fig {
        Figure::LaplaceJump { from, tol } => {
            let w: Vec<f64> = s.iter().filter(|r| r[0] >= from).map(|r| r[1]).collect();
            let value = w.iter().sum::<f64>() / w.len().max(1) as f64;
            let theory = 2.0 * SIGMA / radius;
            let error = value / theory - 1.0;
            Measured {
                value,
                theory,
                error,
                pass: error.abs() <= tol && !w.is_empty(),
                text: format!(
                    "p_in {value:.2} Pa vs 2 sigma/R {theory:.2} Pa (R {:.2} mm): {:+.1} %",
                    1e3 * radius,
                    100.0 * error
                ),
            }
        }
        Figure::Rayleigh { tol } => {
            let omega = crossing_frequency(&s);
            let theory = (8.0 * SIGMA / (RHO0 * radius.powi(3))).sqrt();
            let error = omega / theory - 1.0;
            Measured {
                value: omega,
                theory,
                error,
                pass: error.abs() <= tol,
                text: format!(
                    "omega {omega:.2} rad/s vs Rayleigh {theory:.2} rad/s (R {:.2} mm): {:+.1} %",
                    1e3 * radius,
                    100.0 * error
                ),
            }
        }
    })
}

/// Angular frequency of the quadrupole's oscillation: `pi` over the mean
/// spacing of its zero crossings about its mean (the crossings found by
/// linear interpolation); NaN with fewer than three crossings.
fn crossing_frequency(s: &[[f64; 3]]) -> f64 {
    let mean = s.iter().map(|r| r[2]).sum::<f64>() / s.len().max(1) as f64;
    let mut crossings = Vec::new();
    for w in s.windows(2) {
        let (a, b) = (w[0][2] - mean, w[1][2] - mean);
        if a != 0.0 && a.signum() != b.signum() {
            crossings.push(w[0][0] + (w[1][0] - w[0][0]) * a / (a - b));
        }
    }
    if crossings.len() < 3 {
        return f64::NAN;
    }
    let span = crossings[crossings.len() - 1] - crossings[0];
    PI * (crossings.len() - 1) as f64 / span
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossings_give_the_frequency_of_a_sampled_damped_cosine() {
        let omega = 24.0;
        let s: Vec<[f64; 3]> = (0..200)
            .map(|i| {
                let t = i as f64 * 0.004;
                [t, 0.0, 3.0 + (-0.3 * t).exp() * (omega * t).cos()]
            })
            .collect();
        // The mean of a decaying signal over a non-whole number of periods
        // is off zero by ~1 % of the amplitude: crossings shift by ~1e-3 s.
        let w = crossing_frequency(&s);
        assert!((w / omega - 1.0).abs() < 0.01, "{w}");
    }

    #[test]
    fn the_cube_and_its_sphere_have_the_same_volume() {
        let l = cube_side();
        assert!((l.powi(3) - 4.0 / 3.0 * PI * R.powi(3)).abs() < 1e-15);
    }
}
