//! The `a >= 0` half of a cylinder's meridian profile: shell and head
//! pieces, the wall radius along the axis and the exact signed distance.

use super::heads::{tori_offset, Heads};
use super::piece::Piece;
use std::f64::consts::FRAC_PI_2;

/// The `a >= 0` half of a cylinder's meridian profile: the shell half
/// `(0, R)-(L/2, R)` (absent when `L = 0`) and the `+a` head's pieces.
#[derive(Debug, Clone, Copy)]
pub(super) struct HalfProfile {
    pub(super) pieces: [Piece; 3],
    pub(super) n: usize,
    /// Index of the first head piece (0 or 1).
    pub(super) head_start: usize,
    pub(super) radius: f64,
    pub(super) half_len: f64,
    /// Axial half extent `A = L/2 + depth`.
    pub(super) end: f64,
}

impl HalfProfile {
    pub(super) fn new(radius: f64, length: f64, heads: Heads) -> HalfProfile {
        let r = radius;
        let hl = 0.5 * length;
        let dummy = Piece::Line {
            a0: 0.0,
            r0: 0.0,
            a1: 0.0,
            r1: 0.0,
        };
        let mut pieces = [dummy; 3];
        let mut n = 0;
        if hl > 0.0 {
            pieces[0] = Piece::Line {
                a0: 0.0,
                r0: r,
                a1: hl,
                r1: r,
            };
            n = 1;
        }
        let head_start = n;
        let mut push = |p: Piece| {
            pieces[n] = p;
            n += 1;
        };
        match heads {
            Heads::Flat => push(Piece::Line {
                a0: hl,
                r0: r,
                a1: hl,
                r1: 0.0,
            }),
            Heads::Hemispherical => push(Piece::Arc {
                ca: hl,
                cr: 0.0,
                rho: r,
                t0: 0.0,
                t1: FRAC_PI_2,
            }),
            Heads::Ellipsoidal => push(Piece::Ellipse {
                ca: hl,
                ea: 0.5 * r,
                er: r,
            }),
            Heads::Torispherical { crown, knuckle } => {
                let d = tori_offset(r, crown, knuckle);
                let phi = (r - knuckle).atan2(d);
                if phi < FRAC_PI_2 {
                    push(Piece::Arc {
                        ca: hl,
                        cr: r - knuckle,
                        rho: knuckle,
                        t0: phi,
                        t1: FRAC_PI_2,
                    });
                }
                if phi > 0.0 {
                    push(Piece::Arc {
                        ca: hl - d,
                        cr: 0.0,
                        rho: crown,
                        t0: 0.0,
                        t1: phi,
                    });
                }
            }
        }
        HalfProfile {
            pieces,
            n,
            head_start,
            radius: r,
            half_len: hl,
            end: hl + heads.depth(r),
        }
    }

    pub(super) fn pieces(&self) -> &[Piece] {
        &self.pieces[..self.n]
    }

    pub(super) fn head(&self) -> &[Piece] {
        &self.pieces[self.head_start..self.n]
    }

    /// Wall radius at axial position `a >= 0` (negative beyond the end).
    pub(super) fn radius_at(&self, a: f64) -> f64 {
        if a <= self.half_len {
            return self.radius;
        }
        if a > self.end {
            return -1.0;
        }
        for p in self.head() {
            if p.is_graph() {
                let (lo, hi) = p.a_range();
                if a >= lo && a <= hi {
                    return p.radius(a);
                }
            }
        }
        0.0
    }

    /// Signed distance of the meridian point `(|a|, r)`.
    pub(super) fn signed_distance(&self, a: f64, r: f64) -> f64 {
        let a = a.abs();
        let mut best = f64::INFINITY;
        // Cheap pieces first so the box test prunes the ellipse search.
        for p in self.pieces() {
            if !matches!(p, Piece::Ellipse { .. }) {
                best = best.min(p.distance(a, r));
            }
        }
        for p in self.pieces() {
            if matches!(p, Piece::Ellipse { .. }) && p.box_distance(a, r) < best {
                best = best.min(p.distance(a, r));
            }
        }
        let inside = a < self.end && r < self.radius_at(a);
        if inside {
            -best
        } else {
            best
        }
    }
}
