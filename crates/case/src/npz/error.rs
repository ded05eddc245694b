//! Errors of writing or reading an NPZ file.

use std::path::PathBuf;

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
