//! Triangle meshes of analytic shapes: surfaces of revolution from rings
//! on the meridian profile, and grids on the faces of boxes.

use super::piece::Piece;
use super::profile::HalfProfile;
use super::{CylinderAxis, Shape};
use crate::error::{GeomError, Result};
use crate::mesh::Mesh;
use std::f64::consts::PI;

impl Shape {
    /// Closed, outward-oriented, watertight triangle mesh with edges no
    /// longer than `target_size` (by construction; the tests measure it).
    ///
    /// Bodies of revolution: rings of vertices on the meridian profile,
    /// joined ring to ring by a shortest-diagonal strip, so shell and heads
    /// share their boundary ring and there are no cracks. On the shell the
    /// profile spacing is `target sqrt(3)/2` and ring chords `target`, with
    /// consecutive rings staggered by half a step (near-equilateral
    /// triangles); on heads and spheres, where ring counts change, spacing
    /// `0.6 target` and chords `0.8 target`. Poles are fans. Groups: `shell`, `head_min`, `head_max` (cylinders), `sphere`.
    /// Boxes: a grid per face with cell sides `<= target / sqrt(2)`, shared
    /// edge vertices, groups `x_min`, `x_max`, `y_min`, ... `z_max`.
    ///
    /// Errors: a target that is not positive, or one so small the mesh would
    /// exceed 50 million triangles (`target_size`).
    pub fn tessellate(&self, target_size: f64) -> Result<Mesh> {
        self.validate()?;
        if !(target_size.is_finite() && target_size > 0.0) {
            return Err(GeomError::param(
                "target_size",
                format!("must be positive, got {target_size}"),
            ));
        }
        let estimate = 4.0 * self.area() / (target_size * target_size);
        if estimate > 5.0e7 {
            return Err(GeomError::param(
                "target_size",
                format!("{target_size} m would give about {estimate:.0} triangles (limit 5e7)"),
            ));
        }
        let mut b = Builder::default();
        match *self {
            Shape::Cylinder {
                radius,
                length,
                axis,
                heads,
            } => {
                let hp = HalfProfile::new(radius, length, heads);
                // Full profile from the -a pole to the +a pole: (a, r, group
                // of the segment ending at the point, chord factor).
                let mut head_pts: Vec<(f64, f64)> = Vec::new();
                for (k, p) in hp.head().iter().enumerate() {
                    // The strip next to the shell joins chords of 1 and 0.8
                    // target (mean offset 0.9): a first step of 0.43 target
                    // keeps its cross edges within the target.
                    let first = if k == 0 { FIRST_DS } else { ZIP_DS };
                    let s = p.sample_first(first * target_size, ZIP_DS * target_size);
                    let skip = usize::from(!head_pts.is_empty());
                    head_pts.extend_from_slice(&s[skip..]);
                }
                let (gmin, gshell, gmax) =
                    (b.group("head_min"), b.group("shell"), b.group("head_max"));
                let mut prof: Vec<(f64, f64, u32, f64)> = Vec::new();
                for &(a, r) in head_pts.iter().rev() {
                    prof.push((-a, r, gmin, ZIP_CHORD));
                }
                if length > 0.0 {
                    // The shell's first ring is the last head_min point.
                    prof.last_mut().unwrap().3 = SHELL_CHORD;
                    let shell = Piece::Line {
                        a0: -hp.half_len,
                        r0: radius,
                        a1: hp.half_len,
                        r1: radius,
                    };
                    for &(a, r) in &shell.sample(SHELL_DS * target_size)[1..] {
                        prof.push((a, r, gshell, SHELL_CHORD));
                    }
                }
                for &(a, r) in &head_pts[1..] {
                    prof.push((a, r, gmax, ZIP_CHORD));
                }
                b.revolve(&prof, axis, target_size);
            }
            Shape::Sphere { radius } => {
                let arc = Piece::Arc {
                    ca: 0.0,
                    cr: 0.0,
                    rho: radius,
                    t0: 0.0,
                    t1: PI,
                };
                let g = b.group("sphere");
                let prof: Vec<(f64, f64, u32, f64)> = arc
                    .sample(ZIP_DS * target_size)
                    .into_iter()
                    .map(|(a, r)| (a, r, g, ZIP_CHORD))
                    .collect();
                b.revolve(&prof, CylinderAxis::Z, target_size);
            }
            Shape::Box { size } => b.box_faces(size, target_size / 2f64.sqrt()),
        }
        Ok(b.mesh)
    }
}

/// 3D point of meridian coordinates `(a, r, theta)`; `(a, r, theta)` is a
/// right-handed cylindrical frame for both axes.
fn from_meridian(axis: CylinderAxis, a: f64, r: f64, t: f64) -> [f64; 3] {
    let (s, c) = t.sin_cos();
    match axis {
        CylinderAxis::X => [a, r * c, r * s],
        CylinderAxis::Z => [r * c, r * s, a],
    }
}

#[derive(Default)]
pub(super) struct Builder {
    pub(super) mesh: Mesh,
}

/// Meridian spacing and ring chord (times the target) on the shell, where
/// consecutive rings have equal vertex counts and are staggered by half a
/// step: cross edges are at most `sqrt(ds^2 + (chord / 2)^2) = target`.
const SHELL_DS: f64 = 0.866_025_403_784_438_6;
const SHELL_CHORD: f64 = 1.0;
/// Same on heads, spheres and plates, where ring counts change from ring to
/// ring and a cross edge may be offset by a whole step of the finer ring:
/// `sqrt(0.6^2 + 0.8^2) = 1`.
pub(super) const ZIP_DS: f64 = 0.6;
/// First head step after the shell: `sqrt(0.43^2 + 0.9^2) < 1`.
const FIRST_DS: f64 = 0.43;
pub(super) const ZIP_CHORD: f64 = 0.8;

/// A ring of vertices: (vertex index, angle in [0, 2 pi)), ascending.
pub(super) type Ring = Vec<(u32, f64)>;

impl Builder {
    pub(super) fn group(&mut self, name: &str) -> u32 {
        if let Some(i) = self.mesh.group_names.iter().position(|n| n == name) {
            return i as u32;
        }
        self.mesh.group_names.push(name.to_string());
        (self.mesh.group_names.len() - 1) as u32
    }

    pub(super) fn vertex(&mut self, p: [f64; 3]) -> u32 {
        self.mesh.vertices.push(p);
        (self.mesh.vertices.len() - 1) as u32
    }

    fn tri(&mut self, a: u32, b: u32, c: u32, g: u32) {
        self.mesh.triangles.push([a, b, c]);
        self.mesh.group.push(g);
    }

    /// Join ring `a` to ring `b` (`b` further along the profile), so that
    /// triangles are counter-clockwise seen from the side the profile's
    /// left normal points to.
    fn zipper(&mut self, a: &Ring, b: &Ring, g: u32) {
        let (na, nb) = (a.len(), b.len());
        if nb == 1 {
            for i in 0..na {
                self.tri(a[i].0, a[(i + 1) % na].0, b[0].0, g);
            }
            return;
        }
        if na == 1 {
            for k in 0..nb {
                self.tri(a[0].0, b[(k + 1) % nb].0, b[k].0, g);
            }
            return;
        }
        // Shortest-diagonal strip: of the two possible next triangles, take
        // the one whose new cross edge is shorter.
        let d2 = |m: &Mesh, p: u32, q: u32| {
            let (x, y) = (m.vertices[p as usize], m.vertices[q as usize]);
            (x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)
        };
        let (mut i, mut k) = (0, 0);
        while i < na || k < nb {
            let adv_a = if i == na {
                false
            } else if k == nb {
                true
            } else {
                let ea = d2(&self.mesh, a[(i + 1) % na].0, b[k].0);
                let eb = d2(&self.mesh, a[i].0, b[(k + 1) % nb].0);
                ea <= eb
            };
            if adv_a {
                self.tri(a[i].0, a[(i + 1) % na].0, b[k % nb].0, g);
                i += 1;
            } else {
                self.tri(a[i % na].0, b[(k + 1) % nb].0, b[k].0, g);
                k += 1;
            }
        }
    }

    /// Surface of revolution of the profile `(a, r, group, chord factor)`
    /// (from a pole at `r = 0` to a pole at `r = 0`, `a` running so that the
    /// outward normal is the profile's left normal). A ring of radius `r`
    /// gets `ceil(2 pi r / (factor target))` vertices (at least 3), so its
    /// chords are at most `factor * target`.
    fn revolve(&mut self, prof: &[(f64, f64, u32, f64)], axis: CylinderAxis, target: f64) {
        let rmax = prof.iter().map(|q| q.1).fold(0.0, f64::max);
        let mut prev: Option<Ring> = None;
        for (k, &(a, r, g, c)) in prof.iter().enumerate() {
            let ring: Ring = if r <= 1e-12 * rmax {
                vec![(self.vertex(from_meridian(axis, a, 0.0, 0.0)), 0.0)]
            } else {
                self.circle(r, c * target, k % 2 == 1, |t| from_meridian(axis, a, r, t))
            };
            self.chain(&mut prev, ring, g);
        }
    }

    /// A ring of `ceil(2 pi r / chord)` vertices (at least 3) at angles
    /// `2 pi (j + off) / n`, `off` half a step on `staggered` rings; `at`
    /// places the vertex of an angle.
    pub(super) fn circle(
        &mut self,
        r: f64,
        chord: f64,
        staggered: bool,
        at: impl Fn(f64) -> [f64; 3],
    ) -> Ring {
        let n = ((2.0 * PI * r / chord).ceil() as usize).max(3);
        let off = if staggered { 0.5 } else { 0.0 };
        (0..n)
            .map(|j| {
                let t = 2.0 * PI * (j as f64 + off) / n as f64;
                (self.vertex(at(t)), t)
            })
            .collect()
    }

    /// Join `ring` to the previous ring of a strip (none for the first)
    /// and make it the previous one.
    pub(super) fn chain(&mut self, prev: &mut Option<Ring>, ring: Ring, g: u32) {
        if let Some(p) = prev.as_ref() {
            self.zipper(p, &ring, g);
        }
        *prev = Some(ring);
    }

    /// Six faces of a centred box, grid cells no larger than `cell`.
    fn box_faces(&mut self, size: [f64; 3], cell: f64) {
        let n: [usize; 3] = [0, 1, 2].map(|k| ((size[k] / cell).ceil() as usize).max(1));
        let mut index = std::collections::HashMap::new();
        let coord = |k: usize, i: usize| -0.5 * size[k] + size[k] * i as f64 / n[k] as f64;
        let names = ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"];
        for k in 0..3 {
            let (u, v) = ((k + 1) % 3, (k + 2) % 3);
            for side in 0..2 {
                let g = self.group(names[2 * k + side]);
                let fixed = side * n[k];
                let mut vid = |b: &mut Builder, iu: usize, iv: usize| {
                    let mut key = [0usize; 3];
                    key[k] = fixed;
                    key[u] = iu;
                    key[v] = iv;
                    *index.entry(key).or_insert_with(|| {
                        b.vertex([coord(0, key[0]), coord(1, key[1]), coord(2, key[2])])
                    })
                };
                for iu in 0..n[u] {
                    for iv in 0..n[v] {
                        let q = [
                            vid(self, iu, iv),
                            vid(self, iu + 1, iv),
                            vid(self, iu + 1, iv + 1),
                            vid(self, iu, iv + 1),
                        ];
                        // e_u x e_v = e_k: counter-clockwise in (u, v) faces +k.
                        if side == 1 {
                            self.tri(q[0], q[1], q[2], g);
                            self.tri(q[0], q[2], q[3], g);
                        } else {
                            self.tri(q[0], q[2], q[1], g);
                            self.tri(q[0], q[3], q[2], g);
                        }
                    }
                }
            }
        }
    }
}
