//! Wavefront OBJ reader.
//!
//! Written by hand rather than with `tobj`: `tobj` stores positions as `f32`
//! (unless a crate-wide feature is switched on), reports errors without a
//! line number, turns points and lines into degenerate triangles, and its
//! index arithmetic can overflow on hostile relative indices. This reader
//! keeps `f64` coordinates, names the line of every error, fan-triangulates
//! polygons (a quad gives two triangles) and keeps each `o`/`g` object as a
//! group named by it. Positions are kept as in the file (all `v` records, in
//! order); face indices may be absolute (1-based) or relative (negative).

use std::collections::BTreeMap;
use std::path::Path;

use super::text::{line_of, parse_f64, parse_i64, show, Cursor};
use super::{push_polygon, stem_name, Groups};
use crate::error::{GeomError, Result};
use crate::mesh::Mesh;

/// Parse OBJ bytes.
pub(super) fn parse(bytes: &[u8], path: &Path, notes: &mut Vec<String>) -> Result<Mesh> {
    let mut c = Cursor::new(bytes);
    let mut r = Reader {
        path,
        bytes,
        mesh: Mesh::default(),
        groups: Groups::default(),
        current_name: None,
        current_group: None,
        max_ref: None,
        skipped: BTreeMap::new(),
        short_faces: 0,
        collapsed_faces: 0,
        poly: Vec::new(),
    };
    let mut any = false;
    while let Some((pos, line)) = c.next_line() {
        let mut words = line
            .split(|b| b.is_ascii_whitespace())
            .filter(|w| !w.is_empty());
        let Some(kw) = words.next() else { continue };
        any = true;
        if kw.starts_with(b"#") {
            continue;
        }
        match kw {
            b"v" => r.vertex(pos, words)?,
            b"f" => r.face(pos, words)?,
            b"o" | b"g" => {
                let rest: Vec<&[u8]> = words.collect();
                let name = String::from_utf8_lossy(&rest.join(&b' ')).into_owned();
                r.current_name = Some(if name.is_empty() {
                    "unnamed".to_string()
                } else {
                    name
                });
                r.current_group = None;
            }
            b"vt" | b"vn" | b"vp" | b"s" | b"mtllib" | b"usemtl" => {}
            other => {
                *r.skipped
                    .entry(String::from_utf8_lossy(other).into_owned())
                    .or_default() += 1;
            }
        }
    }
    if !any {
        return Err(GeomError::in_file(
            path,
            "empty file: expected OBJ records (`v x y z`, `f i j k`)",
        ));
    }
    r.finish(notes)
}

/// What the records of an OBJ file build up.
struct Reader<'a> {
    path: &'a Path,
    bytes: &'a [u8],
    mesh: Mesh,
    groups: Groups,
    /// Name of the current `o`/`g` object, and its group once a face uses it.
    current_name: Option<String>,
    current_group: Option<u32>,
    /// Largest absolute index seen and its line (checked at the end, as
    /// faces may refer to positions defined later in the file).
    max_ref: Option<(u64, usize)>,
    skipped: BTreeMap<String, usize>,
    short_faces: usize,
    collapsed_faces: usize,
    /// Vertex indices of the current face.
    poly: Vec<u32>,
}

impl<'a> Reader<'a> {
    /// An error at the line that starts at byte `pos`.
    fn err(&self, pos: usize, msg: String) -> GeomError {
        GeomError::at_line(self.path, line_of(self.bytes, pos), msg)
    }

    /// A `v x y z` record (the line at `pos`, after the keyword).
    fn vertex<'w>(&mut self, pos: usize, mut words: impl Iterator<Item = &'w [u8]>) -> Result<()> {
        let mut p = [0.0; 3];
        for (k, pk) in p.iter_mut().enumerate() {
            let Some(w) = words.next() else {
                return Err(self.err(
                    pos,
                    format!("vertex record with {k} coordinates: expected `v x y z`"),
                ));
            };
            match parse_f64(w) {
                Some(x) if x.is_finite() => *pk = x,
                Some(_) => {
                    return Err(self.err(
                        pos,
                        format!(
                            "non-finite vertex coordinate `{}`: expected a finite number",
                            show(w)
                        ),
                    ))
                }
                None => {
                    return Err(self.err(
                        pos,
                        format!(
                            "expected a vertex coordinate (a number), found `{}`",
                            show(w)
                        ),
                    ))
                }
            }
        }
        self.mesh.vertices.push(p);
        Ok(())
    }

    /// An `f` record (the line at `pos`, after the keyword): a polygon,
    /// fan-triangulated into the current group.
    fn face<'w>(&mut self, pos: usize, words: impl Iterator<Item = &'w [u8]>) -> Result<()> {
        self.poly.clear();
        for w in words {
            let idx = self.index(pos, w)?;
            self.poly.push(idx);
        }
        if self.poly.len() < 3 {
            self.short_faces += 1;
            return Ok(());
        }
        let g = match self.current_group {
            Some(g) => g,
            None => {
                let name = self
                    .current_name
                    .clone()
                    .unwrap_or_else(|| stem_name(self.path));
                let g = self.groups.id(&name);
                self.current_group = Some(g);
                g
            }
        };
        let mut collapsed = false;
        let pushed = push_polygon(&self.poly, g, &mut self.mesh, &mut collapsed);
        if collapsed || !pushed {
            self.collapsed_faces += 1;
        }
        Ok(())
    }

    /// The vertex (0-based) of face word `w` (`v`, `v/vt`, `v//vn` or
    /// `v/vt/vn`, absolute or relative) on the line at `pos`.
    fn index(&mut self, pos: usize, w: &[u8]) -> Result<u32> {
        let nv = self.mesh.vertices.len() as i64;
        let vpart = w.split(|&b| b == b'/').next().unwrap_or(b"");
        let Some(i) = parse_i64(vpart) else {
            return Err(self.err(
                pos,
                format!(
                    "expected a vertex index (`v`, `v/vt`, `v//vn` or `v/vt/vn`), \
                     found `{}`",
                    show(w)
                ),
            ));
        };
        if i > 0 {
            let k = (i - 1) as u64;
            if k > u32::MAX as u64 - 1 {
                return Err(self.err(pos, format!("vertex index {i} is too large")));
            }
            if self.max_ref.is_none_or(|(m, _)| k > m) {
                self.max_ref = Some((k, line_of(self.bytes, pos)));
            }
            Ok(k as u32)
        } else if i < 0 {
            // Relative: -1 is the last vertex defined so far.
            match nv.checked_add(i).filter(|&k| k >= 0) {
                Some(k) => Ok(k as u32),
                None => Err(self.err(
                    pos,
                    format!(
                        "relative vertex index {i} refers before the first vertex \
                         ({nv} defined so far)"
                    ),
                )),
            }
        } else {
            Err(self.err(
                pos,
                "vertex index 0: OBJ indices start at 1 (or are negative)".into(),
            ))
        }
    }

    /// Check the largest index against the vertex count, collect the notes
    /// and name the groups.
    fn finish(self, notes: &mut Vec<String>) -> Result<Mesh> {
        let path = self.path;
        let mut mesh = self.mesh;
        if let Some((m, line)) = self.max_ref {
            if m >= mesh.vertices.len() as u64 {
                return Err(GeomError::at_line(
                    path,
                    line,
                    format!(
                        "face refers to vertex {}, but the file defines only {} vertices",
                        m + 1,
                        mesh.vertices.len()
                    ),
                ));
            }
        }
        if self.short_faces > 0 {
            notes.push(format!(
                "{}: skipped {} faces with fewer than 3 vertices",
                path.display(),
                self.short_faces
            ));
        }
        if self.collapsed_faces > 0 {
            notes.push(format!(
                "{}: {} polygons had repeated vertices (degenerate parts dropped)",
                path.display(),
                self.collapsed_faces
            ));
        }
        for (kw, n) in self.skipped {
            let what = match kw.as_str() {
                "l" => "line".to_string(),
                "p" => "point".to_string(),
                _ => format!("`{kw}`"),
            };
            notes.push(format!("{}: skipped {n} {what} records", path.display()));
        }
        if mesh.triangles.is_empty() {
            notes.push(format!("{}: the OBJ file has no faces", path.display()));
        }
        mesh.group_names = self.groups.names;
        Ok(mesh)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_polygons_relative_indices() {
        let s = b"# box part\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\no lid\n\
v 0 0 1.25\nf -4/1 -3//2 -1/3/3\nl 1 2\n";
        let mut notes = vec![];
        let m = parse(s, Path::new("part.obj"), &mut notes).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [1, 2, 4]]);
        assert_eq!(m.group, vec![0, 0, 1]);
        assert_eq!(m.group_names, vec!["part".to_string(), "lid".to_string()]);
        assert_eq!(m.vertices[4], [0.0, 0.0, 1.25]);
        assert!(notes.iter().any(|n| n.contains("1 line")), "{notes:?}");
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse(b"v 0 0 0\nv 1 0\n", Path::new("a.obj"), &mut vec![])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("a.obj: line 2:"), "{e}");
        let e = parse(
            b"v 0 0 0\nv 1 0 0\nv 0 nan 0\n",
            Path::new("a.obj"),
            &mut vec![],
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("a.obj: line 3:") && e.contains("non-finite"),
            "{e}"
        );
        let e = parse(
            b"v 0 0 0\nf 1 2 9\nv 1 0 0\n",
            Path::new("a.obj"),
            &mut vec![],
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("a.obj: line 2:") && e.contains("vertex 9"),
            "{e}"
        );
        let e = parse(
            b"v 0 0 0\nf 1 -9223372036854775808 1\n",
            Path::new("a.obj"),
            &mut vec![],
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("a.obj: line 2:"), "{e}");
    }
}
