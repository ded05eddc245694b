//! Meshes shared by the geometry tests: a unit cube, its triangle soup
//! an icosphere and a torus.
#![allow(dead_code)]

use slosh_geom::Mesh;

/// Unit cube [0,1]^3, 12 triangles wound counter-clockwise from outside.
/// Vertex `i + 2j + 4k` is at `(i, j, k)`.
pub fn cube() -> Mesh {
    let vertices = (0..8)
        .map(|v| [(v & 1) as f64, ((v >> 1) & 1) as f64, ((v >> 2) & 1) as f64])
        .collect();
    let triangles = vec![
        [0, 2, 3],
        [0, 3, 1], // z = 0
        [4, 5, 7],
        [4, 7, 6], // z = 1
        [0, 1, 5],
        [0, 5, 4], // y = 0
        [2, 6, 7],
        [2, 7, 3], // y = 1
        [0, 4, 6],
        [0, 6, 2], // x = 0
        [1, 3, 7],
        [1, 7, 5], // x = 1
    ];
    Mesh {
        vertices,
        triangles,
        group: vec![0; 12],
        group_names: vec!["cube".into()],
    }
}

/// The cube as an STL-like soup: every triangle has its own 3 vertices.
pub fn soup(m: &Mesh) -> Mesh {
    let mut out = Mesh {
        group: m.group.clone(),
        group_names: m.group_names.clone(),
        ..Default::default()
    };
    for t in 0..m.len() {
        let c = m.corners(t);
        let b = out.vertices.len() as u32;
        out.vertices.extend_from_slice(&c);
        out.triangles.push([b, b + 1, b + 2]);
    }
    out
}

/// Icosahedron subdivided `level` times, projected on the sphere of radius
/// `r` centred at `c`; outward.
pub fn icosphere(level: u32, r: f64, c: [f64; 3]) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let unit = |p: [f64; 3]| {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    };
    v.iter_mut().for_each(|p| *p = unit(*p));
    for _ in 0..level {
        let mut mid = std::collections::HashMap::new();
        let mut nf = Vec::with_capacity(4 * f.len());
        for tri in &f {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (tri[k].min(tri[(k + 1) % 3]), tri[k].max(tri[(k + 1) % 3]));
                m[k] = *mid.entry((a, b)).or_insert_with(|| {
                    let (pa, pb) = (v[a as usize], v[b as usize]);
                    v.push(unit([pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]]));
                    (v.len() - 1) as u32
                });
            }
            nf.push([tri[0], m[0], m[2]]);
            nf.push([tri[1], m[1], m[0]]);
            nf.push([tri[2], m[2], m[1]]);
            nf.push(m);
        }
        f = nf;
    }
    let n = f.len();
    Mesh {
        vertices: v
            .iter()
            .map(|p| [c[0] + r * p[0], c[1] + r * p[1], c[2] + r * p[2]])
            .collect(),
        triangles: f,
        group: vec![0; n],
        group_names: vec!["sphere".into()],
    }
}

/// Closed outward torus (major radius 1, minor 0.3) on an `nu x nv` grid.
pub fn torus(nu: usize, nv: usize) -> Mesh {
    let mut m = Mesh {
        group_names: vec!["torus".into()],
        ..Default::default()
    };
    for i in 0..nu {
        for j in 0..nv {
            let u = 2.0 * std::f64::consts::PI * i as f64 / nu as f64;
            let v = 2.0 * std::f64::consts::PI * j as f64 / nv as f64;
            let r = 1.0 + 0.3 * v.cos();
            m.vertices.push([r * u.cos(), r * u.sin(), 0.3 * v.sin()]);
        }
    }
    let id = |i: usize, j: usize| ((i % nu) * nv + j % nv) as u32;
    for i in 0..nu {
        for j in 0..nv {
            m.triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            m.triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    m.group = vec![0; m.triangles.len()];
    m
}
