//! How the camera pipeline did on rendered frames, judged against the renderer's truth
//! boxes: the detector's recall and precision at its detection steps, the image
//! tracker's losses and restarts, and whose box the leader's box was.

use super::score::TimingStats;
use footsteps_core::BoxPx;
use footsteps_sim::{CameraTruth, ObservationSource};
use footsteps_vision::identify::{IdentifierCounts, LeaderEstimate, Phase};
use serde::Serialize;

/// People counted for the detector's recall show at least this fraction of themselves.
pub const RECALL_MIN_VISIBLE: f64 = 0.5;
/// People counted for the detector's recall are at most this far (m, optical depth).
pub const RECALL_MAX_DEPTH_M: f64 = 8.0;
/// A detection finds a person when it overlaps their true box by this IoU (PASCAL VOC's).
pub const DETECTION_MATCH_IOU: f64 = 0.5;
/// The leader's box shows a person when it overlaps their true box by this IoU: looser than
/// a detection's, because a tracker's box keeps its size while the person's changes.
pub const LEADER_BOX_MATCH_IOU: f64 = 0.3;

/// The camera pipeline's score over a run with rendered frames. Keys in docs/CLI.md.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct VisionScore {
    /// Camera frames handled.
    pub frames: usize,
    /// Frames that ran the detector.
    pub detection_frames: usize,
    /// Frames the image tracker followed the leader on.
    pub tracker_frames: usize,
    /// Times the image tracker reported a loss before its next detection step.
    pub tracker_losses: usize,
    /// Times the image tracker was started or restarted on a leader box.
    pub tracker_starts: usize,
    /// People at detection frames that count for recall (≥ 50 % visible, ≤ 8 m).
    pub people_judged: usize,
    /// Of those, the ones a detection found.
    pub people_found: usize,
    /// Detections made.
    pub detections: usize,
    /// Detections on a person (any visibility).
    pub detections_on_people: usize,
    /// `people_found / people_judged`.
    pub detector_recall: Option<f64>,
    /// The same by depth band: 0–2, 2–4, 4–6 and 6–8 m.
    pub recall_by_depth: Vec<DepthBand>,
    /// `detections_on_people / detections`.
    pub detector_precision: Option<f64>,
    /// Frames after the bootstrap with a leader box.
    pub leader_box_frames: usize,
    /// Of those, frames whose leader box shows someone other than the leader best.
    pub leader_box_on_other: usize,
    /// Of those, frames whose leader box shows nobody (the background).
    pub leader_box_on_nobody: usize,
    /// Pipeline time of the frames that ran the detector (ms).
    pub detection_frame_ms: Option<TimingStats>,
    /// Pipeline time of the other frames (ms).
    pub tracker_frame_ms: Option<TimingStats>,
}

/// The detector's recall over the people at one range of depths.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct DepthBand {
    /// Nearest depth of the band (m).
    pub from_m: f64,
    /// Farthest depth of the band (m).
    pub to_m: f64,
    /// People judged in the band.
    pub judged: usize,
    /// Of those, the ones a detection found.
    pub found: usize,
}

/// Width of the recall's depth bands (m).
const DEPTH_BAND_M: f64 = 2.0;

/// Accumulates a [`VisionScore`] frame by frame.
#[derive(Debug, Default)]
pub(super) struct VisionScorer {
    score: VisionScore,
    detection_ms: Vec<f64>,
    detection_cpu_ms: Vec<f64>,
    tracker_ms: Vec<f64>,
    tracker_cpu_ms: Vec<f64>,
    last_counts: IdentifierCounts,
}

impl VisionScorer {
    /// Scores one frame: `estimate` is what the identification made of it, `counts` the
    /// identification's counters after it, `truth` the renderer's, `wall_ms` and
    /// `cpu_ms` its time.
    pub(super) fn frame(
        &mut self,
        estimate: Option<&LeaderEstimate>,
        counts: IdentifierCounts,
        truth: &CameraTruth,
        wall_ms: f64,
        cpu_ms: Option<f64>,
    ) {
        let s = &mut self.score;
        s.frames += 1;
        let detected = counts.detection_frames > self.last_counts.detection_frames;
        self.last_counts = counts;
        let (wall, cpu) = if detected {
            (&mut self.detection_ms, &mut self.detection_cpu_ms)
        } else {
            (&mut self.tracker_ms, &mut self.tracker_cpu_ms)
        };
        wall.push(wall_ms);
        cpu.extend(cpu_ms);
        let Some(estimate) = estimate else {
            return;
        };
        if detected {
            let boxes: Vec<BoxPx> = estimate.candidates.iter().map(|c| c.bbox).collect();
            s.detections += boxes.len();
            s.detections_on_people += boxes
                .iter()
                .filter(|b| {
                    truth
                        .labels
                        .iter()
                        .any(|l| l.true_box.iou(b) >= DETECTION_MATCH_IOU)
                })
                .count();
            let judged = truth.labels.iter().filter(|l| {
                matches!(l.source, ObservationSource::Person(_))
                    && l.visible_fraction >= RECALL_MIN_VISIBLE
                    && l.true_depth_m <= RECALL_MAX_DEPTH_M
            });
            if s.recall_by_depth.is_empty() {
                let bands = (RECALL_MAX_DEPTH_M / DEPTH_BAND_M).ceil() as usize;
                s.recall_by_depth = (0..bands)
                    .map(|i| DepthBand {
                        from_m: i as f64 * DEPTH_BAND_M,
                        to_m: ((i + 1) as f64 * DEPTH_BAND_M).min(RECALL_MAX_DEPTH_M),
                        ..DepthBand::default()
                    })
                    .collect();
            }
            for label in judged {
                let found = boxes
                    .iter()
                    .any(|b| label.true_box.iou(b) >= DETECTION_MATCH_IOU);
                s.people_judged += 1;
                s.people_found += usize::from(found);
                let band = ((label.true_depth_m.max(0.0) / DEPTH_BAND_M) as usize)
                    .min(s.recall_by_depth.len() - 1);
                s.recall_by_depth[band].judged += 1;
                s.recall_by_depth[band].found += usize::from(found);
            }
        }
        if estimate.phase == Phase::Following
            && let Some(leader) = &estimate.leader
        {
            s.leader_box_frames += 1;
            let best = truth
                .labels
                .iter()
                .map(|l| (l, l.true_box.iou(&leader.bbox)))
                .filter(|(_, iou)| *iou >= LEADER_BOX_MATCH_IOU)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            match best {
                None => s.leader_box_on_nobody += 1,
                Some((l, _)) if !matches!(l.source, ObservationSource::Person(id) if id.is_leader()) => {
                    s.leader_box_on_other += 1
                }
                Some(_) => {}
            }
        }
    }

    pub(super) fn finish(mut self) -> VisionScore {
        let s = &mut self.score;
        s.tracker_frames = self.last_counts.tracker_frames;
        s.tracker_losses = self.last_counts.tracker_losses;
        s.tracker_starts = self.last_counts.tracker_starts;
        s.detection_frames = self.last_counts.detection_frames;
        s.detector_recall =
            (s.people_judged > 0).then(|| s.people_found as f64 / s.people_judged as f64);
        s.detector_precision =
            (s.detections > 0).then(|| s.detections_on_people as f64 / s.detections as f64);
        s.detection_frame_ms = TimingStats::of(&self.detection_ms, &self.detection_cpu_ms);
        s.tracker_frame_ms = TimingStats::of(&self.tracker_ms, &self.tracker_cpu_ms);
        self.score
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use footsteps_core::Timestamp;
    use footsteps_sim::{ObservationLabel, PersonId};
    use footsteps_vision::identify::{BoxSource, Candidate, LeaderBox, Verdict};

    fn label(id: u32, bbox: BoxPx, visible: f64, depth_m: f64) -> ObservationLabel {
        ObservationLabel {
            source: ObservationSource::Person(PersonId(id)),
            true_box: bbox,
            visible_fraction: visible,
            true_depth_m: depth_m,
        }
    }

    fn estimate(boxes: &[BoxPx], leader: Option<BoxPx>) -> LeaderEstimate {
        LeaderEstimate {
            stamp: Timestamp::ZERO,
            phase: Phase::Following,
            leader: leader.map(|bbox| LeaderBox {
                bbox,
                source: BoxSource::Detection,
                confidence: 0.9,
            }),
            candidates: boxes
                .iter()
                .map(|&bbox| Candidate {
                    bbox,
                    verdict: Verdict::Stranger,
                    leader_probability: None,
                })
                .collect(),
        }
    }

    #[test]
    fn recall_counts_only_people_mostly_visible_and_near_and_precision_every_box() {
        let leader = BoxPx::new(100.0, 100.0, 60.0, 200.0);
        let other = BoxPx::new(300.0, 120.0, 50.0, 160.0);
        let hidden = BoxPx::new(500.0, 120.0, 20.0, 160.0);
        let far = BoxPx::new(20.0, 200.0, 10.0, 30.0);
        let truth = CameraTruth {
            stamp: Timestamp::ZERO,
            labels: vec![
                label(0, leader, 1.0, 2.0),
                label(1, other, 0.9, 4.0),
                label(2, hidden, 0.3, 3.0),
                label(3, far, 1.0, 9.0),
            ],
            missed: vec![],
        };
        let background = BoxPx::new(400.0, 0.0, 40.0, 100.0);
        let mut scorer = VisionScorer::default();
        let counts = IdentifierCounts {
            detection_frames: 1,
            ..IdentifierCounts::default()
        };
        scorer.frame(
            Some(&estimate(&[leader, hidden, background], Some(other))),
            counts,
            &truth,
            50.0,
            Some(48.0),
        );
        let s = scorer.finish();
        // Judged: the leader and `other`; only the leader was found.
        assert_eq!((s.people_judged, s.people_found), (2, 1));
        assert_eq!(s.detector_recall, Some(0.5));
        let bands: Vec<(usize, usize)> = s
            .recall_by_depth
            .iter()
            .map(|b| (b.judged, b.found))
            .collect();
        assert_eq!(
            bands,
            [(0, 0), (1, 1), (1, 0), (0, 0)],
            "the leader at 2 m, `other` at 4 m"
        );
        // The box on the barely visible person is right; the background's is not.
        assert_eq!((s.detections, s.detections_on_people), (3, 2));
        assert_eq!(s.leader_box_on_other, 1);
        assert_eq!(s.detection_frame_ms.map(|t| t.count), Some(1));
        assert!(s.tracker_frame_ms.is_none());
    }

    #[test]
    fn a_frame_without_a_detection_step_is_a_tracker_frame_and_judges_no_recall() {
        let leader = BoxPx::new(100.0, 100.0, 60.0, 200.0);
        let truth = CameraTruth {
            stamp: Timestamp::ZERO,
            labels: vec![label(0, leader, 1.0, 2.0)],
            missed: vec![],
        };
        let mut scorer = VisionScorer::default();
        scorer.frame(
            Some(&estimate(&[], Some(BoxPx::new(400.0, 0.0, 60.0, 200.0)))),
            IdentifierCounts::default(),
            &truth,
            5.0,
            None,
        );
        let s = scorer.finish();
        assert_eq!(s.people_judged, 0);
        assert_eq!(s.detector_recall, None);
        assert_eq!(s.leader_box_on_nobody, 1);
        assert_eq!(s.tracker_frame_ms.map(|t| t.count), Some(1));
    }
}
