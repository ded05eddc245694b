//! Writing an NPZ file.

use super::npy::{npy_header, Element};
use super::zip::{CENTRAL_SIG, DOS_DATE, DOS_TIME, END_SIG, LOCAL_SIG};
use super::NpzError;
use crate::fsutil::AtomicWriter;
use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};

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

    /// Push the members written so far to the temporary file (the target
    /// is still untouched; a crash now leaves a partial temporary file).
    pub fn flush(&mut self) -> Result<(), NpzError> {
        self.out.flush().map_err(|e| self.io(e))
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
