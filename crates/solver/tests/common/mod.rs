//! Test helpers: a closed box case built by hand (lattice fluid with a
//! hydrostatic density, square wall elements on the six faces).
#![allow(dead_code)]

use slosh_case::{BoundaryArrays, Case, CaseMeta, FluidArrays, Scene};
use slosh_solver::{FrameState, Simulation, SolverError, StepInfo};
use std::collections::BTreeMap;
use std::path::Path;

/// A box tank centred on the origin.
pub struct BoxSpec {
    /// Size (m).
    pub size: [f64; 3],
    /// Particle spacing (m).
    pub dr: f64,
    /// Gravity in the tank frame at t = 0 used for the initial hydrostatic
    /// state and the fill surface (the surface is normal to it).
    pub g_frame: [f64; 3],
    /// Fill: depth of liquid at the box centre, measured from the bottom
    /// along the surface normal (m).
    pub depth: f64,
    /// Extra TOML appended to the scene (physics, time, guards sections).
    pub extra_toml: String,
    /// Largest boundary-element side over dr.
    pub element_size: f64,
    /// Gravity written in the scene (world frame); default `(0, 0, -9.81)`.
    pub world_gravity: [f64; 3],
    /// Scale of the initial hydrostatic pressure (1: hydrostatic, 0: uniform density).
    pub hydrostatic: f64,
}

impl BoxSpec {
    /// Box with vertical gravity 9.81.
    pub fn new(size: [f64; 3], dr: f64, depth: f64) -> BoxSpec {
        BoxSpec {
            size,
            dr,
            g_frame: [0.0, 0.0, -9.81],
            depth,
            extra_toml: String::new(),
            element_size: 1.0,
            world_gravity: [0.0, 0.0, -9.81],
            hydrostatic: 1.0,
        }
    }
}

/// Bottom of the box.
pub fn z_bottom(s: &BoxSpec) -> f64 {
    -0.5 * s.size[2]
}

/// Build the case. Fluid lattice nodes `(i + 1/2) dr` from the walls whose
/// depth below the surface (plane through `(0, 0, bottom + depth)` normal
/// to `g_frame`) is positive; `p = rho0 |g| depth`, `rho = rho0 + p/c0^2`,
/// `m = rho dr^3`.
pub fn box_case(s: &BoxSpec) -> Case {
    let [lx, ly, lz] = s.size;
    let dr = s.dr;
    let h = 2.0 * dr;
    let g = (s.g_frame[0].powi(2) + s.g_frame[1].powi(2) + s.g_frame[2].powi(2)).sqrt();
    let up = [-s.g_frame[0] / g, -s.g_frame[1] / g, -s.g_frame[2] / g];
    let zs = z_bottom(s) + s.depth;
    let depth_at = |x: [f64; 3]| -(x[0] * up[0] + x[1] * up[1] + (x[2] - zs) * up[2]);
    let c0 = 10.0 * (g * s.depth).sqrt();
    let rho0 = 1000.0;
    let toml = format!(
        "name = \"box\"\ngravity = [{}, {}, {}]\n[tank]\nshape = \"box\"\nsize = [{lx}, {ly}, {lz}]\n[fill]\nlevel = {zs}\n[resolution]\ndr = {dr}\n{}\n",
        s.world_gravity[0], s.world_gravity[1], s.world_gravity[2], s.extra_toml
    );
    let scene = Scene::from_toml_str(&toml, Path::new("box.toml")).expect("test scene parses");
    let n = [
        (lx / dr).round() as usize,
        (ly / dr).round() as usize,
        (lz / dr).round() as usize,
    ];
    let mut fluid = FluidArrays::default();
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let x = [
                    -0.5 * lx + (i as f64 + 0.5) * dr,
                    -0.5 * ly + (j as f64 + 0.5) * dr,
                    -0.5 * lz + (k as f64 + 0.5) * dr,
                ];
                let d = depth_at(x);
                if d <= 0.0 {
                    continue;
                }
                let rho = rho0 + s.hydrostatic * rho0 * g * d / (c0 * c0);
                fluid.position.push([x[0] as f32, x[1] as f32, x[2] as f32]);
                fluid.density.push(rho as f32);
                fluid.mass.push((rho * dr * dr * dr) as f32);
            }
        }
    }
    let mut b = BoundaryArrays::default();
    let es = s.element_size * dr;
    // Each face: (axis of the normal, sign, the two in-plane axes).
    for (ax, sign) in [
        (0usize, -1.0f64),
        (0, 1.0),
        (1, -1.0),
        (1, 1.0),
        (2, -1.0),
        (2, 1.0),
    ] {
        let (a1, a2) = ((ax + 1) % 3, (ax + 2) % 3);
        let n1 = (s.size[a1] / es).ceil() as usize;
        let n2 = (s.size[a2] / es).ceil() as usize;
        let d1 = s.size[a1] / n1 as f64;
        let d2 = s.size[a2] / n2 as f64;
        for i in 0..n1 {
            for j in 0..n2 {
                let mut c = [0.0f64; 3];
                c[ax] = sign * 0.5 * s.size[ax];
                c[a1] = -0.5 * s.size[a1] + (i as f64 + 0.5) * d1;
                c[a2] = -0.5 * s.size[a2] + (j as f64 + 0.5) * d2;
                let mut nrm = [0f32; 3];
                nrm[ax] = sign as f32;
                let mut t = [0f32; 3];
                t[a1] = 1.0;
                b.centroid.push([c[0] as f32, c[1] as f32, c[2] as f32]);
                b.normal.push(nrm);
                b.tangent.push(t);
                b.area.push((d1 * d2) as f32);
                b.group.push(0);
            }
        }
    }
    let nf = fluid.position.len();
    let meta = CaseMeta {
        format: "slosh-case".into(),
        version: 1,
        units: "SI".into(),
        tool_version: "test".into(),
        scene,
        input_hashes: BTreeMap::new(),
        n_fluid: nf,
        n_boundary: b.centroid.len(),
        dr,
        h,
        c0,
        rho0,
        fill_level: zs,
        fill_fraction: s.depth / lz,
        liquid_volume: nf as f64 * dr * dr * dr,
        lattice_volume: nf as f64 * dr * dr * dr,
        tank_volume: lx * ly * lz,
        tank_min: [-0.5 * lx, -0.5 * ly, -0.5 * lz],
        tank_max: [0.5 * lx, 0.5 * ly, 0.5 * lz],
        group_names: vec!["wall".into()],
    };
    Case {
        meta,
        fluid,
        boundary: b,
    }
}

/// Frame with gravity tilted by `theta` about +y (rotation world-from-tank
/// about y by `theta`, so `R^T g` has an x component `g sin(theta)`... see
/// `tilted_gravity`).
pub fn tilted_frame(theta: f64) -> impl Fn(f64) -> FrameState {
    move |t| {
        let mut f = FrameState::at_rest(t);
        let (c, s) = (theta.cos(), theta.sin());
        f.rotation = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]];
        f.angle = theta;
        f
    }
}

/// `R^T g` for [`tilted_frame`] with `g = (0, 0, -g)`.
pub fn tilted_gravity(theta: f64, g: f64) -> [f64; 3] {
    // R^T (0,0,-g) = -g (R[2][0], R[2][1], R[2][2]) = -g (-s, 0, c).
    [g * theta.sin(), 0.0, -g * theta.cos()]
}

/// Run until `t_end`, calling `sample` after every step.
pub fn run_until(
    sim: &mut Simulation,
    frame: &dyn Fn(f64) -> FrameState,
    t_end: f64,
    mut sample: impl FnMut(&Simulation, &StepInfo),
) -> Result<(), SolverError> {
    while sim.time() < t_end {
        let info = sim.step(frame)?;
        sample(sim, &info);
    }
    Ok(())
}

/// Pressure sampled by depth, in dr-thick layers centred on the lattice's
/// layers, for time averages (an acoustic mode of a few per cent makes
/// single snapshots a measure of that mode, not of the hydrostatic field).
pub struct Layers {
    dr: f64,
    offset: f64,
    /// Per layer: sum of p, sum of depth, count.
    bins: Vec<(f64, f64, usize)>,
}

impl Layers {
    /// Layers down to `depth_max`; `offset` is the depth of a lattice layer
    /// modulo dr (dr/2 for a lattice whose cells end at the level, 0 when
    /// a layer lies on it).
    pub fn new(dr: f64, offset: f64, depth_max: f64) -> Layers {
        Layers {
            dr,
            offset,
            bins: vec![(0.0, 0.0, 0); (depth_max / dr).ceil() as usize + 1],
        }
    }

    /// One particle's pressure at `depth` below the level.
    pub fn add(&mut self, depth: f64, p: f64) {
        let l = ((depth - self.offset) / self.dr + 0.5).floor().max(0.0) as usize;
        let l = l.min(self.bins.len() - 1);
        self.bins[l].0 += p;
        self.bins[l].1 += depth;
        self.bins[l].2 += 1;
    }

    /// Prints every layer's mean error against `rho0 g depth` over
    /// `scale` (a reference pressure, named `scale_name`) and returns the
    /// largest among the layers whose mean depth exceeds `min_depth`.
    pub fn worst_error(&self, rho0_g: f64, scale: f64, scale_name: &str, min_depth: f64) -> f64 {
        let mut worst = 0.0f64;
        for (l, s) in self.bins.iter().enumerate().filter(|s| s.1 .2 > 0) {
            let depth = s.1 / s.2 as f64;
            let err = (s.0 / s.2 as f64 - rho0_g * depth) / scale;
            eprintln!(
                "layer {l}: depth {depth:.4} m, {} samples, p error {err:+.4} {scale_name}",
                s.2
            );
            if depth > min_depth {
                worst = worst.max(err.abs());
            }
        }
        worst
    }
}

/// Mean of a series.
pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Prints the mean of each tenth of a series (a kinetic energy history).
pub fn print_tenths(name: &str, v: &[f64]) {
    let nt = (v.len() / 10).max(1);
    let tenths: Vec<String> = v
        .chunks(nt)
        .take(10)
        .map(|c| format!("{:.2e}", mean(c)))
        .collect();
    eprintln!("{name} by tenths: {tenths:?}");
}
