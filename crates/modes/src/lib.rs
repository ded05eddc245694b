//! Linear sloshing modes of a tank: natural frequencies and free-surface
//! shapes from linear potential theory.
//!
//! The velocity potential `phi` of small oscillations about rest solves
//! Laplace's equation in the liquid, `dphi/dn = 0` on the walls, and
//! `omega^2 phi = g dphi/dz` on the flat free surface `z = level`. Its
//! weak form over the trilinear functions `N` of a Cartesian grid is the
//! generalised eigenproblem
//!
//! ```text
//!     K phi = lambda M phi,   lambda = omega^2 / g,
//!     K_ab = int_liquid grad N_a . grad N_b,   M_ab = int_surface N_a N_b.
//! ```
//!
//! The walls enter only through the domain of the integrals (the wall
//! condition is natural), so the grid need not fit them: each cell is
//! integrated over its liquid part, found from the tank's signed distance
//! (the finite cell method; [`cut`] says how). The grid spans the tank's
//! bounding box, with its top node plane on the free surface and a node
//! plane on every baffle, whose nodes are split in two so that the liquid
//! does not flow through the plate (only through its hole). The constant
//! potential is the eigenvalue 0 and is removed; the smallest nonzero
//! eigenvalues come from shift-invert Lanczos on the surface dofs, each
//! step a solve with faer's sparse Cholesky factor of `K + sigma M`
//! ([`eigen`]).
//!
//! Files: `grid` (node planes), `cut` (quadrature of cut cells),
//! `assemble` (element matrices, dofs, `K` and `M`), `eigen` (the
//! eigensolver), `label` (names from the surface shape), `scene` (a
//! scene's tank, fill and forcing), `output` (JSON, CSV and VTK files).

pub mod assemble;
pub mod cut;
pub mod eigen;
pub mod error;
pub mod grid;
pub mod label;
pub mod output;
pub mod scene;

pub use error::{ModesError, Result};
pub use label::Label;
pub use scene::{first_mode, scene_modes, sways_along, AxisMode, FirstMode, Forcing, SceneModes};

use serde::Serialize;
use slosh_geom::{Aabb, Sdf};
use std::f64::consts::PI;
use std::time::Instant;

/// A baffle plate: a zero-thickness wall on the plane `x_axis = position`.
pub struct Plate<'a> {
    /// Axis the plate is perpendicular to (0, 1 or 2).
    pub axis: usize,
    /// Its coordinate on that axis (m).
    pub position: f64,
    /// True at points of the plane that are plate (not hole, not outside).
    pub solid: Box<dyn Fn([f64; 3]) -> bool + Sync + 'a>,
}

/// The liquid at rest.
pub struct Liquid<'a> {
    /// Signed distance of the region the liquid may fill (negative
    /// inside; 1-Lipschitz): the tank minus its obstacles, baffle plates
    /// not included.
    pub sdf: &'a dyn Sdf,
    /// A box holding the tank (m).
    pub bbox: Aabb,
    /// Height of the free surface (m).
    pub level: f64,
    /// Baffle plates.
    pub plates: Vec<Plate<'a>>,
    /// The tank's horizontal axis (0: x, 1: y) that names longitudinal
    /// modes; `None`: the longer side of the free surface.
    pub axis: Option<usize>,
}

/// How finely to discretise, and how many modes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Options {
    /// Grid cells across the liquid depth (`level - bottom of the box`);
    /// the cell size in every direction follows.
    pub cells_across_depth: usize,
    /// The cell size (m), instead of `cells_across_depth`.
    pub cell_size: Option<f64>,
    /// Number of modes wanted.
    pub modes: usize,
    /// Times a cut cell is split for its quadrature (leaves of `1/2^refine`
    /// of the cell).
    pub refine: u32,
    /// Relative Lanczos residual at which a mode has converged.
    pub tolerance: f64,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            cells_across_depth: 16,
            cell_size: None,
            modes: 6,
            refine: 3,
            tolerance: 1e-10,
        }
    }
}

/// One mode.
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    /// 1 for the lowest.
    pub index: usize,
    /// `omega^2 / g` (1/m).
    pub lambda: f64,
    /// Angular frequency (rad/s).
    pub omega: f64,
    /// Frequency (Hz).
    pub frequency_hz: f64,
    /// Period (s).
    pub period_s: f64,
    /// What it looks like on the surface.
    pub label: Label,
    /// Lanczos residual (relative).
    pub residual: f64,
}

/// The free surface of the discretisation and the mode shapes on it.
#[derive(Debug, Clone)]
pub struct Surface {
    /// Surface nodes (m); two at the same place where a baffle pierces the
    /// surface.
    pub points: Vec<[f64; 3]>,
    /// Lumped surface mass of each node (m^2).
    pub weights: Vec<f64>,
    /// Faces (indices into `points`, counter-clockwise seen from above).
    pub quads: Vec<[usize; 4]>,
    /// Per mode, the potential at each point, scaled to largest magnitude
    /// 1 and positive there (the free-surface elevation has this shape).
    pub shapes: Vec<Vec<f64>>,
}

/// Sizes and checks of the discretisation.
#[derive(Debug, Clone, Serialize)]
pub struct Discretisation {
    /// Largest cell side (m).
    pub cell_size: f64,
    /// Cells along x, y, z.
    pub cells: [usize; 3],
    /// Cells holding liquid.
    pub wet_cells: usize,
    /// Of those, cells cut by a wall.
    pub cut_cells: usize,
    /// Degrees of freedom.
    pub dofs: usize,
    /// Of those, on the free surface.
    pub surface_dofs: usize,
    /// Connected bodies of liquid with a free surface (more than one when
    /// plates without holes split the tank).
    pub bodies: usize,
    /// Bodies of liquid sealed from the free surface (left out: they do
    /// not slosh).
    pub sealed_bodies: usize,
    /// Liquid volume the quadrature holds (m^3).
    pub volume: f64,
    /// Free-surface area the quadrature holds (m^2).
    pub surface_area: f64,
    /// Lanczos steps.
    pub lanczos_steps: usize,
    /// Wall time of the grid and the assembly (s).
    pub assemble_s: f64,
    /// Wall time in all (s).
    pub wall_s: f64,
}

/// The result.
#[derive(Debug, Clone)]
pub struct Modes {
    /// The modes, lowest first.
    pub modes: Vec<Mode>,
    /// The surface and the shapes.
    pub surface: Surface,
    /// The discretisation.
    pub discretisation: Discretisation,
}

/// The first `opts.modes` sloshing modes of `liquid` under gravity `g`
/// (m/s^2).
pub fn compute(liquid: &Liquid, g: f64, opts: &Options) -> Result<Modes> {
    let t0 = Instant::now();
    let b = &liquid.bbox;
    let depth = liquid.level - b.min[2];
    if depth.is_nan() || depth <= 0.0 {
        return Err(ModesError::invalid(
            "fill",
            format!(
                "the level {} m is not above the tank bottom {} m",
                liquid.level, b.min[2]
            ),
        ));
    }
    if g.is_nan() || g <= 0.0 {
        return Err(ModesError::invalid(
            "gravity",
            "sloshing needs gravity (|g| > 0)",
        ));
    }
    if opts.modes == 0 {
        return Err(ModesError::invalid("modes", "ask for at least one mode"));
    }
    let h = match opts.cell_size {
        Some(h) if h > 0.0 => h,
        Some(h) => {
            return Err(ModesError::invalid(
                "cell_size",
                format!("{h} m must be > 0"),
            ))
        }
        None if opts.cells_across_depth >= 1 => depth / opts.cells_across_depth as f64,
        None => {
            return Err(ModesError::invalid(
                "cells_across_depth",
                "must be at least 1",
            ))
        }
    };
    let grid = grid::Grid::new(liquid, h)?;
    let sys = assemble::assemble(liquid, &grid, opts.refine);
    let assemble_s = t0.elapsed().as_secs_f64();
    if sys.area <= 0.0 {
        return Err(ModesError::invalid(
            "fill",
            format!(
                "no free surface at the level {} m (the liquid fills the tank there)",
                liquid.level
            ),
        ));
    }
    // Shift: a tenth of the rectangular-tank estimate over the longer side.
    let span = (b.max[0] - b.min[0]).max(b.max[1] - b.min[1]);
    let k1 = PI / span;
    let sigma = 0.1 * k1 * (k1 * depth).tanh();
    let eig = eigen::smallest(
        &sys.k,
        &sys.m,
        &sys.component,
        opts.modes,
        sigma,
        opts.tolerance,
    )?;

    // The surface: dofs on faces, in first-seen order.
    let mut point_of = vec![usize::MAX; sys.n];
    let mut points = Vec::new();
    let mut quads = Vec::new();
    for (q, _) in &sys.faces {
        quads.push(q.map(|d| {
            if point_of[d] == usize::MAX {
                point_of[d] = points.len();
                points.push(d);
            }
            point_of[d]
        }));
    }
    let mut weights = vec![0.0; points.len()];
    for &(r, c, v) in &sys.m {
        weights[point_of[r]] += v;
        if r != c {
            weights[point_of[c]] += v;
        }
    }
    let xy: Vec<[f64; 2]> = points
        .iter()
        .map(|&d| [sys.positions[d][0], sys.positions[d][1]])
        .collect();
    let mut modes = Vec::new();
    let mut shapes = Vec::new();
    for (i, (&lambda, v)) in eig.values.iter().zip(&eig.vectors).enumerate() {
        let mut s: Vec<f64> = points.iter().map(|&d| v[d]).collect();
        let big = s
            .iter()
            .copied()
            .fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
        s.iter_mut().for_each(|x| *x /= big);
        let omega = (g * lambda.max(0.0)).sqrt();
        modes.push(Mode {
            index: i + 1,
            lambda,
            omega,
            frequency_hz: omega / (2.0 * PI),
            period_s: 2.0 * PI / omega,
            label: label::label(&xy, &weights, &s, liquid.axis),
            residual: eig.residuals[i],
        });
        shapes.push(s);
    }
    let surface = Surface {
        points: points.iter().map(|&d| sys.positions[d]).collect(),
        weights,
        quads,
        shapes,
    };
    Ok(Modes {
        modes,
        discretisation: Discretisation {
            cell_size: grid.max_side(),
            cells: grid.cells(),
            wet_cells: sys.wet_cells,
            cut_cells: sys.cut_cells,
            dofs: sys.n,
            surface_dofs: surface.points.len(),
            bodies: sys.components,
            sealed_bodies: sys.sealed,
            volume: sys.volume,
            surface_area: sys.area,
            lanczos_steps: eig.steps,
            assemble_s,
            wall_s: t0.elapsed().as_secs_f64(),
        },
        surface,
    })
}
