//! Trackers on real video: `testdata/track/tennis` holds every second frame of
//! `../shared/data/video/tennis` (854 × 480, one player swinging and moving) plus the
//! last one (69), at JPEG quality 50. The initial box is the SSD person detector's box
//! on frame 0, and its boxes on frames 20, 40 and 69 (TensorFlow's full graph) are the
//! truth the tracked box is compared with.

#![allow(clippy::unwrap_used)]

mod track_support;

use footsteps_core::BoxPx;
use footsteps_vision::track::TrackerKind;
use track_support::{load_frames, run, testdata};

/// (frame number, detector box) from `detections.txt`.
fn detections() -> Vec<(usize, BoxPx)> {
    std::fs::read_to_string(testdata("tennis").join("detections.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|s| s.trim().parse().unwrap()).collect();
            (v[0] as usize, BoxPx::new(v[1], v[2], v[3], v[4]))
        })
        .collect()
}

/// IoU with the detector at frames 20, 40 and 69, and the number of lost frames.
fn ious(kind: TrackerKind) -> (Vec<f64>, usize) {
    let frames = load_frames(&testdata("tennis"));
    let dets = detections();
    let images: Vec<_> = frames.iter().map(|(_, f)| f.clone()).collect();
    let outcomes = run(kind.create().as_mut(), &images, dets[0].1);
    let mut out = Vec::new();
    for &(frame, truth) in &dets[1..] {
        let k = frames
            .iter()
            .position(|(stem, _)| stem.parse::<usize>().unwrap() == frame)
            .unwrap();
        out.push(outcomes[k - 1].bbox.iou(&truth));
    }
    (out, outcomes.iter().filter(|o| o.lost).count())
}

/// The player changes shape a lot (arms and racket out on frames 20 and 40, where the
/// detector's box is 1.8 times wider than on frame 0), so a tracker that keeps the
/// aspect ratio cannot reach a high IoU there; 0.4 still means "on the player".
#[test]
fn trackers_stay_on_the_player() {
    for kind in TrackerKind::ALL {
        let (iou, lost) = ious(kind);
        println!("{kind}: IoU at frames 20, 40, 69 = {iou:.3?}, lost on {lost} frames");
        assert!(
            iou.iter().all(|&v| v >= 0.4),
            "{kind}: IoU at frames 20, 40, 69 = {iou:.3?}"
        );
        assert!(iou[2] >= 0.7, "{kind}: IoU at the last frame {:.3}", iou[2]);
        assert_eq!(lost, 0, "{kind}: the player is never occluded");
    }
}
