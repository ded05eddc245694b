//! The finite-cell system: trilinear elements on the grid, integrated over
//! the liquid part of each cell; the Laplacian's stiffness `K` and the
//! free-surface mass `M`, and the degrees of freedom (nodes split in two
//! across a baffle plate).

// Element matrices read best with index loops.
#![allow(clippy::needless_range_loop)]

use crate::cut::{CutRule, Point};
use crate::grid::Grid;
use crate::Liquid;
use rayon::prelude::*;

/// Finite-cell stabilisation: every cut cell also gets this fraction of
/// its whole-cell stiffness, so that a node whose support holds a sliver of
/// liquid keeps a pivot (Parvizian, Duester and Rank 2007 use 1e-8 to
/// 1e-12). It raises the eigenvalues by at most this relative amount.
pub const GHOST: f64 = 1e-8;

/// A symmetric matrix as its lower triangle's `(row, col, value)`
/// entries, duplicates to be summed.
pub type Triplets = Vec<(usize, usize, f64)>;

/// What a cell holds.
enum CellPart {
    Dry,
    /// Wholly liquid: the plain element matrix.
    Wet,
    /// Cut by a wall: its element matrix and liquid volume.
    Cut(Box<[[f64; 8]; 8]>, f64),
}

/// The assembled system.
pub struct System {
    /// Number of degrees of freedom.
    pub n: usize,
    /// Stiffness (lower triangle).
    pub k: Triplets,
    /// Free-surface mass (lower triangle), on surface dofs only.
    pub m: Triplets,
    /// Position of each dof's node.
    pub positions: Vec<[f64; 3]>,
    /// Free-surface faces (quads, counter-clockwise seen from above) with
    /// their liquid area (m^2).
    pub faces: Vec<([usize; 4], f64)>,
    /// Connected body of liquid of each dof (0..components).
    pub component: Vec<usize>,
    /// Connected bodies of liquid with a free surface.
    pub components: usize,
    /// Bodies of liquid without one (dropped).
    pub sealed: usize,
    /// Liquid volume of the discretisation (m^3).
    pub volume: f64,
    /// Free-surface area of the discretisation (m^2).
    pub area: f64,
    /// Cells wholly liquid and cut by a wall.
    pub wet_cells: usize,
    /// Cells cut by a wall.
    pub cut_cells: usize,
}

/// `sum_q w_q grad N_a . grad N_b` over the points of a cell.
///
/// With `N_a = f(a_x, xi) f(a_y, eta) f(a_z, zeta)`, `f(0, t) = 1 - t`,
/// `f(1, t) = t`, the x-term of the entry is
/// `+-1/h_x^2 sum_q w f(a_y) f(b_y) f(a_z) f(b_z)`, which depends on the
/// pair bits only through `a_y + b_y` and `a_z + b_z`: 9 moments per term,
/// 27 per cell, gathered point by point and expanded once.
fn stiffness(lo: [f64; 3], h: [f64; 3], pts: &[Point<3>]) -> [[f64; 8]; 8] {
    // mom[k][p][q]: term k (derivative along k), p and q the bit sums of
    // the other two axes in increasing order.
    let mut mom = [[[0.0; 3]; 3]; 3];
    for (p, w) in pts {
        let g: [[f64; 3]; 3] = std::array::from_fn(|k| {
            let t = (p[k] - lo[k]) / h[k];
            [(1.0 - t) * (1.0 - t), t * (1.0 - t), t * t]
        });
        for (k, (u, v)) in [(1, 2), (0, 2), (0, 1)].into_iter().enumerate() {
            for i in 0..3 {
                let wi = w * g[u][i];
                for j in 0..3 {
                    mom[k][i][j] += wi * g[v][j];
                }
            }
        }
    }
    let mut ke = [[0.0; 8]; 8];
    for a in 0..8 {
        for b in 0..=a {
            let bit = |n: usize, k: usize| n >> k & 1;
            let mut v = 0.0;
            for (k, (u, w)) in [(1, 2), (0, 2), (0, 1)].into_iter().enumerate() {
                let sign = if bit(a, k) == bit(b, k) { 1.0 } else { -1.0 };
                v += sign / (h[k] * h[k]) * mom[k][bit(a, u) + bit(b, u)][bit(a, w) + bit(b, w)];
            }
            ke[a][b] = v;
        }
    }
    ke
}

/// The whole cell's stiffness (two-point Gauss: exact).
fn wet_stiffness(h: [f64; 3]) -> [[f64; 8]; 8] {
    let g = 0.288_675_134_594_812_9;
    let w = h[0] * h[1] * h[2] / 8.0;
    let pts: Vec<Point<3>> = (0..8)
        .map(|k| {
            let p = [0, 1, 2].map(|a| h[a] * (0.5 + if k >> a & 1 == 1 { g } else { -g }));
            (p, w)
        })
        .collect();
    stiffness([0.0; 3], h, &pts)
}

/// `sum_q w_q N_a N_b` over the points of a free-surface face (bilinear,
/// local node `a = dx + 2 dy`).
fn surface_mass(lo: [f64; 2], h: [f64; 2], pts: &[Point<2>]) -> [[f64; 4]; 4] {
    let mut me = [[0.0; 4]; 4];
    for (p, w) in pts {
        let xi = [(p[0] - lo[0]) / h[0], (p[1] - lo[1]) / h[1]];
        let n = [0, 1, 2, 3].map(|a| {
            let fx = if a & 1 == 1 { xi[0] } else { 1.0 - xi[0] };
            let fy = if a & 2 == 2 { xi[1] } else { 1.0 - xi[1] };
            fx * fy
        });
        for a in 0..4 {
            for b in 0..=a {
                me[a][b] += w * n[a] * n[b];
            }
        }
    }
    me
}

/// The dof numbering: a node, or its copy on one side of a baffle plate.
struct Dofs<'a> {
    grid: &'a Grid,
    liquid: &'a Liquid<'a>,
    /// Per node, three slots: shared, below the plate, above it.
    id: Vec<u32>,
    positions: Vec<[f64; 3]>,
    /// Node-plane index of each plate along its axis.
    plate_planes: Vec<usize>,
}

impl<'a> Dofs<'a> {
    fn new(grid: &'a Grid, liquid: &'a Liquid<'a>) -> Dofs<'a> {
        let nn: usize = grid.node_counts().iter().product();
        let plate_planes = liquid
            .plates
            .iter()
            .map(|p| {
                let nodes = &grid.nodes[p.axis];
                // The grid has a node plane on every plate (Grid::new).
                nodes
                    .iter()
                    .position(|&x| x == p.position)
                    .unwrap_or(usize::MAX)
            })
            .collect();
        Dofs {
            grid,
            liquid,
            id: vec![u32::MAX; 3 * nn],
            positions: Vec::new(),
            plate_planes,
        }
    }

    /// The dof of corner `corner` (bits dx, dy, dz) of cell `c`.
    fn dof(&mut self, c: [usize; 3], corner: usize) -> usize {
        let n = [0, 1, 2].map(|k| c[k] + (corner >> k & 1));
        let pos = self.grid.node_position(n);
        let mut slot = 0;
        for (p, &plane) in self.liquid.plates.iter().zip(&self.plate_planes) {
            if n[p.axis] == plane && (p.solid)(pos) {
                // The cell lies above the plate when the node is its lower corner.
                slot = if corner >> p.axis & 1 == 0 { 2 } else { 1 };
                break;
            }
        }
        let key = 3 * self.grid.node_index(n) + slot;
        if self.id[key] == u32::MAX {
            self.id[key] = self.positions.len() as u32;
            self.positions.push(pos);
        }
        self.id[key] as usize
    }
}

/// Assemble `K` and `M` of `liquid` on `grid`, splitting cut cells `depth`
/// times.
pub fn assemble(liquid: &Liquid, grid: &Grid, depth: u32) -> System {
    let [nx, ny, nz] = grid.cells();
    let sdf = |p: [f64; 3]| liquid.sdf.signed_distance(p);
    let rule3 = CutRule::<3> { sdf: &sdf, depth };
    let parts: Vec<CellPart> = (0..nx * ny * nz)
        .into_par_iter()
        .map_init(Vec::new, |pts, idx| {
            let (lo, h) = grid.cell_box(grid.cell_of(idx));
            pts.clear();
            if rule3.points(lo, h, pts) {
                return CellPart::Wet;
            }
            let volume: f64 = pts.iter().map(|p| p.1).sum();
            if volume <= 0.0 {
                return CellPart::Dry;
            }
            // Split only because a wall touches it (a box tank's wall
            // cells): wholly liquid after all.
            if volume >= (1.0 - 1e-12) * h[0] * h[1] * h[2] {
                return CellPart::Wet;
            }
            let mut ke = stiffness(lo, h, pts);
            let whole = wet_stiffness(h);
            for a in 0..8 {
                for b in 0..=a {
                    ke[a][b] += GHOST * whole[a][b];
                }
            }
            CellPart::Cut(Box::new(ke), volume)
        })
        .collect();

    let level = liquid.level;
    let sdf2 = |p: [f64; 2]| liquid.sdf.signed_distance([p[0], p[1], level]);
    let rule2 = CutRule::<2> { sdf: &sdf2, depth };
    let top = nz - 1;
    let faces: Vec<Option<([[f64; 4]; 4], f64)>> = (0..nx * ny)
        .into_par_iter()
        .map_init(Vec::new, |pts, idx| {
            let (i, j) = (idx % nx, idx / nx);
            if matches!(parts[i + nx * (j + ny * top)], CellPart::Dry) {
                return None;
            }
            let (lo, h) = grid.cell_box([i, j, top]);
            pts.clear();
            rule2.points([lo[0], lo[1]], [h[0], h[1]], pts);
            let area: f64 = pts.iter().map(|p| p.1).sum();
            (area > 0.0).then(|| (surface_mass([lo[0], lo[1]], [h[0], h[1]], pts), area))
        })
        .collect();

    let mut dofs = Dofs::new(grid, liquid);
    let mut k = Triplets::new();
    let (mut volume, mut wet_cells, mut cut_cells) = (0.0, 0, 0);
    let mut wet_cache: Option<([f64; 3], [[f64; 8]; 8])> = None;
    for (idx, part) in parts.iter().enumerate() {
        let c = grid.cell_of(idx);
        let (_, h) = grid.cell_box(c);
        let ke = match part {
            CellPart::Dry => continue,
            CellPart::Wet => {
                wet_cells += 1;
                volume += h[0] * h[1] * h[2];
                match &wet_cache {
                    Some((hc, ke)) if *hc == h => *ke,
                    _ => {
                        let ke = wet_stiffness(h);
                        wet_cache = Some((h, ke));
                        ke
                    }
                }
            }
            CellPart::Cut(ke, v) => {
                cut_cells += 1;
                volume += v;
                **ke
            }
        };
        let d: [usize; 8] = std::array::from_fn(|a| dofs.dof(c, a));
        push_lower(&mut k, &d, |a, b| ke[a][b]);
    }

    let mut m = Triplets::new();
    let mut quads = Vec::new();
    let mut area = 0.0;
    for (idx, f) in faces.iter().enumerate() {
        let Some((me, a)) = f else { continue };
        let c = [idx % nx, idx / nx, top];
        // Top-face corners: local 3D corner a + 4.
        let d: [usize; 4] = std::array::from_fn(|a| dofs.dof(c, a + 4));
        push_lower(&mut m, &d, |a, b| me[a][b]);
        quads.push(([d[0], d[1], d[3], d[2]], *a));
        area += a;
    }
    let mut sys = System {
        n: dofs.positions.len(),
        k,
        m,
        positions: dofs.positions,
        faces: quads,
        component: Vec::new(),
        components: 0,
        sealed: 0,
        volume,
        area,
        wet_cells: wet_cells + cut_cells,
        cut_cells,
    };
    sys.split_components();
    sys
}

/// Union-find root of `i`, with path halving.
fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

impl System {
    /// Number the connected bodies of liquid (coupled through `K`), and
    /// drop those without free surface (a pocket sealed under a plate does
    /// not slosh, and would make `K + sigma M` singular).
    fn split_components(&mut self) {
        let n = self.n;
        let mut parent: Vec<usize> = (0..n).collect();
        for &(r, c, _) in &self.k {
            let (a, b) = (root(&mut parent, r), root(&mut parent, c));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
        let mut has_surface = vec![false; n];
        for &(r, _, _) in &self.m {
            let a = root(&mut parent, r);
            has_surface[a] = true;
        }
        let mut id = vec![usize::MAX; n];
        let mut comp_of_root = vec![usize::MAX; n];
        let mut kept = 0;
        let mut component = Vec::new();
        let mut positions = Vec::new();
        let mut sealed = std::collections::BTreeSet::new();
        for d in 0..n {
            let a = root(&mut parent, d);
            if !has_surface[a] {
                sealed.insert(a);
                continue;
            }
            if comp_of_root[a] == usize::MAX {
                comp_of_root[a] = self.components;
                self.components += 1;
            }
            id[d] = kept;
            kept += 1;
            component.push(comp_of_root[a]);
            positions.push(self.positions[d]);
        }
        let renumber = |t: &mut Triplets| {
            t.retain(|e| id[e.0] != usize::MAX);
            for e in t.iter_mut() {
                *e = (id[e.0], id[e.1], e.2);
            }
        };
        renumber(&mut self.k);
        renumber(&mut self.m);
        for (q, _) in &mut self.faces {
            *q = q.map(|d| id[d]);
        }
        self.n = kept;
        self.positions = positions;
        self.component = component;
        self.sealed = sealed.len();
    }
}

/// The lower triangle of an element matrix (`value(a, b)`, `b <= a`) in
/// global dofs.
fn push_lower<const N: usize>(
    t: &mut Triplets,
    d: &[usize; N],
    value: impl Fn(usize, usize) -> f64,
) {
    for a in 0..N {
        for b in 0..=a {
            let v = value(a, b);
            let (r, c) = if d[a] >= d[b] {
                (d[a], d[b])
            } else {
                (d[b], d[a])
            };
            t.push((r, c, v));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Trilinear shape function gradients at local point `xi` (local node
    /// `a = dx + 2 dy + 4 dz`).
    fn grads(xi: [f64; 3], h: [f64; 3]) -> [[f64; 3]; 8] {
        let mut g = [[0.0; 3]; 8];
        for (a, ga) in g.iter_mut().enumerate() {
            let f = [0, 1, 2].map(|k| if a >> k & 1 == 1 { xi[k] } else { 1.0 - xi[k] });
            let df = [0, 1, 2].map(|k| {
                if a >> k & 1 == 1 {
                    1.0 / h[k]
                } else {
                    -1.0 / h[k]
                }
            });
            *ga = [
                df[0] * f[1] * f[2],
                f[0] * df[1] * f[2],
                f[0] * f[1] * df[2],
            ];
        }
        g
    }

    #[test]
    fn moments_give_the_gradient_products() {
        let (lo, h) = ([0.1, -0.2, 0.3], [0.3, 0.5, 0.7]);
        let pts: Vec<Point<3>> = vec![([0.2, 0.1, 0.5], 0.01), ([0.35, -0.15, 0.9], 0.02)];
        let ke = stiffness(lo, h, &pts);
        for a in 0..8 {
            for b in 0..=a {
                let mut direct = 0.0;
                for (p, w) in &pts {
                    let g = grads([0, 1, 2].map(|k| (p[k] - lo[k]) / h[k]), h);
                    direct += w * (0..3).map(|k| g[a][k] * g[b][k]).sum::<f64>();
                }
                assert!((ke[a][b] - direct).abs() < 1e-14, "{a} {b}");
            }
        }
    }

    #[test]
    fn element_matrices_annihilate_constants_and_hold_the_area() {
        let h = [0.3, 0.5, 0.7];
        let ke = wet_stiffness(h);
        // Rows sum to zero (constants have no gradient).
        for a in 0..8 {
            let s: f64 = (0..8)
                .map(|b| if b <= a { ke[a][b] } else { ke[b][a] })
                .sum();
            assert!(s.abs() < 1e-14, "row {a}: {s}");
        }
        // Diagonal of the trilinear brick: (hy hz / hx + hx hz / hy + hx hy / hz) / 9.
        let d = (h[1] * h[2] / h[0] + h[0] * h[2] / h[1] + h[0] * h[1] / h[2]) / 9.0;
        assert!((ke[0][0] - d).abs() < 1e-14, "{} vs {d}", ke[0][0]);
        // Surface mass of a whole face: entries sum to its area.
        let g = 0.288_675_134_594_812_9;
        let pts: Vec<Point<2>> = (0..4)
            .map(|k| {
                let p = [0, 1].map(|a| h[a] * (0.5 + if k >> a & 1 == 1 { g } else { -g }));
                (p, h[0] * h[1] / 4.0)
            })
            .collect();
        let me = surface_mass([0.0, 0.0], [h[0], h[1]], &pts);
        let s: f64 = (0..4)
            .flat_map(|a| (0..4).map(move |b| (a, b)))
            .map(|(a, b)| if b <= a { me[a][b] } else { me[b][a] })
            .sum();
        assert!((s - h[0] * h[1]).abs() < 1e-15);
        // Consistent bilinear mass: diagonal area / 9.
        assert!((me[0][0] - h[0] * h[1] / 9.0).abs() < 1e-15);
    }
}
