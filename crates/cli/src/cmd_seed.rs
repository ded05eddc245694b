//! `slosh seed`: a scene into a packed case file.

use anyhow::{bail, Context, Result};
use clap::Args;
use slosh_case::{Case, Scene};
use std::path::{Path, PathBuf};

/// Arguments of `slosh seed`.
#[derive(Args, Debug)]
pub struct SeedArgs {
    /// Scene file (TOML); see docs/scene.md.
    pub scene: PathBuf,
    /// Case file to write (.npz).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write `fluid.vtu` and `walls.vtu` previews into this folder.
    #[arg(long)]
    pub vtu: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Overwrite existing outputs.
    #[arg(long)]
    pub force: bool,
}

/// Read, validate and seed a scene file.
pub fn seed_scene_file(path: &Path) -> Result<(Case, slosh_seed::SeedReport)> {
    let scene = Scene::from_file(path)?;
    // The check names the key; the file is named here.
    scene
        .validate()
        .with_context(|| path.display().to_string())?;
    let dir = path.parent().unwrap_or(Path::new("."));
    seed_scene(&scene, dir)
}

/// Seed a validated scene whose relative paths are resolved against `dir`.
pub fn seed_scene(scene: &Scene, dir: &Path) -> Result<(Case, slosh_seed::SeedReport)> {
    let (case, report) = slosh_seed::seed(scene, dir).context("seeding")?;
    Ok((case, report))
}

pub fn run(a: SeedArgs) -> Result<()> {
    if a.output.exists() && !a.force {
        bail!("{} exists; use --force to overwrite", a.output.display());
    }
    let (case, report) = seed_scene_file(&a.scene)?;
    case.write(&a.output)
        .with_context(|| format!("writing {}", a.output.display()))?;
    let mut written = vec![a.output.display().to_string()];
    if let Some(dir) = &a.vtu {
        written.extend(write_previews(&case, dir, a.force)?);
    }
    if a.json {
        let v = serde_json::json!({ "report": report, "outputs": written });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("{}", slosh_seed::format_report(&report));
        for w in &written {
            println!("  wrote {w}");
        }
    }
    Ok(())
}

/// `fluid.vtu` (positions, density, mass) and `walls.vtu` (element
/// centroids with normal, tangent, area, group) for ParaView.
pub fn write_previews(case: &Case, dir: &Path, force: bool) -> Result<Vec<String>> {
    use slosh_case::vtu::{write_points_vtu, VtuField};
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let fluid = dir.join("fluid.vtu");
    let walls = dir.join("walls.vtu");
    for p in [&fluid, &walls] {
        if p.exists() && !force {
            bail!("{} exists; use --force to overwrite", p.display());
        }
    }
    let f = &case.fluid;
    let mut fields = vec![
        VtuField::Scalar("density", &f.density),
        VtuField::Scalar("mass", &f.mass),
    ];
    if !f.velocity.is_empty() {
        fields.push(VtuField::Vector("velocity", &f.velocity));
    }
    write_points_vtu(&fluid, &f.position, &fields)?;
    let b = &case.boundary;
    write_points_vtu(
        &walls,
        &b.centroid,
        &[
            VtuField::Vector("normal", &b.normal),
            VtuField::Vector("tangent", &b.tangent),
            VtuField::Scalar("area", &b.area),
            VtuField::Int("group", &b.group),
        ],
    )?;
    Ok(vec![
        fluid.display().to_string(),
        walls.display().to_string(),
    ])
}
