//! STL reader, ASCII and binary.
//!
//! Binary STL: an 80-byte header, a little-endian `u32` triangle count at
//! byte 80, then 50 bytes per triangle (normal, three corners as `f32`, a
//! 2-byte attribute). A file is binary when its size is exactly
//! `84 + 50 n` for the count `n` at byte 80, even if its header starts with
//! `solid` (many exporters write that); otherwise a file starting with
//! `solid` is ASCII. ASCII files may hold several `solid ... endsolid`
//! blocks; each becomes a group named by its solid name.

use std::path::Path;

use super::text::{line_of, parse_f64, show, Cursor};
use super::{stem_name, Groups};
use crate::error::{GeomError, Result};
use crate::mesh::Mesh;

const HEADER: usize = 80;
const RECORD: usize = 50;

/// Triangle count declared at byte 80 of a binary STL (if the file is long
/// enough to have one).
fn declared_count(bytes: &[u8]) -> Option<u64> {
    let b = bytes.get(HEADER..HEADER + 4)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as u64)
}

/// True when the size is exactly that of a binary STL with the count at
/// byte 80.
pub(super) fn binary_size_matches(bytes: &[u8]) -> bool {
    match declared_count(bytes) {
        Some(n) => (HEADER as u64 + 4 + RECORD as u64 * n) == bytes.len() as u64,
        None => false,
    }
}

fn starts_with_solid(bytes: &[u8]) -> bool {
    let mut c = Cursor::new(bytes);
    matches!(c.token(), Some((_, t)) if t.len() >= 5 && t[..5].eq_ignore_ascii_case(b"solid"))
}

/// Parse STL bytes, ASCII or binary.
pub(super) fn parse(bytes: &[u8], path: &Path, notes: &mut Vec<String>) -> Result<Mesh> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(GeomError::in_file(
            path,
            "empty file: expected an ASCII STL (`solid ...`) or a binary STL (84-byte header)",
        ));
    }
    if binary_size_matches(bytes) {
        // A file of exactly binary size whose every byte is printable text
        // and that contains `endsolid` is an ASCII STL of unlucky length.
        let texty = bytes
            .iter()
            .all(|&b| b.is_ascii_graphic() || b.is_ascii_whitespace());
        if !(texty && starts_with_solid(bytes) && contains(bytes, b"endsolid")) {
            return parse_binary(bytes, path, notes);
        }
    }
    let head = &bytes[..bytes.len().min(4096)];
    if starts_with_solid(bytes) {
        // A NUL byte is never in an ASCII STL but nearly always in binary
        // records (zero coordinates, the attribute count): a binary file
        // whose header starts with `solid` but whose size is wrong.
        if !head.contains(&0) {
            return parse_ascii(bytes, path, notes);
        }
    } else if bytes.len() >= HEADER + 4
        && head
            .iter()
            .all(|&b| b.is_ascii_graphic() || b.is_ascii_whitespace())
    {
        return Err(GeomError::in_file(
            path,
            format!(
                "not an STL file: it is text that does not start with `solid` (an ASCII STL), \
                 and its size, {} bytes, is not 84 + 50 n for the count n at byte 80 (a binary \
                 STL)",
                bytes.len()
            ),
        ));
    }
    parse_binary(bytes, path, notes)
}

fn contains(hay: &[u8], needle: &[u8]) -> bool {
    hay.windows(needle.len()).any(|w| w == needle)
}

/// Parse a binary STL (the layout is checked first; every coordinate must
/// be finite).
pub(super) fn parse_binary(bytes: &[u8], path: &Path, notes: &mut Vec<String>) -> Result<Mesh> {
    let Some(n) = declared_count(bytes) else {
        return Err(GeomError::at_byte(
            path,
            bytes.len() as u64,
            format!(
                "truncated binary STL: the file has {} bytes, shorter than the 84-byte header \
                 (80-byte text + u32 triangle count); an ASCII STL must start with `solid`",
                bytes.len()
            ),
        ));
    };
    let len = bytes.len() as u64;
    let body_len = len - (HEADER as u64 + 4);
    let n = if n == 0 && body_len > 0 && body_len.checked_rem(RECORD as u64) == Some(0) {
        // Some exporters leave the count at 0; the size says how many.
        notes.push(format!(
            "{}: the triangle count at byte 80 is 0 but the file holds {} triangle records; \
             reading them",
            path.display(),
            body_len / RECORD as u64
        ));
        body_len / RECORD as u64
    } else {
        n
    };
    let expected = HEADER as u64 + 4 + RECORD as u64 * n;
    if len < expected {
        let complete = (len - 84) / RECORD as u64;
        return Err(GeomError::at_byte(
            path,
            len,
            format!(
                "truncated binary STL: the count at byte 80 declares {n} triangles, which need \
                 {expected} bytes (84 + 50 x {n}), but the file ends after {len} bytes \
                 ({complete} complete triangles)"
            ),
        ));
    }
    if len > expected {
        notes.push(format!(
            "{}: ignored {} bytes after the {n} triangles declared at byte 80",
            path.display(),
            len - expected
        ));
    }
    let n = n as usize;
    let body = &bytes[HEADER + 4..HEADER + 4 + RECORD * n];
    let mut vertices = Vec::with_capacity(3 * n);
    for (t, rec) in body.chunks_exact(RECORD).enumerate() {
        for k in 0..3 {
            let off = 12 + 12 * k;
            let mut p = [0.0f64; 3];
            for (j, pj) in p.iter_mut().enumerate() {
                let o = off + 4 * j;
                let v = f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]);
                if !v.is_finite() {
                    let byte = (HEADER + 4 + RECORD * t + o) as u64;
                    return Err(GeomError::at_byte(
                        path,
                        byte,
                        format!(
                            "non-finite coordinate ({v}) in corner {} of triangle {}: expected a \
                             finite f32",
                            k + 1,
                            t + 1
                        ),
                    ));
                }
                *pj = v as f64;
            }
            vertices.push(p);
        }
    }
    if n == 0 {
        notes.push(format!(
            "{}: the binary STL has no triangles",
            path.display()
        ));
    }
    let triangles = (0..n as u32)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    Ok(Mesh {
        vertices,
        triangles,
        group: vec![0; n],
        group_names: vec![stem_name(path)],
    })
}

struct Ascii<'a, 'p> {
    c: Cursor<'a>,
    path: &'p Path,
}

impl<'a> Ascii<'a, '_> {
    fn err_at(&self, pos: usize, msg: String) -> GeomError {
        GeomError::at_line(self.path, line_of(self.c.buf, pos), msg)
    }

    /// The next token, or an end-of-file error saying what was expected.
    fn next(&mut self, expected: &str) -> Result<(usize, &'a [u8])> {
        match self.c.token() {
            Some(t) => Ok(t),
            None => Err(self.err_at(
                self.c.buf.len(),
                format!("unexpected end of file: expected {expected}"),
            )),
        }
    }

    fn keyword(&mut self, kw: &str) -> Result<()> {
        let (pos, tok) = self.next(&format!("`{kw}`"))?;
        if tok.eq_ignore_ascii_case(kw.as_bytes()) {
            Ok(())
        } else {
            Err(self.err_at(pos, format!("expected `{kw}`, found `{}`", show(tok))))
        }
    }

    fn number(&mut self, what: &str, finite: bool) -> Result<f64> {
        let (pos, tok) = self.next(what)?;
        match parse_f64(tok) {
            Some(v) if v.is_finite() || !finite => Ok(v),
            Some(_) => Err(self.err_at(
                pos,
                format!(
                    "non-finite {what} `{}`: expected a finite number",
                    show(tok)
                ),
            )),
            None => Err(self.err_at(
                pos,
                format!("expected {what} (a number), found `{}`", show(tok)),
            )),
        }
    }
}

/// Parse an ASCII STL with one or more `solid` blocks.
pub(super) fn parse_ascii(bytes: &[u8], path: &Path, notes: &mut Vec<String>) -> Result<Mesh> {
    let mut p = Ascii {
        c: Cursor::new(bytes),
        path,
    };
    let mut mesh = Mesh::default();
    let mut groups = Groups::default();
    let mut solids = 0usize;
    while let Some((pos, tok)) = p.c.token() {
        if !tok.eq_ignore_ascii_case(b"solid") {
            return Err(p.err_at(
                pos,
                format!("expected `solid` (start of a solid), found `{}`", show(tok)),
            ));
        }
        solids += 1;
        let name = String::from_utf8_lossy(p.c.rest_of_line()).into_owned();
        let name = if name.is_empty() {
            if solids == 1 {
                stem_name(path)
            } else {
                format!("solid {solids}")
            }
        } else {
            name
        };
        let g = groups.id(&name);
        loop {
            let (pos, tok) = p.next("`facet` or `endsolid`")?;
            if tok.eq_ignore_ascii_case(b"endsolid") {
                p.c.rest_of_line();
                break;
            }
            if !tok.eq_ignore_ascii_case(b"facet") {
                return Err(p.err_at(
                    pos,
                    format!("expected `facet` or `endsolid`, found `{}`", show(tok)),
                ));
            }
            p.keyword("normal")?;
            for _ in 0..3 {
                // Normals are recomputed from the corners; a `nan` normal
                // of a degenerate facet is not an error.
                p.number("normal component", false)?;
            }
            p.keyword("outer")?;
            p.keyword("loop")?;
            let base = mesh.vertices.len() as u32;
            for _ in 0..3 {
                p.keyword("vertex")?;
                let x = p.number("vertex coordinate", true)?;
                let y = p.number("vertex coordinate", true)?;
                let z = p.number("vertex coordinate", true)?;
                mesh.vertices.push([x, y, z]);
            }
            p.keyword("endloop")?;
            p.keyword("endfacet")?;
            mesh.triangles.push([base, base + 1, base + 2]);
            mesh.group.push(g);
        }
    }
    if solids == 0 {
        return Err(GeomError::in_file(path, "empty file: expected `solid`"));
    }
    if mesh.triangles.is_empty() {
        notes.push(format!("{}: the ASCII STL has no facets", path.display()));
    }
    mesh.group_names = groups.names;
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn facet(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> Vec<u8> {
        let mut v = vec![0u8; 12];
        for p in [a, b, c] {
            for x in p {
                v.extend_from_slice(&x.to_le_bytes());
            }
        }
        v.extend_from_slice(&[0, 0]);
        v
    }

    fn binary(header: &[u8], facets: &[Vec<u8>]) -> Vec<u8> {
        let mut b = vec![b' '; 80];
        b[..header.len()].copy_from_slice(header);
        b.extend_from_slice(&(facets.len() as u32).to_le_bytes());
        for f in facets {
            b.extend_from_slice(f);
        }
        b
    }

    #[test]
    fn binary_with_solid_header_is_binary() {
        let f = facet([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.5]);
        let b = binary(b"solid exported by a CAD tool", &[f.clone(), f]);
        let mut notes = vec![];
        let m = parse(&b, Path::new("cad.stl"), &mut notes).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(m.vertices[2], [0.0, 1.0, 0.5]);
        assert_eq!(m.group_names, vec!["cad".to_string()]);
    }

    #[test]
    fn binary_truncated_and_nan() {
        let f = facet([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let b = binary(b"x", &[f.clone(), f.clone()]);
        let e = parse(&b[..150], Path::new("t.stl"), &mut vec![])
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.stl: byte 150") && e.contains("184"), "{e}");
        let g = facet([0.0, 0.0, 0.0], [1.0, f32::NAN, 0.0], [0.0, 1.0, 0.0]);
        let b = binary(b"x", &[f.clone(), g]);
        let e = parse(&b, Path::new("t.stl"), &mut vec![])
            .unwrap_err()
            .to_string();
        // Triangle 2 starts at 84 + 50; its corner 2 y is at +12+12+4.
        assert!(e.contains(&format!("byte {}", 84 + 50 + 28)), "{e}");
        // A zero count with whole records after the header: read them.
        let mut b = binary(b"x", &[f.clone(), f]);
        b[80..84].copy_from_slice(&[0; 4]);
        let mut notes = vec![];
        let m = parse(&b, Path::new("t.stl"), &mut notes).unwrap();
        assert_eq!((m.len(), notes.len()), (2, 1), "{notes:?}");
    }

    #[test]
    fn truncated_binary_with_solid_header_and_stray_text() {
        let f = facet([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let b = binary(b"solid from a CAD tool", &[f.clone(), f]);
        let e = parse(&b[..170], Path::new("cad.stl"), &mut vec![])
            .unwrap_err()
            .to_string();
        assert!(e.contains("byte 170") && e.contains("184"), "{e}");
        let text =
            "this is a text file, long enough to have a header, but it is not a mesh at all. \
                    none of it is STL.";
        let e = parse(text.as_bytes(), Path::new("notes.stl"), &mut vec![])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("notes.stl: not an STL file"), "{e}");
    }

    #[test]
    fn ascii_solids_and_errors() {
        let s = b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
vertex 0 1 0\nendloop\nendfacet\nendsolid a\nsolid b\n facet normal nan nan nan\n outer loop\n\
vertex 0 0 1\nvertex 1 0 1\nvertex 0 1 1.5e0\nendloop\nendfacet\nendsolid b\n";
        let m = parse(s, Path::new("two.stl"), &mut vec![]).unwrap();
        assert_eq!(m.group_names, vec!["a".to_string(), "b".to_string()]);
        assert_eq!(m.group, vec![0, 1]);
        assert_eq!(m.vertices[5], [0.0, 1.0, 1.5]);
        let bad = String::from_utf8_lossy(s).replace("vertex 1 0 1", "vertex 1 inf 1");
        let e = parse(bad.as_bytes(), Path::new("two.stl"), &mut vec![])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("two.stl: line 14:"), "{e}");
        let e = parse(&s[..60], Path::new("two.stl"), &mut vec![])
            .unwrap_err()
            .to_string();
        assert!(e.contains("end of file"), "{e}");
    }
}
