//! Helpers shared by the integration tests that need the real networks.

#![allow(clippy::unwrap_used)]
#![allow(dead_code)]

use std::path::PathBuf;

/// Fetches the models if needed (the fetch is serialised across threads and processes).
pub fn ensure_models() {
    if let Err(e) = footsteps_vision::models::ensure_models() {
        panic!("the models are needed for this test and could not be fetched: {e}");
    }
}

/// A path under the repository's `testdata/vision/`.
pub fn testdata(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/vision")
        .join(rel)
}
