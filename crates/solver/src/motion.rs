//! Prescribed tank motion: the scene's `[motion]` turned into the frame
//! kinematics ([`FrameState`]) the physics needs at any time.
//!
//! Three laws, as in the scene schema:
//!
//! - **Rotation** `theta(t) = A ramp(s) sin(2 pi f (t - t0) + phase)` for
//!   `t > t0` (0 before) about a fixed axis `n` through the pivot. The ramp
//!   is the quintic smoothstep `ramp(s) = 10 s^3 - 15 s^4 + 6 s^5` of
//!   `s = (t - t0) / (N T)` (`N` = `ramp_periods`, `T = 1 / f`), clamped to 1
//!   for `s >= 1`; it has zero first and second derivatives at both ends, so
//!   `theta`, `theta'` and `theta''` are continuous (C2). With `N = 0` there
//!   is no ramp. `theta'` and `theta''` are computed analytically with the
//!   product rule. The axis is fixed in both frames (`R n = n`), so
//!   `omega = theta' n` and `alpha = theta'' n` in either frame's components.
//! - **Translation** of the pivot, per world axis, with the same form and
//!   ramp; its acceleration is reported in tank-frame components (`R^T a`).
//!   A rotation and a translation may be combined.
//! - **Table**: a CSV file with a header and columns
//!   `t, roll_deg, pitch_deg, yaw_deg, x, y, z`, `R = Rz(yaw) Ry(pitch)
//!   Rx(roll)`, each column interpolated with a natural cubic spline. The
//!   angular velocity is the axial vector of `R^T dR/dt` and the angular
//!   acceleration that of the skew part of `R^T d2R/dt2` (both tank-frame
//!   components), from the spline's analytic derivatives. Before the first
//!   and after the last row the table's end values are held with zero rates.
//!
//! **Displacement convention.** [`FrameState::displacement`] is the pivot's
//! displacement `u(t)` in the world frame, so a tank point `x` is at
//! `x_world = R (x - p) + p + u` for the pivot `p` (as the physics computes
//! the potential energy); at `t = 0` both frames coincide. With the pivot at
//! the origin this is `x_world = R x + u`.

use crate::types::{FrameState, SolverError};
use nalgebra::{Matrix3, Unit, Vector3};
use slosh_case::scene;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Quintic smoothstep ramp and its first two derivatives with respect to `s`.
///
/// `ramp(s) = 10 s^3 - 15 s^4 + 6 s^5` on `[0, 1]`, 0 below, 1 above.
pub fn ramp(s: f64) -> (f64, f64, f64) {
    if s <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if s >= 1.0 {
        (1.0, 0.0, 0.0)
    } else {
        let s2 = s * s;
        let s3 = s2 * s;
        (
            s3 * (10.0 - 15.0 * s + 6.0 * s2),
            30.0 * s2 * (1.0 - 2.0 * s + s2),
            60.0 * s * (1.0 - 3.0 * s + 2.0 * s2),
        )
    }
}

/// A ramped sinusoid `a ramp((t - t0) / (N T)) sin(2 pi f (t - t0) + phase)`
/// for `t > t0`, 0 before; unit amplitude (callers scale).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RampedSine {
    /// Frequency (Hz).
    pub frequency: f64,
    /// Start `t0` (s).
    pub start: f64,
    /// Ramp length in periods.
    pub ramp_periods: f64,
    /// Phase (rad).
    pub phase: f64,
}

impl RampedSine {
    /// Value, first and second time derivatives at `t`.
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let tau = t - self.start;
        if tau <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let w = 2.0 * PI * self.frequency;
        let (r, dr, ddr) = if self.ramp_periods > 0.0 {
            let len = self.ramp_periods / self.frequency;
            let (r, dr, ddr) = ramp(tau / len);
            (r, dr / len, ddr / (len * len))
        } else {
            (1.0, 0.0, 0.0)
        };
        let (sn, cs) = (w * tau + self.phase).sin_cos();
        (
            r * sn,
            dr * sn + r * w * cs,
            ddr * sn + 2.0 * dr * w * cs - r * w * w * sn,
        )
    }

    /// Time at which the ramp has ended and 20 full periods have followed.
    pub fn default_end(&self) -> f64 {
        self.start + (self.ramp_periods + 20.0) / self.frequency
    }
}

/// Rotation part of an analytic law.
#[derive(Debug, Clone, PartialEq)]
struct RotationLaw {
    axis: Vector3<f64>,
    amplitude: f64,
    sine: RampedSine,
}

/// Translation part of an analytic law.
#[derive(Debug, Clone, PartialEq)]
struct TranslationLaw {
    amplitude: Vector3<f64>,
    sine: RampedSine,
}

/// A natural cubic spline through `(t_i, y_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    t: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots (0 at both ends: natural spline).
    m: Vec<f64>,
}

impl CubicSpline {
    /// Fit a natural cubic spline. `t` must be strictly increasing with at
    /// least two knots (checked by the caller; see [`MotionLaw::from_scene`]).
    pub fn natural(t: &[f64], y: &[f64]) -> CubicSpline {
        let n = t.len();
        assert!(n >= 2 && y.len() == n, "spline needs >= 2 knots");
        let mut m = vec![0.0; n];
        if n > 2 {
            // Tridiagonal system for m[1..n-1] (Thomas algorithm).
            let k = n - 2;
            let mut diag = vec![0.0; k];
            let mut upper = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            for j in 0..k {
                let i = j + 1;
                let h0 = t[i] - t[i - 1];
                let h1 = t[i + 1] - t[i];
                diag[j] = 2.0 * (h0 + h1);
                upper[j] = h1;
                rhs[j] = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
            }
            // Forward sweep; the sub-diagonal of row j is h0 of row j.
            for j in 1..k {
                let lower = t[j + 1] - t[j];
                let f = lower / diag[j - 1];
                diag[j] -= f * upper[j - 1];
                rhs[j] -= f * rhs[j - 1];
            }
            let mut x = vec![0.0; k];
            x[k - 1] = rhs[k - 1] / diag[k - 1];
            for j in (0..k - 1).rev() {
                x[j] = (rhs[j] - upper[j] * x[j + 1]) / diag[j];
            }
            m[1..n - 1].copy_from_slice(&x);
        }
        CubicSpline {
            t: t.to_vec(),
            y: y.to_vec(),
            m,
        }
    }

    /// Value, first and second derivatives at `t`; outside the knots the end
    /// value is held with zero derivatives.
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let n = self.t.len();
        if t <= self.t[0] {
            return (self.y[0], 0.0, 0.0);
        }
        if t >= self.t[n - 1] {
            return (self.y[n - 1], 0.0, 0.0);
        }
        // Interval i with t[i] <= t < t[i+1].
        let i = match self.t.binary_search_by(|v| v.partial_cmp(&t).unwrap()) {
            Ok(i) => i.min(n - 2),
            Err(i) => i - 1,
        };
        let h = self.t[i + 1] - self.t[i];
        let a = self.t[i + 1] - t;
        let b = t - self.t[i];
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let c0 = self.y[i] / h - m0 * h / 6.0;
        let c1 = self.y[i + 1] / h - m1 * h / 6.0;
        let v = m0 * a * a * a / (6.0 * h) + m1 * b * b * b / (6.0 * h) + c0 * a + c1 * b;
        let d = -m0 * a * a / (2.0 * h) + m1 * b * b / (2.0 * h) - c0 + c1;
        let dd = (m0 * a + m1 * b) / h;
        (v, d, dd)
    }

    /// First and last knot times.
    pub fn range(&self) -> (f64, f64) {
        (self.t[0], self.t[self.t.len() - 1])
    }
}

/// A 6-DOF motion table, one spline per column.
#[derive(Debug, Clone, PartialEq)]
struct TableLaw {
    path: PathBuf,
    /// roll, pitch, yaw (rad).
    angles: [CubicSpline; 3],
    /// x, y, z translation of the pivot (m, world).
    shift: [CubicSpline; 3],
    /// Which Euler angle is reported as `angle` (largest range).
    main_angle: usize,
}

#[derive(Debug, Clone, PartialEq)]
enum Law {
    Still,
    Analytic {
        rotation: Option<RotationLaw>,
        translation: Option<TranslationLaw>,
    },
    Table(Box<TableLaw>),
}

/// The tank's prescribed motion, evaluated at any time by [`MotionLaw::frame`].
#[derive(Debug, Clone, PartialEq)]
pub struct MotionLaw {
    pivot: Vector3<f64>,
    law: Law,
}

fn invalid(msg: String) -> SolverError {
    SolverError::InvalidCase(msg)
}

fn check_sine(
    what: &str,
    frequency: f64,
    start: f64,
    ramp_periods: f64,
    phase_deg: f64,
) -> Result<RampedSine, SolverError> {
    if !(frequency.is_finite() && frequency > 0.0) {
        return Err(invalid(format!(
            "motion.{what}.frequency must be a positive number of Hz, got {frequency}"
        )));
    }
    if !(ramp_periods.is_finite() && ramp_periods >= 0.0) {
        return Err(invalid(format!(
            "motion.{what}.ramp_periods must be >= 0, got {ramp_periods}"
        )));
    }
    if !start.is_finite() || !phase_deg.is_finite() {
        return Err(invalid(format!(
            "motion.{what}.start and phase_deg must be finite"
        )));
    }
    Ok(RampedSine {
        frequency,
        start,
        ramp_periods,
        phase: phase_deg.to_radians(),
    })
}

impl MotionLaw {
    /// A tank that never moves.
    pub fn still() -> MotionLaw {
        MotionLaw {
            pivot: Vector3::zeros(),
            law: Law::Still,
        }
    }

    /// Build the law of a scene's `[motion]`; a table path is resolved
    /// relative to `scene_dir` unless absolute.
    ///
    /// Errors: a zero or non-finite axis, a non-positive frequency, a
    /// negative ramp, a table combined with an analytic law, and an
    /// unreadable or malformed table (naming the file and line).
    pub fn from_scene(motion: &scene::Motion, scene_dir: &Path) -> Result<MotionLaw, SolverError> {
        let pivot = Vector3::from(motion.pivot);
        if !pivot.iter().all(|v| v.is_finite()) {
            return Err(invalid("motion.pivot must be finite".into()));
        }
        if let Some(table) = &motion.table {
            if motion.rotation.is_some() || motion.translation.is_some() {
                return Err(invalid(
                    "motion.table replaces motion.rotation and motion.translation; give only one"
                        .into(),
                ));
            }
            let path = if table.path.is_absolute() {
                table.path.clone()
            } else {
                scene_dir.join(&table.path)
            };
            return Ok(MotionLaw {
                pivot,
                law: Law::Table(Box::new(read_table(&path)?)),
            });
        }
        let rotation = match &motion.rotation {
            None => None,
            Some(r) => {
                let axis = Vector3::from(r.axis);
                let norm = axis.norm();
                if !(norm.is_finite() && norm > 0.0) {
                    return Err(invalid(format!(
                        "motion.rotation.axis must be a non-zero vector, got {:?}",
                        r.axis
                    )));
                }
                if !r.amplitude_deg.is_finite() {
                    return Err(invalid(
                        "motion.rotation.amplitude_deg must be finite".into(),
                    ));
                }
                Some(RotationLaw {
                    axis: axis / norm,
                    amplitude: r.amplitude_deg.to_radians(),
                    sine: check_sine(
                        "rotation",
                        r.frequency,
                        r.start,
                        r.ramp_periods,
                        r.phase_deg,
                    )?,
                })
            }
        };
        let translation = match &motion.translation {
            None => None,
            Some(tr) => {
                if !tr.amplitude.iter().all(|v| v.is_finite()) {
                    return Err(invalid(
                        "motion.translation.amplitude must be finite".into(),
                    ));
                }
                Some(TranslationLaw {
                    amplitude: Vector3::from(tr.amplitude),
                    sine: check_sine(
                        "translation",
                        tr.frequency,
                        tr.start,
                        tr.ramp_periods,
                        tr.phase_deg,
                    )?,
                })
            }
        };
        let law = if rotation.is_none() && translation.is_none() {
            Law::Still
        } else {
            Law::Analytic {
                rotation,
                translation,
            }
        };
        Ok(MotionLaw { pivot, law })
    }

    /// The pivot (tank frame, m).
    pub fn pivot(&self) -> [f64; 3] {
        self.pivot.into()
    }

    /// Whether the tank moves at all.
    pub fn is_still(&self) -> bool {
        matches!(self.law, Law::Still)
    }

    /// The default end of a run: for analytic laws the latest of `t0 + (ramp
    /// + 20) periods` over rotation and translation; for a table its last
    /// time; `None` for a still tank.
    pub fn default_end_time(&self) -> Option<f64> {
        match &self.law {
            Law::Still => None,
            Law::Analytic {
                rotation,
                translation,
            } => {
                let a = rotation.as_ref().map(|r| r.sine.default_end());
                let b = translation.as_ref().map(|t| t.sine.default_end());
                match (a, b) {
                    (Some(a), Some(b)) => Some(a.max(b)),
                    (a, b) => a.or(b),
                }
            }
            Law::Table(t) => Some(t.angles[0].range().1),
        }
    }

    /// The excitation period (s) used for amplitude figures: the rotation's,
    /// else the translation's; `None` for a still tank or a table.
    pub fn period(&self) -> Option<f64> {
        match &self.law {
            Law::Analytic {
                rotation,
                translation,
            } => rotation
                .as_ref()
                .map(|r| 1.0 / r.sine.frequency)
                .or(translation.as_ref().map(|t| 1.0 / t.sine.frequency)),
            _ => None,
        }
    }

    /// The tank frame's kinematics at time `t`.
    pub fn frame(&self, t: f64) -> FrameState {
        match &self.law {
            Law::Still => FrameState::at_rest(t),
            Law::Analytic {
                rotation,
                translation,
            } => {
                let (rot, omega, alpha, angle) = match rotation {
                    None => (Matrix3::identity(), Vector3::zeros(), Vector3::zeros(), 0.0),
                    Some(r) => {
                        let (s, ds, dds) = r.sine.eval(t);
                        let theta = r.amplitude * s;
                        let rot = nalgebra::Rotation3::from_axis_angle(
                            &Unit::new_unchecked(r.axis),
                            theta,
                        )
                        .into_inner();
                        (
                            rot,
                            r.axis * (r.amplitude * ds),
                            r.axis * (r.amplitude * dds),
                            theta,
                        )
                    }
                };
                let (u, acc_world) = match translation {
                    None => (Vector3::zeros(), Vector3::zeros()),
                    Some(tr) => {
                        let (s, _, dds) = tr.sine.eval(t);
                        (tr.amplitude * s, tr.amplitude * dds)
                    }
                };
                self.assemble(t, rot, u, omega, alpha, rot.transpose() * acc_world, angle)
            }
            Law::Table(tab) => {
                let mut a = [[0.0; 3]; 3];
                for (k, s) in tab.angles.iter().enumerate() {
                    let (v, d, dd) = s.eval(t);
                    a[k] = [v, d, dd];
                }
                let (rot, omega, alpha) = euler_zyx_kinematics(a[0], a[1], a[2]);
                let mut u = Vector3::zeros();
                let mut acc = Vector3::zeros();
                for (k, s) in tab.shift.iter().enumerate() {
                    let (v, _, dd) = s.eval(t);
                    u[k] = v;
                    acc[k] = dd;
                }
                let angle = a[tab.main_angle][0];
                self.assemble(t, rot, u, omega, alpha, rot.transpose() * acc, angle)
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn assemble(
        &self,
        t: f64,
        rot: Matrix3<f64>,
        u: Vector3<f64>,
        omega: Vector3<f64>,
        alpha: Vector3<f64>,
        accel: Vector3<f64>,
        angle: f64,
    ) -> FrameState {
        let mut rotation = [[0.0; 3]; 3];
        for (i, row) in rotation.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = rot[(i, j)];
            }
        }
        FrameState {
            t,
            rotation,
            displacement: u.into(),
            omega: omega.into(),
            alpha: alpha.into(),
            accel: accel.into(),
            angle,
        }
    }

    /// Path of the motion table, if the law is one.
    pub fn table_path(&self) -> Option<&Path> {
        match &self.law {
            Law::Table(t) => Some(&t.path),
            _ => None,
        }
    }
}

/// Elementary rotation about axis `k` (0 = x, 1 = y, 2 = z) by `a`, and its
/// first and second derivatives with respect to `a`.
fn axis_rotation(k: usize, a: f64) -> [Matrix3<f64>; 3] {
    let (s, c) = a.sin_cos();
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let mut r = Matrix3::zeros();
    let mut d = Matrix3::zeros();
    let mut dd = Matrix3::zeros();
    r[(k, k)] = 1.0;
    r[(i, i)] = c;
    r[(j, j)] = c;
    r[(i, j)] = -s;
    r[(j, i)] = s;
    d[(i, i)] = -s;
    d[(j, j)] = -s;
    d[(i, j)] = -c;
    d[(j, i)] = c;
    dd[(i, i)] = -c;
    dd[(j, j)] = -c;
    dd[(i, j)] = s;
    dd[(j, i)] = -s;
    [r, d, dd]
}

/// Axial vector of the skew part of `m`.
fn vee_skew(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// `R = Rz(yaw) Ry(pitch) Rx(roll)`, its tank-frame angular velocity
/// `vee(R^T R')` and angular acceleration `vee(skew(R^T R''))`, from each
/// angle's `[value, rate, second rate]`.
fn euler_zyx_kinematics(
    roll: [f64; 3],
    pitch: [f64; 3],
    yaw: [f64; 3],
) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    // Factor f = A B C with A = Rz(yaw), B = Ry(pitch), C = Rx(roll).
    let factor = |k: usize, ang: [f64; 3]| {
        let [r, d, dd] = axis_rotation(k, ang[0]);
        // d/dt R(a(t)) = a' R_a; d2/dt2 = a'' R_a + a'^2 R_aa.
        [r, d * ang[1], d * ang[2] + dd * (ang[1] * ang[1])]
    };
    let [a, a1, a2] = factor(2, yaw);
    let [b, b1, b2] = factor(1, pitch);
    let [c, c1, c2] = factor(0, roll);
    let r = a * b * c;
    let r1 = a1 * b * c + a * b1 * c + a * b * c1;
    let r2 = a2 * b * c + a * b2 * c + a * b * c2 + (a1 * b1 * c + a1 * b * c1 + a * b1 * c1) * 2.0;
    let rt = r.transpose();
    (r, vee_skew(&(rt * r1)), vee_skew(&(rt * r2)))
}

/// Read a motion table with the case crate's loader (header, seven finite
/// columns, strictly increasing times; errors name the file and line).
fn read_table(path: &Path) -> Result<TableLaw, SolverError> {
    let data = scene::MotionTable::load(path).map_err(|e| match e {
        slosh_case::SceneError::Io { path, source } => SolverError::Io {
            path,
            msg: format!("cannot read motion table: {source}"),
        },
        other => invalid(other.to_string()),
    })?;
    let cols: [&Vec<f64>; 7] = [
        &data.t,
        &data.roll_deg,
        &data.pitch_deg,
        &data.yaw_deg,
        &data.x,
        &data.y,
        &data.z,
    ];
    let t = cols[0];
    let rad = |c: &Vec<f64>| c.iter().map(|v| v.to_radians()).collect::<Vec<_>>();
    let angles = [
        CubicSpline::natural(t, &rad(cols[1])),
        CubicSpline::natural(t, &rad(cols[2])),
        CubicSpline::natural(t, &rad(cols[3])),
    ];
    let shift = [
        CubicSpline::natural(t, cols[4]),
        CubicSpline::natural(t, cols[5]),
        CubicSpline::natural(t, cols[6]),
    ];
    let range = |c: &Vec<f64>| {
        let (lo, hi) = c
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        hi - lo
    };
    let mut main_angle = 0;
    for k in 1..3 {
        if range(cols[k + 1]) > range(cols[main_angle + 1]) {
            main_angle = k;
        }
    }
    Ok(TableLaw {
        path: path.to_path_buf(),
        angles,
        shift,
        main_angle,
    })
}
