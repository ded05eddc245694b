//! Uncompressed NPZ files: a zip archive (method "stored", CRC-32 checked, no
//! zip64) of `.npy` v1.0 arrays, as `numpy.savez` writes them, plus any other
//! members (e.g. `meta.json`). `numpy.load` reads the arrays; other members
//! come back from it as raw bytes.
//!
//! Supported dtypes: little-endian `<f4`, `<f8`, `<u4`, `<i8` and `|u1`, C
//! order, any shape (the case file uses `(n,)` and `(n, 3)`).

use crate::fsutil::AtomicWriter;
use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Errors of writing or reading an NPZ file. Each names the file and, where
/// one is at fault, the member.
#[derive(Debug, thiserror::Error)]
pub enum NpzError {
    /// The file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The NPZ file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The zip structure is broken (no end record, bad signature, a record
    /// that runs past the end of the file).
    #[error("{}: not a valid NPZ file: {message}", path.display())]
    Corrupt {
        /// The NPZ file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A member's data runs past the end of the file.
    #[error("{}: member {member}: truncated ({needed} bytes needed at offset {offset}, only {len} available)", path.display())]
    Truncated {
        /// The NPZ file.
        path: PathBuf,
        /// The member.
        member: String,
        /// Byte offset of the member's data.
        offset: u64,
        /// Bytes the member needs.
        needed: u64,
        /// Where the available data ends (the zip directory, or the end of
        /// the member for a short array).
        len: u64,
    },
    /// A member's CRC-32 does not match its data.
    #[error("{}: member {member}: CRC-32 mismatch (stored {stored:08x}, computed {computed:08x})", path.display())]
    Crc {
        /// The NPZ file.
        path: PathBuf,
        /// The member.
        member: String,
        /// CRC in the zip directory.
        stored: u32,
        /// CRC of the data found.
        computed: u32,
    },
    /// A member is compressed or otherwise not supported.
    #[error("{}: member {member}: {message}", path.display())]
    Unsupported {
        /// The NPZ file.
        path: PathBuf,
        /// The member.
        member: String,
        /// What is not supported.
        message: String,
    },
    /// A requested member is not in the file.
    #[error("{}: no member {member} (members: {})", path.display(), available.join(", "))]
    Missing {
        /// The NPZ file.
        path: PathBuf,
        /// The member asked for.
        member: String,
        /// The members present.
        available: Vec<String>,
    },
    /// A member is not a well-formed `.npy` array.
    #[error("{}: member {member}: malformed .npy: {message}", path.display())]
    Npy {
        /// The NPZ file.
        path: PathBuf,
        /// The member.
        member: String,
        /// What is wrong.
        message: String,
    },
    /// An array has another dtype than the one asked for.
    #[error("{}: member {member}: dtype {found}, expected {expected}", path.display())]
    Dtype {
        /// The NPZ file.
        path: PathBuf,
        /// The member.
        member: String,
        /// The dtype asked for.
        expected: &'static str,
        /// The dtype in the file.
        found: String,
    },
    /// An array has another shape than the one required.
    #[error("{}: member {member}: shape {found:?}, expected {expected}", path.display())]
    Shape {
        /// The NPZ file.
        path: PathBuf,
        /// The member.
        member: String,
        /// The shape required, in words (e.g. `(n, 3)`).
        expected: String,
        /// The shape in the file.
        found: Vec<usize>,
    },
    /// The data given to the writer does not fit, or the archive outgrows
    /// plain zip (4 GiB members, 65535 entries).
    #[error("{}: member {member}: {message}", path.display())]
    Invalid {
        /// The NPZ file.
        path: PathBuf,
        /// The member.
        member: String,
        /// What is wrong.
        message: String,
    },
    /// A JSON member could not be written or parsed.
    #[error("{}: member {member}: JSON: {message}", path.display())]
    Json {
        /// The NPZ file.
        path: PathBuf,
        /// The member.
        member: String,
        /// The parser's message.
        message: String,
    },
}

/// Element types of `.npy` arrays this module reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dtype {
    /// `<f4`
    F32,
    /// `<f8`
    F64,
    /// `<u4`
    U32,
    /// `<i8`
    I64,
    /// `|u1`
    U8,
}

impl Dtype {
    /// The numpy `descr` string.
    pub fn descr(self) -> &'static str {
        match self {
            Dtype::F32 => "<f4",
            Dtype::F64 => "<f8",
            Dtype::U32 => "<u4",
            Dtype::I64 => "<i8",
            Dtype::U8 => "|u1",
        }
    }

    /// Bytes per element.
    pub fn size(self) -> usize {
        match self {
            Dtype::F32 | Dtype::U32 => 4,
            Dtype::F64 | Dtype::I64 => 8,
            Dtype::U8 => 1,
        }
    }

    fn from_descr(d: &str) -> Option<Dtype> {
        Some(match d {
            "<f4" => Dtype::F32,
            "<f8" => Dtype::F64,
            "<u4" => Dtype::U32,
            "<i8" => Dtype::I64,
            "|u1" | "<u1" | "u1" => Dtype::U8,
            _ => return None,
        })
    }
}

/// Element types that can be stored in an NPZ array.
pub trait Element: Copy {
    /// The dtype.
    const DTYPE: Dtype;
    /// Append the little-endian bytes of `self`.
    fn put(self, out: &mut Vec<u8>);
    /// Read one element from exactly `DTYPE.size()` little-endian bytes.
    fn get(bytes: &[u8]) -> Self;
}

macro_rules! element {
    ($t:ty, $d:expr) => {
        impl Element for $t {
            const DTYPE: Dtype = $d;
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
            fn get(bytes: &[u8]) -> Self {
                <$t>::from_le_bytes(bytes.try_into().expect("element size"))
            }
        }
    };
}
element!(f32, Dtype::F32);
element!(f64, Dtype::F64);
element!(u32, Dtype::U32);
element!(i64, Dtype::I64);
element!(u8, Dtype::U8);

const LOCAL_SIG: u32 = 0x0403_4b50;
const CENTRAL_SIG: u32 = 0x0201_4b50;
const END_SIG: u32 = 0x0605_4b50;
/// 1980-01-01 00:00, the zip epoch (fixed so files are reproducible).
const DOS_DATE: u16 = (1 << 5) | 1;
const DOS_TIME: u16 = 0;
const NPY_MAGIC: &[u8] = b"\x93NUMPY";

/// The `.npy` v1.0 header for `dtype` and `shape`, padded to 64 bytes.
pub fn npy_header(dtype: Dtype, shape: &[usize]) -> Vec<u8> {
    let shape_txt = match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let dict = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {shape_txt}, }}",
        dtype.descr()
    );
    let unpadded = NPY_MAGIC.len() + 2 + 2 + dict.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    let header_len = dict.len() + pad + 1;
    let mut out = Vec::with_capacity(unpadded + pad);
    out.extend_from_slice(NPY_MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&(header_len as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out.extend(std::iter::repeat_n(b' ', pad));
    out.push(b'\n');
    out
}

struct CentralEntry {
    name: String,
    crc: u32,
    size: u32,
    offset: u32,
}

/// Writes an NPZ file member by member to a temporary file; [`finish`]
/// writes the zip directory and renames the file into place.
///
/// [`finish`]: NpzWriter::finish
pub struct NpzWriter {
    path: PathBuf,
    out: AtomicWriter,
    offset: u64,
    entries: Vec<CentralEntry>,
    names: HashSet<String>,
}

impl NpzWriter {
    /// Start writing `path` (replaced only when [`NpzWriter::finish`] succeeds).
    pub fn create(path: &Path) -> Result<NpzWriter, NpzError> {
        let out = AtomicWriter::create(path).map_err(|source| NpzError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(NpzWriter {
            path: path.to_path_buf(),
            out,
            offset: 0,
            entries: Vec::new(),
            names: HashSet::new(),
        })
    }

    fn invalid(&self, member: &str, message: String) -> NpzError {
        NpzError::Invalid {
            path: self.path.clone(),
            member: member.to_string(),
            message,
        }
    }

    fn io(&self, source: std::io::Error) -> NpzError {
        NpzError::Io {
            path: self.path.clone(),
            source,
        }
    }

    /// Add a raw member `name` (stored as is).
    pub fn add_bytes(&mut self, name: &str, data: &[u8]) -> Result<(), NpzError> {
        if name.is_empty() || name.len() > u16::MAX as usize {
            return Err(self.invalid(name, "member names must have 1 to 65535 bytes".into()));
        }
        if !self.names.insert(name.to_string()) {
            return Err(self.invalid(name, "member written twice".into()));
        }
        if self.entries.len() >= u16::MAX as usize {
            return Err(self.invalid(name, "more than 65534 members need zip64".into()));
        }
        let size = u32::try_from(data.len())
            .ok()
            .filter(|&s| s < u32::MAX)
            .ok_or_else(|| self.invalid(name, format!("{} bytes need zip64", data.len())))?;
        let offset = u32::try_from(self.offset)
            .ok()
            .filter(|&o| o < u32::MAX)
            .ok_or_else(|| self.invalid(name, "archive beyond 4 GiB needs zip64".into()))?;
        let crc = crc32fast::hash(data);
        let mut h = Vec::with_capacity(30 + name.len());
        h.extend_from_slice(&LOCAL_SIG.to_le_bytes());
        h.extend_from_slice(&20u16.to_le_bytes()); // version needed: 2.0
        h.extend_from_slice(&0u16.to_le_bytes()); // flags
        h.extend_from_slice(&0u16.to_le_bytes()); // method: stored
        h.extend_from_slice(&DOS_TIME.to_le_bytes());
        h.extend_from_slice(&DOS_DATE.to_le_bytes());
        h.extend_from_slice(&crc.to_le_bytes());
        h.extend_from_slice(&size.to_le_bytes());
        h.extend_from_slice(&size.to_le_bytes());
        h.extend_from_slice(&(name.len() as u16).to_le_bytes());
        h.extend_from_slice(&0u16.to_le_bytes()); // extra length
        h.extend_from_slice(name.as_bytes());
        self.out.write_all(&h).map_err(|e| self.io(e))?;
        self.out.write_all(data).map_err(|e| self.io(e))?;
        self.offset += (h.len() + data.len()) as u64;
        self.entries.push(CentralEntry {
            name: name.to_string(),
            crc,
            size,
            offset,
        });
        Ok(())
    }

    /// Add array `name` (stored as `name.npy`) of the given shape.
    pub fn add<T: Element>(
        &mut self,
        name: &str,
        shape: &[usize],
        data: &[T],
    ) -> Result<(), NpzError> {
        let count = shape
            .iter()
            .try_fold(1usize, |a, &d| a.checked_mul(d))
            .ok_or_else(|| self.invalid(name, format!("shape {shape:?} overflows")))?;
        if count != data.len() {
            return Err(self.invalid(
                name,
                format!(
                    "shape {shape:?} holds {count} elements, {} given",
                    data.len()
                ),
            ));
        }
        let mut bytes = npy_header(T::DTYPE, shape);
        bytes.reserve(data.len() * T::DTYPE.size());
        for &x in data {
            x.put(&mut bytes);
        }
        self.add_bytes(&format!("{name}.npy"), &bytes)
    }

    /// Add an `f32` array.
    pub fn add_f32(&mut self, name: &str, shape: &[usize], data: &[f32]) -> Result<(), NpzError> {
        self.add(name, shape, data)
    }

    /// Add an `f64` array.
    pub fn add_f64(&mut self, name: &str, shape: &[usize], data: &[f64]) -> Result<(), NpzError> {
        self.add(name, shape, data)
    }

    /// Add a `u32` array.
    pub fn add_u32(&mut self, name: &str, shape: &[usize], data: &[u32]) -> Result<(), NpzError> {
        self.add(name, shape, data)
    }

    /// Add an `i64` array.
    pub fn add_i64(&mut self, name: &str, shape: &[usize], data: &[i64]) -> Result<(), NpzError> {
        self.add(name, shape, data)
    }

    /// Add a `u8` array.
    pub fn add_u8(&mut self, name: &str, shape: &[usize], data: &[u8]) -> Result<(), NpzError> {
        self.add(name, shape, data)
    }

    /// Add an `(n, 3)` `f32` array.
    pub fn add_vec3_f32(&mut self, name: &str, data: &[[f32; 3]]) -> Result<(), NpzError> {
        let flat: Vec<f32> = data.iter().flatten().copied().collect();
        self.add(name, &[data.len(), 3], &flat)
    }

    /// Add JSON member `name` (stored under that exact name, e.g. `meta.json`),
    /// pretty-printed.
    pub fn add_json(&mut self, name: &str, value: &serde_json::Value) -> Result<(), NpzError> {
        let text = serde_json::to_vec_pretty(value).map_err(|e| NpzError::Json {
            path: self.path.clone(),
            member: name.to_string(),
            message: e.to_string(),
        })?;
        self.add_bytes(name, &text)
    }

    /// Write the zip directory and move the file into place.
    pub fn finish(mut self) -> Result<(), NpzError> {
        let cd_offset = u32::try_from(self.offset)
            .ok()
            .filter(|&o| o < u32::MAX)
            .ok_or_else(|| {
                self.invalid("(directory)", "archive beyond 4 GiB needs zip64".into())
            })?;
        let mut cd = Vec::new();
        for e in &self.entries {
            cd.extend_from_slice(&CENTRAL_SIG.to_le_bytes());
            cd.extend_from_slice(&20u16.to_le_bytes()); // made by: 2.0, MS-DOS
            cd.extend_from_slice(&20u16.to_le_bytes()); // needed
            cd.extend_from_slice(&0u16.to_le_bytes()); // flags
            cd.extend_from_slice(&0u16.to_le_bytes()); // stored
            cd.extend_from_slice(&DOS_TIME.to_le_bytes());
            cd.extend_from_slice(&DOS_DATE.to_le_bytes());
            cd.extend_from_slice(&e.crc.to_le_bytes());
            cd.extend_from_slice(&e.size.to_le_bytes());
            cd.extend_from_slice(&e.size.to_le_bytes());
            cd.extend_from_slice(&(e.name.len() as u16).to_le_bytes());
            cd.extend_from_slice(&0u16.to_le_bytes()); // extra
            cd.extend_from_slice(&0u16.to_le_bytes()); // comment
            cd.extend_from_slice(&0u16.to_le_bytes()); // disk
            cd.extend_from_slice(&0u16.to_le_bytes()); // internal attributes
            cd.extend_from_slice(&0u32.to_le_bytes()); // external attributes
            cd.extend_from_slice(&e.offset.to_le_bytes());
            cd.extend_from_slice(e.name.as_bytes());
        }
        let cd_size = u32::try_from(cd.len())
            .ok()
            .filter(|&s| s < u32::MAX)
            .ok_or_else(|| self.invalid("(directory)", "directory too large".into()))?;
        if u64::from(cd_offset) + u64::from(cd_size) >= u64::from(u32::MAX) {
            return Err(self.invalid("(directory)", "archive beyond 4 GiB needs zip64".into()));
        }
        let n = self.entries.len() as u16;
        cd.extend_from_slice(&END_SIG.to_le_bytes());
        cd.extend_from_slice(&0u16.to_le_bytes());
        cd.extend_from_slice(&0u16.to_le_bytes());
        cd.extend_from_slice(&n.to_le_bytes());
        cd.extend_from_slice(&n.to_le_bytes());
        cd.extend_from_slice(&cd_size.to_le_bytes());
        cd.extend_from_slice(&cd_offset.to_le_bytes());
        cd.extend_from_slice(&0u16.to_le_bytes());
        self.out.write_all(&cd).map_err(|e| self.io(e))?;
        let path = self.path.clone();
        self.out
            .commit()
            .map_err(|source| NpzError::Io { path, source })
    }
}

/// One member of an archive, from the zip directory.
#[derive(Debug, Clone)]
struct Member {
    name: String,
    crc: u32,
    method: u16,
    flags: u16,
    compressed: u64,
    size: u64,
    header_offset: u64,
}

/// A parsed `.npy` array header.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NpyInfo {
    /// The dtype's `descr` as written.
    pub descr: String,
    /// The shape.
    pub shape: Vec<usize>,
}

/// An NPZ file held in memory, with its zip directory parsed. Every read
/// checks the member's CRC-32.
pub struct NpzReader {
    path: PathBuf,
    bytes: Vec<u8>,
    members: Vec<Member>,
    /// Start of the zip directory: member data must end before it.
    data_end: u64,
}

fn u16_at(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([b[i], b[i + 1]])
}
fn u32_at(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]])
}

impl NpzReader {
    /// Read `path` and parse its zip directory.
    pub fn open(path: &Path) -> Result<NpzReader, NpzError> {
        let bytes = std::fs::read(path).map_err(|source| NpzError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        NpzReader::from_bytes(bytes, path)
    }

    /// Parse an archive already in memory; `path` labels errors.
    pub fn from_bytes(bytes: Vec<u8>, path: &Path) -> Result<NpzReader, NpzError> {
        let corrupt = |message: String| NpzError::Corrupt {
            path: path.to_path_buf(),
            message,
        };
        let len = bytes.len();
        if len < 22 {
            return Err(corrupt(format!("{len} bytes is too short for a zip file")));
        }
        let lowest = len.saturating_sub(22 + u16::MAX as usize);
        let end = (lowest..=len - 22)
            .rev()
            .find(|&i| {
                u32_at(&bytes, i) == END_SIG && i + 22 + u16_at(&bytes, i + 20) as usize == len
            })
            .ok_or_else(|| {
                corrupt("no end-of-directory record (truncated or not a zip file)".into())
            })?;
        let entries = u16_at(&bytes, end + 10) as usize;
        let cd_size = u32_at(&bytes, end + 12) as usize;
        let cd_offset = u32_at(&bytes, end + 16) as usize;
        if u16_at(&bytes, end + 4) != 0 || u16_at(&bytes, end + 6) != 0 {
            return Err(corrupt("multi-disk archives are not supported".into()));
        }
        if cd_offset == u32::MAX as usize || entries == u16::MAX as usize {
            return Err(corrupt("zip64 archives are not supported".into()));
        }
        if cd_offset + cd_size > end {
            return Err(corrupt(format!(
                "directory at {cd_offset}+{cd_size} runs past its end record at {end}"
            )));
        }
        let mut members = Vec::with_capacity(entries);
        let mut p = cd_offset;
        for k in 0..entries {
            if p + 46 > end || u32_at(&bytes, p) != CENTRAL_SIG {
                return Err(corrupt(format!(
                    "directory entry {k} at byte {p} is malformed"
                )));
            }
            let name_len = u16_at(&bytes, p + 28) as usize;
            let extra_len = u16_at(&bytes, p + 30) as usize;
            let comment_len = u16_at(&bytes, p + 32) as usize;
            let next = p + 46 + name_len + extra_len + comment_len;
            if next > end {
                return Err(corrupt(format!(
                    "directory entry {k} runs past the directory"
                )));
            }
            let name = String::from_utf8_lossy(&bytes[p + 46..p + 46 + name_len]).into_owned();
            members.push(Member {
                name,
                flags: u16_at(&bytes, p + 8),
                method: u16_at(&bytes, p + 10),
                crc: u32_at(&bytes, p + 16),
                compressed: u64::from(u32_at(&bytes, p + 20)),
                size: u64::from(u32_at(&bytes, p + 24)),
                header_offset: u64::from(u32_at(&bytes, p + 42)),
            });
            p = next;
        }
        Ok(NpzReader {
            path: path.to_path_buf(),
            bytes,
            members,
            data_end: cd_offset as u64,
        })
    }

    /// The file this reader was opened from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every member name, in file order (arrays with their `.npy` suffix).
    pub fn members(&self) -> Vec<&str> {
        self.members.iter().map(|m| m.name.as_str()).collect()
    }

    /// Names of the arrays (the `.npy` members without the suffix).
    pub fn arrays(&self) -> Vec<&str> {
        self.members
            .iter()
            .filter_map(|m| m.name.strip_suffix(".npy"))
            .collect()
    }

    /// Whether array `name` (without `.npy`) is present.
    pub fn has_array(&self, name: &str) -> bool {
        let full = format!("{name}.npy");
        self.members.iter().any(|m| m.name == full)
    }

    /// The CRC-checked bytes of member `member` (full name).
    pub fn read_bytes(&self, member: &str) -> Result<&[u8], NpzError> {
        let m = self
            .members
            .iter()
            .find(|m| m.name == member)
            .ok_or_else(|| NpzError::Missing {
                path: self.path.clone(),
                member: member.to_string(),
                available: self.members.iter().map(|m| m.name.clone()).collect(),
            })?;
        let unsupported = |message: String| NpzError::Unsupported {
            path: self.path.clone(),
            member: member.to_string(),
            message,
        };
        if m.method != 0 {
            return Err(unsupported(format!(
                "compression method {} (only stored members are supported; write with numpy.savez, not savez_compressed)",
                m.method
            )));
        }
        if m.flags & 1 != 0 {
            return Err(unsupported("encrypted".into()));
        }
        if m.compressed != m.size {
            return Err(unsupported(format!(
                "stored member with compressed size {} != size {}",
                m.compressed, m.size
            )));
        }
        let len = self.data_end;
        let h = m.header_offset;
        if h + 30 > len {
            return Err(NpzError::Truncated {
                path: self.path.clone(),
                member: member.to_string(),
                offset: h,
                needed: 30,
                len,
            });
        }
        let hu = h as usize;
        if u32_at(&self.bytes, hu) != LOCAL_SIG {
            return Err(NpzError::Corrupt {
                path: self.path.clone(),
                message: format!("member {member}: no local header at byte {h}"),
            });
        }
        let name_len = u16_at(&self.bytes, hu + 26) as u64;
        let extra_len = u16_at(&self.bytes, hu + 28) as u64;
        let start = h + 30 + name_len + extra_len;
        if start + m.size > len {
            return Err(NpzError::Truncated {
                path: self.path.clone(),
                member: member.to_string(),
                offset: start,
                needed: m.size,
                len,
            });
        }
        let data = &self.bytes[start as usize..(start + m.size) as usize];
        let computed = crc32fast::hash(data);
        if computed != m.crc {
            return Err(NpzError::Crc {
                path: self.path.clone(),
                member: member.to_string(),
                stored: m.crc,
                computed,
            });
        }
        Ok(data)
    }

    /// Check the CRC of every member.
    pub fn verify(&self) -> Result<(), NpzError> {
        for m in &self.members {
            self.read_bytes(&m.name)?;
        }
        Ok(())
    }

    fn npy_error(&self, member: &str, message: impl Into<String>) -> NpzError {
        NpzError::Npy {
            path: self.path.clone(),
            member: member.to_string(),
            message: message.into(),
        }
    }

    /// Parse the header of array `name`; returns it and the data bytes.
    fn npy(&self, name: &str) -> Result<(NpyInfo, &[u8]), NpzError> {
        let member = format!("{name}.npy");
        let b = self.read_bytes(&member)?;
        if b.len() < 10 || &b[..6] != NPY_MAGIC {
            return Err(self.npy_error(&member, "no .npy magic"));
        }
        let (header_len, start) = match b[6] {
            1 => (u16_at(b, 8) as usize, 10),
            2 | 3 if b.len() >= 12 => (u32_at(b, 8) as usize, 12),
            v => return Err(self.npy_error(&member, format!("version {v}.{} not supported", b[7]))),
        };
        if start + header_len > b.len() {
            return Err(self.npy_error(&member, "header runs past the data"));
        }
        let header = std::str::from_utf8(&b[start..start + header_len])
            .map_err(|_| self.npy_error(&member, "header is not text"))?;
        let info = parse_npy_dict(header).map_err(|m| self.npy_error(&member, m))?;
        Ok((info, &b[start + header_len..]))
    }

    /// The dtype and shape of array `name`.
    pub fn info(&self, name: &str) -> Result<NpyInfo, NpzError> {
        self.npy(name).map(|(info, _)| info)
    }

    /// Read array `name` as `T`; returns its shape and elements (C order).
    pub fn read<T: Element>(&self, name: &str) -> Result<(Vec<usize>, Vec<T>), NpzError> {
        let member = format!("{name}.npy");
        let (info, data) = self.npy(name)?;
        if Dtype::from_descr(&info.descr) != Some(T::DTYPE) {
            return Err(NpzError::Dtype {
                path: self.path.clone(),
                member,
                expected: T::DTYPE.descr(),
                found: info.descr,
            });
        }
        let count = info
            .shape
            .iter()
            .try_fold(1usize, |a, &d| a.checked_mul(d))
            .ok_or_else(|| self.npy_error(&member, "shape overflows"))?;
        let size = T::DTYPE.size();
        if count.checked_mul(size) != Some(data.len()) {
            return Err(NpzError::Truncated {
                path: self.path.clone(),
                member,
                offset: 0,
                needed: (count as u64).saturating_mul(size as u64),
                len: data.len() as u64,
            });
        }
        let values = data.chunks_exact(size).map(T::get).collect();
        Ok((info.shape, values))
    }

    /// Read an `f32` array.
    pub fn read_f32(&self, name: &str) -> Result<(Vec<usize>, Vec<f32>), NpzError> {
        self.read(name)
    }

    /// Read an `f64` array.
    pub fn read_f64(&self, name: &str) -> Result<(Vec<usize>, Vec<f64>), NpzError> {
        self.read(name)
    }

    /// Read a `u32` array.
    pub fn read_u32(&self, name: &str) -> Result<(Vec<usize>, Vec<u32>), NpzError> {
        self.read(name)
    }

    /// Read an `i64` array.
    pub fn read_i64(&self, name: &str) -> Result<(Vec<usize>, Vec<i64>), NpzError> {
        self.read(name)
    }

    /// Read a `u8` array.
    pub fn read_u8(&self, name: &str) -> Result<(Vec<usize>, Vec<u8>), NpzError> {
        self.read(name)
    }

    /// Read a one-dimensional array, requiring `len` elements when given.
    pub fn read_1d<T: Element>(&self, name: &str, len: Option<usize>) -> Result<Vec<T>, NpzError> {
        let (shape, v) = self.read::<T>(name)?;
        let ok = shape.len() == 1 && len.is_none_or(|n| shape[0] == n);
        if !ok {
            return Err(NpzError::Shape {
                path: self.path.clone(),
                member: format!("{name}.npy"),
                expected: len.map_or("(n,)".into(), |n| format!("({n},)")),
                found: shape,
            });
        }
        Ok(v)
    }

    /// Read an `(n, 3)` `f32` array, requiring `n` rows when given.
    pub fn read_vec3_f32(&self, name: &str, n: Option<usize>) -> Result<Vec<[f32; 3]>, NpzError> {
        let (shape, v) = self.read::<f32>(name)?;
        let ok = shape.len() == 2 && shape[1] == 3 && n.is_none_or(|n| shape[0] == n);
        if !ok {
            return Err(NpzError::Shape {
                path: self.path.clone(),
                member: format!("{name}.npy"),
                expected: n.map_or("(n, 3)".into(), |n| format!("({n}, 3)")),
                found: shape,
            });
        }
        Ok(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    }

    /// Parse JSON member `member` (full name, e.g. `meta.json`).
    pub fn read_json(&self, member: &str) -> Result<serde_json::Value, NpzError> {
        let b = self.read_bytes(member)?;
        serde_json::from_slice(b).map_err(|e| NpzError::Json {
            path: self.path.clone(),
            member: member.to_string(),
            message: e.to_string(),
        })
    }
}

/// Parse the Python dict literal of a `.npy` header.
fn parse_npy_dict(header: &str) -> Result<NpyInfo, String> {
    let h = header.trim();
    let inner = h
        .strip_prefix('{')
        .and_then(|s| s.strip_suffix('}'))
        .ok_or_else(|| format!("header {h:?} is not a dict"))?;
    let value_of = |key: &str| -> Result<&str, String> {
        let k1 = format!("'{key}'");
        let k2 = format!("\"{key}\"");
        let at = inner
            .find(&k1)
            .map(|i| i + k1.len())
            .or_else(|| inner.find(&k2).map(|i| i + k2.len()))
            .ok_or_else(|| format!("header lacks {key:?}"))?;
        let rest = inner[at..].trim_start();
        rest.strip_prefix(':')
            .map(str::trim_start)
            .ok_or_else(|| format!("no ':' after {key:?}"))
    };
    let d = value_of("descr")?;
    let quote = d.chars().next().filter(|c| *c == '\'' || *c == '"');
    let descr = quote
        .and_then(|q| d[1..].find(q).map(|e| d[1..1 + e].to_string()))
        .ok_or_else(|| "descr is not a string (structured dtypes are not supported)".to_string())?;
    let f = value_of("fortran_order")?;
    if f.starts_with("True") {
        return Err("Fortran-ordered arrays are not supported".into());
    }
    if !f.starts_with("False") {
        return Err("fortran_order is neither True nor False".into());
    }
    let s = value_of("shape")?;
    let close = s
        .find(')')
        .filter(|_| s.starts_with('('))
        .ok_or_else(|| "shape is not a tuple".to_string())?;
    let shape = s[1..close]
        .split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.trim_end_matches('L')
                .parse::<usize>()
                .map_err(|_| format!("shape entry {t:?} is not a size"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(NpyInfo { descr, shape })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_padded_and_parses_back() {
        for shape in [vec![0], vec![7], vec![12345, 3], vec![2, 3, 4]] {
            let h = npy_header(Dtype::F32, &shape);
            assert_eq!(h.len() % 64, 0);
            assert_eq!(*h.last().unwrap(), b'\n');
            let len = u16_at(&h, 8) as usize;
            assert_eq!(10 + len, h.len());
            let info = parse_npy_dict(std::str::from_utf8(&h[10..]).unwrap()).unwrap();
            assert_eq!(info.descr, "<f4");
            assert_eq!(info.shape, shape);
        }
        assert_eq!(
            std::str::from_utf8(&npy_header(Dtype::U32, &[5])[10..])
                .unwrap()
                .trim_end(),
            "{'descr': '<u4', 'fortran_order': False, 'shape': (5,), }"
        );
    }

    #[test]
    fn dict_parser_accepts_numpy_variants_and_refuses_others() {
        let info =
            parse_npy_dict("{\"descr\": \"<f8\", \"fortran_order\": False, \"shape\": (3L, 2L)}")
                .unwrap();
        assert_eq!(info.shape, vec![3, 2]);
        let scalar =
            parse_npy_dict("{'descr': '<i8', 'fortran_order': False, 'shape': (), }").unwrap();
        assert!(scalar.shape.is_empty());
        assert!(
            parse_npy_dict("{'descr': '<f4', 'fortran_order': True, 'shape': (3,), }")
                .unwrap_err()
                .contains("Fortran")
        );
        assert!(parse_npy_dict(
            "{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (3,), }"
        )
        .is_err());
        assert!(parse_npy_dict("{'fortran_order': False, 'shape': (3,), }").is_err());
    }
}
