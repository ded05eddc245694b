//! `slosh run` draws its plots at the end, `slosh report` redraws them:
//! valid PNG and SVG files, with no system font to be found.

use std::path::Path;

mod common;
use common::{assert_refused, run_scene_ok, slosh};

/// A tiny pitched box, a few tens of steps.
const TINY: &str = r#"
name = "tiny"
[tank]
shape = "box"
size = [0.4, 0.1, 0.3]
[fill]
level = -0.05
[resolution]
dr = 0.02
[motion.rotation]
axis = [0.0, 1.0, 0.0]
amplitude_deg = 2.0
frequency = 5.0
start = 0.0
ramp_periods = 0.0
[time]
end = 0.04
"#;

fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: not a PNG",
        path.display()
    );
    assert_eq!(&b[12..16], b"IHDR", "{}: no IHDR first", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

fn svg_root(path: &Path) -> String {
    let s = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&s).unwrap();
    doc.root_element().tag_name().name().to_string()
}

#[test]
fn run_writes_its_plots_and_report_redraws_them_without_system_fonts() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tiny.toml");
    std::fs::write(&scene, TINY).unwrap();
    let run_dir = dir.path().join("run");
    // No font configuration to be found: the font is in the binary.
    let no_fonts = [
        ("FONTCONFIG_FILE", "/nonexistent/fonts.conf"),
        ("FONTCONFIG_PATH", "/nonexistent"),
    ];
    let res = slosh()
        .args([
            "run",
            scene.to_str().unwrap(),
            "-o",
            run_dir.to_str().unwrap(),
            "--progress",
            "quiet",
        ])
        .args(["--backend", "cpu"])
        .envs(no_fonts)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&res.stdout);
    assert!(
        res.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&res.stderr)
    );
    assert!(out.contains("plots (PNG and SVG): "), "{out}");
    let plots = run_dir.join("plots");
    let sizes = [
        ("motion_moment", (1200, 900)),
        ("energy", (1200, 700)),
        ("guards", (1200, 700)),
    ];
    for (stem, size) in sizes {
        assert!(
            out.contains(&plots.join(format!("{stem}.png")).display().to_string()),
            "{out}"
        );
        assert_eq!(png_size(&plots.join(format!("{stem}.png"))), size, "{stem}");
        assert_eq!(
            svg_root(&plots.join(format!("{stem}.svg"))),
            "svg",
            "{stem}"
        );
    }
    // The moment panel's label names the non-dimensional moment.
    let svg = std::fs::read_to_string(plots.join("motion_moment.svg")).unwrap();
    assert!(svg.contains("filtered moment M*") && svg.contains("motion angle (deg)"));

    // slosh report redraws them (a fresh folder: nothing left from the run).
    std::fs::remove_dir_all(&plots).unwrap();
    let res = slosh()
        .args(["report", run_dir.to_str().unwrap()])
        .envs(no_fonts)
        .output()
        .unwrap();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&res.stdout).lines().count(), 6);
    assert_eq!(png_size(&plots.join("energy.png")), (1200, 700));

    // --no-report: no plots.
    let quiet = dir.path().join("quiet");
    let res = slosh()
        .args([
            "run",
            scene.to_str().unwrap(),
            "-o",
            quiet.to_str().unwrap(),
            "--progress",
            "quiet",
        ])
        .args(["--backend", "cpu", "--no-report", "--t-end", "0.01"])
        .output()
        .unwrap();
    assert!(res.status.success());
    assert!(!quiet.join("plots").exists());

    assert_refused(
        &["report", dir.path().to_str().unwrap()],
        &["not a run folder"],
    );
}

#[test]
fn a_translating_motion_is_drawn_as_the_pivot_displacement() {
    // The tiny box surged instead of pitched: no rotation angle to draw,
    // the displacement (mm) instead, above the moment.
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("surge.toml");
    let surge = TINY.replace(
        "[motion.rotation]\naxis = [0.0, 1.0, 0.0]\namplitude_deg = 2.0\n",
        "[motion.translation]\namplitude = [0.01, 0.0, 0.0]\n",
    );
    assert!(surge.contains("[motion.translation]"));
    std::fs::write(&scene, surge).unwrap();
    let run_dir = dir.path().join("run");
    run_scene_ok(
        &scene,
        &run_dir,
        &["--progress", "quiet", "--backend", "cpu"],
    );
    let plots = run_dir.join("plots");
    assert_eq!(png_size(&plots.join("motion_moment.png")), (1200, 900));
    let svg = std::fs::read_to_string(plots.join("motion_moment.svg")).unwrap();
    assert!(svg.contains("pivot displacement (mm)") && svg.contains("dx (world frame)"));
    assert!(!svg.contains("motion angle (deg)"));
    // The column the panel draws: x = a sin(2 pi f t), a = 10 mm, f = 5 Hz.
    let text = std::fs::read_to_string(run_dir.join("timeseries.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (it, ix) = (0, head.iter().position(|h| *h == "dx").unwrap());
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
        let want = 0.01 * (2.0 * std::f64::consts::PI * 5.0 * v[it]).sin();
        assert!(
            (v[ix] - want).abs() < 1e-12,
            "t = {}: {} vs {want}",
            v[it],
            v[ix]
        );
    }
}
