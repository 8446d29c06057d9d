//! The paper's vision loop closed in simulation: rendered frames through the SSD detector,
//! the image tracker between detections, the drift gate and the KNN, with the robot
//! following the estimate they feed.

use footsteps::follower::FollowerParams;
use footsteps::run::{RunOptions, build_identifier, run_pipeline};
use footsteps_sim::{CameraOutput, Scenario};
use footsteps_vision::detect::{DetectorParams, load_detector};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn rendered_frames_drive_the_detector_and_the_tracker_and_the_robot_follows_the_leader() {
    footsteps_vision::models::ensure_models().expect("model files (scripts/fetch-models.sh)");
    let mut scenario = Scenario::load(&repo().join("scenarios/hallway.toml")).unwrap();
    scenario.sensors.camera.output = CameraOutput::Images;
    // The bootstrap and 9 s of following.
    scenario.duration_s = 15.0;
    let params = FollowerParams::default();
    let detector = load_detector(params.inference_engine, DetectorParams::default())
        .expect("detector")
        .model;
    let identifier = build_identifier(
        &repo().join("testdata/vision/gallery"),
        params.identifier.clone(),
        params.knn.clone(),
        params.embedder_input_px,
    )
    .expect("CNN recogniser")
    .with_detector(detector)
    .with_tracker(params.image_tracker.create());
    let options = RunOptions {
        seed: 2,
        params,
        keep_traces: false,
        ..RunOptions::default()
    };
    let report = run_pipeline(&scenario, &options, Some(identifier), |_| {})
        .unwrap()
        .report;
    let context = format!("{report:#?}");
    let vision = report
        .vision
        .as_ref()
        .expect("a vision score with rendered frames");
    assert_eq!(vision.frames, 225, "15 s at 15 Hz: {context}");
    assert!(report.timing.contains_key("camera") && !report.timing.contains_key("people"));
    // The detector finds people in the frames, and what it finds is people.
    assert!(
        vision.people_found > 0 && vision.detector_precision.is_some_and(|p| p >= 0.9),
        "{context}"
    );
    // Between detection steps the image tracker carries the leader's box.
    assert!(
        vision.tracker_starts > 0 && vision.tracker_frames > 0,
        "{context}"
    );
    assert!(vision.leader_box_frames > 0, "{context}");
    assert_eq!(vision.leader_box_on_other, 0, "{context}");
    // The fused estimate is the leader, and the robot follows their footsteps.
    assert!(report.fusion_seconds["fused"] > 1.0, "{context}");
    assert_eq!(report.identity_switches, 0, "{context}");
    assert_eq!(report.collisions, 0, "{context}");
    assert!(report.error_max_m.is_some_and(|e| e <= 0.20), "{context}");
}
