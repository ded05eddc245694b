//! gmsh MSH reader: versions 2.x (2.0-2.2) and 4.1, ASCII and binary.
//!
//! Sections read: `$MeshFormat`, `$PhysicalNames`, `$Entities` (4.1),
//! `$Nodes`, `$Elements`; any other section is skipped up to its `$End`
//! marker. 3-node triangles are kept, 4-node quadrangles are split into two
//! triangles; lines, points, higher-order surface elements and volume
//! elements are skipped with a note. A triangle's group is the physical name
//! of its surface (`$PhysicalNames`), else `physical N` for a physical tag
//! without a name, else `surface N` for a surface without a physical tag.
//!
//! Vertices are the nodes used by the kept triangles, in increasing node-tag
//! order, so every flavour (2.2/4.1, ASCII/binary) of one mesh gives the same
//! vertex list. Errors in text parts name the line, errors in binary data
//! the byte offset.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use super::text::{line_of, parse_f64, parse_i64, parse_u64, show, Cursor};
use super::{push_polygon, stem_name, Groups};
use crate::error::{GeomError, Result};
use crate::mesh::Mesh;

/// True when the content looks like an ANSYS Fluent mesh (Scheme-like
/// `(index ...)` records).
pub(super) fn looks_like_fluent(bytes: &[u8]) -> bool {
    let mut c = Cursor::new(bytes);
    c.skip_ws();
    let head = &bytes[c.pos..bytes.len().min(c.pos + 64)];
    if head.first() != Some(&b'(') {
        return false;
    }
    let digits = head[1..].iter().take_while(|b| b.is_ascii_digit()).count();
    digits > 0
        && head
            .get(1 + digits)
            .is_some_and(|b| b.is_ascii_whitespace())
}

/// The refusal of a Fluent mesh.
pub(super) fn fluent_error(path: &Path) -> GeomError {
    GeomError::Unsupported {
        path: path.to_path_buf(),
        msg: "this is an ANSYS Fluent mesh, not a gmsh .msh (no $MeshFormat section); \
              export it as gmsh MSH 2.2/4.1 or STL"
            .to_string(),
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Version {
    V2,
    V41,
}

/// What a gmsh element type is, for keeping or skipping it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Point,
    Line,
    Triangle,
    Quad,
    HighOrderSurface,
    Volume,
}

impl Kind {
    fn note(self) -> &'static str {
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
fn element_info(t: i64) -> Option<(usize, Kind)> {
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

/// How a triangle's group is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum GroupKey {
    /// A physical tag (2.x element tag 0).
    Physical(i64),
    /// A 2.x elementary (geometrical) surface tag without physical tag.
    Elementary(i64),
    /// A 4.1 surface entity, resolved through `$Entities`.
    Entity(i64),
    /// No tag at all.
    Unassigned,
}

/// Nodes sorted by tag, with a tag -> slot lookup.
struct Nodes {
    tags: Vec<u64>,
    coords: Vec<[f64; 3]>,
    dense: Option<Vec<u32>>,
    sparse: HashMap<u64, u32>,
}

impl Nodes {
    fn build(mut raw: Vec<(u64, [f64; 3])>) -> std::result::Result<Nodes, u64> {
        raw.sort_unstable_by_key(|r| r.0);
        if let Some(w) = raw.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(w[0].0);
        }
        let tags: Vec<u64> = raw.iter().map(|r| r.0).collect();
        let coords = raw.iter().map(|r| r.1).collect();
        let n = tags.len() as u64;
        let max = tags.last().copied().unwrap_or(0);
        let (dense, sparse) = if max <= 2 * n + 1024 {
            let mut d = vec![u32::MAX; max as usize + 1];
            for (i, &t) in tags.iter().enumerate() {
                d[t as usize] = i as u32;
            }
            (Some(d), HashMap::new())
        } else {
            let s = tags
                .iter()
                .enumerate()
                .map(|(i, &t)| (t, i as u32))
                .collect();
            (None, s)
        };
        Ok(Nodes {
            tags,
            coords,
            dense,
            sparse,
        })
    }

    fn slot(&self, tag: u64) -> Option<u32> {
        match &self.dense {
            Some(d) => d.get(tag as usize).copied().filter(|&s| s != u32::MAX),
            None => self.sparse.get(&tag).copied(),
        }
    }
}

/// Where an element was read, for error messages.
#[derive(Clone, Copy)]
enum At {
    Line(usize),
    Byte(usize),
}

struct Reader<'a, 'p> {
    c: Cursor<'a>,
    path: &'p Path,
    version: Version,
    binary: bool,
    big_endian: bool,
    phys_names: HashMap<(i64, i64), String>,
    surface_phys: HashMap<i64, Vec<i64>>,
    nodes: Option<Nodes>,
    /// Kept triangles as node slots; `group` holds indices into `keys`.
    tris: Mesh,
    keys: Vec<GroupKey>,
    key_index: HashMap<GroupKey, u32>,
    skipped: BTreeMap<&'static str, usize>,
    collapsed_quads: usize,
    saw_elements: bool,
    notes: Vec<String>,
}

type R<T> = Result<T>;

impl<'a> Reader<'a, '_> {
    fn at_line(&self, pos: usize, msg: impl Into<String>) -> GeomError {
        GeomError::at_line(self.path, line_of(self.c.buf, pos), msg)
    }
    fn at_byte(&self, pos: usize, msg: impl Into<String>) -> GeomError {
        GeomError::at_byte(self.path, pos as u64, msg)
    }
    fn at(&self, at: At, msg: impl Into<String>) -> GeomError {
        match at {
            At::Line(p) => self.at_line(p, msg),
            At::Byte(p) => self.at_byte(p, msg),
        }
    }

    // ---- text -------------------------------------------------------------

    fn tok(&mut self, expected: &str) -> R<(usize, &'a [u8])> {
        match self.c.token() {
            Some(t) => Ok(t),
            None => Err(self.at_line(
                self.c.buf.len(),
                format!("unexpected end of file: expected {expected}"),
            )),
        }
    }

    fn int(&mut self, what: &str) -> R<i64> {
        let (pos, t) = self.tok(what)?;
        parse_i64(t).ok_or_else(|| {
            self.at_line(
                pos,
                format!("expected {what} (an integer), found `{}`", show(t)),
            )
        })
    }

    fn count(&mut self, what: &str) -> R<u64> {
        let (pos, t) = self.tok(what)?;
        parse_u64(t).ok_or_else(|| {
            self.at_line(
                pos,
                format!(
                    "expected {what} (a non-negative integer), found `{}`",
                    show(t)
                ),
            )
        })
    }

    fn real(&mut self, what: &str) -> R<f64> {
        let (pos, t) = self.tok(what)?;
        match parse_f64(t) {
            Some(v) if v.is_finite() => Ok(v),
            Some(_) => Err(self.at_line(
                pos,
                format!("non-finite {what} `{}`: expected a finite number", show(t)),
            )),
            None => Err(self.at_line(
                pos,
                format!("expected {what} (a number), found `{}`", show(t)),
            )),
        }
    }

    fn expect_end(&mut self, section: &str) -> R<()> {
        let want = format!("$End{section}");
        let (pos, t) = self.tok(&format!("`{want}`"))?;
        if t == want.as_bytes() {
            Ok(())
        } else {
            let msg = format!(
                "expected `{want}`, found `{}` (the counts of ${section} do not match its data?)",
                show(t)
            );
            Err(
                if self.binary && section != "PhysicalNames" && section != "MeshFormat" {
                    self.at_byte(pos, msg)
                } else {
                    self.at_line(pos, msg)
                },
            )
        }
    }

    // ---- binary -----------------------------------------------------------

    fn bytes(&mut self, n: usize, what: &str) -> R<&'a [u8]> {
        let pos = self.c.pos;
        match self.c.take(n) {
            Some(b) => Ok(b),
            None => Err(self.at_byte(
                pos,
                format!(
                    "truncated file: expected {what} ({n} bytes) but the file ends at byte {}",
                    self.c.buf.len()
                ),
            )),
        }
    }

    fn bin_i32(&mut self, what: &str) -> R<i32> {
        let b: [u8; 4] = self.bytes(4, what)?.try_into().expect("4 bytes");
        Ok(if self.big_endian {
            i32::from_be_bytes(b)
        } else {
            i32::from_le_bytes(b)
        })
    }

    fn bin_u64(&mut self, what: &str) -> R<u64> {
        let b: [u8; 8] = self.bytes(8, what)?.try_into().expect("8 bytes");
        Ok(if self.big_endian {
            u64::from_be_bytes(b)
        } else {
            u64::from_le_bytes(b)
        })
    }

    fn bin_f64(&mut self, what: &str) -> R<f64> {
        let pos = self.c.pos;
        let b: [u8; 8] = self.bytes(8, what)?.try_into().expect("8 bytes");
        let v = if self.big_endian {
            f64::from_be_bytes(b)
        } else {
            f64::from_le_bytes(b)
        };
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.at_byte(
                pos,
                format!("non-finite {what} ({v}): expected a finite number"),
            ))
        }
    }

    /// Check that `n` records of `size` bytes fit in what is left.
    fn need(&self, n: u64, size: u64, what: &str) -> R<()> {
        let left = self.c.remaining() as u64;
        let want = n.saturating_mul(size);
        if want > left {
            return Err(self.at_byte(
                self.c.pos,
                format!(
                    "truncated file: {n} {what} need {want} bytes from byte {}, but only {left} \
                     are left (file size {})",
                    self.c.pos,
                    self.c.buf.len()
                ),
            ));
        }
        Ok(())
    }

    // ---- sections ---------------------------------------------------------

    fn mesh_format(&mut self) -> R<()> {
        let (vpos, v) = self.tok("the MSH version (e.g. `4.1`)")?;
        self.version = match v {
            b"2" | b"2.0" | b"2.1" | b"2.2" => Version::V2,
            b"4.1" => Version::V41,
            other => {
                let ver = show(other);
                let hint = if ver == "4" || ver == "4.0" {
                    " (MSH 4.0 has a different layout)"
                } else {
                    ""
                };
                return Err(GeomError::Unsupported {
                    path: self.path.to_path_buf(),
                    msg: format!(
                        "line {}: gmsh MSH version {ver} is not supported{hint}: expected 2.2 or \
                         4.1; re-export the mesh with `Mesh.MshFileVersion = 4.1` or 2.2",
                        line_of(self.c.buf, vpos)
                    ),
                });
            }
        };
        let tpos = self.c.pos;
        let file_type = self.int("the file type (0 = ASCII, 1 = binary)")?;
        let data_size = self.int("the data size")?;
        match file_type {
            0 => {}
            1 => {
                if data_size != 8 {
                    return Err(self.at_line(
                        tpos,
                        format!("binary MSH with data size {data_size}: expected 8"),
                    ));
                }
                self.binary = true;
                self.c.skip_line_break();
                let pos = self.c.pos;
                let b: [u8; 4] = self
                    .bytes(4, "the binary endianness check (integer 1)")?
                    .try_into()
                    .expect("4 bytes");
                if i32::from_le_bytes(b) == 1 {
                    self.big_endian = false;
                } else if i32::from_be_bytes(b) == 1 {
                    self.big_endian = true;
                } else {
                    return Err(self.at_byte(
                        pos,
                        format!("binary endianness check: expected the integer 1, found {b:?}"),
                    ));
                }
            }
            _ => {
                return Err(self.at_line(
                    tpos,
                    format!("file type {file_type}: expected 0 (ASCII) or 1 (binary)"),
                ))
            }
        }
        self.expect_end("MeshFormat")
    }

    fn physical_names(&mut self) -> R<()> {
        let n = self.count("the number of physical names")?;
        for _ in 0..n {
            let dim = self.int("a physical dimension")?;
            let tag = self.int("a physical tag")?;
            let pos = self.c.pos;
            let rest = self.c.rest_of_line();
            let name = rest
                .strip_prefix(b"\"")
                .and_then(|r| r.strip_suffix(b"\""))
                .unwrap_or(rest);
            if rest.is_empty() {
                return Err(self.at_line(pos, "expected a quoted physical name"));
            }
            self.phys_names
                .insert((dim, tag), String::from_utf8_lossy(name).into_owned());
        }
        self.expect_end("PhysicalNames")
    }

    fn entities(&mut self) -> R<()> {
        let mut counts = [0u64; 4];
        for (d, n) in counts.iter_mut().enumerate() {
            let what = ["points", "curves", "surfaces", "volumes"][d];
            *n = if self.binary {
                self.bin_u64(&format!("the number of {what}"))?
            } else {
                self.count(&format!("the number of {what}"))?
            };
        }
        for (dim, &n) in counts.iter().enumerate() {
            for _ in 0..n {
                let (tag, phys) = if self.binary {
                    self.entity_binary(dim)?
                } else {
                    self.entity_ascii(dim)?
                };
                if dim == 2 {
                    self.surface_phys.insert(tag, phys);
                }
            }
        }
        self.expect_end("Entities")
    }

    fn entity_ascii(&mut self, dim: usize) -> R<(i64, Vec<i64>)> {
        let tag = self.int("an entity tag")?;
        let nreal = if dim == 0 { 3 } else { 6 };
        for _ in 0..nreal {
            self.real("an entity coordinate")?;
        }
        let np = self.count("the number of physical tags")?;
        let mut phys = Vec::new();
        for _ in 0..np {
            phys.push(self.int("a physical tag")?);
        }
        if dim > 0 {
            let nb = self.count("the number of bounding entities")?;
            for _ in 0..nb {
                self.int("a bounding entity tag")?;
            }
        }
        Ok((tag, phys))
    }

    fn entity_binary(&mut self, dim: usize) -> R<(i64, Vec<i64>)> {
        let tag = self.bin_i32("an entity tag")? as i64;
        let nreal = if dim == 0 { 3 } else { 6 };
        for _ in 0..nreal {
            self.bin_f64("an entity coordinate")?;
        }
        let np = self.bin_u64("the number of physical tags")?;
        self.need(np, 4, "physical tags")?;
        let mut phys = Vec::new();
        for _ in 0..np {
            phys.push(self.bin_i32("a physical tag")? as i64);
        }
        if dim > 0 {
            let nb = self.bin_u64("the number of bounding entities")?;
            self.need(nb, 4, "bounding entity tags")?;
            for _ in 0..nb {
                self.bin_i32("a bounding entity tag")?;
            }
        }
        Ok((tag, phys))
    }

    fn nodes(&mut self, section_pos: usize) -> R<()> {
        if self.nodes.is_some() {
            return Err(self.at_line(section_pos, "a second $Nodes section: expected one"));
        }
        let raw = match (self.version, self.binary) {
            (Version::V2, false) => self.nodes_v2_ascii()?,
            (Version::V2, true) => self.nodes_v2_binary()?,
            (Version::V41, false) => self.nodes_v41_ascii()?,
            (Version::V41, true) => self.nodes_v41_binary()?,
        };
        self.expect_end("Nodes")?;
        match Nodes::build(raw) {
            Ok(n) => {
                self.nodes = Some(n);
                Ok(())
            }
            Err(tag) => Err(self.at_line(
                section_pos,
                format!("$Nodes defines node tag {tag} twice: expected unique tags"),
            )),
        }
    }

    /// Capacity for `n` declared records of at least `min` bytes each,
    /// bounded by what is left of the input.
    fn cap(&self, n: u64, min: u64) -> usize {
        n.min(self.c.remaining() as u64 / min.max(1)) as usize
    }

    fn nodes_v2_ascii(&mut self) -> R<Vec<(u64, [f64; 3])>> {
        let n = self.count("the number of nodes")?;
        let mut raw = Vec::with_capacity(self.cap(n, 8));
        for _ in 0..n {
            let tag = self.count("a node tag")?;
            let x = self.real("a node coordinate")?;
            let y = self.real("a node coordinate")?;
            let z = self.real("a node coordinate")?;
            raw.push((tag, [x, y, z]));
        }
        Ok(raw)
    }

    fn nodes_v2_binary(&mut self) -> R<Vec<(u64, [f64; 3])>> {
        let n = self.count("the number of nodes")?;
        self.c.skip_line_break();
        self.need(n, 28, "nodes (int tag + 3 doubles)")?;
        let mut raw = Vec::with_capacity(n as usize);
        for _ in 0..n {
            let pos = self.c.pos;
            let tag = self.bin_i32("a node tag")?;
            if tag < 0 {
                return Err(self.at_byte(pos, format!("negative node tag {tag}")));
            }
            let x = self.bin_f64("a node coordinate")?;
            let y = self.bin_f64("a node coordinate")?;
            let z = self.bin_f64("a node coordinate")?;
            raw.push((tag as u64, [x, y, z]));
        }
        Ok(raw)
    }

    fn nodes_v41_ascii(&mut self) -> R<Vec<(u64, [f64; 3])>> {
        let start = self.c.pos;
        let blocks = self.count("the number of node blocks")?;
        let total = self.count("the number of nodes")?;
        self.count("the smallest node tag")?;
        self.count("the largest node tag")?;
        let mut raw = Vec::with_capacity(self.cap(total, 8));
        let mut tags = Vec::new();
        for _ in 0..blocks {
            let dim = self.int("the entity dimension of a node block")?;
            self.int("the entity tag of a node block")?;
            let parametric = self.int("the parametric flag of a node block")?;
            let n = self.count("the number of nodes in a block")?;
            let extra = if parametric != 0 { dim.clamp(0, 3) } else { 0 };
            tags.clear();
            for _ in 0..n {
                tags.push(self.count("a node tag")?);
            }
            for &tag in &tags {
                let x = self.real("a node coordinate")?;
                let y = self.real("a node coordinate")?;
                let z = self.real("a node coordinate")?;
                for _ in 0..extra {
                    self.real("a parametric coordinate")?;
                }
                raw.push((tag, [x, y, z]));
            }
        }
        if raw.len() as u64 != total {
            return Err(self.at_line(
                start,
                format!(
                    "$Nodes declares {total} nodes but its blocks hold {}",
                    raw.len()
                ),
            ));
        }
        Ok(raw)
    }

    fn nodes_v41_binary(&mut self) -> R<Vec<(u64, [f64; 3])>> {
        let start = self.c.pos;
        let blocks = self.bin_u64("the number of node blocks")?;
        let total = self.bin_u64("the number of nodes")?;
        self.bin_u64("the smallest node tag")?;
        self.bin_u64("the largest node tag")?;
        let mut raw = Vec::with_capacity(self.cap(total, 32));
        let mut tags = Vec::new();
        for _ in 0..blocks {
            let dim = self.bin_i32("the entity dimension of a node block")?;
            self.bin_i32("the entity tag of a node block")?;
            let parametric = self.bin_i32("the parametric flag of a node block")?;
            let n = self.bin_u64("the number of nodes in a block")?;
            let extra = if parametric != 0 { dim.clamp(0, 3) } else { 0 } as u64;
            self.need(n, 8 + 8 * (3 + extra), "nodes of a block")?;
            tags.clear();
            for _ in 0..n {
                tags.push(self.bin_u64("a node tag")?);
            }
            for &tag in &tags {
                let x = self.bin_f64("a node coordinate")?;
                let y = self.bin_f64("a node coordinate")?;
                let z = self.bin_f64("a node coordinate")?;
                for _ in 0..extra {
                    self.bin_f64("a parametric coordinate")?;
                }
                raw.push((tag, [x, y, z]));
            }
        }
        if raw.len() as u64 != total {
            return Err(self.at_byte(
                start,
                format!(
                    "$Nodes declares {total} nodes but its blocks hold {}",
                    raw.len()
                ),
            ));
        }
        Ok(raw)
    }

    fn key(&mut self, k: GroupKey) -> u32 {
        if let Some(&i) = self.key_index.get(&k) {
            return i;
        }
        let i = self.keys.len() as u32;
        self.keys.push(k);
        self.key_index.insert(k, i);
        i
    }

    /// Keep or skip one element.
    fn element(&mut self, etype: i64, kind: Kind, nodes: &[u64], key: GroupKey, at: At) -> R<()> {
        if !matches!(kind, Kind::Triangle | Kind::Quad) {
            *self.skipped.entry(kind.note()).or_default() += 1;
            return Ok(());
        }
        let table = self.nodes.as_ref().expect("checked before elements");
        let mut slots = [0u32; 4];
        for (s, &tag) in slots.iter_mut().zip(nodes) {
            match table.slot(tag) {
                Some(v) => *s = v,
                None => {
                    return Err(self.at(
                        at,
                        format!(
                            "element (type {etype}) refers to node {tag}, which $Nodes does not \
                             define"
                        ),
                    ))
                }
            }
        }
        let g = self.key(key);
        let mut collapsed = false;
        push_polygon(&slots[..nodes.len()], g, &mut self.tris, &mut collapsed);
        if collapsed {
            self.collapsed_quads += 1;
        }
        Ok(())
    }

    fn elements(&mut self, section_pos: usize) -> R<()> {
        if self.nodes.is_none() {
            return Err(self.at_line(
                section_pos,
                "$Elements before $Nodes: expected the $Nodes section first",
            ));
        }
        if self.saw_elements {
            return Err(self.at_line(section_pos, "a second $Elements section: expected one"));
        }
        self.saw_elements = true;
        match (self.version, self.binary) {
            (Version::V2, false) => self.elements_v2_ascii()?,
            (Version::V2, true) => self.elements_v2_binary()?,
            (Version::V41, false) => self.elements_v41_ascii()?,
            (Version::V41, true) => self.elements_v41_binary()?,
        }
        self.expect_end("Elements")
    }

    fn unknown_type(&mut self) {
        *self.skipped.entry("elements of unknown type").or_default() += 1;
    }

    fn elements_v2_ascii(&mut self) -> R<()> {
        let n = self.count("the number of elements")?;
        let mut ints: Vec<i64> = Vec::new();
        for _ in 0..n {
            let Some((pos, line)) = self.c.next_line() else {
                return Err(self.at_line(
                    self.c.buf.len(),
                    "unexpected end of file: expected an element line",
                ));
            };
            ints.clear();
            for w in line
                .split(|b| b.is_ascii_whitespace())
                .filter(|w| !w.is_empty())
            {
                match parse_i64(w) {
                    Some(v) => ints.push(v),
                    None => {
                        return Err(self.at_line(
                            pos,
                            format!("expected integers in an element line, found `{}`", show(w)),
                        ))
                    }
                }
            }
            if ints.len() < 3 || ints[2] < 0 || ints.len() < 3 + ints[2] as usize {
                return Err(self.at_line(
                    pos,
                    "expected `elm-number elm-type number-of-tags <tags> <nodes>`",
                ));
            }
            let etype = ints[1];
            let ntags = ints[2] as usize;
            let node_ints = &ints[3 + ntags..];
            let Some((nn, kind)) = element_info(etype) else {
                self.unknown_type();
                continue;
            };
            if node_ints.len() != nn {
                return Err(self.at_line(
                    pos,
                    format!(
                        "element of type {etype} has {} node numbers: expected {nn}",
                        node_ints.len()
                    ),
                ));
            }
            let tags = &ints[3..3 + ntags];
            let key = v2_key(tags);
            let mut nodes = [0u64; 4];
            if matches!(kind, Kind::Triangle | Kind::Quad) {
                for (d, &s) in nodes.iter_mut().zip(node_ints) {
                    *d = u64::try_from(s)
                        .map_err(|_| self.at_line(pos, format!("negative node number {s}")))?;
                }
            }
            self.element(etype, kind, &nodes[..nn.min(4)], key, At::Line(pos))?;
        }
        Ok(())
    }

    fn elements_v2_binary(&mut self) -> R<()> {
        let n = self.count("the number of elements")?;
        self.c.skip_line_break();
        let mut done = 0u64;
        let mut rec: Vec<i64> = Vec::new();
        while done < n {
            let hpos = self.c.pos;
            let etype = self.bin_i32("an element type")? as i64;
            let follow = self.bin_i32("the number of elements that follow")?;
            let ntags = self.bin_i32("the number of element tags")?;
            let Some((nn, kind)) = element_info(etype) else {
                return Err(self.at_byte(
                    hpos,
                    format!("unknown element type {etype}: its node count is not known"),
                ));
            };
            if follow <= 0 || follow as u64 > n - done || ntags < 0 {
                return Err(self.at_byte(
                    hpos,
                    format!(
                        "element header block (type {etype}, {follow} elements, {ntags} tags): \
                         expected 1..={} elements and >= 0 tags",
                        n - done
                    ),
                ));
            }
            let per = 1 + ntags as u64 + nn as u64;
            self.need(follow as u64, 4 * per, "elements")?;
            for _ in 0..follow {
                let pos = self.c.pos;
                rec.clear();
                for _ in 0..per {
                    rec.push(self.bin_i32("an element record")? as i64);
                }
                let tags = &rec[1..1 + ntags as usize];
                let key = v2_key(tags);
                let mut nodes = [0u64; 4];
                if matches!(kind, Kind::Triangle | Kind::Quad) {
                    for (d, &s) in nodes.iter_mut().zip(&rec[1 + ntags as usize..]) {
                        *d = u64::try_from(s)
                            .map_err(|_| self.at_byte(pos, format!("negative node number {s}")))?;
                    }
                }
                self.element(etype, kind, &nodes[..nn.min(4)], key, At::Byte(pos))?;
            }
            done += follow as u64;
        }
        Ok(())
    }

    fn elements_v41_ascii(&mut self) -> R<()> {
        let start = self.c.pos;
        let blocks = self.count("the number of element blocks")?;
        let total = self.count("the number of elements")?;
        self.count("the smallest element tag")?;
        self.count("the largest element tag")?;
        let mut seen = 0u64;
        let mut ints: Vec<u64> = Vec::new();
        for _ in 0..blocks {
            let dim = self.int("the entity dimension of an element block")?;
            let etag = self.int("the entity tag of an element block")?;
            let etype = self.int("the element type of an element block")?;
            let n = self.count("the number of elements in a block")?;
            let info = element_info(etype);
            for _ in 0..n {
                let Some((pos, line)) = self.c.next_line() else {
                    return Err(self.at_line(
                        self.c.buf.len(),
                        "unexpected end of file: expected an element line",
                    ));
                };
                seen += 1;
                let Some((nn, kind)) = info else {
                    self.unknown_type();
                    continue;
                };
                ints.clear();
                for w in line
                    .split(|b| b.is_ascii_whitespace())
                    .filter(|w| !w.is_empty())
                {
                    match parse_u64(w) {
                        Some(v) => ints.push(v),
                        None => {
                            return Err(self.at_line(
                                pos,
                                format!("expected element and node tags, found `{}`", show(w)),
                            ))
                        }
                    }
                }
                if ints.len() != 1 + nn {
                    return Err(self.at_line(
                        pos,
                        format!(
                            "element of type {etype} has {} node tags: expected {nn}",
                            ints.len().saturating_sub(1)
                        ),
                    ));
                }
                let key = v41_key(dim, etag);
                let nodes: Vec<u64> = ints[1..].iter().take(4).copied().collect();
                self.element(etype, kind, &nodes, key, At::Line(pos))?;
            }
        }
        if seen != total {
            return Err(self.at_line(
                start,
                format!("$Elements declares {total} elements but its blocks hold {seen}"),
            ));
        }
        Ok(())
    }

    fn elements_v41_binary(&mut self) -> R<()> {
        let start = self.c.pos;
        let blocks = self.bin_u64("the number of element blocks")?;
        let total = self.bin_u64("the number of elements")?;
        self.bin_u64("the smallest element tag")?;
        self.bin_u64("the largest element tag")?;
        let mut seen = 0u64;
        let mut rec: Vec<u64> = Vec::new();
        for _ in 0..blocks {
            let hpos = self.c.pos;
            let dim = self.bin_i32("the entity dimension of an element block")? as i64;
            let etag = self.bin_i32("the entity tag of an element block")? as i64;
            let etype = self.bin_i32("the element type of an element block")? as i64;
            let n = self.bin_u64("the number of elements in a block")?;
            let Some((nn, kind)) = element_info(etype) else {
                return Err(self.at_byte(
                    hpos,
                    format!("unknown element type {etype}: its node count is not known"),
                ));
            };
            self.need(n, 8 * (1 + nn as u64), "elements")?;
            let key = v41_key(dim, etag);
            for _ in 0..n {
                let pos = self.c.pos;
                rec.clear();
                for _ in 0..1 + nn {
                    rec.push(self.bin_u64("an element record")?);
                }
                self.element(etype, kind, &rec[1..1 + nn.min(4)], key, At::Byte(pos))?;
            }
            seen += n;
        }
        if seen != total {
            return Err(self.at_byte(
                start,
                format!("$Elements declares {total} elements but its blocks hold {seen}"),
            ));
        }
        Ok(())
    }

    /// Skip a section up to its `$End` marker.
    fn skip_section(&mut self, name: &[u8], pos: usize) -> R<()> {
        let mut marker = b"$End".to_vec();
        marker.extend_from_slice(&name[1..]);
        let hay = &self.c.buf[self.c.pos..];
        let found = hay
            .windows(marker.len())
            .position(|w| w == marker.as_slice());
        match found {
            Some(off) => {
                self.c.pos += off + marker.len();
                self.notes.push(format!(
                    "{}: skipped section {}",
                    self.path.display(),
                    show(name)
                ));
                Ok(())
            }
            None => Err(self.at_line(
                pos,
                format!(
                    "section {} has no `{}` marker before the end of the file",
                    show(name),
                    show(&marker)
                ),
            )),
        }
    }
}

fn v2_key(tags: &[i64]) -> GroupKey {
    match tags {
        [p, ..] if *p != 0 => GroupKey::Physical(*p),
        [_, e, ..] => GroupKey::Elementary(*e),
        _ => GroupKey::Unassigned,
    }
}

fn v41_key(dim: i64, tag: i64) -> GroupKey {
    if dim == 2 {
        GroupKey::Entity(tag)
    } else {
        GroupKey::Unassigned
    }
}

/// Parse gmsh MSH bytes.
pub(super) fn parse(bytes: &[u8], path: &Path, notes: &mut Vec<String>) -> Result<Mesh> {
    let mut r = Reader {
        c: Cursor::new(bytes),
        path,
        version: Version::V2,
        binary: false,
        big_endian: false,
        phys_names: HashMap::new(),
        surface_phys: HashMap::new(),
        nodes: None,
        tris: Mesh::default(),
        keys: Vec::new(),
        key_index: HashMap::new(),
        skipped: BTreeMap::new(),
        collapsed_quads: 0,
        saw_elements: false,
        notes: Vec::new(),
    };
    let Some((pos, first)) = r.c.token() else {
        return Err(GeomError::in_file(
            path,
            "empty file: expected a gmsh mesh starting with `$MeshFormat`",
        ));
    };
    if first != b"$MeshFormat" {
        if first == b"$NOD" {
            return Err(GeomError::Unsupported {
                path: path.to_path_buf(),
                msg: "gmsh MSH 1.0 ($NOD) is not supported: expected MSH 2.2 or 4.1".into(),
            });
        }
        if looks_like_fluent(bytes) {
            return Err(fluent_error(path));
        }
        return Err(r.at_line(
            pos,
            format!(
                "not a gmsh mesh: expected `$MeshFormat` at the start, found `{}`",
                show(first)
            ),
        ));
    }
    r.mesh_format()?;
    while let Some((pos, name)) = r.c.token() {
        match name {
            b"$PhysicalNames" => r.physical_names()?,
            b"$Entities" if r.version == Version::V41 => {
                if r.binary {
                    r.c.skip_line_break();
                }
                r.entities()?
            }
            b"$Nodes" => {
                if r.binary && r.version == Version::V41 {
                    r.c.skip_line_break();
                }
                r.nodes(pos)?
            }
            b"$Elements" => {
                if r.binary && r.version == Version::V41 {
                    r.c.skip_line_break();
                }
                r.elements(pos)?
            }
            n if n.starts_with(b"$") && !n.starts_with(b"$End") && n.len() > 1 => {
                r.skip_section(n, pos)?
            }
            other => {
                return Err(r.at_line(
                    pos,
                    format!(
                        "expected a section header (`$Name`), found `{}`",
                        show(other)
                    ),
                ))
            }
        }
    }
    let Some(nodes) = r.nodes.take() else {
        return Err(GeomError::in_file(path, "no $Nodes section: expected one"));
    };
    if !r.saw_elements {
        return Err(GeomError::in_file(
            path,
            "no $Elements section: expected one",
        ));
    }
    finish(r, nodes, notes)
}

/// Resolve groups, compact the used nodes and collect the notes.
fn finish(r: Reader, nodes: Nodes, notes: &mut Vec<String>) -> Result<Mesh> {
    let path = r.path;
    let mut groups = Groups::default();
    let mut multi_phys = 0usize;
    let mut resolved = Vec::with_capacity(r.keys.len());
    for k in &r.keys {
        let phys_name = |p: i64| {
            r.phys_names
                .get(&(2, p))
                .cloned()
                .unwrap_or_else(|| format!("physical {p}"))
        };
        let name = match *k {
            GroupKey::Physical(p) => phys_name(p),
            GroupKey::Elementary(e) => format!("surface {e}"),
            GroupKey::Entity(e) => match r.surface_phys.get(&e).map(|v| v.as_slice()) {
                Some([p, rest @ ..]) => {
                    if !rest.is_empty() {
                        multi_phys += 1;
                    }
                    phys_name(*p)
                }
                _ => format!("surface {e}"),
            },
            GroupKey::Unassigned => stem_name(path),
        };
        resolved.push(groups.id(&name));
    }
    let mut tris = r.tris;
    // Keep the used nodes, in node-tag order.
    let mut new_index = vec![u32::MAX; nodes.tags.len()];
    for t in &tris.triangles {
        for &s in t {
            new_index[s as usize] = 0;
        }
    }
    let mut vertices = Vec::new();
    for (s, ni) in new_index.iter_mut().enumerate() {
        if *ni == 0 {
            *ni = vertices.len() as u32;
            vertices.push(nodes.coords[s]);
        }
    }
    for t in &mut tris.triangles {
        for s in t.iter_mut() {
            *s = new_index[*s as usize];
        }
    }
    for g in &mut tris.group {
        *g = resolved[*g as usize];
    }
    let unused = nodes.tags.len() - vertices.len();
    notes.extend(r.notes);
    for (what, n) in &r.skipped {
        notes.push(format!("{}: skipped {n} {what}", path.display()));
    }
    if r.collapsed_quads > 0 {
        notes.push(format!(
            "{}: {} triangles or quadrangles had repeated nodes (degenerate parts dropped)",
            path.display(),
            r.collapsed_quads
        ));
    }
    if multi_phys > 0 {
        notes.push(format!(
            "{}: {multi_phys} surfaces belong to several physical groups; the first is used",
            path.display()
        ));
    }
    if unused > 0 {
        notes.push(format!(
            "{}: {unused} nodes not used by any triangle or quadrangle were dropped",
            path.display()
        ));
    }
    if tris.triangles.is_empty() {
        notes.push(format!(
            "{}: no triangles or quadrangles in $Elements",
            path.display()
        ));
    }
    Ok(Mesh {
        vertices,
        triangles: tris.triangles,
        group: tris.group,
        group_names: groups.names,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const V22: &str = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 7 \"wall\"\n\
$EndPhysicalNames\n$Nodes\n5\n10 0 0 0\n20 1 0 0\n30 1 1 0\n40 0 1 0\n50 9 9 9\n$EndNodes\n\
$Elements\n4\n1 1 2 7 1 10 20\n2 3 2 7 1 10 20 30 40\n3 2 2 0 5 10 30 40\n4 4 2 0 1 10 20 30 40\n\
$EndElements\n$NodeData\n1\n\"x\"\n$EndNodeData\n";

    #[test]
    fn v22_ascii_groups_quads_notes() {
        let mut notes = vec![];
        let m = parse(V22.as_bytes(), Path::new("q.msh"), &mut notes).unwrap();
        // Node 50 is unused and dropped; tags 10..40 map to 0..3.
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
        assert_eq!(
            m.group_names,
            vec!["wall".to_string(), "surface 5".to_string()]
        );
        assert_eq!(m.group, vec![0, 0, 1]);
        let all = notes.join("\n");
        assert!(
            all.contains("1 line elements") && all.contains("1 volume elements"),
            "{all}"
        );
        assert!(
            all.contains("$NodeData") && all.contains("1 nodes not used"),
            "{all}"
        );
    }

    #[test]
    fn v22_errors() {
        let bad = V22.replace("3 2 2 0 5 10 30 40", "3 2 2 0 5 10 30 41");
        let e = parse(bad.as_bytes(), Path::new("q.msh"), &mut vec![])
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("q.msh: line 20:") && e.contains("node 41"),
            "{e}"
        );
        let bad = V22.replace("5\n10 0 0 0", "6\n10 0 0 0");
        let e = parse(bad.as_bytes(), Path::new("q.msh"), &mut vec![])
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 15") && e.contains("$EndNodes"), "{e}");
        let bad = V22.replace("2.2 0 8", "3.0 0 8");
        let e = parse(bad.as_bytes(), Path::new("q.msh"), &mut vec![]).unwrap_err();
        assert!(matches!(e, GeomError::Unsupported { .. }), "{e}");
    }

    #[test]
    fn fluent_is_refused() {
        let e = parse(
            b"(0 \"Created by Fluent\")\n(2 3)\n",
            Path::new("f.msh"),
            &mut vec![],
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("Fluent") && e.contains("$MeshFormat"), "{e}");
    }
}
