//! `ReportError`: what could not be read or drawn, and where.

/// An error of the plots.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A run folder's file could not be read.
    #[error("{path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The run folder lacks what a plot needs.
    #[error("{path}: {message}")]
    Missing {
        /// The file.
        path: String,
        /// What it lacks.
        message: String,
    },
    /// A folder could not be made.
    #[error("{path}: {source}")]
    Io {
        /// The folder.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Drawing or writing a figure failed.
    #[error("drawing {path}: {message}")]
    Draw {
        /// The figure's file.
        path: String,
        /// The cause.
        message: String,
    },
    /// The embedded font could not be loaded.
    #[error("the embedded font (DejaVu Sans) could not be registered")]
    Font,
    /// Bad input to a plot function.
    #[error("{0}")]
    Invalid(String),
}

/// Result of this crate.
pub type Result<T> = std::result::Result<T, ReportError>;
