//! ParaView output: point clouds as VTK XML unstructured grids (`.vtu`, raw
//! appended binary data with `UInt64` block headers, one `VTK_VERTEX` cell
//! per point) and `.pvd` collections of time steps.
//!
//! [`read_points_vtu`] reads back what [`write_points_vtu`] writes (it is
//! not a general VTU reader); tests across the workspace use it.

use crate::fsutil::{write_atomic, AtomicWriter};
use std::io::{self, Write};
use std::path::Path;

/// VTK cell type of a single point.
pub const VTK_VERTEX: u8 = 1;

/// A per-point field of a snapshot.
#[derive(Debug, Clone, Copy)]
pub enum VtuField<'a> {
    /// One `f32` per point.
    Scalar(&'a str, &'a [f32]),
    /// Three `f32` per point.
    Vector(&'a str, &'a [[f32; 3]]),
    /// One `u32` per point (flags, groups, ids).
    Int(&'a str, &'a [u32]),
}

impl VtuField<'_> {
    /// The field's name.
    pub fn name(&self) -> &str {
        match self {
            VtuField::Scalar(n, _) | VtuField::Vector(n, _) | VtuField::Int(n, _) => n,
        }
    }

    fn len(&self) -> usize {
        match self {
            VtuField::Scalar(_, v) => v.len(),
            VtuField::Vector(_, v) => v.len(),
            VtuField::Int(_, v) => v.len(),
        }
    }

    fn vtk_type(&self) -> &'static str {
        match self {
            VtuField::Scalar(..) | VtuField::Vector(..) => "Float32",
            VtuField::Int(..) => "UInt32",
        }
    }

    fn components(&self) -> usize {
        match self {
            VtuField::Vector(..) => 3,
            _ => 1,
        }
    }

    fn bytes(&self) -> Vec<u8> {
        match self {
            VtuField::Scalar(_, v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            VtuField::Vector(_, v) => v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect(),
            VtuField::Int(_, v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        }
    }
}

/// Escape text for an XML attribute value.
pub fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

fn invalid_input(path: &Path, message: String) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("{}: {message}", path.display()),
    )
}

/// Write `points` and their `fields` as a VTU file, atomically. Every field
/// must have one entry per point and a unique, non-empty name.
pub fn write_points_vtu(path: &Path, points: &[[f32; 3]], fields: &[VtuField]) -> io::Result<()> {
    let n = points.len();
    for (i, f) in fields.iter().enumerate() {
        if f.len() != n {
            return Err(invalid_input(
                path,
                format!("field {:?} has {} values for {n} points", f.name(), f.len()),
            ));
        }
        if f.name().is_empty() || fields[..i].iter().any(|g| g.name() == f.name()) {
            return Err(invalid_input(
                path,
                format!("field name {:?} is empty or repeated", f.name()),
            ));
        }
    }
    // Blocks in file order: fields, points, connectivity, offsets, types.
    let mut sizes: Vec<u64> = fields
        .iter()
        .map(|f| (f.len() * f.components() * 4) as u64)
        .collect();
    sizes.extend([(n * 12) as u64, (n * 8) as u64, (n * 8) as u64, n as u64]);
    let mut offsets = Vec::with_capacity(sizes.len());
    let mut at = 0u64;
    for s in &sizes {
        offsets.push(at);
        at += 8 + s;
    }
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\"?>\n");
    x.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
    x.push_str("  <UnstructuredGrid>\n");
    x.push_str(&format!(
        "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n"
    ));
    x.push_str("      <PointData>\n");
    for (f, off) in fields.iter().zip(&offsets) {
        x.push_str(&format!(
            "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{off}\"/>\n",
            f.vtk_type(),
            xml_escape(f.name()),
            f.components()
        ));
    }
    x.push_str("      </PointData>\n");
    let k = fields.len();
    x.push_str("      <Points>\n");
    x.push_str(&format!(
        "        <DataArray type=\"Float32\" Name=\"Points\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{}\"/>\n",
        offsets[k]
    ));
    x.push_str("      </Points>\n");
    x.push_str("      <Cells>\n");
    x.push_str(&format!(
        "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"{}\"/>\n",
        offsets[k + 1]
    ));
    x.push_str(&format!(
        "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"{}\"/>\n",
        offsets[k + 2]
    ));
    x.push_str(&format!(
        "        <DataArray type=\"UInt8\" Name=\"types\" format=\"appended\" offset=\"{}\"/>\n",
        offsets[k + 3]
    ));
    x.push_str("      </Cells>\n");
    x.push_str("    </Piece>\n");
    x.push_str("  </UnstructuredGrid>\n");
    x.push_str("  <AppendedData encoding=\"raw\">\n   _");

    let mut w = AtomicWriter::create(path)?;
    w.write_all(x.as_bytes())?;
    let block = |w: &mut AtomicWriter, bytes: &[u8]| -> io::Result<()> {
        w.write_all(&(bytes.len() as u64).to_le_bytes())?;
        w.write_all(bytes)
    };
    for f in fields {
        block(&mut w, &f.bytes())?;
    }
    block(&mut w, &VtuField::Vector("", points).bytes())?;
    let ids: Vec<u8> = (0..n as i64).flat_map(|i| i.to_le_bytes()).collect();
    block(&mut w, &ids)?;
    let ends: Vec<u8> = (1..=n as i64).flat_map(|i| i.to_le_bytes()).collect();
    block(&mut w, &ends)?;
    block(&mut w, &vec![VTK_VERTEX; n])?;
    w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")?;
    w.commit()
}

/// Write a `.pvd` collection: one data set per `(time, file)`, with `file`
/// relative to the `.pvd`'s directory. Written atomically, so it can be
/// rewritten after every snapshot.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> io::Result<()> {
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\"?>\n");
    x.push_str("<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    x.push_str("  <Collection>\n");
    for (t, file) in entries {
        if !t.is_finite() {
            return Err(invalid_input(
                path,
                format!("time {t} of {file:?} is not finite"),
            ));
        }
        x.push_str(&format!(
            "    <DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
            xml_escape(file)
        ));
    }
    x.push_str("  </Collection>\n");
    x.push_str("</VTKFile>\n");
    write_atomic(path, x.as_bytes())
}

/// The content of a VTU file written by [`write_points_vtu`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VtuData {
    /// The points.
    pub points: Vec<[f32; 3]>,
    /// `Float32` fields with 1 component: name and values.
    pub scalars: Vec<(String, Vec<f32>)>,
    /// `Float32` fields with 3 components.
    pub vectors: Vec<(String, Vec<[f32; 3]>)>,
    /// `UInt32` fields.
    pub ints: Vec<(String, Vec<u32>)>,
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    let j = tag[i..].find('"')?;
    Some(&tag[i..i + j])
}

/// Read a VTU file as [`write_points_vtu`] writes it, checking the block
/// headers, offsets and sizes against the XML and the cells (one vertex per
/// point, in order).
pub fn read_points_vtu(path: &Path) -> io::Result<VtuData> {
    let bytes = std::fs::read(path)?;
    parse_points_vtu(&bytes).map_err(|m| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: {m}", path.display()),
        )
    })
}

/// [`read_points_vtu`] of the file's bytes; the error is the message.
fn parse_points_vtu(bytes: &[u8]) -> Result<VtuData, String> {
    let (xml, base) = split_appended(bytes)?;
    let n = point_count(xml)?;
    let mut out = VtuData::default();
    let mut expected_offset = 0u64;
    let mut cells: Vec<(String, Vec<u8>)> = Vec::new();
    for tag in xml.split("<DataArray").skip(1) {
        let block = Block::read(tag, bytes, base, n, expected_offset)?;
        expected_offset = block.end;
        out.take(block, &mut cells)?;
    }
    let tail = &bytes[base + expected_offset as usize..];
    if tail != b"\n  </AppendedData>\n</VTKFile>\n" {
        return Err(format!(
            "{} unexpected bytes after the last block",
            tail.len()
        ));
    }
    check_cells(&cells)?;
    Ok(out)
}

/// The XML header and the offset of the first byte of appended data.
fn split_appended(bytes: &[u8]) -> Result<(&str, usize), String> {
    let marker = b"<AppendedData encoding=\"raw\">";
    let head_end = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .ok_or_else(|| "no raw AppendedData".to_string())?;
    let underscore = bytes[head_end..]
        .iter()
        .position(|&b| b == b'_')
        .ok_or_else(|| "no '_' starting the appended data".to_string())?
        + head_end;
    let base = underscore + 1;
    let xml = std::str::from_utf8(&bytes[..head_end]).map_err(|_| "header is not UTF-8")?;
    if !xml.contains("header_type=\"UInt64\"") || !xml.contains("byte_order=\"LittleEndian\"") {
        return Err("expected LittleEndian with UInt64 headers".into());
    }
    Ok((xml, base))
}

/// The number of points of the piece, checked equal to its number of cells.
fn point_count(xml: &str) -> Result<usize, String> {
    let piece = xml.find("<Piece").ok_or_else(|| "no Piece".to_string())?;
    let count = |k: &str| -> Result<usize, String> {
        attr(&xml[piece..], k)
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| format!("Piece lacks {k}"))
    };
    let n = count("NumberOfPoints")?;
    if count("NumberOfCells")? != n {
        return Err("NumberOfCells differs from NumberOfPoints".into());
    }
    Ok(n)
}

/// One `DataArray` and its block of appended data.
struct Block<'a> {
    name: String,
    ty: &'a str,
    comps: usize,
    data: &'a [u8],
    /// Offset just past the block, where the next one must start.
    end: u64,
}

impl<'a> Block<'a> {
    /// The array of `DataArray` tag text `tag` (up to its `/>`), checked to
    /// start at `expected_offset` and to hold `n` tuples.
    fn read(
        tag: &'a str,
        bytes: &'a [u8],
        base: usize,
        n: usize,
        expected_offset: u64,
    ) -> Result<Block<'a>, String> {
        let tag = &tag[..tag
            .find("/>")
            .ok_or_else(|| "unterminated DataArray".to_string())?];
        let name = attr(tag, "Name").unwrap_or("").to_string();
        let ty = attr(tag, "type").ok_or_else(|| format!("{name}: no type"))?;
        let comps: usize = attr(tag, "NumberOfComponents")
            .map_or(Ok(1), |c| c.parse())
            .map_err(|_| format!("{name}: bad NumberOfComponents"))?;
        let offset: u64 = attr(tag, "offset")
            .and_then(|o| o.parse().ok())
            .ok_or_else(|| format!("{name}: no offset"))?;
        if offset != expected_offset {
            return Err(format!(
                "{name}: offset {offset}, blocks end at {expected_offset}"
            ));
        }
        let at = base + offset as usize;
        if at + 8 > bytes.len() {
            return Err(format!("{name}: block header past the end of the file"));
        }
        let size = u64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes")) as usize;
        let elem = match ty {
            "Float32" | "UInt32" => 4,
            "Int64" => 8,
            "UInt8" => 1,
            _ => return Err(format!("{name}: unexpected type {ty}")),
        };
        if size != n * comps * elem {
            return Err(format!(
                "{name}: block of {size} bytes, expected {}",
                n * comps * elem
            ));
        }
        if at + 8 + size > bytes.len() {
            return Err(format!("{name}: block runs past the end of the file"));
        }
        Ok(Block {
            name,
            ty,
            comps,
            data: &bytes[at + 8..at + 8 + size],
            end: offset + 8 + size as u64,
        })
    }
}

impl VtuData {
    /// File `block` as the points, a field, or (into `cells`) a cell array.
    fn take(&mut self, block: Block, cells: &mut Vec<(String, Vec<u8>)>) -> Result<(), String> {
        let Block {
            name,
            ty,
            comps,
            data,
            ..
        } = block;
        let f32s = || -> Vec<f32> {
            data.chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().expect("4")))
                .collect()
        };
        match (ty, comps, name.as_str()) {
            ("Float32", 3, "Points") => {
                self.points = f32s().chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
            }
            ("Float32", 3, _) => self.vectors.push((
                name,
                f32s().chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            )),
            ("Float32", 1, _) => self.scalars.push((name, f32s())),
            ("UInt32", 1, _) => self.ints.push((
                name,
                data.chunks_exact(4)
                    .map(|c| u32::from_le_bytes(c.try_into().expect("4")))
                    .collect(),
            )),
            ("Int64" | "UInt8", 1, "connectivity" | "offsets" | "types") => {
                cells.push((name, data.to_vec()))
            }
            _ => return Err(format!("{name}: unexpected {ty} with {comps} components")),
        }
        Ok(())
    }
}

/// The cell arrays say one vertex per point, in order.
fn check_cells(cells: &[(String, Vec<u8>)]) -> Result<(), String> {
    let i64s = |d: &[u8]| -> Vec<i64> {
        d.chunks_exact(8)
            .map(|c| i64::from_le_bytes(c.try_into().expect("8")))
            .collect()
    };
    for (name, data) in cells {
        let ok = match name.as_str() {
            "connectivity" => i64s(data).iter().enumerate().all(|(i, &v)| v == i as i64),
            "offsets" => i64s(data)
                .iter()
                .enumerate()
                .all(|(i, &v)| v == i as i64 + 1),
            _ => data.iter().all(|&t| t == VTK_VERTEX),
        };
        if !ok {
            return Err(format!("cells: {name} is not one vertex per point"));
        }
    }
    if cells.len() != 3 {
        return Err("cells: expected connectivity, offsets and types".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_points_and_fields() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.vtu");
        let pts: Vec<[f32; 3]> = (0..37).map(|i| [i as f32, -0.5 * i as f32, 1e-3]).collect();
        let rho: Vec<f32> = (0..37).map(|i| 1000.0 + i as f32).collect();
        let vel: Vec<[f32; 3]> = (0..37).map(|i| [0.0, i as f32, -1.0]).collect();
        let flag: Vec<u32> = (0..37).map(|i| i % 2).collect();
        write_points_vtu(
            &p,
            &pts,
            &[
                VtuField::Vector("velocity", &vel),
                VtuField::Scalar("density", &rho),
                VtuField::Int("free_surface", &flag),
            ],
        )
        .unwrap();
        let d = read_points_vtu(&p).unwrap();
        assert_eq!(d.points, pts);
        assert_eq!(d.vectors, vec![("velocity".to_string(), vel)]);
        assert_eq!(d.scalars, vec![("density".to_string(), rho)]);
        assert_eq!(d.ints, vec![("free_surface".to_string(), flag)]);
        // Header: 4 + 3 blocks, so the file length is the XML, 7 block
        // headers of 8 bytes, the data and the closing tags.
        let len = std::fs::metadata(&p).unwrap().len() as usize;
        let text = std::fs::read(&p).unwrap();
        let marker = b"encoding=\"raw\">\n   _";
        let base = text
            .windows(marker.len())
            .position(|w| w == marker)
            .unwrap()
            + marker.len();
        let data = 37 * (12 + 4 + 4 + 12 + 8 + 8 + 1);
        assert_eq!(
            len,
            base + 7 * 8 + data + b"\n  </AppendedData>\n</VTKFile>\n".len()
        );
    }

    #[test]
    fn empty_cloud_and_bad_input() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.vtu");
        write_points_vtu(&p, &[], &[]).unwrap();
        assert_eq!(read_points_vtu(&p).unwrap(), VtuData::default());
        let e = write_points_vtu(&p, &[[0.0; 3]], &[VtuField::Scalar("a", &[])]).unwrap_err();
        assert!(e.to_string().contains("0 values for 1 points"), "{e}");
        let e = write_points_vtu(
            &p,
            &[[0.0; 3]],
            &[VtuField::Scalar("a", &[1.0]), VtuField::Int("a", &[1])],
        )
        .unwrap_err();
        assert!(e.to_string().contains("repeated"), "{e}");
    }

    #[test]
    fn damaged_vtu_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.vtu");
        write_points_vtu(
            &p,
            &[[1.0, 2.0, 3.0]; 4],
            &[VtuField::Scalar("p", &[0.0; 4])],
        )
        .unwrap();
        let good = std::fs::read(&p).unwrap();
        std::fs::write(&p, &good[..good.len() - 40]).unwrap();
        assert!(read_points_vtu(&p).is_err());
        let text = String::from_utf8_lossy(&good).replace("offset=\"24\"", "offset=\"23\"");
        let mut b = good.clone();
        let at = String::from_utf8_lossy(&good)
            .find("offset=\"24\"")
            .unwrap();
        b[at..at + 11].copy_from_slice(&text.as_bytes()[at..at + 11]);
        std::fs::write(&p, &b).unwrap();
        let e = read_points_vtu(&p).unwrap_err();
        assert!(e.to_string().contains("offset 23"), "{e}");
    }

    #[test]
    fn pvd_lists_files_with_times() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("snapshots.pvd");
        write_pvd(
            &p,
            &[
                (0.0, "snap_000000.vtu".into()),
                (0.05, "snap_000001.vtu".into()),
                (1e-7, "a&b.vtu".into()),
            ],
        )
        .unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let sets: Vec<&str> = text.lines().filter(|l| l.contains("<DataSet")).collect();
        assert_eq!(sets.len(), 3);
        assert_eq!(attr(sets[1], "timestep"), Some("0.05"));
        assert_eq!(attr(sets[1], "file"), Some("snap_000001.vtu"));
        assert_eq!(
            attr(sets[2], "timestep").unwrap().parse::<f64>().unwrap(),
            1e-7
        );
        assert_eq!(attr(sets[2], "file"), Some("a&amp;b.vtu"));
        assert!(text.starts_with("<?xml") && text.trim_end().ends_with("</VTKFile>"));
        assert!(write_pvd(&p, &[(f64::NAN, "x.vtu".into())]).is_err());
    }
}
