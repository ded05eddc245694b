//! The liquid volume each particle stands for.
//!
//! The lattice keeps points at least `dr/2` inside the walls, so along a
//! wall that is not a lattice plane (a cylinder's shell, a head, a sloping
//! face) it leaves a gap of up to about `1.4 dr`, and below a level that
//! falls between layers a gap of up to `dr`. At 8 particles across the depth
//! of the seed's half-full cylinder the kept cells `n dr^3` cover only 79 %
//! of the liquid. Giving every particle the same mass `rho0 V / n` spreads
//! the gaps over the whole liquid: each particle then carries `1.27 dr^3`
//! on a `dr^3` cell, every kernel sum is inflated by that factor, and the
//! liquid, which cannot expand into the gaps without losing density, sinks.
//!
//! Here the liquid is split among the particles as the lattice's cells
//! split space: a particle whose cell lies wholly in the liquid stands for
//! `dr^3`; the liquid in cells along the walls and the surface (kept or not)
//! goes, sample by sample, to the nearest particle (a Voronoi split, looked
//! up in a `kiddo` tree). Interior particles keep exactly `dr^3`; those
//! next to a gap take it over, so kernel sums see the liquid where it is.

use crate::error::SeedError;
use crate::lattice::{fill, Cut, Lattice, LiquidPoints, Search};
use crate::liquid::{FillLevel, Liquid};
use crate::vec3::norm;
use rayon::prelude::*;
use slosh_geom::{Aabb, Sdf};
use std::collections::HashSet;

/// Samples per cell edge in the cells along walls and surface: 64 per cell,
/// so a cell's liquid is known to about one sample volume, `dr^3 / 64`.
pub const SUBSAMPLES: usize = 4;

/// Per-particle volumes and how they were found.
#[derive(Debug, Clone)]
pub struct CellVolumes {
    /// Volume of each point of `points` (m^3), in the same order; before
    /// any rescaling they add up to the sampled liquid volume.
    pub volume: Vec<f64>,
    /// Cells along walls and surface that were sampled.
    pub sampled_cells: usize,
    /// SDF evaluations (cell classification and samples).
    pub sdf_queries: u64,
}

fn grow(r: Aabb, d: f64) -> Aabb {
    Aabb {
        min: r.min.map(|x| x - d),
        max: r.max.map(|x| x + d),
    }
}

/// Split the liquid `{sdf < 0, z < cut.level, inside cut.region}` among
/// `points`, the points of `lat` that `cut` keeps (any order).
///
/// Fails only when the nearest-point tree cannot be built (the message of
/// `kiddo`).
pub fn cell_volumes(
    sdf: &dyn Sdf,
    lat: &Lattice,
    cut: &Cut,
    points: &[[f64; 3]],
) -> Result<CellVolumes, String> {
    let dr = lat.dr;
    let cell = dr * dr * dr;
    let cells = classify_cells(sdf, lat, cut);
    let mut volume = vec![0.0; points.len()];
    if points.is_empty() {
        return Ok(CellVolumes {
            volume,
            sampled_cells: cells.band.len(),
            sdf_queries: cells.sdf_queries,
        });
    }
    let tree = kiddo::ImmutableKdTree::<f64, 3>::new_from_slice(points)
        .map_err(|e| format!("nearest-particle tree: {e}"))?;
    let nearest = |q: &[f64; 3]| -> usize {
        tree.query(q)
            .nearest_one::<kiddo::SquaredEuclidean<f64>>()
            .execute()
            .item as usize
    };
    for p in &cells.whole {
        volume[nearest(p)] += cell;
    }
    let owners = band_samples(sdf, cut, dr, &cells.band, &nearest);
    let sub = SUBSAMPLES;
    let sample = cell / (sub * sub * sub) as f64;
    let mut sdf_queries = cells.sdf_queries;
    for (own, q) in owners {
        sdf_queries += q;
        for i in own {
            volume[i] += sample;
        }
    }
    Ok(CellVolumes {
        volume,
        sampled_cells: cells.band.len(),
        sdf_queries,
    })
}

/// The lattice's cells by the liquid they may hold.
struct Cells {
    /// Centres of the cells wholly in the liquid (kept points).
    whole: Vec<[f64; 3]>,
    /// Centres of the other cells that may hold liquid: along the walls,
    /// the level and the region's faces.
    band: Vec<[f64; 3]>,
    /// SDF evaluations of the classification.
    sdf_queries: u64,
}

/// The cells of `lat` wholly in the liquid of `cut`, and the band of
/// cells that may hold some of it.
fn classify_cells(sdf: &dyn Sdf, lat: &Lattice, cut: &Cut) -> Cells {
    let dr = lat.dr;
    let half_diagonal = 0.5 * 3f64.sqrt() * dr * (1.0 + 1e-9);
    // Cells wholly in the liquid: the centre deeper than the half diagonal
    // (the SDF is 1-Lipschitz), the top face below the level, the cell
    // inside the region. Their centres are kept points.
    let inner = Cut {
        margin: half_diagonal,
        level: cut.level - 0.5 * dr,
        region: cut.region.map(|r| grow(r, -0.5 * dr)),
    };
    // Cells that may hold liquid.
    let outer = Cut {
        margin: -half_diagonal,
        level: cut.level + 0.5 * dr,
        region: cut.region.map(|r| grow(r, 0.5 * dr)),
    };
    let inner_cells = fill(sdf, lat, &inner, Search::Coarse);
    let outer_cells = fill(sdf, lat, &outer, Search::Coarse);
    let key = |p: &[f64; 3]| -> [i64; 3] {
        [0, 1, 2].map(|k| ((p[k] - lat.first[k]) / dr).round() as i64)
    };
    let whole: HashSet<[i64; 3]> = inner_cells.points.iter().map(key).collect();
    let band: Vec<[f64; 3]> = outer_cells
        .points
        .iter()
        .filter(|p| !whole.contains(&key(p)))
        .copied()
        .collect();
    Cells {
        whole: inner_cells.points,
        band,
        sdf_queries: inner_cells.sdf_queries + outer_cells.sdf_queries,
    }
}

/// Samples ([`SUBSAMPLES`] per cell edge) of the `band` cells that lie in
/// the liquid, each as the index `nearest` gives it; per chunk of cells,
/// with the SDF evaluations it took.
fn band_samples<F>(
    sdf: &dyn Sdf,
    cut: &Cut,
    dr: f64,
    band: &[[f64; 3]],
    nearest: &F,
) -> Vec<(Vec<usize>, u64)>
where
    F: Fn(&[f64; 3]) -> usize + Sync,
{
    let inside_cut = |s: [f64; 3]| {
        s[2] < cut.level
            && cut
                .region
                .is_none_or(|r| (0..3).all(|k| s[k] > r.min[k] && s[k] < r.max[k]))
    };
    let sub = SUBSAMPLES;
    let offsets: Vec<[f64; 3]> = (0..sub * sub * sub)
        .map(|a| {
            let idx = [a % sub, a / sub % sub, a / (sub * sub)];
            idx.map(|i| ((i as f64 + 0.5) / sub as f64 - 0.5) * dr)
        })
        .collect();
    // Distance of each sample from its cell centre, with a margin for the
    // rounding of the SDF.
    let reach: Vec<f64> = offsets.iter().map(|o| norm(*o) + 1e-9 * dr).collect();
    band.par_chunks(256)
        .map(|cells| {
            let mut own = Vec::new();
            let mut q = 0u64;
            for c in cells {
                // The SDF is 1-Lipschitz: one query at the centre decides
                // every sample farther from the wall than from the centre
                // (a cell cut only by the level needs no other query).
                let d_c = sdf.signed_distance(*c);
                q += 1;
                for (o, &reach) in offsets.iter().zip(&reach) {
                    let s = [c[0] + o[0], c[1] + o[1], c[2] + o[2]];
                    if !inside_cut(s) || d_c >= reach {
                        continue;
                    }
                    let inside = d_c < -reach || {
                        q += 1;
                        sdf.signed_distance(s) < 0.0
                    };
                    if inside {
                        own.push(nearest(&s));
                    }
                }
            }
            (own, q)
        })
        .collect()
}

/// The volume each particle stands for, scaled to the exact liquid volume,
/// and how well the lattice and the samples met it.
pub(crate) struct ParticleVolumes {
    /// Volume of each kept point (m^3), in the order of the points; they
    /// add up to the exact liquid volume.
    pub volume: Vec<f64>,
    /// `n dr^3` (m^3).
    pub lattice_volume: f64,
    /// `(n dr^3 - V) / V`.
    pub lattice_volume_error: f64,
    /// Smallest and largest volume over `dr^3`.
    pub range: [f64; 2],
    /// Cells along walls and surface that were sampled.
    pub sampled_cells: usize,
    /// The sampled liquid volume before scaling (m^3).
    pub sampled_volume: f64,
    /// SDF evaluations of the split.
    pub sdf_queries: u64,
}

/// A stage of [`crate::seed`]: [`cell_volumes`] of the kept points, scaled
/// so that they add up to the exact liquid volume. A lattice volume more
/// than 10 % off the liquid volume adds a warning.
pub(crate) fn particle_volumes(
    liquid: &Liquid,
    points: &LiquidPoints,
    fill: &FillLevel,
    warnings: &mut Vec<String>,
) -> crate::Result<ParticleVolumes> {
    let (lattice, cut, filled) = (&points.lattice, &points.cut, &points.filled);
    let (dr, liquid_volume) = (lattice.dr, fill.volume);
    let n = filled.points.len();
    let lattice_volume = n as f64 * dr.powi(3);
    let lattice_volume_error = (lattice_volume - liquid_volume) / liquid_volume;
    if lattice_volume_error.abs() > 0.1 {
        warnings.push(format!(
            "the lattice volume differs from the liquid volume by {:+.1} %: the resolution is \
             coarse for this tank (the particles next to the gaps take their volume)",
            100.0 * lattice_volume_error
        ));
    }
    let cells = cell_volumes(&liquid.sdf(), lattice, cut, &filled.points)
        .map_err(|e| SeedError::invalid("resolution.dr", e))?;
    let sampled_volume: f64 = cells.volume.iter().sum();
    // The samples miss the exact volume by about a sample per wall cell;
    // the exact volume decides the mass.
    let scale = liquid_volume / sampled_volume;
    let volume: Vec<f64> = cells.volume.iter().map(|v| v * scale).collect();
    let cell = dr.powi(3);
    let (vmin, vmax) = volume
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    Ok(ParticleVolumes {
        volume,
        lattice_volume,
        lattice_volume_error,
        range: [vmin / cell, vmax / cell],
        sampled_cells: cells.sampled_cells,
        sampled_volume,
        sdf_queries: cells.sdf_queries,
    })
}
