//! The leader identification state machine (see the module docs of [`crate::identify`]).

use footsteps_core::{BoxPx, CameraIntrinsics, PersonObservations, RgbImage, Timestamp};

use super::front::front_cost;

use super::gate::{drift_radius_px, inside_gate};
use super::{
    BoxSource, Candidate, IdentifierCounts, IdentifierParams, IdentifyError, LeaderBox,
    LeaderEstimate, LeaderPrior, Phase, Verdict,
};
use crate::detect::PersonDetector;
use crate::embed::{AppearanceEmbedder, Embedding, crop_box};
use crate::reid::KnnRecogniser;
use crate::track::ImageTracker;

/// A box of a detection step with the crop it can be embedded from, if any. Embeddings
/// are computed only for the boxes a step must judge: every box while bootstrapping, only
/// the gated-in and not previously rejected ones while following (the network costs tens
/// of milliseconds per crop, the gate nothing).
struct Input<'a> {
    bbox: BoxPx,
    crop: Option<&'a RgbImage>,
}

/// Finds and follows the leader (see [`crate::identify`]).
pub struct LeaderIdentifier {
    params: IdentifierParams,
    knn: KnnRecogniser,
    embedder: Box<dyn AppearanceEmbedder>,
    detector: Option<Box<dyn PersonDetector>>,
    tracker: Option<Box<dyn ImageTracker>>,
    phase: Phase,
    start: Option<Timestamp>,
    previous: Option<Timestamp>,
    /// The last valid leader box (detection or tracker), the drift gate's centre.
    last_box: Option<BoxPx>,
    /// Time of the last correct detection, the drift gate's `t` origin.
    last_confirmed: Option<Timestamp>,
    /// Tracker frames since the last detection step.
    tracker_frames: usize,
    tracking: bool,
    /// Boxes rejected at the previous detection step.
    rejected: Vec<BoxPx>,
    /// The other people's boxes at the previous bootstrap step, already learnt as
    /// negatives: the same person in the next frame is not embedded again.
    bootstrap_others: Vec<BoxPx>,
    /// The camera's intrinsics, once known: where a box's person stands.
    camera: Option<CameraIntrinsics>,
    counts: IdentifierCounts,
}

impl std::fmt::Debug for LeaderIdentifier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LeaderIdentifier")
            .field("params", &self.params)
            .field("phase", &self.phase)
            .field("last_box", &self.last_box)
            .field("tracking", &self.tracking)
            .finish_non_exhaustive()
    }
}

impl LeaderIdentifier {
    /// A machine in the bootstrap phase, learning into `knn` with `embedder`.
    pub fn new(
        params: IdentifierParams,
        knn: KnnRecogniser,
        embedder: Box<dyn AppearanceEmbedder>,
    ) -> Result<Self, IdentifyError> {
        let bad = |name, value: f64| Err(IdentifyError::InvalidParam { name, value });
        if !(params.bootstrap_s.is_finite() && params.bootstrap_s >= 0.0) {
            return bad("bootstrap_s", params.bootstrap_s);
        }
        if params.detect_every == 0 {
            return bad("detect_every", 0.0);
        }
        if !(params.drift_s.is_finite() && params.drift_s >= 0.0) {
            return bad("drift_s", params.drift_s);
        }
        if !(params.min_gate_widths.is_finite() && params.min_gate_widths >= 0.0) {
            return bad("min_gate_widths", params.min_gate_widths);
        }
        Ok(Self {
            params,
            knn,
            embedder,
            detector: None,
            tracker: None,
            phase: Phase::Bootstrap,
            start: None,
            previous: None,
            last_box: None,
            last_confirmed: None,
            tracker_frames: 0,
            tracking: false,
            rejected: Vec::new(),
            bootstrap_others: Vec::new(),
            camera: None,
            counts: IdentifierCounts::default(),
        })
    }

    /// Adds the detector that [`Self::step_frame`] runs.
    pub fn with_detector(mut self, detector: Box<dyn PersonDetector>) -> Self {
        self.detector = Some(detector);
        self
    }

    /// Adds the image tracker run between detection steps in [`Self::step_frame`].
    pub fn with_tracker(mut self, tracker: Box<dyn ImageTracker>) -> Self {
        self.tracker = Some(tracker);
        self
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The recogniser, with what it has learnt so far.
    pub fn recogniser(&self) -> &KnnRecogniser {
        &self.knn
    }

    /// What the machine has done so far: detection and tracker frames, tracker losses.
    pub fn counts(&self) -> IdentifierCounts {
        self.counts
    }

    /// The last valid leader box, if any.
    pub fn last_leader_box(&self) -> Option<BoxPx> {
        self.last_box
    }

    /// The leader is lost (the caller's tracking says so): forget where their box was,
    /// so that the next detection steps judge every box by appearance instead of only
    /// those in the drift gate around a stale position, and stop the image tracker.
    pub fn forget_position(&mut self) {
        self.last_box = None;
        self.tracking = false;
    }

    fn advance_clock(&mut self, stamp: Timestamp) -> Result<(), IdentifyError> {
        if let Some(previous) = self.previous
            && stamp < previous
        {
            return Err(IdentifyError::TimeWentBackwards { stamp, previous });
        }
        self.previous = Some(stamp);
        self.start.get_or_insert(stamp);
        Ok(())
    }

    /// The camera's intrinsics for the frames that follow (the bootstrap places each
    /// box's person with them to find who stands in front; observations carry their own).
    pub fn set_camera(&mut self, intrinsics: CameraIntrinsics) {
        self.camera = Some(intrinsics);
    }

    /// Processes one camera frame: detection, or the tracker between detections.
    pub fn step_frame(
        &mut self,
        stamp: Timestamp,
        frame: &RgbImage,
        prior: Option<LeaderPrior>,
    ) -> Result<LeaderEstimate, IdentifyError> {
        if self.detector.is_none() {
            return Err(IdentifyError::NoDetector);
        }
        self.advance_clock(stamp)?;
        if self.phase == Phase::Following
            && self.tracking
            && self.tracker_frames + 1 < self.params.detect_every
            && let Some(tracker) = self.tracker.as_mut()
        {
            match tracker.update(frame) {
                Ok(outcome) if !outcome.lost && outcome.bbox.is_valid() => {
                    self.tracker_frames += 1;
                    self.counts.tracker_frames += 1;
                    self.last_box = Some(outcome.bbox);
                    let leader = LeaderBox {
                        bbox: outcome.bbox,
                        source: BoxSource::Tracker,
                        confidence: outcome.confidence,
                    };
                    return Ok(LeaderEstimate {
                        stamp,
                        phase: self.phase,
                        leader: Some(leader),
                        candidates: vec![],
                    });
                }
                // A lost target or a tracker error: detect on this very frame instead.
                _ => {
                    self.tracking = false;
                    self.counts.tracker_losses += 1;
                }
            }
        }
        let detections = match self.detector.as_mut() {
            Some(d) => d.detect(frame)?,
            None => return Err(IdentifyError::NoDetector),
        };
        let mut crops = Vec::with_capacity(detections.len());
        for d in &detections {
            crops.push(crop_box(frame, d.bbox)?);
        }
        let inputs: Vec<Input> = detections
            .iter()
            .zip(&crops)
            .map(|(d, crop)| Input {
                bbox: d.bbox,
                crop: Some(crop),
            })
            .collect();
        let estimate = self.detection_step(stamp, &inputs, prior)?;
        self.tracker_frames = 0;
        self.tracking = false;
        if let (Some(leader), Some(tracker)) = (estimate.leader, self.tracker.as_mut()) {
            // A box the tracker refuses (e.g. too small) only means no tracking until the
            // next detection step, which is then the next frame.
            self.tracking = tracker.init(frame, leader.bbox).is_ok();
            self.counts.tracker_starts += usize::from(self.tracking);
        }
        Ok(estimate)
    }

    /// Processes the simulator's observations: always a detection step, no tracker.
    /// Observations without a crop are judged by the gate (and prior) alone.
    pub fn step_observations(
        &mut self,
        observations: &PersonObservations,
        prior: Option<LeaderPrior>,
    ) -> Result<LeaderEstimate, IdentifyError> {
        self.advance_clock(observations.stamp)?;
        self.camera = Some(observations.intrinsics);
        let valid: Vec<_> = observations
            .observations
            .iter()
            .filter(|o| o.bbox.is_valid())
            .collect();
        let inputs: Vec<Input> = valid
            .iter()
            .map(|o| Input {
                bbox: o.bbox,
                crop: o.crop.as_deref(),
            })
            .collect();
        self.detection_step(observations.stamp, &inputs, prior)
    }

    /// Embeds, in one batch, the crops of the inputs that `wanted` selects; the result has
    /// one entry per input (`None` where not wanted or without a crop).
    fn embed_where(
        &mut self,
        inputs: &[Input],
        wanted: impl Fn(usize) -> bool,
    ) -> Result<Vec<Option<Embedding>>, IdentifyError> {
        let chosen: Vec<(usize, &RgbImage)> = inputs
            .iter()
            .enumerate()
            .filter(|(i, _)| wanted(*i))
            .filter_map(|(i, input)| input.crop.map(|c| (i, c)))
            .collect();
        let crops: Vec<&RgbImage> = chosen.iter().map(|(_, c)| *c).collect();
        let mut out: Vec<Option<Embedding>> = inputs.iter().map(|_| None).collect();
        if crops.is_empty() {
            return Ok(out);
        }
        for ((i, _), e) in chosen.iter().zip(self.embedder.embed(&crops)?) {
            out[*i] = Some(e);
        }
        Ok(out)
    }

    fn detection_step(
        &mut self,
        stamp: Timestamp,
        inputs: &[Input],
        prior: Option<LeaderPrior>,
    ) -> Result<LeaderEstimate, IdentifyError> {
        self.counts.detection_frames += 1;
        match self.phase {
            Phase::Bootstrap => self.bootstrap_step(stamp, inputs),
            Phase::Following => self.following_step(stamp, inputs, prior),
        }
    }

    fn bootstrap_step(
        &mut self,
        stamp: Timestamp,
        inputs: &[Input],
    ) -> Result<LeaderEstimate, IdentifyError> {
        // The person most likely to stand in front of the robot (front.rs); without the
        // camera's intrinsics nothing says where a box's person stands, and the largest
        // box, the nearest person, is the paper's choice.
        let largest = match self.camera {
            Some(camera) => inputs
                .iter()
                .enumerate()
                .map(|(i, input)| (i, front_cost(&input.bbox, &camera, &self.params)))
                .filter(|(_, cost)| cost.is_finite())
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .map(|(i, _)| i),
            None => inputs
                .iter()
                .enumerate()
                .max_by(|a, b| {
                    a.1.bbox
                        .area()
                        .total_cmp(&b.1.bbox.area())
                        .then(b.0.cmp(&a.0))
                })
                .map(|(i, _)| i),
        };
        // The leader's box is embedded every frame (a positive each time); another
        // person's only when new, i.e. not overlapping one of the previous frame's others
        // by `rejected_iou` (a near copy of a negative already learnt).
        let seen_before: Vec<bool> = inputs
            .iter()
            .map(|input| {
                self.bootstrap_others
                    .iter()
                    .any(|b| b.iou(&input.bbox) >= self.params.rejected_iou)
            })
            .collect();
        let embeddings = self.embed_where(inputs, |i| Some(i) == largest || !seen_before[i])?;
        self.bootstrap_others = inputs
            .iter()
            .enumerate()
            .filter(|(i, _)| Some(*i) != largest)
            .map(|(_, input)| input.bbox)
            .collect();
        let mut candidates = Vec::with_capacity(inputs.len());
        let mut leader = None;
        for (i, input) in inputs.iter().enumerate() {
            let is_leader = Some(i) == largest;
            if let Some(e) = &embeddings[i] {
                if is_leader {
                    self.knn.add_positive(e, true)?;
                } else {
                    self.knn.add_negative(e)?;
                }
            }
            if is_leader {
                leader = Some(LeaderBox {
                    bbox: input.bbox,
                    source: BoxSource::Bootstrap,
                    confidence: 1.0,
                });
                self.last_box = Some(input.bbox);
                self.last_confirmed = Some(stamp);
            }
            let verdict = if is_leader {
                Verdict::Leader
            } else {
                Verdict::BootstrapOther
            };
            candidates.push(Candidate {
                bbox: input.bbox,
                verdict,
                leader_probability: None,
            });
        }
        let phase = self.phase;
        let elapsed = self.start.map(|s| stamp.secs_since(s)).unwrap_or(0.0);
        if elapsed >= self.params.bootstrap_s
            && self.knn.num_positives() >= self.params.min_bootstrap_samples
        {
            self.phase = Phase::Following;
            // The acceptance distance, from the bootstrap's own leader and strangers.
            self.knn.calibrate();
        }
        Ok(LeaderEstimate {
            stamp,
            phase,
            leader,
            candidates,
        })
    }

    fn following_step(
        &mut self,
        stamp: Timestamp,
        inputs: &[Input],
        prior: Option<LeaderPrior>,
    ) -> Result<LeaderEstimate, IdentifyError> {
        let t_ms = self
            .last_confirmed
            .map(|t| stamp.secs_since(t) * 1e3)
            .unwrap_or(f64::INFINITY);
        let width = self.last_box.map(|b| b.w).unwrap_or(0.0);
        let eq2 = drift_radius_px(
            t_ms,
            self.params.drift_s,
            width,
            self.params.min_gate_widths * width,
        );
        let (centre, radius) = match (prior, self.last_box) {
            (Some(p), _) => (Some(p.centre_px), p.radius_px.unwrap_or(eq2)),
            (None, Some(b)) => (Some(b.centre()), eq2),
            (None, None) => (None, f64::INFINITY),
        };
        let gated_in: Vec<bool> = inputs
            .iter()
            .map(|input| centre.is_none_or(|c| inside_gate(&input.bbox, c, radius)))
            .collect();
        let previously_rejected: Vec<bool> = inputs
            .iter()
            .map(|input| self.was_rejected(&input.bbox))
            .collect();
        let embeddings = self.embed_where(inputs, |i| gated_in[i] && !previously_rejected[i])?;
        let mut candidates = Vec::with_capacity(inputs.len());
        let mut rejected_now = Vec::new();
        let mut accepted: Vec<(usize, f64)> = Vec::new();
        for (i, input) in inputs.iter().enumerate() {
            let (verdict, probability) = if !gated_in[i] {
                (Verdict::OutsideGate, None)
            } else if previously_rejected[i] {
                rejected_now.push(input.bbox);
                (Verdict::PreviouslyRejected, None)
            } else if let Some(e) = &embeddings[i] {
                let decision = self.knn.classify(e)?;
                if decision.leader {
                    accepted.push((candidates.len(), decision.leader_probability));
                    (Verdict::RunnerUp, Some(decision.leader_probability))
                } else {
                    self.knn.add_negative(e)?;
                    rejected_now.push(input.bbox);
                    (Verdict::Stranger, Some(decision.leader_probability))
                }
            } else {
                // No crop: the gate alone vouches for it, at even odds.
                accepted.push((candidates.len(), 0.5));
                (Verdict::RunnerUp, None)
            };
            candidates.push(Candidate {
                bbox: input.bbox,
                verdict,
                leader_probability: probability,
            });
        }
        self.rejected = rejected_now;
        let best = self.choose(&accepted, &candidates, prior);
        let mut leader = None;
        if let Some((index, probability)) = best {
            candidates[index].verdict = Verdict::Leader;
            let bbox = candidates[index].bbox;
            if let Some(e) = &embeddings[index] {
                self.knn.add_positive(e, false)?;
            }
            self.last_box = Some(bbox);
            self.last_confirmed = Some(stamp);
            leader = Some(LeaderBox {
                bbox,
                source: BoxSource::Detection,
                confidence: probability,
            });
        }
        Ok(LeaderEstimate {
            stamp,
            phase: self.phase,
            leader,
            candidates,
        })
    }

    /// Whether `bbox` is the same person as a box rejected at the previous detection step:
    /// it overlaps that box by at least `rejected_iou`, and more than it overlaps the last
    /// leader box (so a leader standing next to a stranger is not mistaken for them).
    fn was_rejected(&self, bbox: &BoxPx) -> bool {
        let leader_overlap = self.last_box.map(|b| b.iou(bbox)).unwrap_or(0.0);
        self.rejected.iter().any(|r| {
            let overlap = r.iou(bbox);
            overlap >= self.params.rejected_iou && overlap > leader_overlap
        })
    }

    /// The accepted candidate with the highest leader probability; with a prior, the one
    /// nearest the prior among those within `ambiguity_margin` of the best.
    fn choose(
        &self,
        accepted: &[(usize, f64)],
        candidates: &[Candidate],
        prior: Option<LeaderPrior>,
    ) -> Option<(usize, f64)> {
        let best = accepted
            .iter()
            .copied()
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))?;
        let Some(prior) = prior else {
            return Some(best);
        };
        let distance = |i: usize| {
            let (u, v) = candidates[i].bbox.centre();
            (u - prior.centre_px.0).hypot(v - prior.centre_px.1)
        };
        accepted
            .iter()
            .copied()
            .filter(|a| a.1 >= best.1 - self.params.ambiguity_margin)
            .min_by(|a, b| distance(a.0).total_cmp(&distance(b.0)).then(a.0.cmp(&b.0)))
    }
}
