//! Person detection: the [`PersonDetector`] trait and the SSDLite-MobileNetV2 detector
//! that implements it on real frames, on either engine ([`crate::engine`]):
//! [`SsdDetector`] runs the ONNX conversion of the cut TensorFlow graph with tract,
//! [`OrtSsdDetector`] the same file with ONNX Runtime; [`load_detector`] picks one.
//!
//! Both run the network from the preprocessed input to the raw box encodings and logits,
//! then decode the boxes against [`anchors::ssd_anchors`], keep those above the score
//! threshold and suppress overlaps, all in Rust.

pub mod anchors;
mod image_io;
pub mod nms;
mod ssd;
mod ssd_ort;

pub use image_io::{ImageDirError, ImageError, image_files_in, load_rgb, to_rgb};
pub use ssd::{
    SSD_INPUT_SIDE, SsdDetector, preprocess_ssd, preprocess_ssd_values, ssd_typed_model,
};
pub use ssd_ort::OrtSsdDetector;

use footsteps_core::{BoxPx, RgbImage};

use crate::engine::{InferenceEngine, Loaded, is_engine_failure};
use crate::models::ModelError;

/// One detected person.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Detection {
    /// The box in image pixels, clipped to the image.
    pub bbox: BoxPx,
    /// Person confidence in [0, 1].
    pub score: f64,
}

/// Anything that finds people in a colour frame.
///
/// The simulator does not need this (it produces boxes directly); real frames go through
/// [`SsdDetector`]. Both end up as boxes that the identification stage consumes.
pub trait PersonDetector {
    /// Finds the people in `frame`, best score first.
    fn detect(&mut self, frame: &RgbImage) -> Result<Vec<Detection>, DetectError>;
}

/// Parameters of [`SsdDetector`].
#[derive(Debug, Clone, PartialEq)]
pub struct DetectorParams {
    /// Minimum person score to report, in [0, 1]. Default 0.5; lower it (e.g. 0.3, the
    /// reference's value) to see more, at the price of false positives.
    pub score_threshold: f32,
    /// IoU above which the weaker of two boxes is suppressed. Default 0.6 (the graph's own
    /// post-processing value).
    pub nms_iou: f32,
    /// At most this many detections per frame. Default 100.
    pub max_detections: usize,
}

impl Default for DetectorParams {
    fn default() -> Self {
        Self {
            score_threshold: 0.5,
            nms_iou: 0.6,
            max_detections: 100,
        }
    }
}

impl DetectorParams {
    /// Checks the parameters' ranges.
    pub fn validate(&self) -> Result<(), DetectError> {
        for (name, value) in [
            ("score_threshold", self.score_threshold),
            ("nms_iou", self.nms_iou),
        ] {
            if !(0.0..=1.0).contains(&value) {
                return Err(DetectError::InvalidParam {
                    name,
                    value: f64::from(value),
                });
            }
        }
        Ok(())
    }
}

/// Loads the person detector on `engine` from the models folder. ONNX Runtime falls back
/// to tract when its library or graph cannot be used (the reason is in
/// [`Loaded::fallback`]); an error of the fallback too is returned as it is.
pub fn load_detector(
    engine: InferenceEngine,
    params: DetectorParams,
) -> Result<Loaded<Box<dyn PersonDetector>>, DetectError> {
    params.validate()?;
    if engine == InferenceEngine::OnnxRuntime {
        match OrtSsdDetector::new(params.clone()) {
            Ok(detector) => {
                return Ok(Loaded {
                    model: Box::new(detector),
                    engine,
                    fallback: None,
                });
            }
            Err(DetectError::Model(error)) if is_engine_failure(&error) => {
                let detector = SsdDetector::new(params)?;
                return Ok(Loaded {
                    model: Box::new(detector),
                    engine: InferenceEngine::Tract,
                    fallback: Some(error),
                });
            }
            Err(other) => return Err(other),
        }
    }
    Ok(Loaded {
        model: Box::new(SsdDetector::new(params)?),
        engine: InferenceEngine::Tract,
        fallback: None,
    })
}

/// Errors of [`PersonDetector::detect`] and of loading the detector.
#[derive(Debug, thiserror::Error)]
pub enum DetectError {
    /// The frame has no pixels.
    #[error("cannot detect in an empty {width_px}x{height_px} image")]
    EmptyImage {
        /// Width (px).
        width_px: u32,
        /// Height (px).
        height_px: u32,
    },
    /// A parameter is out of range.
    #[error("invalid detector parameter {name} = {value}")]
    InvalidParam {
        /// The field.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The model could not be found, loaded or run.
    #[error(transparent)]
    Model(#[from] ModelError),
}
