//! End-to-end: the whole pipeline in the simulator's loop on the paper's scenarios
//! (issue 6). Each run asserts the following error against the leader's true footsteps,
//! the absence of collisions and of identity switches to a pedestrian.

use footsteps::run::{PipelineRun, RunOptions, RunReport, build_identifier, run_pipeline};
use footsteps_sim::Scenario;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(scenario: &str, seed: u64, cnn: bool) -> RunReport {
    run_keeping_traces(scenario, seed, cnn, false).report
}

fn run_keeping_traces(scenario: &str, seed: u64, cnn: bool, keep_traces: bool) -> PipelineRun {
    let scenario =
        Scenario::load(&repo().join("scenarios").join(scenario)).expect("scenario loads");
    let options = RunOptions {
        seed,
        keep_traces,
        ..RunOptions::default()
    };
    let identifier = cnn.then(|| {
        footsteps_vision::models::ensure_models().expect("model files (scripts/fetch-models.sh)");
        let params = footsteps::follower::FollowerParams::default();
        build_identifier(
            &repo().join("testdata/vision/gallery"),
            params.identifier,
            params.knn,
            params.embedder_input_px,
        )
        .expect("CNN recogniser")
    });
    run_pipeline(&scenario, &options, identifier, |_| {}).expect("run")
}

fn check(report: &RunReport, p95_m: f64, max_m: f64) {
    let context = format!("{} seed {}: {report:#?}", report.scenario, report.seed);
    assert!(
        report.error_samples > 500,
        "the robot never moved: {context}"
    );
    assert!(
        report.error_p95_m.is_some_and(|e| e <= p95_m),
        "p95 {:?} > {p95_m}: {context}",
        report.error_p95_m
    );
    assert!(
        report.error_max_m.is_some_and(|e| e <= max_m),
        "max {:?} > {max_m}: {context}",
        report.error_max_m
    );
    assert_eq!(report.collisions, 0, "{context}");
    assert_eq!(report.identity_switches, 0, "{context}");
    assert!(report.path_length_m > 10.0, "{context}");
}

#[test]
fn hallway_follows_the_footsteps_over_several_seeds() {
    for seed in [1, 2, 3] {
        let report = run("hallway.toml", seed, false);
        check(&report, 0.10, 0.20);
        assert_eq!(report.faults, 0, "{report:#?}");
    }
}

#[test]
fn hallway_with_the_cnn_in_the_loop() {
    let report = run("hallway.toml", 1, true);
    check(&report, 0.10, 0.20);
}

#[test]
fn crossing_pedestrian_does_not_steal_the_track() {
    for seed in [1, 2, 3] {
        let report = run("b_crossing.toml", seed, false);
        check(&report, 0.10, 0.20);
        assert!(report.expected.iter().all(|e| e.met), "{report:#?}");
    }
}

#[test]
fn right_turn_keeps_the_leader_through_the_blind_spot() {
    for seed in [1, 2, 3] {
        let report = run("c_right_turn.toml", seed, false);
        check(&report, 0.10, 0.20);
        assert!(report.leader_recovered, "{report:#?}");
        assert!(
            report.fusion_seconds["lidar_only"] > 0.0,
            "the leader never left the camera cone: {report:#?}"
        );
    }
}

#[test]
fn same_seed_gives_the_same_run() {
    let a = run("hallway.toml", 7, false);
    let b = run("hallway.toml", 7, false);
    assert_eq!(
        a.error_rms_m.map(f64::to_bits),
        b.error_rms_m.map(f64::to_bits)
    );
    assert_eq!(a.path_length_m.to_bits(), b.path_length_m.to_bits());
    assert_eq!(a.fusion_seconds, b.fusion_seconds);
}

#[test]
fn a_companion_covering_the_leader_does_not_steal_the_track() {
    // Seeds 1 and 9 once rode the companion's leg off the leader.
    for seed in [1, 9] {
        let report = run("a_occlusion.toml", seed, false);
        check(&report, 0.10, 0.20);
        assert!(report.expected.iter().all(|e| e.met), "{report:#?}");
    }
}

#[test]
fn a_closing_door_stops_the_robot_and_the_leader_is_found_beyond_it() {
    for seed in [1, 2] {
        let report = run("d_obstacle.toml", seed, false);
        check(&report, 0.10, 0.20);
        assert!(report.expected.iter().all(|e| e.met), "{report:#?}");
        assert_eq!(report.faults, 0, "{report:#?}");
        // The leader is re-acquired beyond the door: the path reaches their waiting spot.
        assert!(report.path_length_m > 20.0, "{report:#?}");
    }
}

#[test]
fn the_teach_loop_is_followed_to_its_end() {
    // Seed 3 once lost the leader behind a table for good.
    let report = run("g_teach_repeat.toml", 3, false);
    check(&report, 0.10, 0.20);
    assert!(report.expected.iter().all(|e| e.met), "{report:#?}");
}

/// The lab's bars over its first 20 seeds. The colleague whom the social force model walks
/// past the leader (within a shoulder's width, head-on) takes the leader's track in about
/// half the runs (docs/EVALUATION.md: 9 switches in 20 runs, no collision); global
/// nearest neighbour hands the colleague's detection to the leader where both gates
/// overlap, and JPDA is the model for it. Run with
/// `cargo test -p footsteps --test pipeline_scenarios -- --ignored`.
#[test]
#[ignore = "known failure: the colleague walking past the leader takes the track (issue 18)"]
fn the_lab_colleague_walking_past_the_leader_does_not_take_the_track() {
    for seed in 1..=20 {
        let report = run("lab.toml", seed, false);
        check(&report, 0.10, 0.20);
        assert!(report.path_length_m > 15.0, "the walk is 16 m: {report:#?}");
        assert!(report.fusion_seconds["lost"] < 8.0, "{report:#?}");
    }
}

#[test]
fn a_leader_running_far_ahead_stays_tracked_by_the_lidar() {
    // 9–12 m ahead a 12 cm leg spans fewer than three beams of 0.3°: with three returns
    // needed everywhere the leader was dropped on many of those scans, the track coasted
    // 2–3 s per run and seeds 5 and 12 left the bars (p95 0.100 and 0.127 m).
    for seed in [5, 12] {
        let report = run("f_too_fast.toml", seed, false);
        check(&report, 0.05, 0.10);
        assert!(report.expected.iter().all(|e| e.met), "{report:#?}");
        assert!(report.fusion_seconds["coasting"] < 0.5, "{report:#?}");
    }
}

#[test]
fn the_robot_rests_the_following_distance_from_a_standing_leader() {
    // The path ends short of a standing leader by its smoothing latency (0.8 m here); the
    // robot keeps its 1.5 m from the leader, not from the path's end (it rested 2.3 m away).
    let run = run_keeping_traces("hallway.toml", 1, false, true);
    check(&run.report, 0.10, 0.20);
    let (robot, leader) = (run.traces.robot.last(), run.traces.leader.last());
    let gap = robot.unwrap().distance(*leader.unwrap());
    assert!(
        (1.4..1.7).contains(&gap),
        "the robot rests {gap} m from the leader"
    );
}

#[test]
fn a_leader_who_walks_off_sideways_from_the_bootstrap_is_followed() {
    // The robot stands in the side corridor facing the hallway; the leader stands 1.8 m
    // in front of it for the bootstrap, then turns left and walks down the hallway. The
    // footsteps begin where the robot stands, so it drives to where the leader stood and
    // then along their walk, rather than waiting beside a path that starts elsewhere.
    let text = r#"
name = "walks_off_sideways"
description = "The leader turns 90 degrees after the bootstrap"
map = "../maps/hallway.toml"
appearance_dir = "../testdata/reid"
duration_s = 30.0
seed = 1

[robot]
start = [8.0, 2.6, -1.5708]

[leader]
appearance = "p"
start = [8.0, 0.8, -1.5708]
bootstrap_s = 5.0
speed_m_s = 1.0
route = [{ to = [9.0, 0.0] }, { to = [24.0, 0.0] }]
"#;
    let scenario = Scenario::from_toml_str(text, &repo().join("scenarios/walks_off_sideways.toml"))
        .expect("scenario parses");
    let options = RunOptions {
        seed: 1,
        ..RunOptions::default()
    };
    let report = run_pipeline(&scenario, &options, None, |_| {})
        .expect("run")
        .report;
    let context = format!("{report:#?}");
    assert!(
        report.error_samples > 500,
        "the robot never moved: {context}"
    );
    assert!(
        report.completion.is_some_and(|c| c >= 0.9),
        "completion {:?}: {context}",
        report.completion
    );
    assert!(
        report.error_max_m.is_some_and(|e| e <= 0.20),
        "max {:?}: {context}",
        report.error_max_m
    );
    assert_eq!(report.collisions, 0, "{context}");
}
