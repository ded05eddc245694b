//! Mesh readers: STL (ASCII and binary), Wavefront OBJ and gmsh MSH 2.2/4.1
//! (ASCII and binary).
//!
//! Readers return the file's raw coordinates as `f64` (no unit conversion,
//! no transform) and the vertices as they are in the file: no welding (an
//! STL gives three vertices per facet), quadrangles split into two
//! triangles, one group per STL `solid`, OBJ `o`/`g` object or gmsh physical
//! surface. A file without group information gives one group named after
//! the file stem. Things a reader skips (lines, points, volume or
//! higher-order elements, degenerate polygons...) are reported as notes by
//! the `*_with_notes` functions.
//!
//! Every function returns a typed [`GeomError`] naming the file and the line
//! (text) or byte offset (binary) of the problem; none panics or loops
//! without bound on malformed input.

mod gmsh;
mod obj;
mod stl;
mod text;

use std::collections::HashMap;
use std::path::Path;

use crate::error::{GeomError, Result};
use crate::mesh::Mesh;

/// The mesh file formats slosh reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// STL, ASCII or binary (`.stl`).
    Stl,
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// gmsh MSH 2.2 or 4.1, ASCII or binary (`.msh`).
    Msh,
}

impl MeshFormat {
    /// The format named by a file extension (case-insensitive), if any.
    pub fn from_extension(path: &Path) -> Option<MeshFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Some(MeshFormat::Stl),
            "obj" => Some(MeshFormat::Obj),
            "msh" => Some(MeshFormat::Msh),
            _ => None,
        }
    }

    /// Human-readable name of the format.
    pub fn describe(self) -> &'static str {
        match self {
            MeshFormat::Stl => "an STL mesh",
            MeshFormat::Obj => "a Wavefront OBJ mesh",
            MeshFormat::Msh => "a gmsh MSH mesh",
        }
    }

    fn extension(self) -> &'static str {
        match self {
            MeshFormat::Stl => ".stl",
            MeshFormat::Obj => ".obj",
            MeshFormat::Msh => ".msh",
        }
    }
}

/// The supported formats, for error messages.
const SUPPORTED: &str = "supported formats are STL (.stl, ASCII or binary), \
Wavefront OBJ (.obj) and gmsh MSH 2.2/4.1 (.msh, ASCII or binary)";

/// What the content of a file looks like.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sniffed {
    Format(MeshFormat),
    Fluent,
}

/// Guess the format from the content alone (`None` when nothing is
/// recognised, e.g. a truncated binary STL, which has no magic bytes).
fn sniff(bytes: &[u8]) -> Option<Sniffed> {
    if stl::binary_size_matches(bytes) {
        return Some(Sniffed::Format(MeshFormat::Stl));
    }
    let mut c = text::Cursor::new(bytes);
    let (_, first) = c.token()?;
    if first.starts_with(b"$MeshFormat") || first == b"$NOD" {
        return Some(Sniffed::Format(MeshFormat::Msh));
    }
    if gmsh::looks_like_fluent(bytes) {
        return Some(Sniffed::Fluent);
    }
    if first.eq_ignore_ascii_case(b"solid") {
        return Some(Sniffed::Format(MeshFormat::Stl));
    }
    // OBJ: the first record that is not a comment has an OBJ keyword.
    let mut c = text::Cursor::new(bytes);
    for _ in 0..1000 {
        let (_, line) = c.next_line()?;
        if line.starts_with(b"#") {
            continue;
        }
        let kw = line
            .split(|b| b.is_ascii_whitespace())
            .next()
            .unwrap_or(b"");
        let obj_kw: &[&[u8]] = &[
            b"v", b"vt", b"vn", b"vp", b"f", b"o", b"g", b"s", b"mtllib", b"usemtl", b"l", b"p",
        ];
        return if obj_kw.contains(&kw) {
            Some(Sniffed::Format(MeshFormat::Obj))
        } else {
            None
        };
    }
    None
}

/// Read a mesh file, choosing the reader from the extension (`.stl`, `.obj`,
/// `.msh`, case-insensitive) and checking that the content agrees.
pub fn read_mesh(path: &Path) -> Result<Mesh> {
    read_mesh_with_notes(path).map(|(m, _)| m)
}

/// [`read_mesh`], also returning notes on what was skipped (lines, points,
/// volume and higher-order elements, degenerate polygons...).
pub fn read_mesh_with_notes(path: &Path) -> Result<(Mesh, Vec<String>)> {
    if MeshFormat::from_extension(path).is_none() {
        // Refuse without reading a possibly large file of another kind: its
        // first 4 KiB are enough to suggest the right extension.
        use std::io::Read;
        let mut head = Vec::new();
        if let Ok(f) = std::fs::File::open(path) {
            let _ = f.take(4096).read_to_end(&mut head);
        }
        return parse_mesh_with_notes(&head, path);
    }
    let bytes = read_bytes(path)?;
    parse_mesh_with_notes(&bytes, path)
}

/// [`read_mesh`] on bytes already in memory; `path` names the file in errors
/// and decides the format by its extension.
pub fn parse_mesh(bytes: &[u8], path: &Path) -> Result<Mesh> {
    parse_mesh_with_notes(bytes, path).map(|(m, _)| m)
}

/// [`parse_mesh`], also returning the reader's notes.
pub fn parse_mesh_with_notes(bytes: &[u8], path: &Path) -> Result<(Mesh, Vec<String>)> {
    let Some(format) = MeshFormat::from_extension(path) else {
        let ext = path
            .extension()
            .map(|e| format!("`.{}`", e.to_string_lossy()))
            .unwrap_or_else(|| "(none)".to_string());
        let seen = match sniff(bytes) {
            Some(Sniffed::Format(f)) => {
                format!(
                    " (the content looks like {}; name it *{})",
                    f.describe(),
                    f.extension()
                )
            }
            _ => String::new(),
        };
        return Err(GeomError::Unsupported {
            path: path.to_path_buf(),
            msg: format!("unknown mesh file extension {ext}: {SUPPORTED}{seen}"),
        });
    };
    match sniff(bytes) {
        Some(Sniffed::Format(found)) if found != format => {
            return Err(GeomError::in_file(
                path,
                format!(
                    "the file is named {} but its content is {}; rename it to *{}",
                    format.extension(),
                    found.describe(),
                    found.extension()
                ),
            ));
        }
        Some(Sniffed::Fluent) if format != MeshFormat::Msh => {
            return Err(gmsh::fluent_error(path));
        }
        _ => {}
    }
    let mut notes = Vec::new();
    let mesh = match format {
        MeshFormat::Stl => stl::parse(bytes, path, &mut notes)?,
        MeshFormat::Obj => obj::parse(bytes, path, &mut notes)?,
        MeshFormat::Msh => gmsh::parse(bytes, path, &mut notes)?,
    };
    Ok((mesh, notes))
}

/// Read an STL file (ASCII or binary, detected from the content).
pub fn read_stl(path: &Path) -> Result<Mesh> {
    parse_stl(&read_bytes(path)?, path)
}

/// Read a Wavefront OBJ file.
pub fn read_obj(path: &Path) -> Result<Mesh> {
    parse_obj(&read_bytes(path)?, path)
}

/// Read a gmsh MSH 2.2 or 4.1 file (ASCII or binary).
pub fn read_msh(path: &Path) -> Result<Mesh> {
    parse_msh(&read_bytes(path)?, path)
}

/// Parse STL bytes (ASCII or binary); `path` names the file in errors and
/// gives the group name of a binary STL (its stem).
pub fn parse_stl(bytes: &[u8], path: &Path) -> Result<Mesh> {
    parse_stl_with_notes(bytes, path).map(|(m, _)| m)
}

/// [`parse_stl`], also returning the reader's notes.
pub fn parse_stl_with_notes(bytes: &[u8], path: &Path) -> Result<(Mesh, Vec<String>)> {
    let mut notes = Vec::new();
    let mesh = stl::parse(bytes, path, &mut notes)?;
    Ok((mesh, notes))
}

/// Parse Wavefront OBJ bytes; `path` names the file in errors.
pub fn parse_obj(bytes: &[u8], path: &Path) -> Result<Mesh> {
    parse_obj_with_notes(bytes, path).map(|(m, _)| m)
}

/// [`parse_obj`], also returning the reader's notes.
pub fn parse_obj_with_notes(bytes: &[u8], path: &Path) -> Result<(Mesh, Vec<String>)> {
    let mut notes = Vec::new();
    let mesh = obj::parse(bytes, path, &mut notes)?;
    Ok((mesh, notes))
}

/// Parse gmsh MSH bytes (2.2 or 4.1, ASCII or binary); `path` names the
/// file in errors.
pub fn parse_msh(bytes: &[u8], path: &Path) -> Result<Mesh> {
    parse_msh_with_notes(bytes, path).map(|(m, _)| m)
}

/// [`parse_msh`], also returning the reader's notes.
pub fn parse_msh_with_notes(bytes: &[u8], path: &Path) -> Result<(Mesh, Vec<String>)> {
    let mut notes = Vec::new();
    let mesh = gmsh::parse(bytes, path, &mut notes)?;
    Ok((mesh, notes))
}

fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| GeomError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Name of the single group of a file without group information.
fn stem_name(path: &Path) -> String {
    match path.file_stem() {
        Some(s) if !s.is_empty() => s.to_string_lossy().into_owned(),
        _ => "mesh".to_string(),
    }
}

/// Group names in order of first use, with a name -> index map.
#[derive(Debug, Default)]
struct Groups {
    names: Vec<String>,
    index: HashMap<String, u32>,
}

impl Groups {
    /// Index of group `name`, created on first use.
    fn id(&mut self, name: &str) -> u32 {
        if let Some(&i) = self.index.get(name) {
            return i;
        }
        let i = self.names.len() as u32;
        self.names.push(name.to_string());
        self.index.insert(name.to_string(), i);
        i
    }
}

/// Split a polygon (vertex indices in order) into a triangle fan, after
/// removing cyclically repeated vertices; fan triangles that would still
/// repeat a vertex are dropped. Returns `false` when nothing was pushed and
/// sets `collapsed` when repeated vertices were removed.
fn push_polygon(poly: &[u32], group: u32, mesh: &mut Mesh, collapsed: &mut bool) -> bool {
    let mut corners: Vec<u32> = Vec::with_capacity(poly.len());
    for &v in poly {
        if corners.last() != Some(&v) {
            corners.push(v);
        }
    }
    while corners.len() > 1 && corners.first() == corners.last() {
        corners.pop();
    }
    if corners.len() < poly.len() {
        *collapsed = true;
    }
    let mut pushed = false;
    for k in 1..corners.len().saturating_sub(1) {
        let t = [corners[0], corners[k], corners[k + 1]];
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            *collapsed = true;
            continue;
        }
        mesh.triangles.push(t);
        mesh.group.push(group);
        pushed = true;
    }
    pushed
}

/// Binary STL bytes of `mesh` (facet normals from the right-hand rule,
/// coordinates rounded to f32 as the format stores them).
pub fn stl_binary_bytes(mesh: &Mesh) -> Vec<u8> {
    let mut b = Vec::with_capacity(84 + 50 * mesh.len());
    b.extend_from_slice(&[b' '; 80]);
    b.extend_from_slice(&(mesh.len() as u32).to_le_bytes());
    for t in 0..mesh.len() {
        let n = mesh.area_vector2(t);
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let inv = if len > 0.0 { 1.0 / len } else { 0.0 };
        for x in n {
            b.extend_from_slice(&((x * inv) as f32).to_le_bytes());
        }
        for c in mesh.corners(t) {
            for x in c {
                b.extend_from_slice(&(x as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

/// Write `mesh` as a binary STL file (groups are not kept: STL has none).
pub fn write_stl(path: &Path, mesh: &Mesh) -> Result<()> {
    std::fs::write(path, stl_binary_bytes(mesh)).map_err(|source| GeomError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quads_split_and_collapse() {
        let mut m = Mesh::default();
        let mut c = false;
        assert!(push_polygon(&[0, 1, 2, 3], 0, &mut m, &mut c));
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert!(!c);
        // A quad with a repeated corner is a triangle.
        assert!(push_polygon(&[4, 5, 5, 6], 1, &mut m, &mut c));
        assert_eq!(m.triangles[2], [4, 5, 6]);
        assert_eq!(m.group, vec![0, 0, 1]);
        assert!(c);
        // A-B-A-B has no area: nothing is kept.
        assert!(!push_polygon(&[7, 8, 7, 8], 1, &mut m, &mut c));
        assert!(!push_polygon(&[7, 8], 1, &mut m, &mut c));
        assert_eq!(m.triangles.len(), 3);
    }

    #[test]
    fn unknown_extension_lists_formats() {
        let e = parse_mesh(b"solid x\nendsolid x\n", Path::new("tank.ply")).unwrap_err();
        let s = e.to_string();
        assert!(
            s.contains("tank.ply") && s.contains(".stl") && s.contains(".msh"),
            "{s}"
        );
        assert!(matches!(e, GeomError::Unsupported { .. }));
    }

    #[test]
    fn content_must_match_extension() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let e = parse_mesh(obj, Path::new("box.STL"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("box.STL") && e.contains("OBJ") && e.contains(".obj"),
            "{e}"
        );
        // The right extension, any case, reads it.
        let m = parse_mesh(obj, Path::new("box.OBJ")).unwrap();
        assert_eq!(m.triangles.len(), 1);
    }
}
