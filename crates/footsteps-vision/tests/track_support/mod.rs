//! Shared helpers of the tracker tests: loading the committed sequences.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use footsteps_core::{BoxPx, RgbImage};
use footsteps_vision::track::{ImageTracker, TrackOutcome};

/// `testdata/track/<name>` at the repository root.
pub fn testdata(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/track")
        .join(name)
}

/// The JPEG frames of a folder, in name order, with their file stems.
pub fn load_frames(dir: &Path) -> Vec<(String, RgbImage)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("test data folder")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "jpg"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| {
            let stem = f.file_stem().expect("stem").to_string_lossy().into_owned();
            (stem, image::open(f).expect("decodable frame").to_rgb8())
        })
        .collect()
}

/// Parses `x,y,w,h` lines.
pub fn read_boxes(path: &Path) -> Vec<BoxPx> {
    std::fs::read_to_string(path)
        .expect("box file")
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .map(|s| s.trim().parse().expect("number"))
                .collect();
            BoxPx::new(v[0], v[1], v[2], v[3])
        })
        .collect()
}

/// Initialises on the first frame and returns the outcome of every later frame.
pub fn run(tracker: &mut dyn ImageTracker, frames: &[RgbImage], init: BoxPx) -> Vec<TrackOutcome> {
    tracker.init(&frames[0], init).expect("valid init");
    frames[1..]
        .iter()
        .map(|f| tracker.update(f).expect("update"))
        .collect()
}

/// Mean of a slice (0 when empty).
pub fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}
