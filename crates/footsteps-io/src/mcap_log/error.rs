use crate::ros2::Ros2Error;
use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong writing or reading an MCAP file; every variant names
/// the file, and the topic or message where one is at fault.
#[derive(Debug, Error)]
pub enum McapLogError {
    /// The file could not be created, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP structure is invalid (bad magic, truncated record, bad CRC, ...).
    #[error("{path}: invalid MCAP: {reason}")]
    Format {
        /// The file.
        path: PathBuf,
        /// The parser's complaint.
        reason: String,
    },
    /// The file uses chunk compression this build cannot read (footsteps links no C
    /// compressors): `mcap decompress IN -o OUT` with the `mcap` CLI makes a readable copy.
    #[error(
        "{path}: compressed MCAP chunks ({reason}); convert with `mcap decompress {path} -o uncompressed.mcap`"
    )]
    Compressed {
        /// The file.
        path: PathBuf,
        /// The parser's complaint.
        reason: String,
    },
    /// A topic asked for is not in the file.
    #[error("{path}: topic `{topic}` is not in the file (it has: {available})")]
    UnknownTopic {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The file's topics, comma-separated, sorted.
        available: String,
    },
    /// A topic's schema is not the type asked for.
    #[error("{path}: topic `{topic}` has schema `{found}`, expected `{expected}`")]
    WrongType {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The expected `pkg/msg/Type`.
        expected: String,
        /// The schema name found (empty if the channel has none).
        found: String,
    },
    /// A channel's messages are not CDR (e.g. JSON or protobuf).
    #[error("{path}: topic `{topic}` has message encoding `{encoding}`, only `cdr` is supported")]
    Encoding {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The encoding found.
        encoding: String,
    },
    /// One message does not decode as its schema's type.
    #[error("{path}: message on `{topic}` at {log_time_ns} ns: {source}")]
    Decode {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The message's log time (ns).
        log_time_ns: u64,
        /// The decoder's error.
        #[source]
        source: Box<Ros2Error>,
    },
    /// A message could not be encoded (only for values CDR cannot express).
    #[error("{path}: cannot encode a message for `{topic}`: {source}")]
    Encode {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The encoder's error.
        #[source]
        source: Box<Ros2Error>,
    },
}

impl McapLogError {
    /// Wraps an `mcap` crate error, telling compression apart from corruption.
    pub(crate) fn from_mcap(path: &std::path::Path, e: mcap::McapError) -> Self {
        match e {
            mcap::McapError::UnsupportedCompression(c) => Self::Compressed {
                path: path.to_owned(),
                reason: format!("`{c}` is not supported"),
            },
            mcap::McapError::Io(source) => Self::Io {
                path: path.to_owned(),
                source,
            },
            other => Self::Format {
                path: path.to_owned(),
                reason: other.to_string(),
            },
        }
    }
}
