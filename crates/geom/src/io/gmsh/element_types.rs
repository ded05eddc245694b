//! The gmsh element types: node count and what the reader does with each.

/// What a gmsh element type is, for keeping or skipping it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    /// A point (skipped).
    Point,
    /// A line of any order (skipped).
    Line,
    /// A 3-node triangle (kept).
    Triangle,
    /// A 4-node quadrangle (kept, split into two triangles).
    Quad,
    /// A higher-order triangle or quadrangle (skipped).
    HighOrderSurface,
    /// A volume element (skipped).
    Volume,
}

impl Kind {
    /// What the notes call skipped elements of this kind.
    pub(super) fn note(self) -> &'static str {
        match self {
            Kind::Point => "point elements",
            Kind::Line => "line elements",
            Kind::HighOrderSurface => "higher-order triangles/quadrangles",
            Kind::Volume => "volume elements",
            Kind::Triangle | Kind::Quad => "surface elements",
        }
    }
}

/// Node count and kind of gmsh element type `t` (the types of gmsh's
/// `GmshDefines.h` up to cubic-and-beyond families in common use).
pub(super) fn element_info(t: i64) -> Option<(usize, Kind)> {
    use Kind::*;
    Some(match t {
        1 => (2, Line),
        2 => (3, Triangle),
        3 => (4, Quad),
        4 => (4, Volume),
        5 => (8, Volume),
        6 => (6, Volume),
        7 => (5, Volume),
        8 => (3, Line),
        9 => (6, HighOrderSurface),
        10 => (9, HighOrderSurface),
        11 => (10, Volume),
        12 => (27, Volume),
        13 => (18, Volume),
        14 => (14, Volume),
        15 => (1, Point),
        16 => (8, HighOrderSurface),
        17 => (20, Volume),
        18 => (15, Volume),
        19 => (13, Volume),
        20 => (9, HighOrderSurface),
        21 => (10, HighOrderSurface),
        22 => (12, HighOrderSurface),
        23 => (15, HighOrderSurface),
        24 => (15, HighOrderSurface),
        25 => (21, HighOrderSurface),
        26 => (4, Line),
        27 => (5, Line),
        28 => (6, Line),
        29 => (20, Volume),
        30 => (35, Volume),
        31 => (56, Volume),
        32 => (22, Volume),
        33 => (28, Volume),
        36 => (16, HighOrderSurface),
        37 => (25, HighOrderSurface),
        38 => (36, HighOrderSurface),
        39 => (12, HighOrderSurface),
        40 => (16, HighOrderSurface),
        41 => (20, HighOrderSurface),
        42 => (28, HighOrderSurface),
        43 => (36, HighOrderSurface),
        44 => (45, HighOrderSurface),
        45 => (55, HighOrderSurface),
        46 => (66, HighOrderSurface),
        47 => (49, HighOrderSurface),
        48 => (64, HighOrderSurface),
        49 => (81, HighOrderSurface),
        50 => (100, HighOrderSurface),
        51 => (121, HighOrderSurface),
        52 => (18, HighOrderSurface),
        53 => (21, HighOrderSurface),
        54 => (24, HighOrderSurface),
        55 => (27, HighOrderSurface),
        56 => (30, HighOrderSurface),
        57 => (24, HighOrderSurface),
        58 => (28, HighOrderSurface),
        59 => (32, HighOrderSurface),
        60 => (36, HighOrderSurface),
        61 => (40, HighOrderSurface),
        62 => (7, Line),
        63 => (8, Line),
        64 => (9, Line),
        65 => (10, Line),
        66 => (11, Line),
        71 => (84, Volume),
        72 => (120, Volume),
        73 => (165, Volume),
        74 => (220, Volume),
        75 => (286, Volume),
        92 => (64, Volume),
        93 => (125, Volume),
        _ => return None,
    })
}
