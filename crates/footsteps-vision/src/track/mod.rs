//! Correlation-filter image trackers (MOSSE, KCF, CSRT) behind one trait.

use footsteps_core::{BoxPx, RgbImage};

/// What a tracker reports for one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackOutcome {
    /// The target's box in this frame (the last good box when `lost`).
    pub bbox: BoxPx,
    /// Detection confidence, e.g. the peak-to-sidelobe ratio of the correlation response.
    pub confidence: f64,
    /// The tracker believes it no longer sees the target and did not update its model.
    pub lost: bool,
}

/// Errors of tracker initialisation and update.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// The initial box is empty, non-finite or does not overlap the image.
    #[error("invalid initial box {bbox:?} for a {width_px}x{height_px} image: {reason}")]
    InvalidBox {
        /// The box given.
        bbox: BoxPx,
        /// Image width (px).
        width_px: u32,
        /// Image height (px).
        height_px: u32,
        /// Why it was refused.
        reason: &'static str,
    },
    /// `update` was called before `init`.
    #[error("tracker updated before it was initialised")]
    NotInitialised,
    /// A frame whose size differs from the frame the tracker was initialised on.
    #[error("frame is {actual_w}x{actual_h}, the tracker was initialised on {expected_w}x{expected_h}")]
    FrameSizeChanged {
        /// Width at init (px).
        expected_w: u32,
        /// Height at init (px).
        expected_h: u32,
        /// Width now (px).
        actual_w: u32,
        /// Height now (px).
        actual_h: u32,
    },
}

/// A single-target image tracker: initialised on a box, then updated frame by frame.
pub trait ImageTracker: Send {
    /// Learns the target's appearance from `bbox` in `frame`.
    fn init(&mut self, frame: &RgbImage, bbox: BoxPx) -> Result<(), TrackError>;
    /// Finds the target in the next frame.
    fn update(&mut self, frame: &RgbImage) -> Result<TrackOutcome, TrackError>;
    /// A short name, e.g. `"kcf"`.
    fn name(&self) -> &'static str;
}
