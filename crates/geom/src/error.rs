//! Typed errors of the geometry layer.

use std::path::PathBuf;

/// Where in a file an error was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// 1-based line number of a text file.
    Line(usize),
    /// Byte offset into a binary file (or binary section).
    Byte(u64),
    /// The file as a whole (empty, unreadable, wrong kind).
    File,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Byte(b) => write!(f, "byte {b}"),
            Location::File => Ok(()),
        }
    }
}

/// Errors of the geometry layer. Every variant that concerns a file names
/// the file, where in it, and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum GeomError {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file's content does not match its format.
    #[error("{path}{sep}{loc}: {msg}", sep = if matches!(.loc, Location::File) { "" } else { ": " })]
    Parse {
        /// The file.
        path: PathBuf,
        /// Where in the file.
        loc: Location,
        /// What is wrong, and what was expected.
        msg: String,
    },
    /// The file is of a format slosh does not read (e.g. a Fluent .msh).
    #[error("{path}: {msg}")]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What the file is, and what to do instead.
        msg: String,
    },
    /// The mesh is unusable for the requested operation (e.g. the SDF of an
    /// open mesh without a fallback, no triangles left after cleaning).
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// An analytic shape or an option has an invalid parameter.
    #[error("invalid parameter `{name}`: {msg}")]
    InvalidParameter {
        /// The parameter, e.g. `heads.knuckle`.
        name: String,
        /// What is wrong, and what was expected.
        msg: String,
    },
}

impl GeomError {
    /// A parse error at a line of a text file.
    pub fn at_line(path: impl Into<PathBuf>, line: usize, msg: impl Into<String>) -> Self {
        GeomError::Parse {
            path: path.into(),
            loc: Location::Line(line),
            msg: msg.into(),
        }
    }
    /// A parse error at a byte offset of a binary file.
    pub fn at_byte(path: impl Into<PathBuf>, byte: u64, msg: impl Into<String>) -> Self {
        GeomError::Parse {
            path: path.into(),
            loc: Location::Byte(byte),
            msg: msg.into(),
        }
    }
    /// A parse error about the file as a whole.
    pub fn in_file(path: impl Into<PathBuf>, msg: impl Into<String>) -> Self {
        GeomError::Parse {
            path: path.into(),
            loc: Location::File,
            msg: msg.into(),
        }
    }
    /// An invalid parameter.
    pub fn param(name: impl Into<String>, msg: impl Into<String>) -> Self {
        GeomError::InvalidParameter {
            name: name.into(),
            msg: msg.into(),
        }
    }
}

/// Result alias of the geometry layer.
pub type Result<T> = std::result::Result<T, GeomError>;
