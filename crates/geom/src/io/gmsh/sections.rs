//! The section parsers of the MSH reader, each written once over the
//! `Data` of the file (ASCII or binary).

use super::element_types::{element_info, Kind};
use super::source::{Data, Encoding, Input, V2Records, V41Block};
use super::{v2_key, v41_key, Nodes, State, Version};
use crate::error::{GeomError, Result};
use crate::io::text::{line_of, show};

/// `$MeshFormat`: the version, and the byte order of a binary file
/// (`None` for ASCII).
pub(super) fn mesh_format(inp: &mut Input) -> Result<(Version, Option<bool>)> {
    let (vpos, v) = inp.tok("the MSH version (e.g. `4.1`)")?;
    let version = match v {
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
                path: inp.path.to_path_buf(),
                msg: format!(
                    "line {}: gmsh MSH version {ver} is not supported{hint}: expected 2.2 or \
                     4.1; re-export the mesh with `Mesh.MshFileVersion = 4.1` or 2.2",
                    line_of(inp.c.buf, vpos)
                ),
            });
        }
    };
    let tpos = inp.c.pos;
    let file_type = inp.int("the file type (0 = ASCII, 1 = binary)")?;
    let data_size = inp.int("the data size")?;
    let big_endian = match file_type {
        0 => None,
        1 => {
            if data_size != 8 {
                return Err(inp.at_line(
                    tpos,
                    format!("binary MSH with data size {data_size}: expected 8"),
                ));
            }
            inp.c.skip_line_break();
            Some(endianness(inp)?)
        }
        _ => {
            return Err(inp.at_line(
                tpos,
                format!("file type {file_type}: expected 0 (ASCII) or 1 (binary)"),
            ))
        }
    };
    inp.expect_end("MeshFormat", false)?;
    Ok((version, big_endian))
}

/// The binary endianness check (the integer 1): true for big-endian.
fn endianness(inp: &mut Input) -> Result<bool> {
    let pos = inp.c.pos;
    let b: [u8; 4] = inp
        .bytes(4, "the binary endianness check (integer 1)")?
        .try_into()
        .expect("4 bytes");
    if i32::from_le_bytes(b) == 1 {
        Ok(false)
    } else if i32::from_be_bytes(b) == 1 {
        Ok(true)
    } else {
        Err(inp.at_byte(
            pos,
            format!("binary endianness check: expected the integer 1, found {b:?}"),
        ))
    }
}

/// `$PhysicalNames` (text in binary files too).
pub(super) fn physical_names(inp: &mut Input, st: &mut State) -> Result<()> {
    let n = inp.count("the number of physical names")?;
    for _ in 0..n {
        let dim = inp.int("a physical dimension")?;
        let tag = inp.int("a physical tag")?;
        let pos = inp.c.pos;
        let rest = inp.c.rest_of_line();
        let name = rest
            .strip_prefix(b"\"")
            .and_then(|r| r.strip_suffix(b"\""))
            .unwrap_or(rest);
        if rest.is_empty() {
            return Err(inp.at_line(pos, "expected a quoted physical name"));
        }
        st.phys_names
            .insert((dim, tag), String::from_utf8_lossy(name).into_owned());
    }
    inp.expect_end("PhysicalNames", false)
}

/// Skip section `name` (its header at `pos`) up to its `$End` marker.
pub(super) fn skip_section(inp: &mut Input, st: &mut State, name: &[u8], pos: usize) -> Result<()> {
    let mut marker = b"$End".to_vec();
    marker.extend_from_slice(&name[1..]);
    let hay = &inp.c.buf[inp.c.pos..];
    let found = hay
        .windows(marker.len())
        .position(|w| w == marker.as_slice());
    match found {
        Some(off) => {
            inp.c.pos += off + marker.len();
            st.notes.push(format!(
                "{}: skipped section {}",
                inp.path.display(),
                show(name)
            ));
            Ok(())
        }
        None => Err(inp.at_line(
            pos,
            format!(
                "section {} has no `{}` marker before the end of the file",
                show(name),
                show(&marker)
            ),
        )),
    }
}

/// `$Entities` (4.1): the physical tags of each surface.
pub(super) fn entities<'a, E: Encoding<'a>>(src: &mut Data<'a, E>, st: &mut State) -> Result<()> {
    let mut counts = [0u64; 4];
    for (d, n) in counts.iter_mut().enumerate() {
        let what = ["points", "curves", "surfaces", "volumes"][d];
        *n = src.size(&format!("the number of {what}"))?;
    }
    for (dim, &n) in counts.iter().enumerate() {
        for _ in 0..n {
            let (tag, phys) = entity(src, dim)?;
            if dim == 2 {
                st.surface_phys.insert(tag, phys);
            }
        }
    }
    src.expect_end("Entities")
}

/// One entity of dimension `dim`: its tag and physical tags.
fn entity<'a, E: Encoding<'a>>(src: &mut Data<'a, E>, dim: usize) -> Result<(i64, Vec<i64>)> {
    let tag = src.int("an entity tag")?;
    let nreal = if dim == 0 { 3 } else { 6 };
    for _ in 0..nreal {
        src.real("an entity coordinate")?;
    }
    let np = src.size("the number of physical tags")?;
    src.need(np, 4, "physical tags")?;
    let mut phys = Vec::new();
    for _ in 0..np {
        phys.push(src.int("a physical tag")?);
    }
    if dim > 0 {
        let nb = src.size("the number of bounding entities")?;
        src.need(nb, 4, "bounding entity tags")?;
        for _ in 0..nb {
            src.int("a bounding entity tag")?;
        }
    }
    Ok((tag, phys))
}

/// `$Nodes` (its header at `section_pos`).
pub(super) fn nodes<'a, E: Encoding<'a>>(
    src: &mut Data<'a, E>,
    st: &mut State,
    section_pos: usize,
) -> Result<()> {
    if st.nodes.is_some() {
        return Err(src
            .inp
            .at_line(section_pos, "a second $Nodes section: expected one"));
    }
    let raw = match st.version {
        Version::V2 => nodes_v2(src)?,
        Version::V41 => nodes_v41(src)?,
    };
    src.expect_end("Nodes")?;
    match Nodes::build(raw) {
        Ok(n) => {
            st.nodes = Some(n);
            Ok(())
        }
        Err(tag) => Err(src.inp.at_line(
            section_pos,
            format!("$Nodes defines node tag {tag} twice: expected unique tags"),
        )),
    }
}

/// MSH 2 nodes: a text count, then `tag x y z` records.
fn nodes_v2<'a, E: Encoding<'a>>(src: &mut Data<'a, E>) -> Result<Vec<(u64, [f64; 3])>> {
    let n = src.inp.count("the number of nodes")?;
    src.begin_data();
    src.need(n, 28, "nodes (int tag + 3 doubles)")?;
    let mut raw = Vec::with_capacity(src.inp.cap(n, 8));
    for _ in 0..n {
        let tag = src.v2_node_tag()?;
        let x = src.real("a node coordinate")?;
        let y = src.real("a node coordinate")?;
        let z = src.real("a node coordinate")?;
        raw.push((tag, [x, y, z]));
    }
    Ok(raw)
}

/// MSH 4.1 nodes: blocks of tags, then their coordinates.
fn nodes_v41<'a, E: Encoding<'a>>(src: &mut Data<'a, E>) -> Result<Vec<(u64, [f64; 3])>> {
    let start = src.pos();
    let blocks = src.size("the number of node blocks")?;
    let total = src.size("the number of nodes")?;
    src.size("the smallest node tag")?;
    src.size("the largest node tag")?;
    let mut raw = Vec::with_capacity(src.inp.cap(total, E::MIN_NODE_BYTES));
    let mut tags = Vec::new();
    for _ in 0..blocks {
        let dim = src.int("the entity dimension of a node block")?;
        src.int("the entity tag of a node block")?;
        let parametric = src.int("the parametric flag of a node block")?;
        let n = src.size("the number of nodes in a block")?;
        let extra = if parametric != 0 { dim.clamp(0, 3) } else { 0 } as u64;
        src.need(n, 8 + 8 * (3 + extra), "nodes of a block")?;
        tags.clear();
        for _ in 0..n {
            tags.push(src.size("a node tag")?);
        }
        for &tag in &tags {
            let x = src.real("a node coordinate")?;
            let y = src.real("a node coordinate")?;
            let z = src.real("a node coordinate")?;
            for _ in 0..extra {
                src.real("a parametric coordinate")?;
            }
            raw.push((tag, [x, y, z]));
        }
    }
    if raw.len() as u64 != total {
        return Err(src.error(
            start,
            format!(
                "$Nodes declares {total} nodes but its blocks hold {}",
                raw.len()
            ),
        ));
    }
    Ok(raw)
}

/// `$Elements` (its header at `section_pos`).
pub(super) fn elements<'a, E: Encoding<'a>>(
    src: &mut Data<'a, E>,
    st: &mut State,
    section_pos: usize,
) -> Result<()> {
    if st.nodes.is_none() {
        return Err(src.inp.at_line(
            section_pos,
            "$Elements before $Nodes: expected the $Nodes section first",
        ));
    }
    if st.saw_elements {
        return Err(src
            .inp
            .at_line(section_pos, "a second $Elements section: expected one"));
    }
    st.saw_elements = true;
    match st.version {
        Version::V2 => elements_v2(src, st)?,
        Version::V41 => elements_v41(src, st)?,
    }
    src.expect_end("Elements")
}

/// MSH 2 elements: a text count, then records of type, tags and nodes.
fn elements_v2<'a, E: Encoding<'a>>(src: &mut Data<'a, E>, st: &mut State) -> Result<()> {
    let n = src.inp.count("the number of elements")?;
    src.begin_data();
    let mut recs = V2Records::default();
    for done in 0..n {
        recs.left = n - done;
        let el = src.v2_element(&mut recs)?;
        let (etype, pos) = (el.etype, el.pos);
        let Some((nn, kind)) = element_info(etype) else {
            st.unknown_type();
            continue;
        };
        let (tags, node_ints) = recs.rec.split_at(el.ntags);
        if node_ints.len() != nn {
            return Err(src.error(
                pos,
                format!(
                    "element of type {etype} has {} node numbers: expected {nn}",
                    node_ints.len()
                ),
            ));
        }
        let key = v2_key(tags);
        let mut nodes = [0u64; 4];
        if matches!(kind, Kind::Triangle | Kind::Quad) {
            for (d, &s) in nodes.iter_mut().zip(node_ints) {
                *d = u64::try_from(s)
                    .map_err(|_| src.error(pos, format!("negative node number {s}")))?;
            }
        }
        st.element(src, etype, kind, &nodes[..nn.min(4)], key, pos)?;
    }
    Ok(())
}

/// MSH 4.1 elements: blocks of one type on one entity.
fn elements_v41<'a, E: Encoding<'a>>(src: &mut Data<'a, E>, st: &mut State) -> Result<()> {
    let start = src.pos();
    let blocks = src.size("the number of element blocks")?;
    let total = src.size("the number of elements")?;
    src.size("the smallest element tag")?;
    src.size("the largest element tag")?;
    let mut seen = 0u64;
    let mut block = V41Block::default();
    for _ in 0..blocks {
        block.pos = src.pos();
        let dim = src.int("the entity dimension of an element block")?;
        let etag = src.int("the entity tag of an element block")?;
        block.etype = src.int("the element type of an element block")?;
        block.n = src.size("the number of elements in a block")?;
        block.info = element_info(block.etype);
        src.v41_block(&block)?;
        let key = v41_key(dim, etag);
        for _ in 0..block.n {
            let pos = src.v41_element(&mut block)?;
            seen += 1;
            let Some((nn, kind)) = block.info else {
                st.unknown_type();
                continue;
            };
            let nodes = &block.rec[1..1 + nn.min(4)];
            st.element(src, block.etype, kind, nodes, key, pos)?;
        }
    }
    if seen != total {
        return Err(src.error(
            start,
            format!("$Elements declares {total} elements but its blocks hold {seen}"),
        ));
    }
    Ok(())
}
