//! Tests of the run folder's file formats: timeseries.csv, the filtered
//! moments, run.json and checkpoint.npz.

use slosh_run::checkpoint::{read_checkpoint, write_checkpoint, DriverState};
use slosh_run::output::{
    read_csv, timeseries_header, write_filtered, Columns, ForcingRatio, LinearModes, MomentScale,
    OutputPaths, RunReport, RunStatus, TimeSeriesRow, TimeSeriesWriter,
};
use slosh_solver::{Checkpoint, Energies, GuardCounters, GuardTrip, Loads};
use std::f64::consts::PI;

fn rot_z(a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

fn row(t: f64, k: u64) -> TimeSeriesRow {
    TimeSeriesRow {
        t,
        angle: 0.1 * t,
        displacement: [0.01 * t, -0.02 * t, 0.0],
        rotation: rot_z(PI / 2.0),
        loads: Some(Loads {
            force: [1.0, 2.0 + t, -3.0],
            moment: [0.5, -t, 0.25],
        }),
        fluid_loads: Some(Loads {
            force: [1.5, 2.0, -3.5 + t],
            moment: [0.25, t, -0.5],
        }),
        energies: Some(Energies {
            kinetic: 0.1 + 0.2 * t,
            potential: -t / 3.0,
        }),
        audit: None,
        probes: vec![],
        dt: 1e-4 / 3.0,
        u_max: 0.7 * t,
        counters: GuardCounters {
            penetration: k,
            shifting_capped: 2 * k,
            spray_clamped: 0,
        },
    }
}

#[test]
fn header_follows_output_switches() {
    let all = timeseries_header(&Columns {
        loads: true,
        energies: true,
        audit: false,
        displacement: false,
        probes: vec![],
    });
    assert_eq!(all.len(), 2 + 18 + 2 + 5);
    assert_eq!(&all[..4], &["t", "angle_deg", "Fx", "Fy"]);
    assert!(["Mz_world", "Mz_fluid", "Ekin"]
        .iter()
        .all(|c| all.iter().any(|a| a == c)));
    let bare = timeseries_header(&Columns {
        loads: false,
        energies: false,
        audit: false,
        displacement: false,
        probes: vec![],
    });
    assert_eq!(
        bare,
        vec![
            "t",
            "angle_deg",
            "dt",
            "u_max",
            "penetration",
            "shifting_capped",
            "spray_clamped"
        ]
    );
    assert!(!timeseries_header(&Columns {
        loads: false,
        energies: true,
        audit: false,
        displacement: false,
        probes: vec![],
    })
    .iter()
    .any(|c| c == "Fx"));
    assert!(!timeseries_header(&Columns {
        loads: true,
        energies: false,
        audit: false,
        displacement: false,
        probes: vec![],
    })
    .iter()
    .any(|c| c == "Epot"));
}

#[test]
fn displacement_columns_only_with_a_translating_motion() {
    let cols = Columns {
        displacement: true,
        ..Columns::default()
    };
    let h = timeseries_header(&cols);
    assert_eq!(&h[..5], &["t", "angle_deg", "dx", "dy", "dz"]);
    assert!(!timeseries_header(&Columns::default())
        .iter()
        .any(|c| c == "dx"));
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("timeseries.csv");
    let mut w = TimeSeriesWriter::create(&p, cols).unwrap();
    let r = row(0.25, 1);
    w.write_row(&r).unwrap();
    let tab = read_csv(&p).unwrap();
    let get = |name: &str| tab.rows[0][tab.column_index(name).unwrap()];
    assert_eq!([get("dx"), get("dy"), get("dz")], r.displacement);
}

#[test]
fn probe_columns_follow_the_scene_order() {
    let h = timeseries_header(&Columns {
        loads: false,
        energies: false,
        audit: false,
        displacement: false,
        probes: vec!["H2".into(), "P1".into()],
    });
    let at = |c: &str| h.iter().position(|a| a == c).unwrap();
    assert!(at("probe_H2") + 1 == at("probe_P1"), "{h:?}");
    assert_eq!(h.len(), 7 + 2);
}

#[test]
fn rows_round_trip_exactly_with_world_frame_loads() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("timeseries.csv");
    let mut w = TimeSeriesWriter::create(
        &p,
        Columns {
            loads: true,
            energies: true,
            audit: false,
            displacement: false,
            probes: vec![],
        },
    )
    .unwrap();
    for k in 0..5 {
        w.write_row(&row(0.01 * k as f64 + 1.0 / 7.0, k)).unwrap();
    }
    assert_eq!(w.rows(), 5);
    // Flushed per row: readable while the writer is open.
    let tab = read_csv(&p).unwrap();
    assert_eq!(tab.rows.len(), 5);
    let r = row(0.03 + 1.0 / 7.0, 3);
    let get = |name: &str| tab.rows[3][tab.column_index(name).unwrap()];
    // Shortest round-trip formatting: exact.
    assert_eq!(get("t"), r.t);
    assert_eq!(get("angle_deg"), r.angle.to_degrees());
    assert_eq!(get("Fy"), 2.0 + r.t);
    assert_eq!(get("dt"), 1e-4 / 3.0);
    assert_eq!(get("Epot"), -r.t / 3.0);
    assert_eq!(get("penetration"), 3.0);
    assert_eq!(get("shifting_capped"), 6.0);
    // R = 90 deg about z: world = (-y, x, z).
    assert!((get("Fx_world") + (2.0 + r.t)).abs() < 1e-15);
    assert!((get("Fy_world") - 1.0).abs() < 1e-15);
    assert_eq!(get("Fz_world"), -3.0);
    assert!((get("Mx_world") - r.t).abs() < 1e-15);
    assert!((get("My_world") - 0.5).abs() < 1e-15);
    // The momentum-balance loads stay in the tank frame.
    assert_eq!(get("Fz_fluid"), -3.5 + r.t);
    assert_eq!(get("My_fluid"), r.t);
}

#[test]
fn resume_truncates_to_checkpoint_rows() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ts.csv");
    let mut w = TimeSeriesWriter::create(
        &p,
        Columns {
            loads: false,
            energies: true,
            audit: false,
            displacement: false,
            probes: vec![],
        },
    )
    .unwrap();
    for k in 0..6 {
        w.write_row(&row(k as f64, k)).unwrap();
    }
    drop(w);
    // A crash mid-line leaves a partial row: it is dropped too.
    let mut text = std::fs::read_to_string(&p).unwrap();
    text.push_str("6,0.6,1e-4");
    std::fs::write(&p, &text).unwrap();
    let mut w = TimeSeriesWriter::resume(
        &p,
        Columns {
            loads: false,
            energies: true,
            audit: false,
            displacement: false,
            probes: vec![],
        },
        4,
    )
    .unwrap();
    assert_eq!(w.rows(), 4);
    w.write_row(&row(9.0, 9)).unwrap();
    drop(w);
    let tab = read_csv(&p).unwrap();
    let t: Vec<f64> = tab.column("t").unwrap();
    assert_eq!(t, vec![0.0, 1.0, 2.0, 3.0, 9.0]);
    // A different header is refused, naming line 1; too few rows is refused.
    let e = TimeSeriesWriter::resume(
        &p,
        Columns {
            loads: true,
            energies: true,
            audit: false,
            displacement: false,
            probes: vec![],
        },
        2,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("ts.csv") && e.contains("line 1"), "{e}");
    let e = TimeSeriesWriter::resume(
        &p,
        Columns {
            loads: false,
            energies: true,
            audit: false,
            displacement: false,
            probes: vec![],
        },
        9,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("expects 9 rows"), "{e}");
}

#[test]
fn filtered_moments_and_amplitudes() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("timeseries.csv");
    let mut w = TimeSeriesWriter::create(
        &p,
        Columns {
            loads: true,
            energies: false,
            audit: false,
            displacement: false,
            probes: vec![],
        },
    )
    .unwrap();
    let dt = 0.005;
    for k in 0..=4000 {
        let t = k as f64 * dt;
        // My: 100 N m at 0.5 Hz plus 30 N m of 40 Hz noise; the tank is not rotated.
        let my = 100.0 * (2.0 * PI * 0.5 * t).sin() + 30.0 * (2.0 * PI * 40.0 * t).sin();
        let mut r = row(t, 0);
        r.rotation = rot_z(0.0);
        r.loads = Some(Loads {
            force: [0.0; 3],
            moment: [0.0, my, 2.0],
        });
        w.write_row(&r).unwrap();
    }
    drop(w);
    let scale = MomentScale::new(50.0, 0.35, "diameter");
    assert!((scale.scale - 50.0 * 0.35 * 0.35 * PI * PI).abs() < 1e-9);
    let out = dir.path().join("f.csv");
    let fig = write_filtered(&p, &out, 15.0, &scale, Some(4.0))
        .unwrap()
        .unwrap();
    assert!((fig.window[0] - 16.0).abs() < 1e-9 && (fig.window[1] - 20.0).abs() < 1e-9);
    assert_eq!(fig.samples, 801);
    // The 40 Hz part is removed: the amplitude is 100 N m (sampling of the
    // peak at dt = 5 ms and filter leakage: within 0.5 %); unfiltered it
    // would read up to 130.
    assert!((fig.max_abs[1] - 100.0).abs() < 0.5, "{:?}", fig.max_abs);
    assert!(
        (fig.amplitude[1] - 100.0).abs() < 0.5,
        "{:?}",
        fig.amplitude
    );
    assert!((fig.max_abs[2] - 2.0).abs() < 1e-9 && fig.amplitude[2] < 1e-9);
    assert!((fig.max_abs_nd[1] - fig.max_abs[1] / scale.scale).abs() < 1e-15);
    assert!((fig.max_abs_world[1] - fig.max_abs[1]).abs() < 1e-12);
    let tab = read_csv(&out).unwrap();
    assert_eq!(tab.header.len(), 13);
    assert_eq!(tab.rows.len(), 4001);
    let i = tab.column_index("My_nd").unwrap();
    let j = tab.column_index("My").unwrap();
    assert!((tab.rows[2000][i] - tab.rows[2000][j] / scale.scale).abs() < 1e-15);
    // Without load columns there is nothing to filter.
    let q = dir.path().join("noloads.csv");
    let mut w = TimeSeriesWriter::create(
        &q,
        Columns {
            loads: false,
            energies: true,
            audit: false,
            displacement: false,
            probes: vec![],
        },
    )
    .unwrap();
    w.write_row(&row(0.0, 0)).unwrap();
    drop(w);
    assert!(write_filtered(&q, &out, 15.0, &scale, None)
        .unwrap()
        .is_none());
}

#[test]
fn run_report_json() {
    let dir = tempfile::tempdir().unwrap();
    let rep = RunReport {
        format: "slosh-run".into(),
        version: "0.1.0".into(),
        scene: "box".into(),
        backend: "cpu".into(),
        device: "CPU".into(),
        status: RunStatus::Failed,
        cause: "density deviation 7.2 % > 5 %".into(),
        failure: Some(GuardTrip {
            guard: "density".into(),
            cause: "density deviation 7.2 % > 5 %".into(),
            step: 12,
            t: 0.0123,
            particle: Some((7, [0.1, 0.2, 0.3])),
        }),
        steps: 12,
        t: 0.0123,
        t_end: 1.0,
        wall_s: 0.5,
        n_particles: 100,
        n_elements: 50,
        pair_interactions: 1000,
        pair_interactions_per_s: 2000.0,
        particle_steps_per_s: 2400.0,
        penetration_share: 0.004,
        counters: GuardCounters::default(),
        dt_limits: slosh_run::output::DtLimits {
            cfl: 10,
            force: 2,
            last: Some(slosh_solver::StepLimit::Cfl),
            ..Default::default()
        },
        plan: serde_json::json!({"passes": ["density"]}),
        moment_scale: None,
        moments: None,
        outputs: OutputPaths::default(),
        resumed: 0,
        options: slosh_run::output::StartOptions {
            t_end: Some(1.0),
            checkpoint_interval: None,
            adapter: None,
        },
        warnings: vec![],
        errors: Vec::new(),
        linear_modes: Some(LinearModes {
            first_mode_hz: 0.626,
            first_mode: "longitudinal 1".into(),
            cells_across_depth: 8,
            forcing: vec![ForcingRatio {
                motion: "motion.rotation".into(),
                frequency_hz: 0.57,
                ratio_to_first_mode: 0.57 / 0.626,
            }],
            along: vec![slosh_run::output::AxisMode {
                axis: "x".into(),
                frequency_hz: 0.626,
                mode: "longitudinal 1".into(),
            }],
        }),
        heads: None,
    };
    rep.write(dir.path()).unwrap();
    let text = std::fs::read_to_string(dir.path().join("run.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["status"], "failed");
    assert_eq!(v["failure"]["guard"], "density");
    assert_eq!(v["linear_modes"]["forcing"][0]["motion"], "motion.rotation");
    let back = RunReport::read(&dir.path().join("run.json")).unwrap();
    assert_eq!(back, rep);
    assert!(!RunStatus::Failed.is_success() && RunStatus::Completed.is_success());
    assert_eq!(RunStatus::Interrupted.as_str(), "interrupted");
}

#[test]
fn checkpoint_round_trip_is_exact() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("checkpoint.npz");
    let n = 37;
    let f = |i: usize, k: u32| ((i as f32 + 0.1) * 1.37 + k as f32).sin();
    let ck = Checkpoint {
        t: 0.1 + 0.2, // not a short decimal: must survive bit-exact
        steps: 1234,
        dt: 1.0 / 3.0 * 1e-4,
        counters: GuardCounters {
            penetration: 5,
            shifting_capped: 6,
            spray_clamped: 7,
        },
        potential_ref: -12.345678901234567,
        id: (0..n as u32).rev().collect(),
        position: (0..n).map(|i| [f(i, 0), f(i, 1), f(i, 2)]).collect(),
        velocity: (0..n).map(|i| [f(i, 3), f(i, 4), f(i, 5)]).collect(),
        density: (0..n).map(|i| 1000.0 + f(i, 6)).collect(),
        mass: (0..n).map(|i| 0.001 * (1.0 + f(i, 7).abs())).collect(),
        rates: (0..n)
            .map(|i| {
                [
                    f(i, 8),
                    f(i, 9),
                    f(i, 10),
                    f(i, 11),
                    f(i, 12),
                    f(i, 13),
                    f(i, 14),
                ]
            })
            .collect(),
        density_excess: (0..n).map(|i| f(i, 15) * 1e-3).collect(),
    };
    let driver = DriverState {
        next_row: 31,
        next_snapshot: 4,
        rows: 31,
        snapshots: vec![
            "snapshots/snap_00001.vtu".into(),
            "snapshots/snap_00002.vtu".into(),
        ],
        pairs: 1 << 40,
        wall_s: 12.5,
        resumed: 1,
        dt_limits: slosh_run::output::DtLimits {
            cfl: 25,
            capillary: 5,
            last: Some(slosh_solver::StepLimit::Capillary),
            ..Default::default()
        },
        snapshot_t: vec![0.0, 0.1 + 0.2],
        // A head without liquid next to it stays `None` through the JSON.
        heads: Some(slosh_run::output::heads::HeadHeights {
            band_m: 0.02,
            head_x_m: [-0.2, 0.2],
            z_bottom_m: -0.15,
            z_roof_m: 0.15,
            z_fill_m: -0.05,
            z_start_m: [Some(-0.06), None],
            z_max_m: [Some(0.1 + 0.2), None],
            t_max_s: [Some(1.25), None],
            samples: 7,
        }),
    };
    write_checkpoint(&p, &ck, &driver).unwrap();
    let (ck2, d2) = read_checkpoint(&p).unwrap();
    assert_eq!(ck2, ck);
    assert_eq!(d2, driver);
    // Without the optional arrays.
    let mut bare = ck.clone();
    bare.rates.clear();
    bare.density_excess.clear();
    write_checkpoint(&p, &bare, &DriverState::default()).unwrap();
    let (ck3, _) = read_checkpoint(&p).unwrap();
    assert_eq!(ck3, bare);
    // Inconsistent lengths are refused before anything is written.
    let mut bad = ck.clone();
    bad.mass.pop();
    assert!(write_checkpoint(&p, &bad, &driver).is_err());
    assert_eq!(read_checkpoint(&p).unwrap().0, bare);
    // A damaged file is an error naming it.
    let mut bytes = std::fs::read(&p).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0xff;
    std::fs::write(&p, &bytes).unwrap();
    let e = read_checkpoint(&p).unwrap_err().to_string();
    assert!(e.contains("checkpoint.npz"), "{e}");
}

#[test]
fn snapshots_hold_the_asked_fields_and_a_valid_collection() {
    use slosh_run::output::{SnapshotField, SnapshotWriter};
    use slosh_solver::Snapshot;
    let dir = tempfile::tempdir().unwrap();
    let fields = SnapshotField::parse_list(&[
        "pressure".to_string(),
        "velocity".to_string(),
        "free_surface".to_string(),
        "pressure".to_string(),
    ])
    .unwrap();
    assert_eq!(
        fields,
        vec![
            SnapshotField::Pressure,
            SnapshotField::Velocity,
            SnapshotField::FreeSurface
        ]
    );
    let e = SnapshotField::parse_list(&["vorticity".to_string()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("vorticity") && e.contains("free_surface"), "{e}");
    let n = 11;
    let snap = |t: f64| Snapshot {
        t,
        position: (0..n).map(|i| [i as f32, 0.5, -1.0]).collect(),
        velocity: (0..n).map(|i| [0.0, i as f32 * 0.1, t as f32]).collect(),
        density: vec![1000.0; n],
        pressure: (0..n).map(|i| 9.81 * i as f32).collect(),
        mass: vec![0.001; n],
        free_surface: None,
        normal: None,
        shifting: None,
    };
    let mut w = SnapshotWriter::new(dir.path(), fields.clone(), vec![]).unwrap();
    assert_eq!(w.write(&snap(0.0)).unwrap(), "snapshots/snap_00001.vtu");
    assert_eq!(w.write(&snap(0.25)).unwrap(), "snapshots/snap_00002.vtu");
    assert_eq!(w.missing_fields(), &["free_surface"]);
    let data =
        slosh_case::vtu::read_points_vtu(&dir.path().join("snapshots/snap_00002.vtu")).unwrap();
    assert_eq!(data.points, snap(0.25).position);
    // Only the asked fields that exist: pressure and velocity, not density.
    assert_eq!(data.scalars.len(), 1);
    assert_eq!(data.scalars[0].0, "pressure");
    assert_eq!(data.scalars[0].1, snap(0.25).pressure);
    assert_eq!(data.vectors[0].1, snap(0.25).velocity);
    assert!(data.ints.is_empty());
    let pvd = std::fs::read_to_string(dir.path().join("snapshots.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 2);
    assert!(pvd.contains("snapshots/snap_00002.vtu") && pvd.contains("0.25"));
    // Continuing after one earlier snapshot numbers the next one 2.
    let mut w2 = SnapshotWriter::new(
        dir.path(),
        fields,
        vec![(0.0, "snapshots/snap_00001.vtu".into())],
    )
    .unwrap();
    assert_eq!(w2.write(&snap(0.5)).unwrap(), "snapshots/snap_00002.vtu");
    assert_eq!(w2.entries().len(), 2);
}

#[test]
fn numbers_round_trip_and_stay_short() {
    use slosh_run::output::fmt_num;
    for v in [
        0.0,
        1e-300,
        -3.128051678791266e-8,
        1.0 / 3.0,
        12345.678,
        1e20,
        f64::MIN_POSITIVE,
        5e-324,
        -2.4557209035394423,
        9.999999999999999e-5,
    ] {
        let s = fmt_num(v);
        assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
        assert!(s.len() <= 24, "{s}");
    }
    assert_eq!(fmt_num(0.0), "0");
    assert_eq!(fmt_num(0.25), "0.25");
    assert_eq!(fmt_num(3e-8), "3e-8");
}
