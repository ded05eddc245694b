//! `ModesError`: what went wrong, with the scene key where one applies.

use slosh_seed::SeedError;

/// An error of the modes computation.
#[derive(Debug, thiserror::Error)]
pub enum ModesError {
    /// The scene's tank or fill (the seeder's checks).
    #[error(transparent)]
    Seed(#[from] SeedError),
    /// A bad input value.
    #[error("{field}: {message}")]
    Invalid {
        /// The scene key or option.
        field: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The linear algebra failed.
    #[error("eigensolver: {0}")]
    Solver(String),
    /// Writing an output file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

impl ModesError {
    /// An invalid value of `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> ModesError {
        ModesError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Result of this crate.
pub type Result<T> = std::result::Result<T, ModesError>;
