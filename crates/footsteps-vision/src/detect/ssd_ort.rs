//! The SSDLite-MobileNetV2 person detector on ONNX Runtime.

use std::path::{Path, PathBuf};

use footsteps_core::RgbImage;
use ort::session::Session;
use ort::value::Tensor;

use super::anchors::{Anchor, ssd_anchors};
use super::ssd::{
    BOXES, INPUT, LOGITS, check_frame, detections_from_raw, preprocess_ssd_values, unpack_raw,
};
use super::{DetectError, Detection, DetectorParams, PersonDetector, SSD_INPUT_SIDE};
use crate::engine::{ort_error, session};
use crate::models::{DETECTOR_ONNX_FILE, ModelError, model_path};

/// The SSD person detector on ONNX Runtime: the same converted cut graph as
/// [`super::SsdDetector`] ([`DETECTOR_ONNX_FILE`]) in one single-threaded session, then
/// the same decoding and suppression.
#[derive(Debug)]
pub struct OrtSsdDetector {
    session: Session,
    anchors: Vec<Anchor>,
    params: DetectorParams,
    file: PathBuf,
}

impl OrtSsdDetector {
    /// Loads the detector from the models folder (see [`crate::models`]).
    pub fn new(params: DetectorParams) -> Result<Self, DetectError> {
        let file = model_path(DETECTOR_ONNX_FILE)?;
        Self::from_file(&file, params)
    }

    /// Loads the detector from a given ONNX file (the output of
    /// `scripts/convert_detector.py`).
    pub fn from_file(file: &Path, params: DetectorParams) -> Result<Self, DetectError> {
        params.validate()?;
        let session = session(file, &[])?;
        let names = |outlets: &[ort::value::Outlet]| {
            outlets
                .iter()
                .map(|o| o.name().to_string())
                .collect::<Vec<_>>()
        };
        let (inputs, outputs) = (names(session.inputs()), names(session.outputs()));
        if inputs != [INPUT]
            || !outputs.iter().any(|o| o == BOXES)
            || !outputs.iter().any(|o| o == LOGITS)
        {
            return Err(ModelError::UnexpectedShape {
                file: file.to_path_buf(),
                reason: format!(
                    "inputs {inputs:?} and outputs {outputs:?}, expected [{INPUT:?}] and {BOXES:?}, {LOGITS:?}"
                ),
            }
            .into());
        }
        Ok(Self {
            session,
            anchors: ssd_anchors(),
            params,
            file: file.to_path_buf(),
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &DetectorParams {
        &self.params
    }

    /// Runs the network on the values of a preprocessed input
    /// ([`super::preprocess_ssd_values`]) and returns the raw box encodings (1917 × 4) and
    /// person scores (1917, after the sigmoid).
    pub fn run_raw(&mut self, input: Vec<f32>) -> Result<(Vec<[f32; 4]>, Vec<f32>), DetectError> {
        let inference = |reason: String| ModelError::Inference {
            file: self.file.clone(),
            reason,
        };
        let side = SSD_INPUT_SIDE as usize;
        let tensor = Tensor::from_array(([1usize, side, side, 3], input))
            .map_err(|e| inference(ort_error(e)))?;
        let outputs = self
            .session
            .run(ort::inputs![INPUT => tensor])
            .map_err(|e| inference(ort_error(e)))?;
        let extract = |name: &str| -> Result<Vec<f32>, ModelError> {
            let value = outputs
                .get(name)
                .ok_or_else(|| inference(format!("no output {name}")))?;
            let (_, data) = value
                .try_extract_tensor::<f32>()
                .map_err(|e| inference(ort_error(e)))?;
            Ok(data.to_vec())
        };
        let (boxes, logits) = (extract(BOXES)?, extract(LOGITS)?);
        Ok(unpack_raw(&boxes, &logits, &self.file)?)
    }
}

impl PersonDetector for OrtSsdDetector {
    fn detect(&mut self, frame: &RgbImage) -> Result<Vec<Detection>, DetectError> {
        check_frame(frame)?;
        let (encodings, scores) = self.run_raw(preprocess_ssd_values(frame))?;
        Ok(detections_from_raw(
            &encodings,
            &scores,
            &self.anchors,
            &self.params,
            frame.dimensions(),
        ))
    }
}
