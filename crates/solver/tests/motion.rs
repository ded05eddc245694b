//! Tests of the prescribed motion laws (crates/solver/src/motion.rs).

use nalgebra::{Matrix3, Vector3};
use slosh_case::scene::{Motion, MotionTable, Rotation, Translation};
use slosh_solver::motion::{ramp, CubicSpline, MotionLaw};
use slosh_solver::FrameState;
use std::f64::consts::PI;
use std::path::Path;

fn seed_rotation(f: f64) -> Motion {
    Motion {
        pivot: [0.0; 3],
        rotation: Some(Rotation {
            axis: [1.0, 0.0, 0.0],
            amplitude_deg: 3.0,
            frequency: f,
            start: 5.0,
            ramp_periods: 2.0,
            phase_deg: 0.0,
        }),
        translation: None,
        table: None,
    }
}

fn rot(fr: &FrameState) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| fr.rotation[i][j])
}

/// World position of a tank-fixed point: `R (x - p) + p + d`.
fn world_point(fr: &FrameState, pivot: Vector3<f64>, x: Vector3<f64>) -> Vector3<f64> {
    rot(fr) * (x - pivot) + pivot + Vector3::from(fr.displacement)
}

#[test]
fn ramp_is_c2_smoothstep() {
    // ramp(s) = 10 s^3 - 15 s^4 + 6 s^5: 0 and 1 at the ends, 1/2 in the middle.
    assert_eq!(ramp(0.0), (0.0, 0.0, 0.0));
    assert_eq!(ramp(1.0), (1.0, 0.0, 0.0));
    let (r, d, dd) = ramp(0.5);
    assert!((r - 0.5).abs() < 1e-15);
    assert!((d - 1.875).abs() < 1e-12); // 30/4 - 60/8 + 30/16
    assert!(dd.abs() < 1e-12); // 30 - 45 + 15
                               // Derivatives vanish approaching both ends (C2 join).
    let (_, d0, dd0) = ramp(1e-6);
    let (_, d1, dd1) = ramp(1.0 - 1e-6);
    assert!(d0 < 1e-10 && dd0 < 1e-4 && d1 < 1e-10 && dd1.abs() < 1e-4);
}

#[test]
fn rotation_angle_values() {
    let f = 0.4;
    let law = MotionLaw::from_scene(&seed_rotation(f), Path::new(".")).unwrap();
    let a = 3f64.to_radians();
    let period = 1.0 / f;
    // Static before t0.
    assert_eq!(law.frame(0.0).angle, 0.0);
    assert_eq!(law.frame(4.999).angle, 0.0);
    assert_eq!(law.frame(3.0).omega, [0.0; 3]);
    // After the ramp: full amplitude at a quarter period.
    let t = 5.0 + 2.0 * period + 0.25 * period;
    assert!((law.frame(t).angle - a).abs() < 1e-14);
    // Inside the ramp, s = (t - t0) / (2 T) = 0.125 at tau = T / 4.
    let s: f64 = 0.125;
    let expected = a * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
    let fr = law.frame(5.0 + 0.25 * period);
    assert!(
        (fr.angle - expected).abs() < 1e-15,
        "{} vs {}",
        fr.angle,
        expected
    );
    // R is the rotation by theta about x.
    let r = rot(&fr);
    let (sn, cs) = fr.angle.sin_cos();
    let want = Matrix3::new(1.0, 0.0, 0.0, 0.0, cs, -sn, 0.0, sn, cs);
    assert!((r - want).abs().max() < 1e-15);
    // Default end: t0 + (2 + 20) periods.
    assert!((law.default_end_time().unwrap() - (5.0 + 22.0 * period)).abs() < 1e-12);
    assert!((law.period().unwrap() - period).abs() < 1e-15);
}

/// Central differences of the angle and omega against the analytic rates,
/// at times spanning t0, the ramp and the steady part.
#[test]
fn rotation_rates_match_finite_differences() {
    let mut m = seed_rotation(0.57);
    m.rotation.as_mut().unwrap().phase_deg = 30.0;
    m.rotation.as_mut().unwrap().axis = [0.0, 2.0, 0.0];
    let law = MotionLaw::from_scene(&m, Path::new(".")).unwrap();
    let w = 2.0 * PI * 0.57;
    let a = 3f64.to_radians();
    let h = 1e-5;
    for k in 0..400 {
        let t = 5.0 + 0.0123 + k as f64 * 0.05; // spans the 2-period ramp (3.5 s) and beyond
        let fr = law.frame(t);
        let dth = (law.frame(t + h).angle - law.frame(t - h).angle) / (2.0 * h);
        let ddth = (law.frame(t + h).omega[1] - law.frame(t - h).omega[1]) / (2.0 * h);
        // Truncation h^2/6 theta''' ~ 1e-10 a w^3 and rounding ~1e-16 a / h:
        // 1e-8 of the rate's scale is far above both.
        assert!(
            (fr.omega[1] - dth).abs() < 1e-8 * a * w,
            "t={t}: omega {} vs fd {}",
            fr.omega[1],
            dth
        );
        assert!(
            (fr.alpha[1] - ddth).abs() < 1e-7 * a * w * w,
            "t={t}: alpha {} vs fd {}",
            fr.alpha[1],
            ddth
        );
        assert_eq!(fr.omega[0], 0.0);
        assert_eq!(fr.omega[2], 0.0);
        // R orthonormal, det 1, axis fixed.
        let r = rot(&fr);
        assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 1e-14);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
        assert!((r * Vector3::y() - Vector3::y()).norm() < 1e-15);
    }
    // The second derivative is continuous across the end of the ramp
    // (t0 + 2 T) and across t0.
    for tj in [5.0, 5.0 + 2.0 / 0.57] {
        let l = law.frame(tj - 1e-9).alpha[1];
        let r = law.frame(tj + 1e-9).alpha[1];
        assert!((l - r).abs() < 1e-6 * a * w * w, "jump at {tj}: {l} vs {r}");
    }
}

/// A tank-fixed point x moves in the world as X(t) = R x + d. Its world
/// acceleration (central second difference) must equal
/// R (a_O + alpha x r + omega x (omega x r)) with r = x - pivot: the rigid-body
/// kinematics the tank-frame physics relies on.
fn check_rigid_body(law: &MotionLaw, pivot: Vector3<f64>, times: &[f64], scale: f64) {
    let h = 1e-4;
    for &t in times {
        for x in [
            Vector3::new(0.3, -0.2, 0.15),
            Vector3::new(-0.4, 0.1, -0.3),
            pivot,
        ] {
            let fr = law.frame(t);
            let acc_fd = (world_point(&law.frame(t + h), pivot, x)
                - 2.0 * world_point(&fr, pivot, x)
                + world_point(&law.frame(t - h), pivot, x))
                / (h * h);
            let r = x - pivot;
            let om = Vector3::from(fr.omega);
            let al = Vector3::from(fr.alpha);
            let acc = rot(&fr) * (Vector3::from(fr.accel) + al.cross(&r) + om.cross(&om.cross(&r)));
            // Truncation h^2/12 X'''' plus rounding 4 eps |X| / h^2 (~1e-8):
            // both below 1e-6 of the acceleration scale.
            assert!(
                (acc - acc_fd).norm() < 1e-6 * scale + 1e-7,
                "t={t} x={x:?}: {acc:?} vs fd {acc_fd:?}"
            );
            // Velocity: X' = R (u_O + omega x r) with the pivot velocity from
            // the pivot's world path.
            let vel_fd = (world_point(&law.frame(t + h), pivot, x)
                - world_point(&law.frame(t - h), pivot, x))
                / (2.0 * h);
            let vp = (world_point(&law.frame(t + h), pivot, pivot)
                - world_point(&law.frame(t - h), pivot, pivot))
                / (2.0 * h);
            let vel = vp + rot(&fr) * om.cross(&r);
            assert!((vel - vel_fd).norm() < 1e-7 * scale.sqrt() + 1e-8);
        }
    }
}

#[test]
fn combined_rotation_translation_is_rigid_motion() {
    let pivot = Vector3::new(0.1, 0.05, -0.2);
    let m = Motion {
        pivot: pivot.into(),
        rotation: Some(Rotation {
            axis: [1.0, 1.0, 0.5],
            amplitude_deg: 10.0,
            frequency: 0.8,
            start: 0.5,
            ramp_periods: 1.0,
            phase_deg: 0.0,
        }),
        translation: Some(Translation {
            amplitude: [0.02, -0.01, 0.03],
            frequency: 1.3,
            start: 0.2,
            ramp_periods: 0.5,
            phase_deg: 45.0,
        }),
        table: None,
    };
    let law = MotionLaw::from_scene(&m, Path::new(".")).unwrap();
    // The pivot stays on its translation path p + u(t).
    let fr = law.frame(0.2 + (0.25 + 1.0 - 0.125) / 1.3);
    let pw = world_point(&fr, pivot, pivot);
    // At that time the translation phase is pi/2 + 2 pi: u = amplitude.
    assert!((pw - pivot - Vector3::new(0.02, -0.01, 0.03)).norm() < 1e-12);
    let times: Vec<f64> = (0..60).map(|k| 0.01 + k as f64 * 0.073).collect();
    let scale = (2.0 * PI * 1.3f64).powi(2) * 0.04 + (2.0 * PI * 0.8f64).powi(2) * 0.2;
    check_rigid_body(&law, pivot, &times, scale);
    // Translation-only default end is the later of the two laws.
    let end_rot: f64 = 0.5 + 21.0 / 0.8;
    let end_tr = 0.2 + 20.5 / 1.3;
    assert!((law.default_end_time().unwrap() - end_rot.max(end_tr)).abs() < 1e-12);
}

fn write_table(dir: &Path, name: &str, rows: &[[f64; 7]]) -> std::path::PathBuf {
    let mut s = String::from("t, roll_deg, pitch_deg, yaw_deg, x, y, z\n");
    for r in rows {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:.17e}")).collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p
}

/// A table sampling the analytic pitch law at dt = 0.01 s gives the
/// analytic omega and alpha within the spline's interpolation error.
#[test]
fn table_of_sinusoid_matches_analytic_law() {
    let dir = tempfile::tempdir().unwrap();
    let mut m = seed_rotation(0.5);
    m.rotation.as_mut().unwrap().axis = [0.0, 1.0, 0.0];
    m.rotation.as_mut().unwrap().start = 1.0;
    m.rotation.as_mut().unwrap().ramp_periods = 1.0;
    let law = MotionLaw::from_scene(&m, Path::new(".")).unwrap();
    let dt = 0.01;
    let rows: Vec<[f64; 7]> = (0..=1200)
        .map(|k| {
            let t = k as f64 * dt;
            [t, 0.0, law.frame(t).angle.to_degrees(), 0.0, 0.0, 0.0, 0.0]
        })
        .collect();
    write_table(dir.path(), "pitch.csv", &rows);
    let mt = Motion {
        pivot: [0.0; 3],
        rotation: None,
        translation: None,
        table: Some(MotionTable {
            path: "pitch.csv".into(),
        }),
    };
    let tab = MotionLaw::from_scene(&mt, dir.path()).unwrap();
    assert!((tab.default_end_time().unwrap() - 12.0).abs() < 1e-12);
    let w = PI;
    let a = 3f64.to_radians();
    let mut worst = [0.0f64; 3];
    for k in 0..1000 {
        let t = 0.5 + k as f64 * 0.010_37; // off the knots, away from the table's ends
        if t > 11.0 {
            break;
        }
        let (fa, ft) = (law.frame(t), tab.frame(t));
        worst[0] = worst[0].max((fa.angle - ft.angle).abs());
        worst[1] = worst[1].max((fa.omega[1] - ft.omega[1]).abs());
        worst[2] = worst[2].max((fa.alpha[1] - ft.alpha[1]).abs());
        assert!(ft.omega[0].abs() < 1e-14 && ft.omega[2].abs() < 1e-14);
        assert!((rot(&fa) - rot(&ft)).abs().max() < 1e-8);
    }
    // Cubic-spline errors for a sine of angular frequency w with knot spacing
    // dt: value ~ (5/384) (w dt)^4 a, rate ~ (w dt)^3 / 24 a w,
    // acceleration ~ (w dt)^2 / 12 a w^2 (plus the ramp's higher
    // derivatives, a few times larger): bound each by 10x its estimate.
    let wd = w * dt;
    assert!(
        worst[0] < 10.0 * 5.0 / 384.0 * wd.powi(4) * a * 10.0,
        "{worst:?}"
    );
    assert!(
        worst[1] < 10.0 * wd.powi(3) / 24.0 * a * w * 10.0,
        "{worst:?}"
    );
    assert!(worst[2] < 10.0 * wd.powi(2) / 12.0 * a * w * w, "{worst:?}");
    // And they are small in absolute terms.
    assert!(worst[2] < 1e-3 * a * w * w, "{worst:?}");
}

/// Roll, pitch and yaw together plus a translation: the Euler-angle
/// kinematics (omega from R^T R', alpha from R^T R'') are those of a rigid
/// motion, checked by finite differences of tank-fixed points.
#[test]
fn six_dof_table_is_rigid_motion() {
    let dir = tempfile::tempdir().unwrap();
    let rows: Vec<[f64; 7]> = (0..=400)
        .map(|k| {
            let t = k as f64 * 0.02;
            [
                t,
                8.0 * (1.1 * t).sin(),
                -5.0 * (0.7 * t + 0.3).sin(),
                12.0 * (0.5 * t).sin(),
                0.05 * (0.9 * t).sin(),
                0.02 * (1.7 * t).cos(),
                -0.03 * (0.4 * t).sin(),
            ]
        })
        .collect();
    write_table(dir.path(), "six.csv", &rows);
    let pivot = Vector3::new(0.0, 0.1, 0.2);
    let mt = Motion {
        pivot: pivot.into(),
        rotation: None,
        translation: None,
        table: Some(MotionTable {
            path: dir.path().join("six.csv"),
        }),
    };
    let law = MotionLaw::from_scene(&mt, Path::new("/nonexistent")).unwrap();
    // Yaw has the largest range: it is the reported angle.
    let fr = law.frame(3.0);
    assert!((fr.angle - (12.0f64 * (0.5f64 * 3.0).sin()).to_radians()).abs() < 1e-6);
    let r = rot(&fr);
    assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 1e-14);
    let times: Vec<f64> = (0..50).map(|k| 0.5 + k as f64 * 0.1371).collect();
    check_rigid_body(&law, pivot, &times, 1.0);
}

#[test]
fn spline_reproduces_cubic_interior_and_knots() {
    // A natural spline through samples of a line is the line, exactly up to rounding.
    let t: Vec<f64> = (0..9).map(|k| (k as f64).powf(1.3)).collect();
    let y: Vec<f64> = t.iter().map(|t| 2.0 - 0.5 * t).collect();
    let s = CubicSpline::natural(&t, &y);
    for k in 0..80 {
        let x = k as f64 * 0.1;
        let (v, d, dd) = s.eval(x);
        assert!((v - (2.0 - 0.5 * x)).abs() < 1e-12, "{x}");
        if x > 0.0 && x < t[8] {
            assert!((d + 0.5).abs() < 1e-12 && dd.abs() < 1e-12);
        }
    }
    // Knot values are interpolated.
    let y2: Vec<f64> = t.iter().map(|t| t.sin()).collect();
    let s2 = CubicSpline::natural(&t, &y2);
    for (ti, yi) in t.iter().zip(&y2) {
        assert!((s2.eval(*ti).0 - yi).abs() < 1e-12);
    }
}

#[test]
fn table_errors_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let mk = |name: &str, text: &str| {
        std::fs::write(dir.path().join(name), text).unwrap();
        Motion {
            pivot: [0.0; 3],
            rotation: None,
            translation: None,
            table: Some(MotionTable { path: name.into() }),
        }
    };
    let err = |m: &Motion| {
        MotionLaw::from_scene(m, dir.path())
            .unwrap_err()
            .to_string()
    };
    let e = err(&mk("a.csv", "time, roll\n0,0\n"));
    assert!(e.contains("a.csv:1:") && e.contains("header"), "{e}");
    let e = err(&mk(
        "b.csv",
        "t, roll_deg, pitch_deg, yaw_deg, x, y, z\n0,0,0,0,0,0,0\n1,0,zz,0,0,0,0\n",
    ));
    assert!(e.contains("b.csv:3:") && e.contains("zz"), "{e}");
    let e = err(&mk(
        "c.csv",
        "t, roll_deg, pitch_deg, yaw_deg, x, y, z\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n",
    ));
    assert!(e.contains("c.csv:3:") && e.contains("increase"), "{e}");
    let e = err(&mk(
        "d.csv",
        "t, roll_deg, pitch_deg, yaw_deg, x, y, z\n0,0,0,0,0,0\n",
    ));
    assert!(e.contains("d.csv:2:") && e.contains("7"), "{e}");
    let e = err(&mk(
        "e.csv",
        "t, roll_deg, pitch_deg, yaw_deg, x, y, z\n0,0,0,0,0,0,0\n",
    ));
    assert!(e.contains("at least 2 rows"), "{e}");
    let e = MotionLaw::from_scene(
        &Motion {
            table: Some(MotionTable {
                path: "missing.csv".into(),
            }),
            ..Default::default()
        },
        dir.path(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("missing.csv"), "{e}");
    // A zero axis and a non-positive frequency are refused.
    let mut m = seed_rotation(0.4);
    m.rotation.as_mut().unwrap().axis = [0.0; 3];
    assert!(MotionLaw::from_scene(&m, dir.path()).is_err());
    let mut m = seed_rotation(0.0);
    m.rotation.as_mut().unwrap().frequency = 0.0;
    assert!(MotionLaw::from_scene(&m, dir.path()).is_err());
    // Still tank: no default end.
    let still = MotionLaw::from_scene(&Motion::default(), dir.path()).unwrap();
    assert!(still.is_still() && still.default_end_time().is_none());
    assert_eq!(still.frame(2.0), FrameState::at_rest(2.0));
}
