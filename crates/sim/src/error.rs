//! Errors of the simulator: a scenario field out of range, or a bad scenario file.

use lqri_core::ConfigError;
use thiserror::Error;

/// A scenario that cannot be simulated.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A field out of its allowed range (the core's one range error, so every command prints
    /// ranges and values alike).
    #[error("{0}")]
    Range(ConfigError),
    /// A field missing or contradictory.
    #[error("{field}: expected {expected}")]
    Field {
        /// Dotted path of the field.
        field: String,
        /// What was expected.
        expected: String,
    },
    /// The controller's configuration is invalid. (Not a `source`: the message already holds
    /// it, and a chain would print it twice.)
    #[error("controller.{0}")]
    Controller(ConfigError),
    /// A name that is not a preset.
    #[error("unknown {kind} `{name}`: known are {known}")]
    UnknownPreset {
        /// "terrain" or "vehicle".
        kind: &'static str,
        /// The name given.
        name: String,
        /// The presets there are.
        known: String,
    },
}

impl From<ConfigError> for SimError {
    fn from(e: ConfigError) -> Self {
        SimError::Controller(e)
    }
}

impl SimError {
    /// A value outside its range.
    pub fn range(field: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        SimError::Range(ConfigError::new(field, value, allowed))
    }

    /// A field missing or contradictory.
    pub fn field(field: impl Into<String>, expected: impl Into<String>) -> Self {
        SimError::Field { field: field.into(), expected: expected.into() }
    }
}
