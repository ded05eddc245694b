//! The tank as the seeder needs it: signed distance, volumes, fill level,
//! depth below the centre, and the wall surface for boundary elements.

use crate::error::{Result, SeedError};
use crate::vec3::centre;
use slosh_case::scene::{self, LengthUnit, Transform};
use slosh_case::Scene;
use slosh_geom::check::MeshReport;
use slosh_geom::prepare::{load_mesh, PrepareOptions, Prepared};
use slosh_geom::shapes::{Baffle, Tank as GeomTank};
use slosh_geom::{
    clip, Aabb, BoundaryElements, CylinderAxis, GeomError, Heads, Mesh, MeshSdf, Sdf, Shape, Units,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Where the tank came from, and what answers its volume queries.
enum Source {
    /// An analytic shape (exact volumes).
    Analytic(GeomTank),
    /// A closed triangle mesh (volumes exact for the polyhedron).
    Mesh { mesh: Box<Mesh>, sdf: Box<MeshSdf> },
}

/// A tank ready for seeding.
///
/// Built by [`build_tank`]. Volumes are exact for analytic shapes and exact
/// for the polyhedron of a mesh tank. The boundary elements depend on the
/// particle spacing, which may depend on the fill, so they are made on
/// demand by [`TankGeometry::boundary_elements`].
pub struct TankGeometry {
    source: Source,
    /// Tank volume (m^3).
    pub volume: f64,
    /// Bounding box in the tank frame (m).
    pub bbox: Aabb,
    /// SHA-256 (hex) of each input file, by path as written in the scene.
    pub input_hashes: BTreeMap<String, String>,
    /// Findings worth reporting (mesh repairs, open components, ...).
    pub warnings: Vec<String>,
    /// Topology report of a mesh tank after repair (`None` for analytic tanks).
    pub mesh_report: Option<MeshReport>,
}

impl TankGeometry {
    /// Signed distance of the tank (negative in the fluid region; baffle
    /// plates count as walls).
    pub fn sdf(&self) -> &dyn Sdf {
        match &self.source {
            Source::Analytic(t) => t,
            Source::Mesh { sdf, .. } => sdf.as_ref(),
        }
    }

    /// The analytic tank, when the tank is one.
    pub fn analytic(&self) -> Option<&GeomTank> {
        match &self.source {
            Source::Analytic(t) => Some(t),
            Source::Mesh { .. } => None,
        }
    }

    /// True when the tank shape is convex (all analytic shapes; baffles do
    /// not change the volume test this is used for).
    pub fn is_convex(&self) -> bool {
        matches!(self.source, Source::Analytic(_))
    }

    /// Volume of the tank below the horizontal plane `z = level` (m^3).
    pub fn volume_below(&self, level: f64) -> f64 {
        match &self.source {
            Source::Analytic(t) => t.volume_below(level),
            Source::Mesh { mesh, .. } => clip::volume_below(mesh, level),
        }
    }

    /// Height `z` of the wall directly below the tank's centre (the centre
    /// of the bounding box for a mesh), from which the liquid depth is
    /// measured.
    pub fn bottom_below_centre(&self) -> f64 {
        match &self.source {
            Source::Analytic(t) => t.lowest_z_at_centre(),
            Source::Mesh { sdf, .. } => {
                let [cx, cy, _] = centre(&self.bbox);
                sdf.lowest_z(cx, cy).unwrap_or(self.bbox.min[2])
            }
        }
    }

    /// True when `p` lies inside the tank (signed distance `<= 0`).
    pub fn contains(&self, p: [f64; 3]) -> bool {
        self.sdf().signed_distance(p) <= 0.0
    }

    /// The wall surface used for boundary elements of size `size`:
    /// the analytic tessellation (walls closed and outward, baffles
    /// two-sided), or the repaired mesh.
    pub fn wall_mesh(&self, size: f64) -> Result<Mesh> {
        match &self.source {
            Source::Analytic(t) => t
                .tessellate(size)
                .map_err(|e| geom("resolution.element_size", e)),
            Source::Mesh { mesh, .. } => Ok(mesh.as_ref().clone()),
        }
    }

    /// Boundary elements of the wall of about `size^2` area each (m).
    pub fn boundary_elements(&self, size: f64) -> Result<BoundaryElements> {
        let mesh = self.wall_mesh(size)?;
        BoundaryElements::from_mesh(&mesh, size).map_err(|e| geom("resolution.element_size", e))
    }
}

fn geom(field: &str, source: GeomError) -> SeedError {
    SeedError::Geometry {
        field: field.to_string(),
        source,
    }
}

/// The analytic shape of a scene tank (`None` for a mesh tank), with
/// torispherical defaults resolved (crown = diameter, knuckle = 10 % of the
/// diameter).
pub fn analytic_tank(tank: &scene::Tank) -> Option<GeomTank> {
    let baffles = |b: &[scene::Baffle]| -> Vec<Baffle> {
        b.iter()
            .map(|b| Baffle {
                position: b.position,
                hole_radius: b.hole_radius,
            })
            .collect()
    };
    match tank {
        scene::Tank::Cylinder {
            radius,
            length,
            axis,
            heads,
            crown_radius,
            knuckle_radius,
            baffles: bf,
        } => {
            let heads = match heads {
                scene::Heads::Flat => Heads::Flat,
                scene::Heads::Hemispherical => Heads::Hemispherical,
                scene::Heads::Ellipsoidal => Heads::Ellipsoidal,
                scene::Heads::Torispherical => {
                    let (crown, knuckle) =
                        Heads::torispherical_radii(*radius, *crown_radius, *knuckle_radius);
                    Heads::Torispherical { crown, knuckle }
                }
            };
            Some(GeomTank {
                shape: Shape::Cylinder {
                    radius: *radius,
                    length: *length,
                    axis: match axis {
                        scene::Axis::X => CylinderAxis::X,
                        scene::Axis::Z => CylinderAxis::Z,
                    },
                    heads,
                },
                baffles: baffles(bf),
            })
        }
        scene::Tank::Box { size, baffles: bf } => Some(GeomTank {
            shape: Shape::Box { size: *size },
            baffles: baffles(bf),
        }),
        scene::Tank::Sphere { radius } => Some(GeomTank::new(Shape::Sphere { radius: *radius })),
        scene::Tank::Mesh { .. } => None,
    }
}

/// Scene field of a geometry parameter name.
fn tank_field(name: &str) -> String {
    match name {
        "heads.crown" => "tank.crown_radius".into(),
        "heads.knuckle" => "tank.knuckle_radius".into(),
        n => format!("tank.{n}"),
    }
}

/// Where a scene path points: relative paths are taken from `scene_dir`
/// when the file exists there, else as written (a scene read by
/// `Scene::from_file` has its paths resolved already).
pub fn resolve_input(path: &Path, scene_dir: &Path) -> PathBuf {
    if path.is_relative() {
        let joined = scene_dir.join(path);
        if joined.exists() {
            return joined;
        }
    }
    path.to_path_buf()
}

fn units(u: LengthUnit) -> Units {
    match u {
        LengthUnit::M => Units::M,
        LengthUnit::Cm => Units::Cm,
        LengthUnit::Mm => Units::Mm,
        LengthUnit::In => Units::In,
    }
}

/// Read, convert, transform, weld, orient and check a mesh tank.
fn mesh_tank(
    path: &Path,
    file: &Path,
    unit: LengthUnit,
    transform: &Transform,
    orient: bool,
    weld_tolerance: f64,
) -> Result<TankGeometry> {
    let field = "tank.path";
    if !file.is_file() {
        return Err(SeedError::invalid(
            field,
            format!("file not found: {}", file.display()),
        ));
    }
    let opts = PrepareOptions {
        units: units(unit),
        scale: transform.scale,
        rotate_deg: transform.rotate_deg,
        translate: transform.translate,
        weld_relative: weld_tolerance,
        orient,
    };
    let Prepared { mesh, report, log } = load_mesh(file, &opts).map_err(|e| geom(field, e))?;
    let mut warnings = log.reader_notes;
    if log.vertices_merged > 0 {
        warnings.push(format!(
            "welded {} vertices (tolerance {:e} m)",
            log.vertices_merged, log.weld_tolerance
        ));
    }
    if log.degenerate_removed > 0 {
        warnings.push(format!(
            "removed {} degenerate triangles",
            log.degenerate_removed
        ));
    }
    if let Some(r) = log.orient {
        if r.flipped > 0 {
            warnings.push(format!("re-oriented {} triangles outward", r.flipped));
        }
        warnings.extend(r.warnings);
    }
    if !report.closed {
        return Err(SeedError::invalid(
            field,
            format!(
                "{}: the mesh is not closed ({} boundary edges, {} non-manifold edges); \
                 the fill volume needs a closed tank",
                file.display(),
                report.boundary_edges,
                report.non_manifold_edges
            ),
        ));
    }
    if !report.outward {
        return Err(SeedError::invalid(
            field,
            format!(
                "{}: the mesh is not consistently oriented outward (volume {:e} m^3); \
                 set tank.orient = true",
                file.display(),
                report.volume
            ),
        ));
    }
    let sdf = MeshSdf::new(&mesh).map_err(|e| geom(field, e))?;
    warnings.extend(sdf.warnings().iter().cloned());
    let hash = slosh_case::fsutil::sha256_file(file)
        .map_err(|e| SeedError::invalid(field, format!("cannot hash {}: {e}", file.display())))?;
    let mut input_hashes = BTreeMap::new();
    input_hashes.insert(path.display().to_string(), hash);
    Ok(TankGeometry {
        volume: report.volume,
        bbox: report.bbox,
        input_hashes,
        warnings,
        mesh_report: Some(report),
        source: Source::Mesh {
            mesh: Box::new(mesh),
            sdf: Box::new(sdf),
        },
    })
}

/// Build the tank of `scene`: the analytic shape of `scene.tank`, or the
/// mesh file (read, unit-converted, transformed as scale, then rotations
/// about x, y, z, then translation; welded, degenerate triangles removed,
/// oriented outward when `orient`, checked closed and outward). Relative
/// mesh paths are resolved with [`resolve_input`].
pub fn build_tank(scene: &Scene, scene_dir: &Path) -> Result<TankGeometry> {
    match &scene.tank {
        scene::Tank::Mesh {
            path,
            units,
            transform,
            orient,
            weld_tolerance,
        } => {
            let file = resolve_input(path, scene_dir);
            mesh_tank(path, &file, *units, transform, *orient, *weld_tolerance)
        }
        other => {
            let tank = analytic_tank(other).expect("not a mesh tank");
            tank.validate().map_err(|e| match e {
                GeomError::InvalidParameter { name, msg } => {
                    SeedError::invalid(tank_field(&name), msg)
                }
                e => geom("tank", e),
            })?;
            Ok(TankGeometry {
                volume: tank.volume(),
                bbox: tank.bbox(),
                input_hashes: BTreeMap::new(),
                warnings: Vec::new(),
                mesh_report: None,
                source: Source::Analytic(tank),
            })
        }
    }
}
