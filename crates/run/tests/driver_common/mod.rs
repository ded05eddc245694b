//! A tiny closed box case built by hand for the driver tests: fluid on a
//! cubic lattice with a hydrostatic density, square wall elements on the
//! six faces (normals out of the fluid).
#![allow(dead_code)]

use slosh_case::{BoundaryArrays, Case, CaseMeta, FluidArrays, Scene};
use std::collections::BTreeMap;
use std::path::Path;

/// Box `size` centred on the origin, spacing `dr`, water `depth` deep,
/// `extra` TOML sections appended to the scene.
pub fn box_case(size: [f64; 3], dr: f64, depth: f64, extra: &str) -> Case {
    let [lx, ly, lz] = size;
    let g = 9.81;
    let rho0 = 1000.0;
    let c0 = 10.0 * (g * depth).sqrt();
    let zs = -0.5 * lz + depth;
    let toml = format!(
        "name = \"box\"\n[tank]\nshape = \"box\"\nsize = [{lx}, {ly}, {lz}]\n[fill]\nlevel = {zs}\n\
         [resolution]\ndr = {dr}\n[fluid]\nsound_speed = {c0}\n{extra}\n"
    );
    let scene = Scene::from_toml_str(&toml, Path::new("box.toml")).expect("test scene parses");
    let n = size.map(|l| (l / dr).round() as usize);
    let mut fluid = FluidArrays::default();
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let x = [
                    -0.5 * lx + (i as f64 + 0.5) * dr,
                    -0.5 * ly + (j as f64 + 0.5) * dr,
                    -0.5 * lz + (k as f64 + 0.5) * dr,
                ];
                let d = zs - x[2];
                if d <= 0.0 {
                    continue;
                }
                let rho = rho0 + rho0 * g * d / (c0 * c0);
                fluid.position.push(x.map(|v| v as f32));
                fluid.density.push(rho as f32);
                fluid.mass.push((rho * dr * dr * dr) as f32);
            }
        }
    }
    let mut b = BoundaryArrays::default();
    for (ax, sign) in [
        (0usize, -1.0f64),
        (0, 1.0),
        (1, -1.0),
        (1, 1.0),
        (2, -1.0),
        (2, 1.0),
    ] {
        let (a1, a2) = ((ax + 1) % 3, (ax + 2) % 3);
        let (n1, n2) = (n[a1], n[a2]);
        let (d1, d2) = (size[a1] / n1 as f64, size[a2] / n2 as f64);
        for i in 0..n1 {
            for j in 0..n2 {
                let mut c = [0.0f64; 3];
                c[ax] = sign * 0.5 * size[ax];
                c[a1] = -0.5 * size[a1] + (i as f64 + 0.5) * d1;
                c[a2] = -0.5 * size[a2] + (j as f64 + 0.5) * d2;
                let mut nrm = [0f32; 3];
                nrm[ax] = sign as f32;
                let mut t = [0f32; 3];
                t[a1] = 1.0;
                b.centroid.push(c.map(|v| v as f32));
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
        h: 2.0 * dr,
        c0,
        rho0,
        fill_level: zs,
        fill_fraction: depth / lz,
        liquid_volume: lx * ly * depth,
        lattice_volume: nf as f64 * dr * dr * dr,
        tank_volume: lx * ly * lz,
        tank_min: size.map(|l| -0.5 * l),
        tank_max: size.map(|l| 0.5 * l),
        group_names: vec!["wall".into()],
    };
    Case {
        meta,
        fluid,
        boundary: b,
    }
}
