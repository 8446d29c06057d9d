//! Leader identification (§III-A, "Overall detection and recognition algorithm"): the state
//! machine that turns detections, appearance and an image tracker into the leader's box.
//!
//! * **Bootstrap** (`bootstrap_s`, Δt in the paper): every frame is a detection step; the
//!   box of the person most likely standing in front of the robot ([`front_cost`]; the
//!   largest box, as in the paper, when the camera's intrinsics are unknown) is the
//!   leader and its embedding becomes a positive of the KNN (with a
//!   gallery negative drawn alongside); the other boxes are certainly not the leader and
//!   become negatives (each person once: a box overlapping one of the previous frame's
//!   other boxes is not embedded again).
//! * The embedder (tens of milliseconds per crop on a CPU) runs only on the boxes a step
//!   judges: while following, not on boxes outside the gate or rejected before.
//! * At the end of the bootstrap the KNN **calibrates its acceptance distance** on what it
//!   learnt ([`crate::reid::KnnRecogniser::calibrate`]).
//! * **Following**: a detection step every `detect_every` frames; in between, the image
//!   tracker (if any) follows the leader box. In a detection step each box is first checked
//!   against the drift gate of eq. 2, then classified by the KNN. Boxes the KNN rejects are
//!   fed back as negatives and remembered: a box overlapping one rejected in the previous
//!   detection step is rejected again without a second look, as in the paper (a mismatch is
//!   not re-evaluated). The accepted box with the highest leader probability is the leader;
//!   its embedding is fed back as a positive, and the tracker is re-initialised on it. If no
//!   box is accepted, the tracker is not started and the next frame is a detection step.
//! * A **prior** from the global filter (a predicted box centre, e.g. from the filtered
//!   leader position projected into the image) can replace the gate's centre and breaks
//!   ties between similarly likely boxes.
//!
//! The drift gate (eq. 2) is a circle around the centre of the last valid leader box of
//! radius `d = t·s·(w/100)²` pixels, with `t` the time since the last correct detection in
//! **milliseconds**, `s = 0.05` and `w` the width of the last leader box in pixels (a
//! stand-in for the leader's distance). With those units a leader 100 px wide gets a 10 px
//! radius after 200 ms. We add a floor of `min_gate_widths` box widths so that a leader
//! walking briskly between two close detection steps is not gated out; after a longer gap
//! eq. 2's growth takes over.
//!
//! Two kinds of input drive the same machine: real frames ([`LeaderIdentifier::step_frame`],
//! with a detector, an embedder and optionally a tracker) and the simulator's
//! [`footsteps_core::PersonObservations`] ([`LeaderIdentifier::step_observations`]: boxes
//! and optional crops, every call a detection step, no tracker).

mod front;
mod gate;
mod machine;

pub use front::front_cost;
pub use gate::{drift_radius_px, inside_gate};
pub use machine::LeaderIdentifier;

use footsteps_core::{BoxPx, Timestamp};

use crate::detect::DetectError;
use crate::embed::{CropError, EmbedError};
use crate::reid::ReidError;

/// Parameters of [`LeaderIdentifier`].
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifierParams {
    /// Length of the bootstrap phase (s), Δt. Default 5 s (the paper's value); shorten it
    /// for short sequences. The phase lasts longer if fewer than `min_bootstrap_samples`
    /// leader samples were collected.
    pub bootstrap_s: f64,
    /// Leader samples needed before following starts. Default 3.
    pub min_bootstrap_samples: usize,
    /// A detection step every this many frames (m): `m − 1` tracker frames in between.
    /// Default 5. 1 detects on every frame.
    pub detect_every: usize,
    /// The drift gate's `s` (eq. 2), px per ms per (w/100 px)². Default 0.05 (the paper's).
    pub drift_s: f64,
    /// Smallest drift gate radius, in widths of the last leader box. Default 0.5: a person
    /// easily moves half a body width between two detection steps, and eq. 2 alone gives
    /// only ~10 px after 200 ms. 0 gives the bare eq. 2.
    pub min_gate_widths: f64,
    /// Reject a box overlapping (IoU ≥ this) a box rejected in the previous detection
    /// step without consulting the KNN. Default 0.5; set above 1 to disable.
    pub rejected_iou: f64,
    /// With a prior, boxes whose leader probability is within this margin of the best are
    /// ranked by distance to the prior instead. Default 0.1.
    pub ambiguity_margin: f64,
    /// Where the leader stands for the bootstrap ([`front_cost`]): standard deviation (m)
    /// across the camera's axis, default 0.3, about a body's half width: they stand in
    /// front of the robot, not beside it.
    pub bootstrap_across_sigma_m: f64,
    /// …and along it (m), default 2.0: at a conversational distance, nearer more likely.
    pub bootstrap_along_sigma_m: f64,
    /// Height (m) of a standing person's box, to place a box's person by its height,
    /// default 1.7.
    pub person_height_m: f64,
}

impl Default for IdentifierParams {
    fn default() -> Self {
        Self {
            bootstrap_s: 5.0,
            min_bootstrap_samples: 3,
            detect_every: 5,
            drift_s: 0.05,
            min_gate_widths: 0.5,
            rejected_iou: 0.5,
            ambiguity_margin: 0.1,
            bootstrap_across_sigma_m: 0.3,
            bootstrap_along_sigma_m: 2.0,
            person_height_m: 1.7,
        }
    }
}

/// What the identification did with the frames it was given, for reports.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct IdentifierCounts {
    /// Frames that ran the detector (or judged the simulator's boxes).
    pub detection_frames: usize,
    /// Frames the image tracker followed the leader on, between detection steps.
    pub tracker_frames: usize,
    /// Times the image tracker reported the target lost (or failed) before its next
    /// detection step was due; that frame then ran the detector instead.
    pub tracker_losses: usize,
    /// Times the image tracker was (re-)started on an accepted leader box.
    pub tracker_starts: usize,
}

/// A prediction of where the leader is in the image, from the global filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeaderPrior {
    /// Predicted centre of the leader's box (u, v) in pixels.
    pub centre_px: (f64, f64),
    /// Gate radius to use around it (px); `None` keeps eq. 2's radius.
    pub radius_px: Option<f64>,
}

/// The phase of the state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Collecting the leader's appearance (the box in front = leader).
    Bootstrap,
    /// Following: gate + KNN at detection steps, tracker in between.
    Following,
}

impl Phase {
    /// The phase's name in reports (as in JSON: `bootstrap`, `following`).
    pub fn name(self) -> &'static str {
        match self {
            Phase::Bootstrap => "bootstrap",
            Phase::Following => "following",
        }
    }
}

/// Where this frame's leader box came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BoxSource {
    /// The detection of a bootstrap frame taken for the leader (the one in front).
    Bootstrap,
    /// A detection accepted by the gate and the KNN.
    Detection,
    /// The image tracker, between detections.
    Tracker,
}

impl BoxSource {
    /// The source's name in reports (as in JSON: `bootstrap`, `detection`, `tracker`).
    pub fn name(self) -> &'static str {
        match self {
            BoxSource::Bootstrap => "bootstrap",
            BoxSource::Detection => "detection",
            BoxSource::Tracker => "tracker",
        }
    }
}

/// The leader's box in one frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LeaderBox {
    /// The box (px).
    pub bbox: BoxPx,
    /// Where it came from.
    pub source: BoxSource,
    /// KNN leader probability for detections, tracker confidence for tracker boxes, 1 in
    /// bootstrap.
    pub confidence: f64,
}

/// What the machine made of one candidate box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Chosen as the leader.
    Leader,
    /// Accepted by the KNN but a better box was chosen.
    RunnerUp,
    /// Rejected by the KNN (fed back as a negative).
    Stranger,
    /// Outside the drift gate: ignored.
    OutsideGate,
    /// Overlaps a box rejected at the previous detection step: rejected again unexamined.
    PreviouslyRejected,
    /// Another person in a bootstrap frame (fed back as a negative).
    BootstrapOther,
}

/// One candidate of a detection step and its verdict.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Candidate {
    /// The box (px).
    pub bbox: BoxPx,
    /// What happened to it.
    pub verdict: Verdict,
    /// KNN leader probability, when it was classified.
    pub leader_probability: Option<f64>,
}

/// The machine's output for one frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LeaderEstimate {
    /// The frame's time.
    pub stamp: Timestamp,
    /// The phase the frame was processed in.
    pub phase: Phase,
    /// The leader's box, if found in this frame.
    pub leader: Option<LeaderBox>,
    /// The candidates of a detection step (empty on tracker frames).
    pub candidates: Vec<Candidate>,
}

/// Errors of the identification steps.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    /// A frame older than the previous one.
    #[error("frame at {stamp} is older than the previous one at {previous}")]
    TimeWentBackwards {
        /// This frame's time.
        stamp: Timestamp,
        /// The previous frame's time.
        previous: Timestamp,
    },
    /// `step_frame` on an identifier built without a detector.
    #[error("step_frame needs a detector (LeaderIdentifier::with_detector)")]
    NoDetector,
    /// A parameter is out of range.
    #[error("invalid identifier parameter {name} = {value}")]
    InvalidParam {
        /// The field.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The detector failed.
    #[error(transparent)]
    Detect(#[from] DetectError),
    /// The embedder failed.
    #[error(transparent)]
    Embed(#[from] EmbedError),
    /// A box could not be cut out of the frame.
    #[error(transparent)]
    Crop(#[from] CropError),
    /// The recogniser refused an embedding.
    #[error(transparent)]
    Reid(#[from] ReidError),
}
