//! The SSDLite-MobileNetV2 person detector on tract.

use std::path::{Path, PathBuf};

use footsteps_core::{BoxPx, RgbImage};
use tract_onnx::prelude::*;

use super::anchors::{Anchor, NUM_ANCHORS, ssd_anchors};
use super::nms::{NormBox, decode, non_max_suppression};
use super::{DetectError, Detection, DetectorParams, PersonDetector};
use crate::models::{DETECTOR_ONNX_FILE, ModelError, model_path};
use crate::resample::resize_rgb_f32;

/// Side of the square network input (px).
pub const SSD_INPUT_SIDE: u32 = 300;
/// The converted graph's input: the preprocessed image, [1, 300, 300, 3] NHWC.
pub(super) const INPUT: &str = "preprocessed";
/// Box encodings [1, 1917, 1, 4] (ty, tx, th, tw).
pub(super) const BOXES: &str = "box_encodings";
/// Class logits [1, 1917, 2] (background, person).
pub(super) const LOGITS: &str = "class_logits";

/// The SSD person detector on tract: the converted cut graph ([`DETECTOR_ONNX_FILE`]),
/// loaded and optimised once, then run per frame.
#[derive(Debug)]
pub struct SsdDetector {
    plan: std::sync::Arc<TypedRunnableModel>,
    /// One execution state, kept between frames: `plan.run` would build a new one (and
    /// its scratch buffers) per call, which costs about a tenth of the network's time.
    state: TypedSimpleState,
    anchors: Vec<Anchor>,
    params: DetectorParams,
    file: PathBuf,
}

/// Resizes a frame to 300x300 (bilinear, antialiased when shrinking, like PIL's) and maps
/// each channel value `p` to `p·2/255 − 1`: the tensor [1, 300, 300, 3] (NHWC, RGB) that the
/// graph's own preprocessing would produce.
///
/// The resize ([`crate::resample::resize_rgb_f32`]) writes straight into the tensor's
/// buffer; only the affine normalisation runs over it afterwards.
pub fn preprocess_ssd(frame: &RgbImage) -> Tensor {
    let side = SSD_INPUT_SIDE as usize;
    let data = preprocess_ssd_values(frame);
    // The length is 300·300·3 by construction, so the shape always matches.
    tract_ndarray::Array4::from_shape_vec((1, side, side, 3), data)
        .map(Tensor::from)
        .unwrap_or_else(|_| Tensor::zero::<f32>(&[1, side, side, 3]).unwrap_or_default())
}

/// The values of [`preprocess_ssd`]'s tensor (300·300·3, NHWC order), for any engine.
pub fn preprocess_ssd_values(frame: &RgbImage) -> Vec<f32> {
    let side = SSD_INPUT_SIDE as usize;
    let mut data = vec![0.0f32; side * side * 3];
    if frame.dimensions() == (SSD_INPUT_SIDE, SSD_INPUT_SIDE) {
        for (d, &p) in data.iter_mut().zip(frame.as_raw()) {
            *d = f32::from(p);
        }
    } else {
        resize_rgb_f32(frame, SSD_INPUT_SIDE, SSD_INPUT_SIDE, &mut data);
    }
    // The reference (and the graph's training data) saw whole 8-bit levels: round first.
    data.iter_mut()
        .for_each(|v| *v = v.round() * (2.0 / 255.0) - 1.0);
    data
}

/// The detector network as a typed (not yet optimised) tract model: the ONNX graph that
/// `scripts/convert_detector.py` cuts from the frozen TensorFlow graph (between its
/// preprocessing output and the two raw outputs, batch norms folded into the
/// convolutions), with the input fixed to `[1, 300, 300, 3]` f32 so that every shape in
/// it is concrete. [`SsdDetector`] optimises this once; the `model_profile` bench uses it
/// to compare optimisation variants.
pub fn ssd_typed_model(file: &Path) -> Result<TypedModel, ModelError> {
    if !file.is_file() {
        return Err(ModelError::Missing {
            file: file.to_path_buf(),
        });
    }
    let side = SSD_INPUT_SIDE as usize;
    let corrupt = |reason: String| ModelError::Corrupt {
        file: file.to_path_buf(),
        reason,
    };
    let mut model = tract_onnx::onnx()
        .model_for_path(file)
        .map_err(|e| corrupt(format!("{e:#}")))?;
    let input_names: Vec<&str> = model
        .input_outlets()
        .map_err(|e| corrupt(format!("{e:#}")))?
        .iter()
        .map(|o| model.node(o.node).name.as_str())
        .collect();
    if input_names != [INPUT] {
        return Err(ModelError::UnexpectedShape {
            file: file.to_path_buf(),
            reason: format!("inputs {input_names:?}, expected [{INPUT:?}]"),
        });
    }
    (|| {
        model.select_outputs_by_name([BOXES, LOGITS])?;
        model.set_input_fact(0, f32::fact([1, side, side, 3]).into())?;
        model.into_typed()
    })()
    .map_err(|e| corrupt(format!("{e:#}")))
}

impl SsdDetector {
    /// Loads the detector from the models folder (see [`crate::models`]).
    pub fn new(params: DetectorParams) -> Result<Self, DetectError> {
        let file = model_path(DETECTOR_ONNX_FILE)?;
        Self::from_file(&file, params)
    }

    /// Loads the detector from a given ONNX file (the output of
    /// `scripts/convert_detector.py`).
    pub fn from_file(file: &Path, params: DetectorParams) -> Result<Self, DetectError> {
        params.validate()?;
        if !file.is_file() {
            return Err(ModelError::Missing {
                file: file.to_path_buf(),
            }
            .into());
        }
        let corrupt = |e: TractError| ModelError::Corrupt {
            file: file.to_path_buf(),
            reason: format!("{e:#}"),
        };
        let plan = ssd_typed_model(file)?
            .into_optimized()
            .and_then(|m| m.into_runnable())
            .map_err(corrupt)?;
        let state = plan.spawn().map_err(corrupt)?;
        Ok(Self {
            plan,
            state,
            anchors: ssd_anchors(),
            params,
            file: file.to_path_buf(),
        })
    }

    /// The optimised plan the detector runs (for profiling, see [`crate::profile`]).
    pub fn plan(&self) -> &std::sync::Arc<TypedRunnableModel> {
        &self.plan
    }

    /// The parameters in use.
    pub fn params(&self) -> &DetectorParams {
        &self.params
    }

    /// Runs the network on a preprocessed input and returns the raw outputs: box
    /// encodings (1917 × 4) and person scores (1917, after the sigmoid). Builds a fresh
    /// execution state; [`Self::run_raw_mut`] reuses the detector's own and is faster.
    pub fn run_raw(&self, input: Tensor) -> Result<(Vec<[f32; 4]>, Vec<f32>), DetectError> {
        let outputs = self.plan.run(tvec!(input.into()));
        self.raw_outputs(outputs)
    }

    /// [`Self::run_raw`] on the detector's kept execution state (what `detect` uses).
    pub fn run_raw_mut(&mut self, input: Tensor) -> Result<(Vec<[f32; 4]>, Vec<f32>), DetectError> {
        let outputs = self.state.run(tvec!(input.into()));
        self.raw_outputs(outputs)
    }

    /// Checks and unpacks the two output tensors.
    fn raw_outputs(
        &self,
        outputs: TractResult<TVec<TValue>>,
    ) -> Result<(Vec<[f32; 4]>, Vec<f32>), DetectError> {
        let inference = |reason: String| ModelError::Inference {
            file: self.file.clone(),
            reason,
        };
        let outputs = outputs.map_err(|e| inference(format!("{e:#}")))?;
        let (boxes, logits) = match outputs.as_slice() {
            [b, l] => (b, l),
            other => {
                return Err(inference(format!("expected 2 outputs, got {}", other.len())).into());
            }
        };
        let view = |t: &TValue| -> Result<Vec<f32>, ModelError> {
            Ok(t.to_plain_array_view::<f32>()
                .map_err(|e| inference(format!("{e:#}")))?
                .iter()
                .copied()
                .collect())
        };
        Ok(unpack_raw(&view(boxes)?, &view(logits)?, &self.file)?)
    }
}

/// The raw outputs as box encodings (1917 × 4) and person scores (1917, after the
/// sigmoid), checking their lengths.
pub(super) fn unpack_raw(
    boxes: &[f32],
    logits: &[f32],
    file: &Path,
) -> Result<(Vec<[f32; 4]>, Vec<f32>), ModelError> {
    if boxes.len() != NUM_ANCHORS * 4 || logits.len() != NUM_ANCHORS * 2 {
        return Err(ModelError::UnexpectedShape {
            file: file.to_path_buf(),
            reason: format!(
                "{} box values and {} logits, expected {} and {}",
                boxes.len(),
                logits.len(),
                NUM_ANCHORS * 4,
                NUM_ANCHORS * 2
            ),
        });
    }
    let encodings = boxes
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .collect();
    let scores = logits
        .chunks_exact(2)
        .map(|c| 1.0 / (1.0 + (-c[1]).exp()))
        .collect();
    Ok((encodings, scores))
}

/// The detections of a `width_px`×`height_px` frame from the raw outputs: boxes decoded
/// against the anchors, kept above the score threshold, overlaps suppressed, clipped to
/// the frame, best first.
pub(super) fn detections_from_raw(
    encodings: &[[f32; 4]],
    scores: &[f32],
    anchors: &[Anchor],
    params: &DetectorParams,
    (width_px, height_px): (u32, u32),
) -> Vec<Detection> {
    let mut boxes: Vec<NormBox> = Vec::new();
    let mut kept_scores: Vec<f32> = Vec::new();
    for ((enc, &score), anchor) in encodings.iter().zip(scores).zip(anchors) {
        if score >= params.score_threshold {
            boxes.push(decode(*enc, anchor));
            kept_scores.push(score);
        }
    }
    let keep = non_max_suppression(&boxes, &kept_scores, params.nms_iou, params.max_detections);
    let (wf, hf) = (f64::from(width_px), f64::from(height_px));
    keep.into_iter()
        .filter_map(|i| {
            let b = boxes[i].clipped();
            let bbox = BoxPx::new(
                f64::from(b.xmin) * wf,
                f64::from(b.ymin) * hf,
                f64::from(b.xmax - b.xmin) * wf,
                f64::from(b.ymax - b.ymin) * hf,
            );
            // A box entirely outside the image clips to nothing: not a detection.
            bbox.is_valid().then_some(Detection {
                bbox,
                score: f64::from(kept_scores[i]),
            })
        })
        .collect()
}

/// [`DetectError::EmptyImage`] for a frame without pixels.
pub(super) fn check_frame(frame: &RgbImage) -> Result<(), DetectError> {
    let (w, h) = frame.dimensions();
    if w == 0 || h == 0 {
        return Err(DetectError::EmptyImage {
            width_px: w,
            height_px: h,
        });
    }
    Ok(())
}

impl PersonDetector for SsdDetector {
    fn detect(&mut self, frame: &RgbImage) -> Result<Vec<Detection>, DetectError> {
        check_frame(frame)?;
        let (encodings, scores) = self.run_raw_mut(preprocess_ssd(frame))?;
        Ok(detections_from_raw(
            &encodings,
            &scores,
            &self.anchors,
            &self.params,
            frame.dimensions(),
        ))
    }
}
