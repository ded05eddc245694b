//! The files of `slosh modes` (docs/modes.md): `modes.json`, the shapes on
//! the free surface as `modes_surface.csv` (numpy, spreadsheets) and
//! `modes_surface.vtk` (ParaView: legacy VTK, quads with one point field
//! per mode).

use crate::error::{ModesError, Result};
use crate::{Options, SceneModes};
use slosh_case::fsutil::write_atomic;
use std::fmt::Write as _;
use std::path::Path;

/// File names in the output folder.
pub const JSON: &str = "modes.json";
/// See [`JSON`].
pub const CSV: &str = "modes_surface.csv";
/// See [`JSON`].
pub const VTK: &str = "modes_surface.vtk";

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ModesError + '_ {
    move |source| ModesError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// `modes.json`: the scene, the options, the discretisation and the
/// modes (numbers in SI units).
pub fn json(m: &SceneModes, scene_name: &str, opts: &Options) -> serde_json::Value {
    serde_json::json!({
        "scene": scene_name,
        "level_m": m.level,
        "liquid_volume_m3": m.volume,
        "gravity_m_s2": m.gravity,
        "options": opts,
        "discretisation": m.modes.discretisation,
        "modes": m.modes.modes,
        "forcing": m.forcing,
        "files": { "surface_csv": CSV, "surface_vtk": VTK },
    })
}

/// Write `modes.json`, the CSV and the VTK file into `dir` (created).
pub fn write_all(dir: &Path, m: &SceneModes, scene_name: &str, opts: &Options) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let j = serde_json::to_string_pretty(&json(m, scene_name, opts))
        .expect("plain numbers and strings");
    let p = dir.join(JSON);
    write_atomic(&p, (j + "\n").as_bytes()).map_err(io(&p))?;
    let p = dir.join(CSV);
    write_atomic(&p, csv(m).as_bytes()).map_err(io(&p))?;
    let p = dir.join(VTK);
    write_atomic(&p, vtk(m, scene_name).as_bytes()).map_err(io(&p))?;
    Ok(())
}

/// The surface table: `x,y,z,weight,mode_1,...` one row per surface node.
pub fn csv(m: &SceneModes) -> String {
    let s = &m.modes.surface;
    let mut out = String::from("x,y,z,weight");
    for k in 1..=s.shapes.len() {
        let _ = write!(out, ",mode_{k}");
    }
    out.push('\n');
    for (i, p) in s.points.iter().enumerate() {
        let _ = write!(out, "{:e},{:e},{:e},{:e}", p[0], p[1], p[2], s.weights[i]);
        for sh in &s.shapes {
            let _ = write!(out, ",{:e}", sh[i]);
        }
        out.push('\n');
    }
    out
}

/// The surface as a legacy ASCII VTK unstructured grid of quads.
pub fn vtk(m: &SceneModes, scene_name: &str) -> String {
    let s = &m.modes.surface;
    let mut out = String::new();
    let title: String = scene_name
        .chars()
        .filter(|c| !c.is_control())
        .take(200)
        .collect();
    let _ = writeln!(out, "# vtk DataFile Version 3.0");
    let _ = writeln!(out, "slosh modes: {title}");
    let _ = writeln!(out, "ASCII\nDATASET UNSTRUCTURED_GRID");
    let _ = writeln!(out, "POINTS {} double", s.points.len());
    for p in &s.points {
        let _ = writeln!(out, "{:e} {:e} {:e}", p[0], p[1], p[2]);
    }
    let _ = writeln!(out, "CELLS {} {}", s.quads.len(), 5 * s.quads.len());
    for q in &s.quads {
        let _ = writeln!(out, "4 {} {} {} {}", q[0], q[1], q[2], q[3]);
    }
    let _ = writeln!(out, "CELL_TYPES {}", s.quads.len());
    for _ in &s.quads {
        out.push_str("9\n");
    }
    let _ = writeln!(out, "POINT_DATA {}", s.points.len());
    for (k, sh) in s.shapes.iter().enumerate() {
        let _ = writeln!(out, "SCALARS mode_{} double 1\nLOOKUP_TABLE default", k + 1);
        for v in sh {
            let _ = writeln!(out, "{v:e}");
        }
    }
    out
}
