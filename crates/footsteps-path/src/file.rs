//! Path files for teach and repeat: a reconstructed path with its metadata, as JSON.
//!
//! Format (version 1), one JSON object:
//!
//! ```json
//! {
//!   "format": "footsteps-path",
//!   "version": 1,
//!   "metadata": { "frame": "world", "recorded_at": 1700000000000000000, "map_id": "lab" },
//!   "segments": [ { "x0": 0.0, "y0": 0.0, "theta0": 0.0, "kappa0": 0.0, "dkappa": 0.0, "length": 1.0 } ]
//! }
//! ```
//!
//! - `frame`: the frame the coordinates are in (`world`, `odom`, … as `footsteps_core::Frame`).
//! - `recorded_at`: when the path was recorded, integer nanoseconds (`Timestamp`).
//! - `map_id`: the prior map the world frame belongs to, or `null`.
//! - `segments`: clothoid segments in order (m, rad, 1/m, 1/m²); at least one, all finite,
//!   lengths positive. Floats are written in shortest round-trip form, so a saved path
//!   loads back bit for bit.
//!
//! Reading distinguishes a truncated file ([`PathError::Truncated`]), invalid JSON or
//! fields ([`PathError::Corrupt`], with line and column), and another format version
//! ([`PathError::WrongVersion`]).

use crate::clothoid::path::ClothoidPath;
use crate::error::PathError;
use footsteps_core::{Frame, Timestamp};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The `format` tag of path files.
pub const PATH_FILE_FORMAT: &str = "footsteps-path";
/// The format version this build writes and reads.
pub const PATH_FILE_VERSION: u64 = 1;

/// Where and when a path was recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathMetadata {
    /// The frame of the coordinates.
    pub frame: Frame,
    /// When the path was recorded.
    pub recorded_at: Timestamp,
    /// The map the frame belongs to, if any.
    pub map_id: Option<String>,
}

/// A path with its metadata, as saved for teach and repeat.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFile {
    /// Frame, time, map.
    pub metadata: PathMetadata,
    /// The clothoid path.
    pub path: ClothoidPath,
}

#[derive(Serialize)]
struct FileOut<'a> {
    format: &'a str,
    version: u64,
    metadata: &'a PathMetadata,
    segments: &'a [crate::ClothoidSegment],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileIn {
    format: String,
    version: u64,
    metadata: PathMetadata,
    segments: ClothoidPath,
}

#[derive(Deserialize)]
struct Probe {
    format: Option<serde_json::Value>,
    version: Option<serde_json::Value>,
}

impl PathFile {
    /// Serialises to the documented JSON (pretty-printed).
    pub fn to_json(&self) -> String {
        let out = FileOut {
            format: PATH_FILE_FORMAT,
            version: PATH_FILE_VERSION,
            metadata: &self.metadata,
            segments: self.path.segments(),
        };
        // Serialising plain structs of finite floats and strings cannot fail.
        serde_json::to_string_pretty(&out).unwrap_or_default()
    }

    /// Parses the documented JSON; `origin` names the source in errors.
    pub fn from_json(text: &str, origin: &Path) -> Result<Self, PathError> {
        let probe: Probe = serde_json::from_str(text).map_err(|e| json_error(e, origin))?;
        let format = probe.format.as_ref().and_then(|v| v.as_str());
        if format != Some(PATH_FILE_FORMAT) {
            return Err(PathError::Corrupt {
                path: origin.to_path_buf(),
                line: 1,
                column: 1,
                message: format!(
                    "field `format` must be \"{PATH_FILE_FORMAT}\", found {:?}",
                    probe.format
                ),
            });
        }
        match probe.version.as_ref().and_then(|v| v.as_u64()) {
            Some(PATH_FILE_VERSION) => {}
            Some(found) => {
                return Err(PathError::WrongVersion {
                    path: origin.to_path_buf(),
                    found,
                    supported: PATH_FILE_VERSION,
                });
            }
            None => {
                return Err(PathError::Corrupt {
                    path: origin.to_path_buf(),
                    line: 1,
                    column: 1,
                    message: format!(
                        "field `version` must be a non-negative integer, found {:?}",
                        probe.version
                    ),
                });
            }
        }
        let file: FileIn = serde_json::from_str(text).map_err(|e| json_error(e, origin))?;
        debug_assert_eq!(
            (file.format.as_str(), file.version),
            (PATH_FILE_FORMAT, PATH_FILE_VERSION)
        );
        Ok(Self {
            metadata: file.metadata,
            path: file.segments,
        })
    }

    /// Writes the file (to a temporary sibling first, then renamed into place, so a
    /// crash never leaves a half-written path under the final name).
    pub fn save(&self, path: &Path) -> Result<(), PathError> {
        let io = |source| PathError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        std::fs::write(&tmp, self.to_json()).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)
    }

    /// Reads a file written by [`PathFile::save`].
    pub fn load(path: &Path) -> Result<Self, PathError> {
        let text = std::fs::read_to_string(path).map_err(|source| PathError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json(&text, path)
    }
}

fn json_error(e: serde_json::Error, origin: &Path) -> PathError {
    let path = origin.to_path_buf();
    match e.classify() {
        serde_json::error::Category::Eof => PathError::Truncated {
            path,
            line: e.line(),
            column: e.column(),
        },
        _ => PathError::Corrupt {
            path,
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{SplineEnds, SplineParams, fit_spline};
    use footsteps_core::Point2;

    fn sample() -> PathFile {
        let pts: Vec<Point2> = (0..8)
            .map(|i| Point2::new(i as f64 * 0.4, (i as f64 * 0.5).sin()))
            .collect();
        let fit = fit_spline(
            &pts,
            SplineEnds::Free { theta_start: None },
            &SplineParams::default(),
        )
        .expect("fit");
        PathFile {
            metadata: PathMetadata {
                frame: Frame::World,
                recorded_at: Timestamp::from_nanos(1_765_590_000_123_456_789),
                map_id: Some("lab-2".into()),
            },
            path: fit.path,
        }
    }

    #[test]
    fn round_trips_bit_for_bit_through_a_file() {
        let f = sample();
        let dir = std::env::temp_dir().join(format!("footsteps-path-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let file = dir.join("taught.json");
        f.save(&file).expect("save");
        let back = PathFile::load(&file).expect("load");
        assert_eq!(back, f);
        std::fs::remove_dir_all(&dir).expect("cleanup");
        assert!(matches!(PathFile::load(&file), Err(PathError::Io { .. })));
    }

    #[test]
    fn truncated_corrupt_and_wrong_version_files_are_told_apart() {
        let text = sample().to_json();
        let origin = Path::new("mem.json");
        let cut = &text[..text.len() / 2];
        assert!(matches!(
            PathFile::from_json(cut, origin),
            Err(PathError::Truncated { .. })
        ));
        let garbage = text.replacen("\"segments\"", "\"segments\" 12", 1);
        assert!(matches!(
            PathFile::from_json(&garbage, origin),
            Err(PathError::Corrupt { .. })
        ));
        let v2 = text.replacen("\"version\": 1", "\"version\": 2", 1);
        assert!(matches!(
            PathFile::from_json(&v2, origin),
            Err(PathError::WrongVersion {
                found: 2,
                supported: 1,
                ..
            })
        ));
        let other = text.replacen("footsteps-path", "something-else", 1);
        assert!(matches!(
            PathFile::from_json(&other, origin),
            Err(PathError::Corrupt { .. })
        ));
        let empty =
            text.split("\"segments\"").next().expect("head").to_string() + "\"segments\": []}";
        match PathFile::from_json(&empty, origin) {
            Err(PathError::Corrupt { message, .. }) => {
                assert!(message.contains("at least one segment"), "{message}")
            }
            other => panic!("expected Corrupt, got {other:?}"),
        }
        let negative = text.replacen("\"length\": ", "\"length\": -", 1);
        match PathFile::from_json(&negative, origin) {
            Err(PathError::Corrupt { message, .. }) => {
                assert!(message.contains("not positive"), "{message}")
            }
            other => panic!("expected Corrupt, got {other:?}"),
        }
    }
}
