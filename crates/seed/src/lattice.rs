//! Cartesian lattice fill: which lattice points lie at least `margin` inside
//! the fluid region and below the fill level.
//!
//! The test per point is `sdf(p) < -margin && z < level` (and strictly
//! inside the liquid region box, when there is one). Querying the SDF at
//! every lattice point is wasteful: a signed distance is 1-Lipschitz, so one
//! query at the centre `c` of a block of points decides the whole block when
//! `sdf(c) < -(R + margin)` (all inside) or `sdf(c) >= R - margin` (all out),
//! `R` the distance from `c` to the block's farthest point. Undecided blocks
//! are split in eight, down to single points, so queries concentrate in a
//! layer a few `dr` thick along the wall. A safety margin of `1e-9 dr` on
//! both block tests keeps rounding from ever deciding a block differently
//! from the point-by-point test, so [`Search::Coarse`] and
//! [`Search::BruteForce`] return the same set.
//!
//! `fill_liquid` is the seeder's lattice stage: the lattice over the tank
//! at the chosen spacing, cut at the liquid.

use crate::error::{Result, SeedError};
use crate::liquid::{FillLevel, Liquid};
use crate::spacing::Spacing;
use crate::vec3::norm;
use rayon::prelude::*;
use slosh_geom::{Aabb, Sdf};

/// Lattice points are kept when `sdf < -WALL_MARGIN dr`: half a spacing,
/// less 1e-9 dr so that points exactly `dr/2` from a flat wall (the first
/// layer along every wall aligned with the bounding box, where the lattice
/// starts) are kept whatever the rounding of the SDF.
pub const WALL_MARGIN: f64 = 0.5 * (1.0 - 1e-9);

/// A Cartesian lattice: points `first + (i, j, k) dr`, `0 <= i < n[0]`, ...
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice {
    /// The first point (m).
    pub first: [f64; 3],
    /// Spacing (m).
    pub dr: f64,
    /// Points per axis.
    pub n: [usize; 3],
}

impl Lattice {
    /// The lattice over `bbox` with its first point at `min + dr/2` in each
    /// direction and points up to `max` (the last at most `dr/2` beyond).
    pub fn over(bbox: &Aabb, dr: f64) -> Lattice {
        let size = bbox.size();
        Lattice {
            first: [0, 1, 2].map(|k| bbox.min[k] + 0.5 * dr),
            dr,
            n: [0, 1, 2].map(|k| ((size[k] / dr).ceil() as usize).max(1)),
        }
    }

    /// The lattice over `bbox` symmetric about its centre: `ceil(size / dr)`
    /// points per axis, the outermost at most `dr/2` inside the box (exactly
    /// `dr/2` when `dr` divides the size, as [`Lattice::over`]).
    pub fn centred(bbox: &Aabb, dr: f64) -> Lattice {
        let size = bbox.size();
        let n = [0, 1, 2].map(|k| ((size[k] / dr - 1e-9).ceil() as usize).max(1));
        Lattice {
            first: [0, 1, 2]
                .map(|k| 0.5 * (bbox.min[k] + bbox.max[k]) - 0.5 * (n[k] - 1) as f64 * dr),
            dr,
            n,
        }
    }

    /// Point of index `i`.
    #[inline]
    pub fn point(&self, i: [usize; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| self.first[k] + i[k] as f64 * self.dr)
    }

    /// Number of lattice points.
    pub fn len(&self) -> u64 {
        self.n.iter().map(|&n| n as u64).product()
    }

    /// True when the lattice has no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// What a lattice point must satisfy besides the wall distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cut {
    /// Keep points with `sdf < -margin` (m); the seeder uses `dr / 2`.
    pub margin: f64,
    /// Keep points with `z < level` (m).
    pub level: f64,
    /// Keep points strictly inside this box, when given.
    pub region: Option<Aabb>,
}

impl Cut {
    /// Level test with a slack of `1e-9 dr`: a lattice layer that lands on
    /// the level (as when `dr` divides the depth into half-integer layers)
    /// is on the free surface and is dropped whatever the rounding.
    #[inline]
    fn accepts_position(&self, p: [f64; 3]) -> bool {
        p[2] < self.level - 2e-9 * self.margin
            && self
                .region
                .is_none_or(|r| (0..3).all(|k| p[k] > r.min[k] && p[k] < r.max[k]))
    }
}

/// Number of kept points on the vertical lattice line nearest `(x, y)`.
pub fn column_count(sdf: &dyn Sdf, lat: &Lattice, cut: &Cut, x: f64, y: f64) -> usize {
    let near = |c: f64, k: usize| {
        let i = ((c - lat.first[k]) / lat.dr).round().max(0.0) as usize;
        i.min(lat.n[k].saturating_sub(1))
    };
    let (i, j) = (near(x, 0), near(y, 1));
    (0..lat.n[2])
        .map(|k| lat.point([i, j, k]))
        .filter(|&p| cut.accepts_position(p) && sdf.signed_distance(p) < -cut.margin)
        .count()
}

/// How the lattice is searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Search {
    /// Hierarchical block classification (few SDF queries).
    Coarse,
    /// One SDF query per lattice point passing the level and region tests
    /// (reference for tests).
    BruteForce,
}

/// The kept points and the work done.
#[derive(Debug, Clone, Default)]
pub struct Filled {
    /// Kept lattice points (m).
    pub points: Vec<[f64; 3]>,
    /// Number of SDF evaluations.
    pub sdf_queries: u64,
}

/// Points per side of a top-level block (a power of two).
const BLOCK: usize = 16;

struct Ctx<'a> {
    sdf: &'a dyn Sdf,
    lat: &'a Lattice,
    cut: &'a Cut,
    eps: f64,
}

impl Ctx<'_> {
    /// Block `[lo, hi)` (lattice indices, non-empty in every axis).
    fn block(&self, lo: [usize; 3], hi: [usize; 3], out: &mut Vec<[f64; 3]>, q: &mut u64) {
        let pmin = self.lat.point(lo);
        let pmax = self.lat.point([hi[0] - 1, hi[1] - 1, hi[2] - 1]);
        if pmin[2] >= self.cut.level {
            return;
        }
        if let Some(r) = &self.cut.region {
            if (0..3).any(|k| pmax[k] <= r.min[k] || pmin[k] >= r.max[k]) {
                return;
            }
        }
        let count = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
        if count <= 2 {
            self.points(lo, hi, out, q, true);
            return;
        }
        let c = [0, 1, 2].map(|k| 0.5 * (pmin[k] + pmax[k]));
        let ext = [0, 1, 2].map(|k| 0.5 * (pmax[k] - pmin[k]));
        let reach = norm(ext);
        let d = self.sdf.signed_distance(c);
        *q += 1;
        let m = self.cut.margin;
        if d < -(reach + m) - self.eps {
            self.points(lo, hi, out, q, false);
            return;
        }
        if d >= reach - m + self.eps {
            return;
        }
        // Split every axis longer than one point at its middle.
        let mid = [0, 1, 2].map(|k| (lo[k] + hi[k]).div_ceil(2));
        for cz in 0..2 {
            for cy in 0..2 {
                for cx in 0..2 {
                    let sel = [cx, cy, cz];
                    let mut a = [0; 3];
                    let mut b = [0; 3];
                    let mut ok = true;
                    for k in 0..3 {
                        if hi[k] - lo[k] == 1 {
                            if sel[k] == 1 {
                                ok = false;
                            }
                            a[k] = lo[k];
                            b[k] = hi[k];
                        } else if sel[k] == 0 {
                            a[k] = lo[k];
                            b[k] = mid[k];
                        } else {
                            a[k] = mid[k];
                            b[k] = hi[k];
                        }
                    }
                    if ok {
                        self.block(a, b, out, q);
                    }
                }
            }
        }
    }

    /// Every point of `[lo, hi)` passing the cut; with `query`, also the
    /// wall test by one SDF query each.
    fn points(
        &self,
        lo: [usize; 3],
        hi: [usize; 3],
        out: &mut Vec<[f64; 3]>,
        q: &mut u64,
        query: bool,
    ) {
        for k in lo[2]..hi[2] {
            for j in lo[1]..hi[1] {
                for i in lo[0]..hi[0] {
                    let p = self.lat.point([i, j, k]);
                    if !self.cut.accepts_position(p) {
                        continue;
                    }
                    if query {
                        *q += 1;
                        if self.sdf.signed_distance(p) >= -self.cut.margin {
                            continue;
                        }
                    }
                    out.push(p);
                }
            }
        }
    }
}

/// Lattice points at least `cut.margin` inside `sdf` and passing `cut`,
/// searched in parallel (rayon) over blocks of 16^3 points (coarse) or
/// z-layers (brute force). The order is deterministic.
pub fn fill(sdf: &dyn Sdf, lat: &Lattice, cut: &Cut, search: Search) -> Filled {
    let ctx = Ctx {
        sdf,
        lat,
        cut,
        eps: 1e-9 * lat.dr,
    };
    let parts: Vec<(Vec<[f64; 3]>, u64)> = match search {
        Search::Coarse => {
            let nb = lat.n.map(|n| n.div_ceil(BLOCK));
            let blocks: Vec<[usize; 3]> = (0..nb[2])
                .flat_map(|k| (0..nb[1]).flat_map(move |j| (0..nb[0]).map(move |i| [i, j, k])))
                .collect();
            blocks
                .par_iter()
                .map(|b| {
                    let lo = [0, 1, 2].map(|k| b[k] * BLOCK);
                    let hi = [0, 1, 2].map(|k| ((b[k] + 1) * BLOCK).min(lat.n[k]));
                    let mut out = Vec::new();
                    let mut q = 0;
                    ctx.block(lo, hi, &mut out, &mut q);
                    (out, q)
                })
                .collect()
        }
        Search::BruteForce => (0..lat.n[2])
            .into_par_iter()
            .map(|k| {
                let mut out = Vec::new();
                let mut q = 0;
                ctx.points(
                    [0, 0, k],
                    [lat.n[0], lat.n[1], k + 1],
                    &mut out,
                    &mut q,
                    true,
                );
                (out, q)
            })
            .collect(),
    };
    let total: usize = parts.iter().map(|p| p.0.len()).sum();
    let mut points = Vec::with_capacity(total);
    let mut sdf_queries = 0;
    for (p, q) in parts {
        points.extend_from_slice(&p);
        sdf_queries += q;
    }
    Filled {
        points,
        sdf_queries,
    }
}

/// A well-mixed hash of a position (splitmix64 of its coordinates' bits).
fn scatter(p: &[f64; 3]) -> u64 {
    let mut h = 0x9e37_79b9_7f4a_7c15u64;
    for v in p {
        h ^= v.to_bits();
        h = h.wrapping_add(0x9e37_79b9_7f4a_7c15);
        h = (h ^ (h >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h = (h ^ (h >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        h ^= h >> 31;
    }
    h
}

/// The seeder's lattice over the tank and the points it keeps in the liquid.
pub(crate) struct LiquidPoints {
    /// The lattice over the tank's bounding box.
    pub lattice: Lattice,
    /// What a kept point satisfies besides the wall distance.
    pub cut: Cut,
    /// The kept points.
    pub filled: Filled,
    /// The largest depth of a kept point inside the liquid: its distance
    /// to the nearest wall, obstacle, free surface or region face (m). The
    /// liquid is about twice this thick where it is thickest.
    pub deepest: f64,
}

/// Depth of `p` inside the liquid: its distance to the walls (`sdf`, the
/// fluid region's signed distance there), the free surface at `level` and
/// the faces of the liquid region, if any (m; negative outside).
fn depth_inside(sdf: f64, p: &[f64; 3], level: f64, region: Option<Aabb>) -> f64 {
    let mut d = (-sdf).min(level - p[2]);
    if let Some(r) = region {
        for (k, pk) in p.iter().enumerate() {
            d = d.min(pk - r.min[k]).min(r.max[k] - pk);
        }
    }
    d
}

/// A stage of [`crate::seed`]: the lattice of spacing `dr` over the tank,
/// first point at `min + dr/2`, and its points at least `WALL_MARGIN dr`
/// inside the fluid region ([`WALL_MARGIN`]), below the level and inside
/// the liquid region. An error when no point is kept.
///
/// With `relax` the particles will be relaxed into the liquid
/// ([`crate::relax`]): the candidates then reach `dr/2` outside it, and
/// the `V / dr^3` deepest of them are kept, so that the relaxed particles
/// stand at about the lattice's spacing.
pub(crate) fn fill_liquid(
    liquid: &Liquid,
    fill_level: &FillLevel,
    spacing: &Spacing,
    relax: bool,
) -> Result<LiquidPoints> {
    let dr = spacing.dr;
    let lattice = if relax {
        Lattice::centred(&liquid.tank.bbox, dr)
    } else {
        Lattice::over(&liquid.tank.bbox, dr)
    };
    let cut = Cut {
        margin: WALL_MARGIN * dr,
        level: fill_level.level,
        region: liquid.region,
    };
    let sdf = liquid.sdf();
    let filled = if relax {
        let wide = Cut {
            margin: -0.5 * dr,
            level: fill_level.level + 0.5 * dr,
            region: liquid.region.map(|r| Aabb {
                min: r.min.map(|v| v - 0.5 * dr),
                max: r.max.map(|v| v + 0.5 * dr),
            }),
        };
        let mut f = fill(&sdf, &lattice, &wide, Search::Coarse);
        let target = (fill_level.volume / dr.powi(3)).round().max(1.0) as usize;
        if f.points.len() > target {
            let inside = |p: &[f64; 3]| {
                depth_inside(sdf.signed_distance(*p), p, fill_level.level, liquid.region)
            };
            // Depths in steps of 1e-6 dr, ties (a shell of points at one
            // depth, of which only some are kept) broken by a hash of the
            // position, so that the kept part of a shell is spread over it.
            let key = |p: &[f64; 3]| {
                let depth = (inside(p) / (1e-6 * dr)).round() as i64;
                (std::cmp::Reverse(depth), scatter(p))
            };
            let mut keyed: Vec<_> = f.points.iter().map(|p| (key(p), *p)).collect();
            keyed.sort_by_key(|k| k.0);
            f.sdf_queries += keyed.len() as u64;
            f.points = keyed.into_iter().take(target).map(|k| k.1).collect();
        }
        f
    } else {
        fill(&sdf, &lattice, &cut, Search::Coarse)
    };
    if filled.points.is_empty() {
        return Err(SeedError::invalid(
            "resolution.dr",
            format!("{dr} m is too coarse: no lattice point lies dr/2 inside the liquid"),
        ));
    }
    let walls = sdf.signed_distance_batch(&filled.points);
    let deepest = filled
        .points
        .iter()
        .zip(&walls)
        .map(|(p, &w)| depth_inside(w, p, fill_level.level, liquid.region))
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(LiquidPoints {
        lattice,
        cut,
        filled,
        deepest,
    })
}
