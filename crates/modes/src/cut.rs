//! Quadrature over the liquid part of a grid cell, from the signed
//! distance alone.
//!
//! A cell is split recursively (an octree in 3D, a quadtree on the free
//! surface): a box whose centre lies farther from the wall than its half
//! diagonal is wholly liquid or wholly dry (the signed distance is
//! 1-Lipschitz), and gets the tensor Gauss rule with two points per axis
//! (exact for the trilinear products the element matrices need) or
//! nothing. A box still cut at the deepest level is a leaf: the wall is
//! taken as the plane of the distance's first-order Taylor expansion at
//! its centre, and each Gauss point of the leaf carries the exact liquid
//! fraction of its octant (quadrant) below that plane. The geometric
//! error is then of the order of the wall's curvature times the leaf
//! size squared, per unit wall area.
//!
//! The liquid fraction of a box below a plane is an integral of a
//! piecewise polynomial, computed one axis at a time by splitting at its
//! kinks (midpoint rule on linear pieces, Simpson's on quadratic ones), so
//! that planes parallel to a face or an edge need no special case.

/// Components of a normalised plane normal below this count as zero.
const FLAT: f64 = 1e-12;

/// Fraction of `t` in `[0, 1]` with `m t <= g` (`m >= 0`).
fn frac1(m: f64, g: f64) -> f64 {
    if m < FLAT {
        if g >= 0.0 {
            1.0
        } else {
            0.0
        }
    } else {
        (g / m).clamp(0.0, 1.0)
    }
}

/// Points in `(0, 1)` where `g - m s` crosses each of `kinks`, sorted, with
/// the ends: the pieces on which an integrand of `g - m s` is smooth.
/// Returns the points and their count.
fn pieces(m: f64, g: f64, kinks: &[f64]) -> ([f64; 6], usize) {
    let mut s = [0.0; 6];
    s[1] = 1.0;
    let mut n = 2;
    for &k in kinks {
        let t = (g - k) / m;
        if t > 0.0 && t < 1.0 {
            s[n] = t;
            n += 1;
        }
    }
    s[..n].sort_by(|a, b| a.total_cmp(b));
    (s, n)
}

/// Area fraction of the unit square with `m1 x + m2 y <= g` (`m >= 0`,
/// `m1 <= m2`).
fn frac2(m1: f64, m2: f64, g: f64) -> f64 {
    if m2 < FLAT {
        return frac1(m1, g);
    }
    // frac1(m1, .) is linear between its kinks 0 and m1: midpoint rule.
    let (s, n) = pieces(m2, g, &[0.0, m1]);
    s[..n]
        .windows(2)
        .map(|w| (w[1] - w[0]) * frac1(m1, g - m2 * 0.5 * (w[0] + w[1])))
        .sum()
}

/// Volume fraction of the unit cube with `m . t <= g` (`m >= 0`, sorted
/// increasing, summing to 1).
fn frac3(m: [f64; 3], g: f64) -> f64 {
    let [m1, m2, m3] = m;
    if m2 < FLAT {
        // frac2 is a step in g - m3 t: integrate it exactly.
        return frac1(m3, g);
    }
    // frac2(m1, m2, .) is quadratic between its kinks: Simpson's rule.
    let (s, n) = pieces(m3, g, &[0.0, m1, m2, m1 + m2]);
    s[..n]
        .windows(2)
        .map(|w| {
            let f = |t: f64| frac2(m1, m2, g - m3 * t);
            (w[1] - w[0]) / 6.0 * (f(w[0]) + 4.0 * f(0.5 * (w[0] + w[1])) + f(w[1]))
        })
        .sum()
}

/// Fraction of the box of half sides `half` centred where the linearised
/// distance is `d`, with gradient `grad`, that lies where `d + grad . u < 0`.
/// `N` is 2 or 3.
pub fn box_fraction<const N: usize>(d: f64, grad: [f64; N], half: [f64; N]) -> f64 {
    // u_k = half_k (2 t_k - 1), flipped so that every coefficient is >= 0:
    // sum m_k t_k <= -d + sum m_k / 2, m_k = 2 |grad_k| half_k.
    let mut m = [0.0; 3];
    for k in 0..N {
        m[k] = 2.0 * grad[k].abs() * half[k];
    }
    let total: f64 = m.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return if d < 0.0 { 1.0 } else { 0.0 };
    }
    let g = (-d + 0.5 * total) / total;
    for v in &mut m {
        *v /= total;
    }
    // Increasing, so that the last coefficient is at least 1/N: the
    // integrands of frac3 and frac2 are then continuous.
    if N == 2 {
        if m[0] > m[1] {
            m.swap(0, 1);
        }
    } else {
        m.sort_by(|a, b| a.total_cmp(b));
    }
    if g <= 0.0 {
        0.0
    } else if g >= 1.0 {
        1.0
    } else if N == 2 {
        frac2(m[0], m[1], g)
    } else {
        frac3(m, g)
    }
}

/// One-sided slopes of the distance differing by more than this mark a
/// ridge (a smooth wall of radius `R` gives `e / R`, `e` a quarter leaf).
const KINK: f64 = 0.25;

/// Points per axis of each octant of a leaf on a ridge, counted inside or
/// out.
const SAMPLES: usize = 4;

/// Offset of the two Gauss points from a box centre, per unit side.
const GAUSS: f64 = 0.288_675_134_594_812_9; // 1 / (2 sqrt 3)

/// A quadrature point: position (m) and weight (m^3 in 3D, m^2 on a face).
pub type Point<const N: usize> = ([f64; N], f64);

/// Quadrature over the liquid part of boxes, from a signed distance.
pub struct CutRule<'a, const N: usize> {
    /// Signed distance of the liquid at an `N`-dimensional point.
    pub sdf: &'a (dyn Fn([f64; N]) -> f64 + Sync),
    /// Levels of splitting below the cell (a leaf is `1 / 2^depth` of it).
    pub depth: u32,
}

impl<const N: usize> CutRule<'_, N> {
    /// The two-point Gauss rule of the box `lo .. lo + size`, each point's
    /// weight times `weight(k)` for its octant `k` (bit `a` set: the upper
    /// half along axis `a`).
    fn gauss(lo: [f64; N], size: [f64; N], weight: impl Fn(usize) -> f64, out: &mut Vec<Point<N>>) {
        let vol: f64 = size.iter().product();
        let w0 = vol / (1 << N) as f64;
        for k in 0..1usize << N {
            let w = weight(k);
            if w <= 0.0 {
                continue;
            }
            let mut p = [0.0; N];
            for a in 0..N {
                let s = if k >> a & 1 == 1 { GAUSS } else { -GAUSS };
                p[a] = lo[a] + size[a] * (0.5 + s);
            }
            out.push((p, w0 * w));
        }
    }

    /// The liquid part of the box `lo .. lo + size` as quadrature points
    /// (appended to `out`). Returns true when the box is wholly liquid (no
    /// splitting: the points are the plain Gauss rule).
    pub fn points(&self, lo: [f64; N], size: [f64; N], out: &mut Vec<Point<N>>) -> bool {
        self.split(lo, size, 0, out) == Some(true)
    }

    /// `Some(true)`: wholly liquid, `Some(false)`: dry, `None`: cut.
    fn split(
        &self,
        lo: [f64; N],
        size: [f64; N],
        level: u32,
        out: &mut Vec<Point<N>>,
    ) -> Option<bool> {
        let mut c = [0.0; N];
        for a in 0..N {
            c[a] = lo[a] + 0.5 * size[a];
        }
        let d = (self.sdf)(c);
        let r = 0.5 * size.iter().map(|s| s * s).sum::<f64>().sqrt();
        if d <= -r {
            Self::gauss(lo, size, |_| 1.0, out);
            return Some(true);
        }
        if d >= r {
            return Some(false);
        }
        if level == self.depth {
            self.leaf(lo, size, c, d, out);
            return None;
        }
        let mut half = size;
        for h in &mut half {
            *h *= 0.5;
        }
        for k in 0..1usize << N {
            let mut l = lo;
            for a in 0..N {
                if k >> a & 1 == 1 {
                    l[a] += half[a];
                }
            }
            self.split(l, half, level + 1, out);
        }
        None
    }

    /// A cut leaf: the wall as the tangent plane of the distance at the
    /// centre (central differences), the liquid fraction of each octant
    /// below it on that octant's Gauss point.
    fn leaf(&self, lo: [f64; N], size: [f64; N], c: [f64; N], d: f64, out: &mut Vec<Point<N>>) {
        let mut grad = [0.0; N];
        let mut kinked = false;
        for a in 0..N {
            let e = 0.25 * size[a];
            let (mut p, mut q) = (c, c);
            p[a] += e;
            q[a] -= e;
            let (fp, fq) = ((self.sdf)(p), (self.sdf)(q));
            grad[a] = (fp - fq) / (2.0 * e);
            // One-sided slopes that differ by O(1): the distance has a
            // ridge here (a tank edge or corner), no tangent plane.
            kinked |= ((fp - d) - (d - fq)).abs() > KINK * e;
        }
        if kinked {
            self.sampled(lo, size, out);
            return;
        }
        let mut half = size;
        for h in &mut half {
            *h *= 0.25;
        }
        Self::gauss(
            lo,
            size,
            |k| {
                let mut dk = d;
                for a in 0..N {
                    let s = if k >> a & 1 == 1 { 1.0 } else { -1.0 };
                    dk += grad[a] * s * 0.25 * size[a];
                }
                box_fraction(dk, grad, half)
            },
            out,
        );
    }
}

impl<const N: usize> CutRule<'_, N> {
    /// A leaf on a ridge of the distance (near a tank edge): each octant's
    /// liquid fraction counted on a lattice of `SAMPLES^N` points.
    fn sampled(&self, lo: [f64; N], size: [f64; N], out: &mut Vec<Point<N>>) {
        let total = SAMPLES.pow(N as u32);
        Self::gauss(
            lo,
            size,
            |k| {
                let mut inside = 0usize;
                for idx in 0..total {
                    let mut p = [0.0; N];
                    let mut rest = idx;
                    for a in 0..N {
                        let i = rest % SAMPLES;
                        rest /= SAMPLES;
                        let half = if k >> a & 1 == 1 { 0.5 } else { 0.0 };
                        p[a] = lo[a] + size[a] * (half + 0.5 * (i as f64 + 0.5) / SAMPLES as f64);
                    }
                    inside += ((self.sdf)(p) < 0.0) as usize;
                }
                inside as f64 / total as f64
            },
            out,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Monte Carlo-free check: a fine midpoint count of the cube below the
    /// plane (error about 1 / n of the cut area).
    fn counted(d: f64, g: [f64; 3], half: [f64; 3], n: usize) -> f64 {
        let mut inside = 0usize;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let t = [i, j, k].map(|v| (v as f64 + 0.5) / n as f64 * 2.0 - 1.0);
                    let v = d + (0..3).map(|a| g[a] * t[a] * half[a]).sum::<f64>();
                    inside += (v < 0.0) as usize;
                }
            }
        }
        inside as f64 / (n * n * n) as f64
    }

    #[test]
    fn fraction_matches_counting_for_oblique_and_aligned_planes() {
        let cases = [
            (0.1, [0.3, -0.5, 0.81], [0.5, 0.7, 0.3]),
            (-0.2, [1.0, 0.0, 0.0], [0.5, 0.5, 0.5]),
            (0.05, [0.0, 0.6, 0.8], [0.5, 0.2, 0.4]),
            (0.0, [0.577, 0.577, 0.577], [0.5, 0.5, 0.5]),
            (-0.3, [0.1, 0.2, -0.97], [0.3, 0.3, 0.6]),
        ];
        for (d, g, h) in cases {
            let exact = box_fraction::<3>(d, g, h);
            // 200^3 points: error below 1 / 200 of the cut face (~ 1e-2).
            let c = counted(d, g, h, 200);
            assert!((exact - c).abs() < 1e-2, "{d} {g:?} {h:?}: {exact} vs {c}");
        }
        // Axis-aligned: exactly the linear fraction.
        let f = box_fraction::<3>(0.1, [0.0, 0.0, 1.0], [0.5, 0.5, 0.5]);
        assert!((f - 0.4).abs() < 1e-14, "{f}");
        // Half space through the centre: one half, whatever the normal.
        let f = box_fraction::<3>(0.0, [0.3, 0.4, 0.5], [0.2, 0.7, 0.1]);
        assert!((f - 0.5).abs() < 1e-14, "{f}");
        // 2D: the triangle below x + y <= 0.5 in the unit square (1/8).
        let f = box_fraction::<2>(0.0, [1.0, 1.0], [0.5, 0.5]);
        assert!((f - 0.5).abs() < 1e-14);
        let f = box_fraction::<2>(0.5, [1.0, 1.0], [0.5, 0.5]);
        assert!((f - 0.125).abs() < 1e-14, "{f}");
    }

    #[test]
    fn disc_area_converges_at_second_order_in_the_leaf_size() {
        // Area of the unit disc from the 2D rule on one cell [-1.1, 1.1]^2.
        let disc = |p: [f64; 2]| p[0].hypot(p[1]) - 1.0;
        let mut errs = Vec::new();
        for depth in [3, 4, 5] {
            let mut pts = Vec::new();
            CutRule::<2> { sdf: &disc, depth }.points([-1.1, -1.1], [2.2, 2.2], &mut pts);
            let area: f64 = pts.iter().map(|p| p.1).sum();
            errs.push((area - std::f64::consts::PI).abs());
        }
        // Each halving of the leaf should cut the error by about 4 (at
        // least 3: second order with the curvature term of the tangent
        // plane).
        for w in errs.windows(2) {
            assert!(w[1] < w[0] / 3.0, "{errs:?}");
        }
        // The tangent planes' chords: about 0.08 s^2 per unit of wall length
        // and curvature, s the leaf size (0.069 at depth 5).
        assert!(errs[2] < 2e-3, "{errs:?}");
    }
}
