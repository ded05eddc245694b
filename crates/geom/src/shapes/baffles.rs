//! Meshes of baffle plates: rings from the plate outline to its hole,
//! two-sided.

use super::tank::{PlateOutline, Tank};
use super::tessellate::{Builder, Ring, ZIP_CHORD, ZIP_DS};
use crate::error::{GeomError, Result};
use crate::mesh::Mesh;
use std::f64::consts::PI;

impl Tank {
    /// Mesh of baffle `k`, two-sided: the plate's triangles once with the
    /// normal along `+axis` and once more, on the same vertices, with the
    /// opposite winding, so boundary elements see a wall on both sides.
    /// Group `baffle_k`. The plate is an open surface; its outline lies on
    /// the tank wall but shares no vertex with the wall mesh.
    pub fn baffle_mesh(&self, k: usize, target_size: f64) -> Result<Mesh> {
        self.validate()?;
        if !(target_size.is_finite() && target_size > 0.0) {
            return Err(GeomError::param(
                "target_size",
                format!("must be positive, got {target_size}"),
            ));
        }
        let b = self.baffles[k];
        let (ax, u, v) = self.baffle_axes();
        let mut bl = Builder::default();
        let g = bl.group(&format!("baffle_{k}"));
        let point = |pu: f64, pv: f64| {
            let mut p = [0.0; 3];
            p[ax] = b.position;
            p[u] = pu;
            p[v] = pv;
            p
        };
        let h = b.hole_radius;
        match self.outline(&b) {
            PlateOutline::Circle(r) => circle_plate(&mut bl, g, &point, r, h, target_size),
            PlateOutline::Rect(hu, hv) => rect_plate(&mut bl, g, &point, [hu, hv], h, target_size),
        }
        Ok(two_sided(bl.mesh, ax, g))
    }
}

/// Where a plate point with in-plane coordinates `(u, v)` lies.
type PlanePoint<'a> = &'a dyn Fn(f64, f64) -> [f64; 3];

/// A disc plate of radius `r` with a hole of radius `h` (0 for none):
/// rings from the outline inwards to the hole (or the centre).
fn circle_plate(bl: &mut Builder, g: u32, point: PlanePoint, r: f64, h: f64, target_size: f64) {
    let m = (((r - h) / (ZIP_DS * target_size)).ceil() as usize).max(1);
    let mut prev: Option<Ring> = None;
    for i in 0..=m {
        let rr = r - (r - h) * i as f64 / m as f64;
        let ring: Ring = if rr <= 0.0 {
            vec![(bl.vertex(point(0.0, 0.0)), 0.0)]
        } else {
            bl.circle(rr, ZIP_CHORD * target_size, i % 2 == 1, |t| {
                point(rr * t.cos(), rr * t.sin())
            })
        };
        bl.chain(&mut prev, ring, g);
    }
}

/// A rectangular plate of half sides `half` with a hole of radius `h`:
/// outline samples (corners included) by angle, and rings that
/// interpolate between the hole circle and the rectangle. Quads of sides
/// `<= target / sqrt(2)` keep diagonals `<= target`.
fn rect_plate(
    bl: &mut Builder,
    g: u32,
    point: PlanePoint,
    half: [f64; 2],
    h: f64,
    target_size: f64,
) {
    let [hu, hv] = half;
    let cell = target_size / 2f64.sqrt();
    let nside = |len: f64| ((len / cell).ceil() as usize).max(1);
    let corners = [(hu, -hv), (hu, hv), (-hu, hv), (-hu, -hv)];
    let mut outline: Vec<(f64, f64)> = Vec::new();
    for c in 0..4 {
        let (x0, y0) = corners[c];
        let (x1, y1) = corners[(c + 1) % 4];
        let n = nside((x1 - x0).hypot(y1 - y0));
        for j in 0..n {
            let s = j as f64 / n as f64;
            outline.push((x0 + s * (x1 - x0), y0 + s * (y1 - y0)));
        }
    }
    let mut samples: Vec<(f64, f64, f64)> = outline
        .into_iter()
        .map(|(x, y)| (y.atan2(x).rem_euclid(2.0 * PI), x, y))
        .collect();
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));
    let gap = hu.hypot(hv) - h;
    let m = ((gap / cell).ceil() as usize).max(1);
    let mut prev: Option<Ring> = None;
    for i in 0..=m {
        let s = 1.0 - i as f64 / m as f64;
        let ring: Ring = if s == 0.0 && h == 0.0 {
            vec![(bl.vertex(point(0.0, 0.0)), 0.0)]
        } else {
            samples
                .iter()
                .map(|&(t, x, y)| {
                    let (hx, hy) = (h * t.cos(), h * t.sin());
                    let q = point(hx + s * (x - hx), hy + s * (y - hy));
                    (bl.vertex(q), t)
                })
                .collect()
        };
        bl.chain(&mut prev, ring, g);
    }
}

/// Orient the plate's first side along `+axis` (coordinate `ax`), then
/// add the opposite side on the same vertices.
fn two_sided(mut mesh: Mesh, ax: usize, g: u32) -> Mesh {
    let nz: f64 = (0..mesh.len()).map(|t| mesh.area_vector2(t)[ax]).sum();
    if nz < 0.0 {
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
    }
    let n = mesh.triangles.len();
    for t in 0..n {
        let [a, b2, c] = mesh.triangles[t];
        mesh.triangles.push([a, c, b2]);
        mesh.group.push(g);
    }
    mesh
}
