//! Boundary elements of the walls (the tank's surface) and of the
//! obstacles' faces, and their arrays in the case file.

use crate::error::{Result, SeedError};
use crate::tank::TankGeometry;
use crate::vec3::to_f32;
use slosh_case::{BoundaryArrays, Scene};
use slosh_geom::{Aabb, BoundaryElements, Mesh, Shape};

/// A stage of [`crate::seed`]: boundary elements with edges of at most
/// `element_size` (m), of the walls (the analytic tessellation or the
/// mesh, group `wall` when it has none), then of the obstacles.
pub(crate) fn boundary_elements(
    scene: &Scene,
    tank: &TankGeometry,
    obstacles: &[Aabb],
    element_size: f64,
) -> Result<BoundaryElements> {
    // Boundary elements: walls, then obstacles.
    let mut wall = tank.wall_mesh(element_size)?;
    if wall.group_names.is_empty() {
        wall.group_names.push("wall".into());
        wall.group = vec![0; wall.triangles.len()];
    }
    if !obstacles.is_empty() {
        append(&mut wall, &obstacle_mesh(scene, obstacles, element_size)?);
    }
    let el: BoundaryElements =
        BoundaryElements::from_mesh(&wall, element_size).map_err(|e| SeedError::Geometry {
            field: "resolution.element_size".into(),
            source: e,
        })?;
    Ok(el)
}

/// The elements as the case file stores them (single precision).
pub(crate) fn boundary_arrays(el: &BoundaryElements) -> BoundaryArrays {
    let f32v = |v: &[[f64; 3]]| -> Vec<[f32; 3]> { v.iter().map(|p| to_f32(*p)).collect() };
    BoundaryArrays {
        centroid: f32v(&el.centroid),
        normal: f32v(&el.normal),
        tangent: f32v(&el.tangent),
        area: el.area.iter().map(|&a| a as f32).collect(),
        group: el.group.clone(),
    }
}

/// Tessellated obstacle boxes, normals into the box (out of the fluid),
/// one group per obstacle.
fn obstacle_mesh(scene: &Scene, boxes: &[Aabb], size: f64) -> Result<Mesh> {
    let mut mesh = Mesh::default();
    for (i, b) in boxes.iter().enumerate() {
        let s = b.size();
        let m = Shape::Box { size: s }
            .tessellate(size)
            .map_err(|e| SeedError::Geometry {
                field: format!("obstacles[{i}]"),
                source: e,
            })?;
        let name = scene.obstacles[i]
            .name
            .clone()
            .unwrap_or_else(|| format!("obstacle{i}"));
        let g = mesh.group_names.len() as u32;
        mesh.group_names.push(name);
        let base = mesh.vertices.len() as u32;
        let c = [0, 1, 2].map(|k| 0.5 * (b.min[k] + b.max[k]));
        mesh.vertices.extend(
            m.vertices
                .iter()
                .map(|v| [v[0] + c[0], v[1] + c[1], v[2] + c[2]]),
        );
        for t in &m.triangles {
            // Reversed winding: the normal points into the solid box.
            mesh.triangles.push([t[0] + base, t[2] + base, t[1] + base]);
            mesh.group.push(g);
        }
    }
    Ok(mesh)
}

fn append(mesh: &mut Mesh, other: &Mesh) {
    let base = mesh.vertices.len() as u32;
    let gbase = mesh.group_names.len() as u32;
    mesh.vertices.extend_from_slice(&other.vertices);
    mesh.group_names.extend(other.group_names.iter().cloned());
    let has_groups = other.group.len() == other.triangles.len();
    for (t, tri) in other.triangles.iter().enumerate() {
        mesh.triangles
            .push([tri[0] + base, tri[1] + base, tri[2] + base]);
        mesh.group
            .push(gbase + if has_groups { other.group[t] } else { 0 });
    }
    if other.group_names.is_empty() && !other.triangles.is_empty() {
        mesh.group_names.push("wall".into());
    }
}
