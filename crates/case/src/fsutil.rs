//! Atomic file writes: write to a temporary file in the target's directory,
//! flush it to disk, then rename it over the target. A reader never sees a
//! half-written file, and a crash leaves either the old file or the new one.

use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

fn temp_path(path: &Path) -> io::Result<PathBuf> {
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{}: not a file path", path.display()),
        )
    })?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp = std::ffi::OsString::from(".");
    tmp.push(name);
    tmp.push(format!(".tmp-{}-{n}", std::process::id()));
    Ok(path.with_file_name(tmp))
}

/// Whether `name` is that of a temporary file left by an atomic write
/// that never committed (the writing process was killed): `.<name>.tmp-<pid>-<n>`.
pub fn is_temp_name(name: &str) -> bool {
    name.starts_with('.')
        && name.rsplit_once(".tmp-").is_some_and(|(_, tail)| {
            tail.split_once('-').is_some_and(|(pid, n)| {
                !pid.is_empty()
                    && !n.is_empty()
                    && pid.bytes().all(|b| b.is_ascii_digit())
                    && n.bytes().all(|b| b.is_ascii_digit())
            })
        })
}

/// Remove the temporary files of uncommitted atomic writes in `dir` (not
/// recursive), left there by a process that was killed mid-write; returns
/// how many were removed. Only for a folder no other process is writing.
pub fn remove_temp_files(dir: &Path) -> io::Result<usize> {
    let mut n = 0;
    for e in std::fs::read_dir(dir).map_err(|e| with_path(dir, e))? {
        let e = e.map_err(|e| with_path(dir, e))?;
        let name = e.file_name();
        if name.to_str().is_some_and(is_temp_name) && e.path().is_file() {
            std::fs::remove_file(e.path()).map_err(|err| with_path(&e.path(), err))?;
            n += 1;
        }
    }
    Ok(n)
}

fn with_path(path: &Path, e: io::Error) -> io::Error {
    io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

/// Write `bytes` to `path` atomically (temporary file in the same directory,
/// fsync, rename). The directory must exist.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut w = AtomicWriter::create(path)?;
    w.write_all(bytes).map_err(|e| with_path(path, e))?;
    w.commit()
}

/// A buffered writer to a temporary file that replaces `path` on
/// [`commit`](AtomicWriter::commit). Dropped without a commit, it removes the
/// temporary file and leaves `path` untouched.
#[derive(Debug)]
pub struct AtomicWriter {
    target: PathBuf,
    temp: PathBuf,
    file: Option<BufWriter<File>>,
}

impl AtomicWriter {
    /// Open a temporary file beside `path`.
    pub fn create(path: &Path) -> io::Result<AtomicWriter> {
        let temp = temp_path(path)?;
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
            .map_err(|e| with_path(path, e))?;
        Ok(AtomicWriter {
            target: path.to_path_buf(),
            temp,
            file: Some(BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// The file this writer will replace.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flush, fsync and rename over the target.
    pub fn commit(mut self) -> io::Result<()> {
        let w = self.file.take().expect("file present until commit");
        let file = w
            .into_inner()
            .map_err(|e| with_path(&self.target, e.into_error()))?;
        file.sync_all().map_err(|e| with_path(&self.target, e))?;
        drop(file);
        std::fs::rename(&self.temp, &self.target).map_err(|e| with_path(&self.target, e))?;
        // Make the rename durable where directories can be synced.
        if let Some(dir) = self.target.parent() {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            if let Ok(d) = File::open(dir) {
                let _ = d.sync_all();
            }
        }
        Ok(())
    }
}

impl Write for AtomicWriter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.file
            .as_mut()
            .expect("file present until commit")
            .write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.file
            .as_mut()
            .expect("file present until commit")
            .write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file
            .as_mut()
            .expect("file present until commit")
            .flush()
    }
}

impl Drop for AtomicWriter {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// SHA-256 of a file's contents, as lowercase hex (for `CaseMeta::input_hashes`).
pub fn sha256_file(path: &Path) -> io::Result<String> {
    use sha2::Digest;
    use std::io::Read;
    let mut file = File::open(path).map_err(|e| with_path(path, e))?;
    let mut hasher = sha2::Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = file.read(&mut buf).map_err(|e| with_path(path, e))?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn replaces_content_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"first").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second");
        assert_eq!(entries(dir.path()), vec!["a.txt"]);
    }

    #[test]
    fn dropped_writer_keeps_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("b.bin");
        write_atomic(&p, b"old").unwrap();
        {
            let mut w = AtomicWriter::create(&p).unwrap();
            w.write_all(b"new, never committed").unwrap();
            assert_eq!(entries(dir.path()).len(), 2);
        }
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(entries(dir.path()), vec!["b.bin"]);
    }

    #[test]
    fn temp_files_of_a_killed_writer_are_recognised_and_removed() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.npz");
        write_atomic(&p, b"kept").unwrap();
        // What a writer killed before its commit leaves behind.
        let w = AtomicWriter::create(&p).unwrap();
        let temp = w.temp.clone();
        std::mem::forget(w);
        let name = temp.file_name().unwrap().to_str().unwrap().to_string();
        assert!(is_temp_name(&name), "{name}");
        for other in [
            "c.npz",
            ".c.npz",
            ".c.tmp-",
            ".c.tmp-12",
            ".c.tmp-12-",
            ".c.tmp-x-1",
            "c.tmp-1-2",
        ] {
            assert!(!is_temp_name(other), "{other}");
        }
        std::fs::write(dir.path().join(".hidden"), b"user file").unwrap();
        assert_eq!(remove_temp_files(dir.path()).unwrap(), 1);
        assert_eq!(entries(dir.path()), vec![".hidden", "c.npz"]);
        assert_eq!(std::fs::read(&p).unwrap(), b"kept");
    }

    #[test]
    fn sha256_of_known_text() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("abc");
        write_atomic(&p, b"abc").unwrap();
        // FIPS 180-2 test vector for "abc".
        assert_eq!(
            sha256_file(&p).unwrap(),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn missing_directory_is_an_error_naming_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("no/such/c.txt");
        let e = write_atomic(&p, b"x").unwrap_err();
        assert!(e.to_string().contains("c.txt"), "{e}");
    }
}
