//! Errors of reading, checking or writing a scene or a motion table.

use std::path::{Path, PathBuf};

/// Errors of reading, checking or writing a scene or a motion table.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// A file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The TOML text is malformed, or does not fit the schema.
    #[error("{origin}:{line}:{column}: {message}")]
    Syntax {
        /// The file name (or other label) the text came from.
        origin: String,
        /// Line, from 1.
        line: usize,
        /// Column (in characters), from 1.
        column: usize,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// A value is out of range or options conflict.
    #[error("{field}: {message}")]
    Invalid {
        /// Dotted path of the offending field, e.g. `resolution.dr`.
        field: String,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// A motion table is malformed.
    #[error("{}:{line}: {message}", path.display())]
    Table {
        /// The CSV file.
        path: PathBuf,
        /// Line, from 1 (0 when the file as a whole is at fault).
        line: usize,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// The scene could not be written as TOML.
    #[error("cannot write the scene as TOML: {0}")]
    Serialize(String),
}

/// The text of `path`, or a [`SceneError::Io`] naming it.
pub(super) fn read_text(path: &Path) -> Result<String, SceneError> {
    std::fs::read_to_string(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })
}
