use thiserror::Error;

/// A failure encoding, decoding or converting a ROS 2 message. Every variant names the
/// message type (`pkg/msg/Type`) at fault.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Ros2Error {
    /// The payload is shorter than the 4-byte encapsulation header or the header is not
    /// plain CDR (00 00 big-endian or 00 01 little-endian).
    #[error(
        "{type_name}: bad CDR encapsulation header {found:02x?} (expected 00 01 00 00 or 00 00 00 00)"
    )]
    Encapsulation {
        /// The message type being decoded.
        type_name: &'static str,
        /// The first bytes found (up to 4).
        found: Vec<u8>,
    },
    /// The CDR body does not decode as the type.
    #[error("{type_name}: CDR decoding failed: {reason}")]
    Decode {
        /// The message type.
        type_name: &'static str,
        /// The decoder's message.
        reason: String,
    },
    /// More bytes follow the message than CDR's final alignment padding (at most 3)
    /// explains: the payload is some other type.
    #[error(
        "{type_name}: {left} bytes left after decoding {len}-byte payload: wrong message type?"
    )]
    TrailingBytes {
        /// The message type.
        type_name: &'static str,
        /// Unread bytes.
        left: usize,
        /// The payload length.
        len: usize,
    },
    /// Serialisation failed (only for values CDR cannot express).
    #[error("{type_name}: CDR encoding failed: {reason}")]
    Encode {
        /// The message type.
        type_name: &'static str,
        /// The encoder's message.
        reason: String,
    },
    /// A decoded message cannot become a footsteps value: a field is out of range or
    /// two sizes disagree (e.g. an image and its CameraInfo).
    #[error("{type_name}: field `{field}`: {reason}")]
    Invalid {
        /// The message type.
        type_name: &'static str,
        /// The offending field.
        field: &'static str,
        /// What is wrong, with the values.
        reason: String,
    },
}
