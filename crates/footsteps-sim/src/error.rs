//! The one error type of the simulator: every variant names the file it came from and,
//! where it applies, the field and the offending value.

use std::path::PathBuf;
use thiserror::Error;

/// Why a map, a scenario or an appearance folder could not be loaded or used.
#[derive(Debug, Error)]
pub enum SimError {
    /// A file could not be read or written.
    #[error("{}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file is not valid TOML/YAML/PGM, has an unknown field or a field of the wrong
    /// type; the parser's message names the field, the value and the line.
    #[error("{}: {message}", file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// The parser's description, naming the field and value.
        message: String,
    },
    /// A field parsed but holds a value outside its domain (NaN, negative, empty list…).
    #[error("{}: field `{field}` has invalid value {value}: {reason}", file.display())]
    InvalidField {
        /// The file (`<memory>` for scenarios built in code).
        file: PathBuf,
        /// The field path, e.g. `leader.route[2].speed_m_s`.
        field: String,
        /// The offending value, formatted.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
}

impl SimError {
    /// Shorthand for [`SimError::InvalidField`].
    pub(crate) fn invalid(
        file: impl Into<PathBuf>,
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        Self::InvalidField {
            file: file.into(),
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`SimError::Io`].
    pub(crate) fn io(file: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            file: file.into(),
            source,
        }
    }
}

/// Checks that a number is finite, naming the field otherwise.
pub(crate) fn check_finite(
    file: &std::path::Path,
    field: &str,
    value: f64,
) -> Result<f64, SimError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SimError::invalid(file, field, value, "must be finite"))
    }
}

/// Checks that a number is finite and strictly positive.
pub(crate) fn check_positive(
    file: &std::path::Path,
    field: &str,
    value: f64,
) -> Result<f64, SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SimError::invalid(
            file,
            field,
            value,
            "must be finite and positive",
        ))
    }
}

/// Checks that a number is finite and not negative.
pub(crate) fn check_non_negative(
    file: &std::path::Path,
    field: &str,
    value: f64,
) -> Result<f64, SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(SimError::invalid(
            file,
            field,
            value,
            "must be finite and non-negative",
        ))
    }
}

/// Checks that a probability lies in [0, 1].
pub(crate) fn check_probability(
    file: &std::path::Path,
    field: &str,
    value: f64,
) -> Result<f64, SimError> {
    if (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(SimError::invalid(
            file,
            field,
            value,
            "must be a probability in [0, 1]",
        ))
    }
}
