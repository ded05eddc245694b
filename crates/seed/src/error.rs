//! Typed errors of seeding; every variant names the scene field at fault.

use slosh_case::SceneError;
use slosh_geom::GeomError;

/// Errors of [`crate::seed`] and [`crate::build_tank`].
#[derive(Debug, thiserror::Error)]
pub enum SeedError {
    /// The scene failed its own validation (`Scene::validate`).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A value is out of range for this tank, or options conflict.
    #[error("{field}: {message}")]
    Invalid {
        /// Dotted path of the offending scene field, e.g. `fill.level`.
        field: String,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// The geometry layer refused the tank (unreadable mesh, bad shape).
    #[error("{field}: {source}")]
    Geometry {
        /// Scene field the geometry came from, e.g. `tank.path`.
        field: String,
        /// The geometry error.
        #[source]
        source: GeomError,
    },
}

impl SeedError {
    /// An [`SeedError::Invalid`] for `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> SeedError {
        SeedError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }

    /// The scene field the error is about.
    pub fn field(&self) -> Option<&str> {
        match self {
            SeedError::Scene(SceneError::Invalid { field, .. }) => Some(field),
            SeedError::Scene(_) => None,
            SeedError::Invalid { field, .. } | SeedError::Geometry { field, .. } => Some(field),
        }
    }
}

/// Result alias of the seeder.
pub type Result<T> = std::result::Result<T, SeedError>;
