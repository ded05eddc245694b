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
//!
//! One reader for both encodings: `sections` parses each section once,
//! over the `Data` of `source`, whose `Encoding` is `Ascii` or `Binary`
//! (how numbers are read, how element records are framed, and whether
//! errors name a line or a byte); `element_types` lists the gmsh element
//! types.

mod element_types;
mod sections;
mod source;

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use self::element_types::Kind;
use self::source::{Ascii, Binary, Data, Encoding, Input};
use super::text::{show, Cursor};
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

/// The MSH versions read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Version {
    /// 2.0, 2.1 or 2.2.
    V2,
    /// 4.1.
    V41,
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

/// Nodes sorted by tag, with a tag -> slot lookup.
struct Nodes {
    tags: Vec<u64>,
    coords: Vec<[f64; 3]>,
    dense: Option<Vec<u32>>,
    sparse: HashMap<u64, u32>,
}

impl Nodes {
    /// Sort the nodes by tag; `Err(tag)` for a tag defined twice.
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

    /// Slot of node `tag`, if defined.
    fn slot(&self, tag: u64) -> Option<u32> {
        match &self.dense {
            Some(d) => d.get(tag as usize).copied().filter(|&s| s != u32::MAX),
            None => self.sparse.get(&tag).copied(),
        }
    }
}

/// What the sections of one file collect.
struct State {
    version: Version,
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

impl State {
    fn new(version: Version) -> State {
        State {
            version,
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
        }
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

    fn unknown_type(&mut self) {
        *self.skipped.entry("elements of unknown type").or_default() += 1;
    }

    /// Keep or skip one element (read at byte offset `pos` of `src`).
    fn element<'a, E: Encoding<'a>>(
        &mut self,
        src: &Data<'a, E>,
        etype: i64,
        kind: Kind,
        nodes: &[u64],
        key: GroupKey,
        pos: usize,
    ) -> Result<()> {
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
                    return Err(src.error(
                        pos,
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
}

/// Parse gmsh MSH bytes.
pub(super) fn parse(bytes: &[u8], path: &Path, notes: &mut Vec<String>) -> Result<Mesh> {
    let mut inp = Input {
        c: Cursor::new(bytes),
        path,
    };
    let Some((pos, first)) = inp.c.token() else {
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
        return Err(inp.at_line(
            pos,
            format!(
                "not a gmsh mesh: expected `$MeshFormat` at the start, found `{}`",
                show(first)
            ),
        ));
    }
    let (version, big_endian) = sections::mesh_format(&mut inp)?;
    let mut st = State::new(version);
    match big_endian {
        None => read_sections(
            &mut Data {
                inp,
                enc: Ascii::default(),
            },
            &mut st,
        )?,
        Some(big_endian) => read_sections(
            &mut Data {
                inp,
                enc: Binary { big_endian },
            },
            &mut st,
        )?,
    }
    let Some(nodes) = st.nodes.take() else {
        return Err(GeomError::in_file(path, "no $Nodes section: expected one"));
    };
    if !st.saw_elements {
        return Err(GeomError::in_file(
            path,
            "no $Elements section: expected one",
        ));
    }
    finish(st, nodes, path, notes)
}

/// The sections after `$MeshFormat`, up to the end of the file.
fn read_sections<'a, E: Encoding<'a>>(src: &mut Data<'a, E>, st: &mut State) -> Result<()> {
    while let Some((pos, name)) = src.inp.c.token() {
        match name {
            b"$PhysicalNames" => sections::physical_names(&mut src.inp, st)?,
            b"$Entities" if st.version == Version::V41 => {
                src.begin_data();
                sections::entities(src, st)?
            }
            b"$Nodes" => {
                if st.version == Version::V41 {
                    src.begin_data();
                }
                sections::nodes(src, st, pos)?
            }
            b"$Elements" => {
                if st.version == Version::V41 {
                    src.begin_data();
                }
                sections::elements(src, st, pos)?
            }
            n if n.starts_with(b"$") && !n.starts_with(b"$End") && n.len() > 1 => {
                sections::skip_section(&mut src.inp, st, n, pos)?
            }
            other => {
                return Err(src.inp.at_line(
                    pos,
                    format!(
                        "expected a section header (`$Name`), found `{}`",
                        show(other)
                    ),
                ))
            }
        }
    }
    Ok(())
}

/// Resolve groups, compact the used nodes and collect the notes.
fn finish(r: State, nodes: Nodes, path: &Path, notes: &mut Vec<String>) -> Result<Mesh> {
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
