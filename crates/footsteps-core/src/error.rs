use thiserror::Error;

/// A message that breaks its own invariants; every variant names the offending field.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MessageError {
    /// A scalar field holds a value outside its documented domain.
    #[error("{message}: field `{field}` has invalid value {value}: {reason}")]
    InvalidField {
        /// The message type, e.g. `LaserScan`.
        message: &'static str,
        /// The field name.
        field: &'static str,
        /// The offending value, formatted.
        value: String,
        /// Why the value is rejected.
        reason: &'static str,
    },
    /// Two sizes that must agree do not.
    #[error("{message}: `{field}` has size {actual}, expected {expected}")]
    SizeMismatch {
        /// The message type.
        message: &'static str,
        /// The field whose size is wrong.
        field: &'static str,
        /// The size the other fields imply.
        expected: String,
        /// The size found.
        actual: String,
    },
}

impl MessageError {
    pub(crate) fn invalid(
        message: &'static str,
        field: &'static str,
        value: impl std::fmt::Display,
        reason: &'static str,
    ) -> Self {
        Self::InvalidField {
            message,
            field,
            value: value.to_string(),
            reason,
        }
    }
}
