//! `slosh mesh`: read or build a tank, check it, write its boundary elements.

use crate::shape_args::ShapeArgs;
use anyhow::{bail, Context, Result};
use clap::Args;
use serde::Serialize;
use slosh_geom::check::MeshReport;
use slosh_geom::elements::ElementStats;
use slosh_geom::prepare::{load_mesh, PrepareLog, PrepareOptions};
use slosh_geom::{BoundaryElements, Mesh, Units};
use std::path::{Path, PathBuf};

/// Arguments of `slosh mesh`.
#[derive(Args, Debug)]
pub struct MeshArgs {
    /// Mesh file (STL, OBJ, gmsh MSH). Without it, an analytic shape is
    /// built (`--shape`, default: the seed's cylinder R 0.175 m, L 0.89 m).
    pub file: Option<PathBuf>,
    #[command(flatten)]
    pub shape: ShapeArgs,
    /// Unit of the file's coordinates: m, cm, mm or in.
    #[arg(long, default_value = "m")]
    pub units: String,
    /// Boundary-element size (m): elements of about its square in area.
    /// Default: the mean edge of the mesh (0.01 m for an analytic shape).
    #[arg(long, conflicts_with = "dr")]
    pub element_size: Option<f64>,
    /// Particle spacing (m); elements are sized to it, as `slosh seed`
    /// does with `resolution.element_size = 1`.
    #[arg(long)]
    pub dr: Option<f64>,
    /// `fix` re-orients triangles so normals point out of the fluid.
    #[arg(long, value_parser = ["fix", "keep"], default_value = "keep")]
    pub orient: String,
    /// Output: `x.npz`, `x.vtu`, or a stem `x` for both.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Overwrite existing outputs.
    #[arg(long)]
    pub force: bool,
}

/// The summary printed by `slosh mesh`.
#[derive(Debug, Serialize)]
pub struct MeshSummary {
    pub source: String,
    pub mesh: MeshReport,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preparation: Option<PrepareLog>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact: Option<ExactFigures>,
    pub elements: ElementSummary,
    pub outputs: Vec<String>,
}

/// Exact area and volume of an analytic shape against its tessellation.
#[derive(Debug, Serialize)]
pub struct ExactFigures {
    pub area: f64,
    pub volume: f64,
    pub area_rel_error: f64,
    pub volume_rel_error: f64,
}

/// Boundary-element statistics.
#[derive(Debug, Serialize)]
pub struct ElementSummary {
    pub count: usize,
    /// The element size `s` (m); elements have about `s^2` area.
    pub target_size: f64,
    pub total_area: f64,
    pub area_min: f64,
    pub area_mean: f64,
    pub area_max: f64,
    /// Element areas over `s^2`.
    pub area_min_rel: f64,
    pub area_mean_rel: f64,
    pub area_max_rel: f64,
    /// Share of elements with area in `[0.5, 1.5] s^2`.
    pub in_range_share: f64,
    /// Largest distance from an element's centroid to its boundary, over `s`.
    pub max_radius_rel: f64,
    /// |sum n s| / sum s: 0 for a closed surface.
    pub closure_residual: f64,
    pub groups: Vec<String>,
    /// What the element builder did (regions by kind, small elements...).
    pub stats: ElementStats,
}

pub fn run(a: MeshArgs) -> Result<()> {
    let (source, mesh, prep, exact) = match &a.file {
        Some(path) => {
            let units: Units = a.units.parse().map_err(anyhow::Error::msg)?;
            let opts = PrepareOptions {
                units,
                orient: a.orient == "fix",
                ..PrepareOptions::default()
            };
            let p = load_mesh(path, &opts)?;
            (path.display().to_string(), p.mesh, Some(p.log), None)
        }
        None => {
            let tank = a.shape.to_geom()?;
            let size = a.element_size.or(a.dr).unwrap_or(0.01);
            let mesh = tank.tessellate(size)?;
            let ex_area = tank.area();
            let ex_vol = tank.volume();
            let exact = ExactFigures {
                area: ex_area,
                volume: ex_vol,
                area_rel_error: (mesh.area() - ex_area) / ex_area,
                volume_rel_error: (mesh.volume() - ex_vol) / ex_vol,
            };
            (a.shape.describe(), mesh, None, Some(exact))
        }
    };
    let report = mesh.check();
    let target = a
        .element_size
        .or(a.dr)
        .unwrap_or(report.edge_mean.max(f64::MIN_POSITIVE));
    if !(target > 0.0 && target.is_finite()) {
        bail!("--element-size/--dr must be a positive length, got {target}");
    }
    let (elements, stats) = BoundaryElements::from_mesh_with_stats(&mesh, target)
        .with_context(|| format!("boundary elements of {source}"))?;
    let el = element_summary(&elements, &stats, target);

    let mut outputs = Vec::new();
    if let Some(out) = &a.output {
        for path in output_paths(out) {
            if path.exists() && !a.force {
                bail!("{} exists; use --force to overwrite", path.display());
            }
            if path.extension().is_some_and(|e| e == "npz") {
                write_elements_npz(&path, &elements)?;
            } else {
                write_elements_vtu(&path, &elements)?;
            }
            outputs.push(path.display().to_string());
        }
    }
    let summary = MeshSummary {
        source,
        mesh: report,
        preparation: prep,
        exact,
        elements: el,
        outputs,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_summary(&summary, &mesh);
    }
    Ok(())
}

fn output_paths(out: &Path) -> Vec<PathBuf> {
    match out.extension().and_then(|e| e.to_str()) {
        Some("npz") | Some("vtu") => vec![out.to_path_buf()],
        _ => vec![out.with_extension("npz"), out.with_extension("vtu")],
    }
}

fn element_summary(e: &BoundaryElements, stats: &ElementStats, target: f64) -> ElementSummary {
    let total = e.total_area();
    let (mut amin, mut amax) = (f64::INFINITY, 0.0f64);
    for &s in &e.area {
        amin = amin.min(s);
        amax = amax.max(s);
    }
    let amin = if e.is_empty() { 0.0 } else { amin };
    let mean = total / e.len().max(1) as f64;
    let s2 = target * target;
    let in_range = e.len() - stats.small_elements - stats.large_elements;
    let v = e.area_vector_sum();
    let res = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() / total.max(f64::MIN_POSITIVE);
    ElementSummary {
        count: e.len(),
        target_size: target,
        total_area: total,
        area_min: amin,
        area_mean: mean,
        area_max: amax,
        area_min_rel: amin / s2,
        area_mean_rel: mean / s2,
        area_max_rel: amax / s2,
        in_range_share: in_range as f64 / e.len().max(1) as f64,
        max_radius_rel: stats.max_radius / target,
        closure_residual: res,
        groups: e.group_names.clone(),
        stats: *stats,
    }
}

fn to_f32(v: &[[f64; 3]]) -> Vec<[f32; 3]> {
    v.iter().map(|p| p.map(|x| x as f32)).collect()
}

/// Elements as one array per field: `centroid`, `normal`, `tangent` (m x 3,
/// f8), `area` (m, f8), `group` (m, u4) and `group_names.json`.
fn write_elements_npz(path: &Path, e: &BoundaryElements) -> Result<()> {
    use slosh_case::npz::NpzWriter;
    let flat = |v: &[[f64; 3]]| v.iter().flat_map(|p| *p).collect::<Vec<f64>>();
    let n = e.len();
    let mut w = NpzWriter::create(path)?;
    w.add_f64("centroid", &[n, 3], &flat(&e.centroid))?;
    w.add_f64("normal", &[n, 3], &flat(&e.normal))?;
    w.add_f64("tangent", &[n, 3], &flat(&e.tangent))?;
    w.add_f64("area", &[n], &e.area)?;
    w.add_u32("group", &[n], &e.group)?;
    w.add_json("group_names.json", &serde_json::json!(e.group_names))?;
    w.finish()?;
    Ok(())
}

fn write_elements_vtu(path: &Path, e: &BoundaryElements) -> Result<()> {
    use slosh_case::vtu::{write_points_vtu, VtuField};
    let area: Vec<f32> = e.area.iter().map(|&s| s as f32).collect();
    let normal = to_f32(&e.normal);
    let tangent = to_f32(&e.tangent);
    write_points_vtu(
        path,
        &to_f32(&e.centroid),
        &[
            VtuField::Vector("normal", &normal),
            VtuField::Vector("tangent", &tangent),
            VtuField::Scalar("area", &area),
            VtuField::Int("group", &e.group),
        ],
    )
    .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

fn print_summary(s: &MeshSummary, mesh: &Mesh) {
    let r = &s.mesh;
    println!("{}", s.source);
    println!(
        "  faces {}   vertices {}   groups {} ({})",
        r.n_triangles,
        r.n_vertices,
        r.n_groups,
        mesh.group_names.join(", ")
    );
    println!(
        "  closed {}   consistently oriented {}   outward {}   components {}",
        r.closed, r.consistently_oriented, r.outward, r.n_components
    );
    println!("  area {:.6e} m^2   volume {:.6e} m^3", r.area, r.volume);
    println!(
        "  bbox [{:.4}, {:.4}, {:.4}] .. [{:.4}, {:.4}, {:.4}] m",
        r.bbox.min[0], r.bbox.min[1], r.bbox.min[2], r.bbox.max[0], r.bbox.max[1], r.bbox.max[2]
    );
    println!(
        "  edges min {:.3e} mean {:.3e} max {:.3e} m",
        r.edge_min, r.edge_mean, r.edge_max
    );
    if let Some(ex) = &s.exact {
        println!(
            "  exact area {:.6e} (rel. error {:.2e})   exact volume {:.6e} (rel. error {:.2e})",
            ex.area, ex.area_rel_error, ex.volume, ex.volume_rel_error
        );
    }
    if let Some(p) = &s.preparation {
        println!(
            "  welded {} vertices (tol {:.1e} m), removed {} degenerate triangles",
            p.vertices_merged, p.weld_tolerance, p.degenerate_removed
        );
        for n in &p.reader_notes {
            println!("  note: {n}");
        }
        if let Some(o) = &p.orient {
            println!("  re-oriented: {} triangles flipped", o.flipped);
            for w in &o.warnings {
                println!("  warning: {w}");
            }
        }
    }
    let e = &s.elements;
    println!(
        "  boundary elements {} (size s = {:.3e} m), area {:.6e} m^2, closure residual {:.1e}",
        e.count, e.target_size, e.total_area, e.closure_residual
    );
    println!(
        "  element area / s^2 min {:.3} mean {:.3} max {:.3}, {:.1} % in [0.5, 1.5], radius <= {:.3} s",
        e.area_min_rel,
        e.area_mean_rel,
        e.area_max_rel,
        100.0 * e.in_range_share,
        e.max_radius_rel
    );
    let st = &e.stats;
    println!(
        "  regions: {} planar, {} cylindrical, {} spherical, {} clustered; {} elements below 0.5 s^2",
        st.planar_regions,
        st.cylindrical_regions,
        st.spherical_regions,
        st.clustered_regions,
        st.small_elements
    );
    for w in &r.warnings {
        println!("  warning: {w}");
    }
    for o in &s.outputs {
        println!("  wrote {o}");
    }
}
