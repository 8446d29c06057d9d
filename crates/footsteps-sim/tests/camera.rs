//! Camera boxes against the pinhole formula, occlusion, detection rates and depth noise.
#![allow(clippy::unwrap_used)]

mod support;

use footsteps_core::{Message, Point2, Pose2, Twist};
use footsteps_sim::{
    CameraTruth, ObservationSource, PersonId, Scenario, Segment, SimMap, Simulator,
    polyline_segments,
};

/// Steps until the next camera frame and returns it with its truth.
fn frame(sim: &mut Simulator) -> (footsteps_core::PersonObservations, CameraTruth) {
    loop {
        let out = sim.step(Twist::ZERO);
        let mut truth = out.camera_truth.into_iter();
        for m in out.messages {
            if let Message::People(p) = m {
                return (p, truth.next().unwrap());
            }
        }
    }
}

fn big_room() -> SimMap {
    support::room(20.0)
}

#[test]
fn a_person_straight_ahead_projects_by_the_pinhole_formula() {
    // Camera optical centre: robot origin + 0.15 (LIDAR) + 0.05 m forward, 1.0 m high.
    let scenario = support::quiet(big_room(), Pose2::new(4.2, 0.0, 0.0));
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let k = sim.intrinsics();
    let (obs, truth) = frame(&mut sim);
    assert_eq!(obs.observations.len(), 1);
    assert_eq!(
        truth.labels[0].source,
        ObservationSource::Person(PersonId::LEADER)
    );
    let b = obs.observations[0].bbox;
    let z = 4.0;
    let r = 0.225;
    assert!((b.x - (k.cx - k.fx * r / z)).abs() < 1e-6, "left {}", b.x);
    assert!((b.x + b.w - (k.cx + k.fx * r / z)).abs() < 1e-6);
    assert!((b.y - (k.cy - k.fy * 0.75 / z)).abs() < 1e-6, "top {}", b.y);
    assert!(
        (b.y + b.h - (k.cy + k.fy * 1.0 / z)).abs() < 1e-6,
        "bottom {}",
        b.y + b.h
    );
    assert!((obs.observations[0].depth_m.unwrap() - (z - r)).abs() < 1e-9);
    assert!((truth.labels[0].visible_fraction - 1.0).abs() < 1e-12);
}

#[test]
fn an_off_axis_person_is_centred_where_its_centre_projects() {
    let scenario = support::quiet(big_room(), Pose2::new(5.2, -1.5, 0.0));
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let k = sim.intrinsics();
    let (obs, _) = frame(&mut sim);
    let (u, _) = obs.observations[0].bbox.centre();
    // Person at 1.5 m to the right (−y): camera x = +1.5 at depth 5.
    let expected = k.cx + k.fx * 1.5 / 5.0;
    // The billboard faces the camera, not the optical axis: a small asymmetry remains.
    assert!((u - expected).abs() < 1.0, "{u} vs {expected}");
}

#[test]
fn people_outside_the_field_of_view_or_behind_a_wall_are_not_seen() {
    // 69° HFOV: a person at 50° to the left is outside the image.
    let scenario = support::quiet(big_room(), Pose2::new(0.2 + 3.0 * 0.87, 3.0 * 0.92, 0.0));
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let (obs, truth) = frame(&mut sim);
    assert!(obs.observations.is_empty());
    assert!(
        truth.missed.is_empty(),
        "not in the image at all, so not missed either"
    );
    // A wall between the robot and the leader hides it entirely.
    let mut segments = support::room(20.0).segments().to_vec();
    segments.push(Segment::new(Point2::new(2.0, -1.0), Point2::new(2.0, 1.0)));
    let scenario = support::quiet(
        SimMap::from_segments("wall", segments),
        Pose2::new(4.2, 0.0, 0.0),
    );
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let (obs, truth) = frame(&mut sim);
    assert!(obs.observations.is_empty());
    assert_eq!(truth.missed, vec![PersonId::LEADER]);
}

#[test]
fn a_pedestrian_in_front_shrinks_the_leaders_box_or_hides_it() {
    let leader = Pose2::new(5.2, 0.0, 0.0);
    let box_with_occluder = |lateral: f64| {
        let mut scenario = support::quiet(big_room(), leader);
        scenario
            .pedestrians
            .push(support::standing("occluder", Pose2::new(2.7, lateral, 0.0)));
        let mut sim = Simulator::new(&scenario, 1).unwrap();
        let (obs, truth) = frame(&mut sim);
        let i = truth
            .labels
            .iter()
            .position(|l| l.source == ObservationSource::Person(PersonId::LEADER));
        (
            i.map(|i| (obs.observations[i].bbox, truth.labels[i].visible_fraction)),
            truth,
        )
    };
    let (full, _) = box_with_occluder(3.0);
    let (full_box, full_vis) = full.unwrap();
    assert!((full_vis - 1.0).abs() < 1e-12);
    // The occluder's body (radius 0.225, 2.5 m from the camera) covers the leader's left part.
    let (partial, _) = box_with_occluder(0.25);
    let (partial_box, partial_vis) = partial.unwrap();
    assert!(partial_vis > 0.3 && partial_vis < 0.9, "{partial_vis}");
    assert!(
        partial_box.w < full_box.w - 5.0,
        "{} vs {}",
        partial_box.w,
        full_box.w
    );
    assert!(
        (partial_box.x + partial_box.w - (full_box.x + full_box.w)).abs() < 1e-6,
        "the right edge stays"
    );
    // Straight in front it hides the leader completely.
    let (hidden, truth) = box_with_occluder(0.0);
    assert!(hidden.is_none());
    assert_eq!(truth.missed, vec![PersonId::LEADER]);
}

#[test]
fn misses_false_positives_and_depth_noise_follow_their_parameters() {
    let mut scenario = support::quiet(big_room(), Pose2::new(4.2, 0.0, 0.0));
    scenario.sensors.lidar.enabled = false;
    let c = &mut scenario.sensors.camera;
    c.miss_probability = 0.2;
    c.false_positives_per_frame = 0.5;
    c.box_noise_px = 3.0;
    c.depth_noise_base_m = 0.005;
    c.depth_noise_per_m2 = 0.004;
    let true_depth = 4.0 - 0.225;
    let sigma = 0.005 + 0.004 * true_depth * true_depth;
    let mut sim = Simulator::new(&scenario, 3).unwrap();
    let frames = 3000;
    let (mut detected, mut false_pos, mut depth_err, mut left_err) = (0, 0, Vec::new(), Vec::new());
    let k = sim.intrinsics();
    for _ in 0..frames {
        let (obs, truth) = frame(&mut sim);
        for (o, l) in obs.observations.iter().zip(&truth.labels) {
            match l.source {
                ObservationSource::Person(_) => {
                    detected += 1;
                    depth_err.push(o.depth_m.unwrap() - true_depth);
                    left_err.push(o.bbox.x - (k.cx - k.fx * 0.225 / 4.0));
                }
                ObservationSource::FalsePositive => false_pos += 1,
            }
        }
    }
    let miss_rate = 1.0 - detected as f64 / frames as f64;
    assert!((miss_rate - 0.2).abs() < 0.025, "miss rate {miss_rate}");
    let fp_rate = false_pos as f64 / frames as f64;
    assert!(
        (fp_rate - 0.5).abs() < 0.05,
        "false positives per frame {fp_rate}"
    );
    let stats = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (
            m,
            (v.iter().map(|e| (e - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt(),
        )
    };
    let (m, s) = stats(&depth_err);
    assert!(
        m.abs() < 0.004 && (s / sigma - 1.0).abs() < 0.07,
        "depth bias {m} std {s} vs {sigma}"
    );
    let (m, s) = stats(&left_err);
    assert!(
        m.abs() < 0.3 && (s / 3.0 - 1.0).abs() < 0.07,
        "box edge bias {m} std {s}"
    );
}

#[test]
fn depth_is_missing_beyond_ten_metres_and_observations_carry_the_right_crops() {
    let mut scenario = support::quiet(big_room(), Pose2::new(11.5, 0.0, 0.0));
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let (obs, _) = frame(&mut sim);
    assert_eq!(obs.observations.len(), 1);
    assert_eq!(obs.observations[0].depth_m, None);

    let reid = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../testdata/reid");
    scenario.appearance = footsteps_sim::AppearanceBank::load_dir(&reid).unwrap();
    scenario.leader = support::standing("leader", Pose2::new(4.2, 0.5, 0.0));
    scenario.leader.behaviour = footsteps_sim::Behaviour::Route(vec![footsteps_sim::Waypoint {
        position: Point2::new(4.2, 0.5),
        speed_m_s: 1.0,
        stop_s: 0.0,
    }]);
    scenario.leader.appearance = Some("p".into());
    let mut other = support::standing("other", Pose2::new(4.2, -0.6, 0.0));
    other.appearance = Some("n05".into());
    scenario.pedestrians.push(other);
    // Without jitter every crop is one of its identity's real pictures.
    scenario.sensors.camera.crop_variants = 0;
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let bank = &scenario.appearance;
    assert_eq!(bank.crops("p").unwrap().len(), 14);
    let mut distinct = std::collections::BTreeSet::new();
    for _ in 0..40 {
        let (obs, truth) = frame(&mut sim);
        assert_eq!(obs.observations.len(), 2);
        for (o, l) in obs.observations.iter().zip(&truth.labels) {
            let crop = o.crop.as_ref().unwrap();
            let identity = if l.source == ObservationSource::Person(PersonId::LEADER) {
                "p"
            } else {
                "n05"
            };
            let k = bank
                .crops(identity)
                .unwrap()
                .iter()
                .position(|c| **c == **crop);
            assert!(
                k.is_some(),
                "a {identity} observation carries a {identity} crop"
            );
            distinct.insert((identity, k));
        }
    }
    assert!(
        distinct.len() > 8,
        "crops are drawn at random: {distinct:?}"
    );
}

#[test]
fn the_scenario_file_can_pitch_the_camera() {
    let text = std::fs::read_to_string(
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/hallway.toml"),
    )
    .unwrap()
        + "\n[sensors.mounts]\ncamera_pitch_down_rad = 0.2\n";
    let path =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/pitched.toml");
    let scenario = Scenario::from_toml_str(&text, &path).unwrap();
    let r = scenario.sensors.mounts.lidar_from_camera.rotation;
    // The optical axis (third column) points forward and down.
    assert!((r[0][2] - 0.2f64.cos()).abs() < 1e-12 && (r[2][2] + 0.2f64.sin()).abs() < 1e-12);
    let _ = polyline_segments(&[], false);
}
