//! Correlation-filter image trackers (MOSSE, KCF, CSRT) behind one trait.
//!
//! All three learn a filter whose correlation with the target's appearance gives a sharp
//! peak, and find the target in the next frame at the peak of the filter's response
//! over a search window, computed with FFTs (planned once per template size):
//!
//! * [`Mosse`] (Bolme et al. 2010): one grey channel, closed-form filter, very fast.
//! * [`Kcf`] (Henriques et al. 2015): kernelised ridge regression with a Gaussian
//!   kernel over HOG + grey cells, scale from a 3-level pyramid.
//! * [`Csrt`] (Lukežič et al. 2017): a filter constrained to a spatial reliability map
//!   (the target's pixels, from colour histograms), per-channel reliability weights,
//!   HOG + grey + colour cells, and a separate 1D scale filter (DSST).
//!
//! Every tracker reports a per-frame confidence, the peak-to-sidelobe ratio (PSR), and,
//! unlike OpenCV's, declares the target *lost* when the PSR collapses (see [`loss`]):
//! it then keeps the last good box, stops learning, searches a growing area and
//! re-acquires the target when the confidence returns.
//!
//! Frames are [`RgbImage`]; grey or RGBA images must be converted by the caller.

use footsteps_core::{BoxPx, RgbImage};

pub mod csrt;
pub mod features;
pub mod fft2;
pub mod hog;
pub mod kcf;
pub mod loss;
pub mod mosse;
pub mod patch;
pub mod response;
pub mod scale;
pub mod validate;
pub mod windows;

pub use csrt::{Csrt, CsrtParams};
pub use kcf::{Kcf, KcfParams};
pub use loss::LossParams;
pub use mosse::{Mosse, MosseParams};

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
    #[error("invalid initial box {bbox} for a {width_px}x{height_px} image: {reason}")]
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
    #[error(
        "frame is {actual_w}x{actual_h}, the tracker was initialised on {expected_w}x{expected_h}"
    )]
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

/// The trackers this module provides, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TrackerKind {
    /// [`Mosse`].
    Mosse,
    /// [`Kcf`].
    Kcf,
    /// [`Csrt`].
    Csrt,
}

impl TrackerKind {
    /// All kinds, in a fixed order.
    pub const ALL: [TrackerKind; 3] = [TrackerKind::Mosse, TrackerKind::Kcf, TrackerKind::Csrt];

    /// The lower-case name (`"mosse"`, `"kcf"`, `"csrt"`).
    pub fn name(self) -> &'static str {
        match self {
            TrackerKind::Mosse => "mosse",
            TrackerKind::Kcf => "kcf",
            TrackerKind::Csrt => "csrt",
        }
    }

    /// A new tracker of this kind with default parameters.
    pub fn create(self) -> Box<dyn ImageTracker> {
        match self {
            TrackerKind::Mosse => Box::new(Mosse::new(MosseParams::default())),
            TrackerKind::Kcf => Box::new(Kcf::new(KcfParams::default())),
            TrackerKind::Csrt => Box::new(Csrt::new(CsrtParams::default())),
        }
    }
}

impl std::str::FromStr for TrackerKind {
    type Err = UnknownTracker;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "mosse" => Ok(TrackerKind::Mosse),
            "kcf" => Ok(TrackerKind::Kcf),
            "csrt" => Ok(TrackerKind::Csrt),
            _ => Err(UnknownTracker(s.to_string())),
        }
    }
}

impl std::fmt::Display for TrackerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A tracker name that is none of `mosse`, `kcf`, `csrt`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown tracker {0:?} (expected mosse, kcf or csrt)")]
pub struct UnknownTracker(pub String);
