//! The leader identification state machine: on synthetic observations (simulator input)
//! with a colour embedder, and on the real tennis frames with the real networks.

#![allow(clippy::unwrap_used)]

mod common;

use std::sync::Arc;

use footsteps_core::{
    BoxPx, CameraIntrinsics, PersonObservation, PersonObservations, RgbImage, Timestamp,
};
use footsteps_vision::embed::{AppearanceEmbedder, EmbedError, Embedding, l2_normalised};
use footsteps_vision::identify::{
    BoxSource, IdentifierParams, IdentifyError, LeaderIdentifier, LeaderPrior, Phase, Verdict,
};
use footsteps_vision::reid::{Gallery, KnnParams, KnnRecogniser};

/// Embeds a crop as its normalised mean colour: enough to tell uniformly coloured people apart.
struct ColourEmbedder;

impl AppearanceEmbedder for ColourEmbedder {
    fn dim(&self) -> usize {
        3
    }
    fn embed(&mut self, crops: &[&RgbImage]) -> Result<Vec<Embedding>, EmbedError> {
        Ok(crops
            .iter()
            .map(|c| {
                let mut m = [0.0f32; 3];
                for p in c.pixels() {
                    for (acc, v) in m.iter_mut().zip(p.0) {
                        *acc += f32::from(v) + 1.0;
                    }
                }
                l2_normalised(m.to_vec()).unwrap()
            })
            .collect())
    }
}

fn person(x: f64, w: f64, colour: [u8; 3]) -> PersonObservation {
    PersonObservation {
        bbox: BoxPx::new(x, 100.0, w, 2.0 * w),
        depth_m: Some(2.0),
        score: 0.9,
        crop: Some(Arc::new(RgbImage::from_pixel(8, 16, image::Rgb(colour)))),
    }
}

fn frame(t: f64, people: Vec<PersonObservation>) -> PersonObservations {
    PersonObservations {
        stamp: Timestamp::from_secs_f64(t),
        intrinsics: CameraIntrinsics {
            width_px: 640,
            height_px: 480,
            fx: 500.0,
            fy: 500.0,
            cx: 320.0,
            cy: 240.0,
        },
        observations: people,
    }
}

const RED: [u8; 3] = [200, 30, 30];
const BLUE: [u8; 3] = [30, 30, 200];
const GREEN: [u8; 3] = [30, 200, 30];

fn identifier() -> LeaderIdentifier {
    let gallery = Gallery::from_embeddings(vec![
        l2_normalised(vec![31.0, 31.0, 201.0]).unwrap(),
        l2_normalised(vec![201.0, 201.0, 31.0]).unwrap(),
    ])
    .unwrap();
    let knn = KnnRecogniser::new(
        KnnParams {
            k: 3,
            ..KnnParams::default()
        },
        gallery,
    )
    .unwrap();
    let params = IdentifierParams {
        bootstrap_s: 1.0,
        ..IdentifierParams::default()
    };
    LeaderIdentifier::new(params, knn, Box::new(ColourEmbedder)).unwrap()
}

#[test]
fn bootstrap_then_follow_with_the_gate_and_the_knn() {
    let mut id = identifier();
    // Bootstrap: the red leader is the largest box, a blue stranger stands aside.
    for i in 0..=10 {
        let t = 0.1 * f64::from(i);
        let est = id
            .step_observations(
                &frame(t, vec![person(300.0, 100.0, RED), person(50.0, 60.0, BLUE)]),
                None,
            )
            .unwrap();
        assert_eq!(est.phase, Phase::Bootstrap);
        assert_eq!(est.leader.unwrap().source, BoxSource::Bootstrap);
        assert_eq!(est.candidates[1].verdict, Verdict::BootstrapOther);
    }
    assert_eq!(id.phase(), Phase::Following);
    assert_eq!(id.recogniser().num_positives(), 11);
    // Following: a green stranger walks right next to the leader (inside the gate) and a
    // larger blue one far away (outside the gate).
    let est = id
        .step_observations(
            &frame(
                1.2,
                vec![
                    person(330.0, 100.0, GREEN),
                    person(305.0, 100.0, RED),
                    person(0.0, 150.0, BLUE),
                ],
            ),
            None,
        )
        .unwrap();
    let leader = est.leader.unwrap();
    assert_eq!(leader.source, BoxSource::Detection);
    assert_eq!(leader.bbox.x, 305.0);
    assert_eq!(est.candidates[0].verdict, Verdict::Stranger);
    assert_eq!(est.candidates[1].verdict, Verdict::Leader);
    assert_eq!(est.candidates[2].verdict, Verdict::OutsideGate);
    // The stranger at the same place is not re-evaluated at the next step.
    let est = id
        .step_observations(
            &frame(
                1.4,
                vec![person(331.0, 100.0, GREEN), person(310.0, 100.0, RED)],
            ),
            None,
        )
        .unwrap();
    assert_eq!(est.candidates[0].verdict, Verdict::PreviouslyRejected);
    assert_eq!(est.leader.unwrap().bbox.x, 310.0);
    // The leader vanishes for 3 s: the gate grows with t (eq. 2) and catches the leader
    // again 140 px away (3000 ms · 0.05 · 1² = 150 px; the floor is 0.5 widths = 50 px).
    let est = id.step_observations(&frame(2.0, vec![]), None).unwrap();
    assert!(est.leader.is_none());
    let est = id
        .step_observations(&frame(4.4, vec![person(450.0, 100.0, RED)]), None)
        .unwrap();
    assert_eq!(est.leader.unwrap().bbox.x, 450.0);
}

#[test]
fn a_prior_moves_the_gate_and_breaks_ties() {
    let mut id = identifier();
    for i in 0..=10 {
        id.step_observations(
            &frame(0.1 * f64::from(i), vec![person(300.0, 100.0, RED)]),
            None,
        )
        .unwrap();
    }
    // Two red people: without a prior both are in reach far away; the prior picks the one
    // it predicts.
    let prior = LeaderPrior {
        centre_px: (560.0, 200.0),
        radius_px: Some(100.0),
    };
    let est = id
        .step_observations(
            &frame(
                1.2,
                vec![person(300.0, 100.0, RED), person(510.0, 100.0, RED)],
            ),
            Some(prior),
        )
        .unwrap();
    assert_eq!(est.leader.unwrap().bbox.x, 510.0);
    assert_eq!(est.candidates[0].verdict, Verdict::OutsideGate);
}

#[test]
fn time_going_backwards_and_bad_params_are_errors() {
    let mut id = identifier();
    id.step_observations(&frame(1.0, vec![person(300.0, 100.0, RED)]), None)
        .unwrap();
    let err = id.step_observations(&frame(0.5, vec![]), None).unwrap_err();
    assert!(
        matches!(err, IdentifyError::TimeWentBackwards { .. }),
        "{err}"
    );
    let knn = KnnRecogniser::new(KnnParams::default(), Gallery::default()).unwrap();
    let params = IdentifierParams {
        detect_every: 0,
        ..IdentifierParams::default()
    };
    assert!(LeaderIdentifier::new(params, knn.clone(), Box::new(ColourEmbedder)).is_err());
    // step_frame without a detector is a clear error.
    let mut id =
        LeaderIdentifier::new(IdentifierParams::default(), knn, Box::new(ColourEmbedder)).unwrap();
    let err = id
        .step_frame(Timestamp::ZERO, &RgbImage::new(4, 4), None)
        .unwrap_err();
    assert!(err.to_string().contains("detector"), "{err}");
}

#[test]
fn the_real_pipeline_follows_the_tennis_player() {
    use footsteps_vision::detect::{
        DetectorParams, PersonDetector, SsdDetector, image_files_in, load_rgb,
    };
    use footsteps_vision::embed::MobileNetEmbedder;
    use footsteps_vision::track::TrackerKind;
    common::ensure_models();
    let mut embedder = MobileNetEmbedder::new(8).unwrap();
    let gallery = Gallery::from_dir(&common::testdata("gallery"), &mut embedder).unwrap();
    let knn = KnnRecogniser::new(KnnParams::default(), gallery).unwrap();
    let params = IdentifierParams {
        bootstrap_s: 0.1,
        detect_every: 3,
        ..IdentifierParams::default()
    };
    let mut id = LeaderIdentifier::new(params, knn, Box::new(embedder))
        .unwrap()
        .with_detector(Box::new(
            SsdDetector::new(DetectorParams::default()).unwrap(),
        ))
        .with_tracker(TrackerKind::Csrt.create());
    let mut reference = SsdDetector::new(DetectorParams::default()).unwrap();
    let files = image_files_in(&common::testdata("tennis")).unwrap();
    let mut sources = Vec::new();
    for (i, f) in files.iter().enumerate() {
        let img = load_rgb(f).unwrap();
        let est = id
            .step_frame(Timestamp::from_secs_f64(i as f64 / 30.0), &img, None)
            .unwrap();
        let truth = reference.detect(&img).unwrap().first().map(|d| d.bbox);
        eprintln!(
            "frame {i}: {:?} {:?} vs detection {truth:?}",
            est.phase, est.leader
        );
        // The detector misses the player on some blurred frames; only a detection step
        // on such a frame may come back empty.
        let Some(leader) = est.leader else { continue };
        if let Some(truth) = truth {
            let iou = leader.bbox.iou(&truth);
            assert!(
                iou > 0.5,
                "frame {i}: leader box {:?} vs detection {truth:?}",
                leader.bbox
            );
        }
        sources.push(leader.source);
    }
    // The detector (score ≥ 0.5) misses the player on frames 3, 4 and 11.
    assert!(
        sources.len() >= 9,
        "a leader in only {} of 12 frames",
        sources.len()
    );
    assert!(sources.contains(&BoxSource::Bootstrap));
    assert!(sources.contains(&BoxSource::Detection));
    assert!(sources.contains(&BoxSource::Tracker));
}

/// Counts the crops it embeds, shared with the test through an `Arc`.
struct CountingEmbedder(Arc<std::sync::atomic::AtomicUsize>);

impl AppearanceEmbedder for CountingEmbedder {
    fn dim(&self) -> usize {
        3
    }
    fn embed(&mut self, crops: &[&RgbImage]) -> Result<Vec<Embedding>, EmbedError> {
        self.0
            .fetch_add(crops.len(), std::sync::atomic::Ordering::SeqCst);
        ColourEmbedder.embed(crops)
    }
}

#[test]
fn following_embeds_only_the_boxes_it_must_judge() {
    use std::sync::atomic::Ordering;
    let count = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let gallery = Gallery::from_embeddings(vec![
        l2_normalised(vec![31.0, 31.0, 201.0]).unwrap(),
        l2_normalised(vec![201.0, 201.0, 31.0]).unwrap(),
    ])
    .unwrap();
    let knn = KnnRecogniser::new(
        KnnParams {
            k: 3,
            ..KnnParams::default()
        },
        gallery,
    )
    .unwrap();
    let params = IdentifierParams {
        bootstrap_s: 1.0,
        ..IdentifierParams::default()
    };
    let mut id =
        LeaderIdentifier::new(params, knn, Box::new(CountingEmbedder(count.clone()))).unwrap();
    for i in 0..=10 {
        let people = vec![person(300.0, 100.0, RED), person(50.0, 60.0, BLUE)];
        id.step_observations(&frame(0.1 * f64::from(i), people), None)
            .unwrap();
    }
    // Bootstrap embeds the leader every frame (11 positives) and the bystander, who does
    // not move, once.
    assert_eq!(count.load(Ordering::SeqCst), 12);
    assert_eq!(id.recogniser().num_positives(), 11);
    assert_eq!(id.phase(), Phase::Following);
    // A stranger beside the leader (judged: embedded) and one far away (outside the
    // gate: not embedded).
    let people = vec![
        person(330.0, 100.0, GREEN),
        person(305.0, 100.0, RED),
        person(0.0, 150.0, BLUE),
    ];
    let est = id.step_observations(&frame(1.2, people), None).unwrap();
    assert_eq!(est.candidates[0].verdict, Verdict::Stranger);
    assert_eq!(est.candidates[2].verdict, Verdict::OutsideGate);
    assert_eq!(count.load(Ordering::SeqCst), 14);
    // The rejected stranger is not re-evaluated, so not embedded again: only the leader.
    let people = vec![person(331.0, 100.0, GREEN), person(310.0, 100.0, RED)];
    let est = id.step_observations(&frame(1.4, people), None).unwrap();
    assert_eq!(est.candidates[0].verdict, Verdict::PreviouslyRejected);
    assert_eq!(est.leader.unwrap().bbox.x, 310.0);
    assert_eq!(count.load(Ordering::SeqCst), 15);
}

/// Once the caller has lost the leader, the drift gate around their last box is stale:
/// after `forget_position` every box is judged by appearance, so the leader found at the
/// other side of the image is taken back and a stranger there is still refused.
#[test]
fn after_forget_position_the_leader_is_found_anywhere_in_the_image() {
    let trained = || {
        let mut id = identifier();
        for i in 0..=10 {
            id.step_observations(
                &frame(0.1 * f64::from(i), vec![person(300.0, 100.0, RED)]),
                None,
            )
            .unwrap();
        }
        assert_eq!(id.phase(), Phase::Following);
        id
    };
    // Two seconds later the leader stands 250 px away: outside the gate around the last box.
    let far = || {
        frame(
            3.0,
            vec![person(50.0, 60.0, RED), person(560.0, 60.0, GREEN)],
        )
    };
    let est = trained().step_observations(&far(), None).unwrap();
    assert!(est.leader.is_none());
    assert_eq!(est.candidates[0].verdict, Verdict::OutsideGate);
    let mut id = trained();
    id.forget_position();
    assert_eq!(id.last_leader_box(), None);
    let est = id.step_observations(&far(), None).unwrap();
    assert_eq!(est.leader.unwrap().bbox.x, 50.0);
    assert_eq!(est.candidates[0].verdict, Verdict::Leader);
    assert_eq!(est.candidates[1].verdict, Verdict::Stranger);
}
