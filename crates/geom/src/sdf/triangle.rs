//! Closest point on a triangle (with the feature it lies on) and corner
//! angles, for the distance queries and the pseudo-normals.

use crate::vec3::{add, cross, dot, norm, scale, sub};

/// Closest point on segment `a + s d`, `s` in [0, 1], to `p`.
#[inline]
fn closest_on_segment(p: [f64; 3], a: [f64; 3], d: [f64; 3]) -> [f64; 3] {
    let dd = dot(d, d);
    let s = if dd > 0.0 {
        (dot(sub(p, a), d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    add(a, scale(d, s))
}

/// Feature of a triangle on which a closest point lies.
pub(super) const FACE: u8 = 0;
pub(super) const VERT_A: u8 = 1;
pub(super) const VERT_B: u8 = 2;
pub(super) const VERT_C: u8 = 3;
pub(super) const EDGE_AB: u8 = 4;
pub(super) const EDGE_BC: u8 = 5;
pub(super) const EDGE_CA: u8 = 6;

/// Closest point on triangle `(a, a + ab, a + ac)` to `p` (Ericson,
/// Real-Time Collision Detection, 5.1.5), with the feature it lies on.
/// Degenerate triangles fall back to their edges.
#[inline(always)]
pub(super) fn closest_on_triangle(
    p: [f64; 3],
    a: [f64; 3],
    ab: [f64; 3],
    ac: [f64; 3],
) -> ([f64; 3], u8) {
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, VERT_A);
    }
    let bp = sub(ap, ab);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (add(a, ab), VERT_B);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let den = d1 - d3;
        let v = if den > 0.0 { d1 / den } else { 0.0 };
        return (add(a, scale(ab, v)), EDGE_AB);
    }
    let cp = sub(ap, ac);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (add(a, ac), VERT_C);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let den = d2 - d6;
        let w = if den > 0.0 { d2 / den } else { 0.0 };
        return (add(a, scale(ac, w)), EDGE_CA);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let den = (d4 - d3) + (d5 - d6);
        let w = if den > 0.0 { (d4 - d3) / den } else { 0.0 };
        let b = add(a, ab);
        return (add(b, scale(sub(ac, ab), w)), EDGE_BC);
    }
    let sum = va + vb + vc;
    if sum > 0.0 && sum.is_finite() {
        let inv = 1.0 / sum;
        let v = vb * inv;
        let w = vc * inv;
        return (add(a, add(scale(ab, v), scale(ac, w))), FACE);
    }
    degenerate_closest(p, a, ab, ac)
}

/// Closest point on a degenerate (zero-area) triangle: the best of its edges.
#[cold]
fn degenerate_closest(p: [f64; 3], a: [f64; 3], ab: [f64; 3], ac: [f64; 3]) -> ([f64; 3], u8) {
    let b = add(a, ab);
    let cands = [
        (closest_on_segment(p, a, ab), EDGE_AB),
        (closest_on_segment(p, b, sub(ac, ab)), EDGE_BC),
        (closest_on_segment(p, a, ac), EDGE_CA),
    ];
    let mut best = cands[0];
    let mut bd = dot(sub(p, best.0), sub(p, best.0));
    for c in &cands[1..] {
        let d = dot(sub(p, c.0), sub(p, c.0));
        if d < bd {
            bd = d;
            best = *c;
        }
    }
    best
}

/// Interior angle at corner `a` of triangle `(a, b, c)`.
pub(super) fn corner_angle(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let u = sub(b, a);
    let v = sub(c, a);
    norm(cross(u, v)).atan2(dot(u, v))
}
