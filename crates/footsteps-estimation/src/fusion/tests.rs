use super::*;

fn t(secs: f64) -> Timestamp {
    Timestamp::from_secs_f64(secs)
}

/// Runs one step with the robot standing still and no prior.
fn still(
    fsm: &mut LeaderFusion,
    secs: f64,
    clusters: &[Point2],
    camera: Option<Point2>,
) -> FusionOutput {
    moving(fsm, secs, clusters, camera, Pose2::IDENTITY)
}

fn moving(
    fsm: &mut LeaderFusion,
    secs: f64,
    clusters: &[Point2],
    camera: Option<Point2>,
    motion: Pose2,
) -> FusionOutput {
    let input = FusionInput {
        stamp: t(secs),
        clusters_in_lidar: clusters,
        clusters_partly_hidden: &[],
        camera_in_lidar: camera,
        prev_lidar_from_lidar: motion,
        prior_in_lidar: None,
    };
    fsm.step(&input).unwrap()
}

/// A fused FSM tracking a leader standing at `leader` after a default bootstrap at 10 Hz.
fn bootstrapped(leader: Point2) -> (LeaderFusion, f64) {
    let mut fsm = LeaderFusion::new(FusionParams::default()).unwrap();
    let mut secs = 0.0;
    while fsm.state() == FusionState::Confirming {
        still(
            &mut fsm,
            secs,
            &[Point2::new(1.0, 2.5), leader],
            Some(leader + Point2::new(0.1, -0.05)),
        );
        secs += 0.1;
        assert!(secs < 2.0, "bootstrap never finished");
    }
    (fsm, secs)
}

#[test]
fn bootstrap_elects_the_cluster_matching_the_box_after_enough_agreements() {
    let mut fsm = LeaderFusion::new(FusionParams::default()).unwrap();
    let leader = Point2::new(1.5, 0.1);
    let clusters = [Point2::new(1.0, 2.5), leader];
    for k in 0..5 {
        let out = still(
            &mut fsm,
            0.1 * k as f64,
            &clusters,
            Some(leader + Point2::new(0.2, 0.0)),
        );
        assert_eq!(out.state, FusionState::Confirming, "step {k}");
    }
    let out = still(
        &mut fsm,
        0.5,
        &clusters,
        Some(leader + Point2::new(0.2, 0.0)),
    );
    assert_eq!(out.state, FusionState::Fused);
    assert_eq!(out.cluster_index, Some(1));
    assert_eq!(out.measurement_in_lidar, Some(leader));
}

#[test]
fn bootstrap_ignores_people_outside_the_front_cone_and_restarts_on_a_gap() {
    let mut fsm = LeaderFusion::new(FusionParams::default()).unwrap();
    let side = Point2::new(0.5, 2.0);
    for k in 0..20 {
        assert_eq!(
            still(&mut fsm, 0.1 * k as f64, &[side], Some(side)).state,
            FusionState::Confirming
        );
    }
    let leader = Point2::new(2.0, 0.0);
    for k in 20..24 {
        still(&mut fsm, 0.1 * k as f64, &[leader], Some(leader));
    }
    // One step without a box only pauses the count; half a second without one restarts it.
    still(&mut fsm, 2.4, &[leader], None);
    for k in 0..5 {
        still(&mut fsm, 2.5 + 0.1 * k as f64, &[leader], None);
    }
    for k in 30..35 {
        let out = still(&mut fsm, 0.1 * k as f64, &[leader], Some(leader));
        assert_eq!(out.state, FusionState::Confirming);
    }
    assert_eq!(
        still(&mut fsm, 3.5, &[leader], Some(leader)).state,
        FusionState::Fused
    );
}

#[test]
fn bootstrap_bridges_scans_without_a_camera_frame() {
    let mut fsm = LeaderFusion::new(FusionParams::default()).unwrap();
    let leader = Point2::new(1.6, 0.0);
    // A 15 Hz camera against a 20 Hz LIDAR: every fourth scan has no box.
    let mut elected = None;
    for k in 0..20 {
        let camera = (k % 4 != 3).then_some(leader + Point2::new(-0.17, 0.0));
        if still(&mut fsm, 0.05 * k as f64, &[leader], camera).state == FusionState::Fused {
            elected = Some(k);
            break;
        }
    }
    assert_eq!(
        elected,
        Some(10),
        "the agreements first span 0.5 s at k = 10"
    );
}

#[test]
fn leader_outside_the_camera_cone_is_followed_by_lidar_alone() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(1.5, 0.0));
    // The leader walks sideways out of the camera's view at 1 m/s.
    let mut leader = Point2::new(1.5, 0.0);
    for _ in 0..30 {
        leader = leader + Point2::new(0.0, 0.1);
        let out = still(&mut fsm, secs, &[leader, Point2::new(4.0, -1.0)], None);
        assert_eq!(out.state, FusionState::LidarOnly);
        assert_eq!(out.measurement_in_lidar, Some(leader));
        secs += 0.1;
    }
    let v = fsm.track.unwrap().velocity;
    assert!(
        (v.y - 1.0).abs() < 0.15 && v.x.abs() < 0.1,
        "velocity {v:?}"
    );
}

#[test]
fn the_track_is_carried_through_the_robot_motion() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(2.0, 0.0));
    // The robot turns 90° left on the spot over 10 scans; the leader stands still in the
    // world, so in ⟨L⟩ it swings round to the right (−y).
    let step = Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2 / 10.0);
    let mut lidar_in_start = Pose2::IDENTITY;
    let leader_in_start = Point2::new(2.0, 0.0);
    // A decoy that a tracker ignoring the motion would jump to: where the leader was.
    let decoy = Point2::new(2.0, 0.0);
    for _ in 0..10 {
        lidar_in_start = lidar_in_start * step;
        let leader = lidar_in_start.inverse() * leader_in_start;
        let out = moving(&mut fsm, secs, &[leader, decoy], None, step);
        assert_eq!(out.cluster_index, Some(0), "took the decoy at {secs}");
        secs += 0.1;
    }
    let p = fsm.leader_in_lidar().unwrap();
    assert!(p.distance(Point2::new(0.0, -2.0)) < 1e-9, "{p:?}");
}

#[test]
fn a_box_on_another_person_is_rejected_while_the_lidar_keeps_the_track() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(1.5, 0.0));
    let other = Point2::new(2.5, 1.8);
    for _ in 0..10 {
        let out = still(&mut fsm, secs, &[Point2::new(1.5, 0.0), other], Some(other));
        assert_eq!(out.state, FusionState::LidarOnly);
        assert!(out.camera_rejected);
        assert_eq!(out.cluster_index, Some(0));
        secs += 0.1;
    }
    assert_eq!(fsm.stats().camera_rejections, 10);
}

#[test]
fn camera_alone_holds_the_track_when_the_cluster_vanishes() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(1.5, 0.0));
    for _ in 0..5 {
        let out = still(&mut fsm, secs, &[], Some(Point2::new(1.55, 0.05)));
        assert_eq!(out.state, FusionState::CameraOnly);
        assert!(out.measurement_in_lidar.is_some());
        secs += 0.1;
    }
}

#[test]
fn without_any_sensor_the_track_coasts_then_is_lost_then_reacquired() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(1.5, 0.0));
    let mut states = Vec::new();
    for _ in 0..25 {
        states.push(still(&mut fsm, secs, &[Point2::new(5.0, 3.0)], None).state);
        secs += 0.1;
    }
    assert_eq!(states[0], FusionState::Coasting);
    assert!(
        states[..19].iter().all(|&s| s == FusionState::Coasting),
        "{states:?}"
    );
    assert_eq!(*states.last().unwrap(), FusionState::Lost);
    assert!(fsm.leader_in_lidar().is_none());
    assert_eq!(fsm.stats().losses, 1);
    let leader = Point2::new(1.2, -0.2);
    for _ in 0..6 {
        still(&mut fsm, secs, &[leader], Some(leader));
        secs += 0.1;
    }
    assert_eq!(fsm.state(), FusionState::Fused);
}

#[test]
fn the_gate_grows_while_unseen_but_never_reaches_a_far_cluster() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(1.5, 0.0));
    let far = Point2::new(1.5, 1.3);
    let mut gates = Vec::new();
    for _ in 0..15 {
        let out = still(&mut fsm, secs, &[far], None);
        assert_eq!(
            out.cluster_index, None,
            "jumped to a cluster 1.3 m away at {secs}"
        );
        gates.push(out.gate_radius_m);
        secs += 0.1;
    }
    assert!(gates.windows(2).all(|w| w[1] >= w[0]));
    assert!((gates.last().unwrap() - FusionParams::default().gate_max_m).abs() < 1e-12);
}

#[test]
fn a_prior_from_the_global_filter_centres_the_gate() {
    let (mut fsm, secs) = bootstrapped(Point2::new(1.5, 0.0));
    let input = FusionInput {
        stamp: t(secs),
        clusters_in_lidar: &[Point2::new(2.1, 0.0), Point2::new(1.0, 0.0)],
        clusters_partly_hidden: &[],
        camera_in_lidar: None,
        prev_lidar_from_lidar: Pose2::IDENTITY,
        prior_in_lidar: Some(Point2::new(2.0, 0.0)),
    };
    let out = fsm.step(&input).unwrap();
    assert_eq!(out.predicted_in_lidar, Some(Point2::new(2.0, 0.0)));
    assert_eq!(out.cluster_index, Some(0));
}

#[test]
fn bad_input_is_an_error_or_a_counted_skip_never_a_panic() {
    let (mut fsm, secs) = bootstrapped(Point2::new(1.5, 0.0));
    let state = fsm.state();
    let nan = Point2::new(f64::NAN, 0.0);
    let input = FusionInput {
        stamp: t(secs - 1.0),
        clusters_in_lidar: &[],
        clusters_partly_hidden: &[],
        camera_in_lidar: None,
        prev_lidar_from_lidar: Pose2::IDENTITY,
        prior_in_lidar: None,
    };
    assert!(matches!(
        fsm.step(&input),
        Err(FusionError::TimeWentBackwards { .. })
    ));
    let input = FusionInput {
        stamp: t(secs),
        prev_lidar_from_lidar: Pose2::new(f64::INFINITY, 0.0, 0.0),
        ..input
    };
    assert!(matches!(
        fsm.step(&input),
        Err(FusionError::NonFiniteMotion { .. })
    ));
    assert_eq!(fsm.state(), state);
    let out = still(&mut fsm, secs, &[nan, Point2::new(1.5, 0.0)], Some(nan));
    assert_eq!(out.skipped_non_finite, 2);
    assert_eq!(out.cluster_index, Some(1));
    assert_eq!(out.state, FusionState::LidarOnly);
    assert!(fsm.start_at(t(secs), nan).is_err());
    assert!(
        LeaderFusion::new(FusionParams {
            gate_max_m: 0.1,
            ..FusionParams::default()
        })
        .is_err()
    );
}

#[test]
fn time_in_each_state_adds_up_to_the_elapsed_time() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(1.5, 0.0));
    for _ in 0..10 {
        still(&mut fsm, secs, &[Point2::new(1.5, 0.0)], None);
        secs += 0.1;
    }
    let stats = *fsm.stats();
    let last = secs - 0.1;
    assert!((stats.total_seconds() - last).abs() < 1e-6, "{stats:?}");
    assert!(
        (stats.seconds_in(FusionState::Confirming) - 0.5).abs() < 1e-6,
        "{stats:?}"
    );
    assert!(
        (stats.seconds_in(FusionState::LidarOnly) - (last - 0.6)).abs() < 1e-6,
        "{stats:?}"
    );
}

/// Scenario `lab` in small: the leader walks along +x, is hidden for 1.2 s, and while
/// hidden another person walks across (+y) through the grown gate. The FSM must not take
/// the crosser, and must take the leader back when they reappear.
#[test]
fn a_person_crossing_a_hidden_leader_does_not_steal_the_track() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(2.0, 0.0));
    let leader_at = |t: f64| Point2::new(2.0 + 1.0 * t, 0.0);
    // τ after the leader is hidden: at τ = 0.6 s the crosser is 0.65 m from the
    // prediction, inside the gate grown to 0.93 m.
    let crosser_at = |tau: f64| Point2::new(4.7, -1.0 + 1.2 * (tau - 0.3));
    let t0 = secs;
    // Walking, seen.
    while secs - t0 < 2.0 {
        let t = secs - t0;
        still(&mut fsm, secs, &[leader_at(t)], None);
        secs += 0.05;
    }
    let hidden_from = secs - t0;
    let mut refused_crosser = true;
    let mut back = None;
    while secs - t0 < hidden_from + 3.0 {
        let t = secs - t0;
        let hidden = t < hidden_from + 1.2;
        let crosser = crosser_at(t - hidden_from);
        let mut clusters = vec![crosser];
        if !hidden {
            clusters.push(leader_at(t));
        }
        let out = still(&mut fsm, secs, &clusters, None);
        if out.measurement_in_lidar == Some(crosser) {
            refused_crosser = false;
        }
        if !hidden && back.is_none() && out.measurement_in_lidar == Some(leader_at(t)) {
            back = Some(t - hidden_from - 1.2);
        }
        secs += 0.05;
    }
    assert!(refused_crosser, "the crosser was taken for the leader");
    assert!(fsm.stats().reassociations_refused >= 1);
    let back = back.expect("the leader was never taken back");
    assert!(back < 0.3, "the leader was taken back only after {back} s");
    assert!(fsm.state().is_tracking());
    let leader = fsm.leader_in_lidar().unwrap();
    assert!(leader.distance(leader_at(secs - 0.05 - t0)) < 0.2);
}

/// A leader hidden for a while and reappearing off the prediction (they turned) is
/// confirmed within a few scans, not lost; on course they are taken back at once.
#[test]
fn a_hidden_leader_reappearing_on_course_is_confirmed() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(2.0, 0.0));
    let t0 = secs;
    let walk = |t: f64| Point2::new(2.0 + 1.0 * t, 0.0);
    while secs - t0 < 1.5 {
        still(&mut fsm, secs, &[walk(secs - t0)], None);
        secs += 0.05;
    }
    // While hidden the leader turns left: 0.4 m off the prediction when seen again.
    let leader_at = |t: f64| walk(t) + Point2::new(-0.1, 0.4);
    // Hidden for 1.0 s.
    while secs - t0 < 2.5 {
        let out = still(&mut fsm, secs, &[], None);
        assert_eq!(out.state, FusionState::Coasting);
        secs += 0.05;
    }
    let mut confirmed_after = None;
    for k in 0..10 {
        let out = still(&mut fsm, secs, &[leader_at(secs - t0)], None);
        if out.state == FusionState::LidarOnly && confirmed_after.is_none() {
            confirmed_after = Some(k);
        }
        secs += 0.05;
    }
    // Sightings every 0.05 s: the seventh spans the 0.3 s the velocity is judged over.
    assert_eq!(confirmed_after, Some(6), "seven sightings, then the leader");
    assert_eq!(fsm.stats().reassociations_refused, 0);
}

/// A leader who walked on while hidden waits farther away than the bootstrap's arm's
/// length: after a loss they are re-acquired out to `reacquire_max_range_m`, while a
/// fresh bootstrap still takes only someone within `bootstrap_max_range_m`.
#[test]
fn a_lost_leader_is_reacquired_farther_away_than_a_bootstrap_elects() {
    let far = Point2::new(6.0, 0.2);
    let mut fresh = LeaderFusion::new(FusionParams::default()).unwrap();
    for k in 0..20 {
        still(&mut fresh, 0.1 * k as f64, &[far], Some(far));
    }
    assert_eq!(fresh.state(), FusionState::Confirming);

    let (mut fsm, mut secs) = bootstrapped(Point2::new(1.5, 0.0));
    while fsm.state() != FusionState::Lost {
        still(&mut fsm, secs, &[], None);
        secs += 0.1;
        assert!(secs < 10.0, "the hidden leader was never lost");
    }
    for _ in 0..8 {
        still(&mut fsm, secs, &[far], Some(far));
        secs += 0.1;
    }
    assert_eq!(fsm.state(), FusionState::Fused);
    assert!(fsm.leader_in_lidar().unwrap().distance(far) < 1e-9);
    // Beyond the re-acquisition range nobody is taken.
    let (mut fsm, mut secs) = bootstrapped(Point2::new(1.5, 0.0));
    while fsm.state() != FusionState::Lost {
        still(&mut fsm, secs, &[], None);
        secs += 0.1;
    }
    let too_far = Point2::new(9.0, 0.0);
    for _ in 0..8 {
        still(&mut fsm, secs, &[too_far], Some(too_far));
        secs += 0.1;
    }
    assert_eq!(fsm.state(), FusionState::Lost);
}

/// A person refused as an impostor stays refused when the camera's box lands on them:
/// the camera point near the impostor does not make the track camera-only on them.
#[test]
fn a_camera_point_on_a_refused_impostor_is_not_taken() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(2.0, 0.0));
    let t0 = secs;
    let leader_at = |t: f64| Point2::new(2.0 + 1.0 * t, 0.0);
    while secs - t0 < 2.0 {
        still(&mut fsm, secs, &[leader_at(secs - t0)], None);
        secs += 0.05;
    }
    let hidden_from = secs - t0;
    // A crosser enters the grown gate while the leader is hidden and is refused.
    let crosser_at = |tau: f64| Point2::new(4.7, -1.0 + 1.2 * (tau - 0.3));
    let mut refused_at = None;
    while secs - t0 < hidden_from + 1.5 {
        let tau = secs - t0 - hidden_from;
        still(&mut fsm, secs, &[crosser_at(tau)], None);
        if refused_at.is_none() && fsm.stats().reassociations_refused > 0 {
            refused_at = Some(tau);
        }
        secs += 0.05;
    }
    assert!(refused_at.is_some(), "the crosser was never refused");
    // The crosser walks on, now also boxed by the camera (the box slid onto them).
    let tau_end = hidden_from + 2.0;
    while secs - t0 < tau_end {
        let tau = secs - t0 - hidden_from;
        let crosser = crosser_at(tau);
        let out = still(&mut fsm, secs, &[crosser], Some(crosser));
        assert_ne!(out.measurement_in_lidar, Some(crosser), "at τ = {tau}");
        assert_ne!(out.state, FusionState::CameraOnly, "at τ = {tau}");
        assert_ne!(out.state, FusionState::Fused, "at τ = {tau}");
        secs += 0.05;
    }
}

/// With the world filter's prior centring the gate (it agrees with the FSM), the FSM's own
/// velocity still learns the leader's: it is corrected by its own prediction's error, not
/// by the measurement's distance to the prior (which says nothing about it).
#[test]
fn the_velocity_is_learnt_while_a_good_prior_centres_the_gate() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(2.0, 0.0));
    let t0 = secs;
    let leader_at = |t: f64| Point2::new(2.0 + 1.0 * t, 0.0);
    let mut velocity = Point2::ORIGIN;
    while secs - t0 < 3.0 {
        let at = leader_at(secs - t0);
        let input = FusionInput {
            stamp: t(secs),
            clusters_in_lidar: &[at],
            clusters_partly_hidden: &[],
            camera_in_lidar: Some(at),
            prev_lidar_from_lidar: Pose2::IDENTITY,
            // A perfect prior.
            prior_in_lidar: Some(at),
        };
        velocity = fsm.step(&input).unwrap().velocity_in_lidar.unwrap();
        secs += 0.05;
    }
    assert!(
        velocity.distance(Point2::new(1.0, 0.0)) < 0.1,
        "velocity {velocity:?}"
    );
}

/// A companion beside the leader covers them in the image, so the camera's box (and its
/// point) lands on the companion, whose leg is at the gate's edge: the leader's cluster,
/// right on the prediction, keeps the track.
#[test]
fn a_camera_point_on_a_companion_at_the_gate_edge_does_not_pull_the_track() {
    let (mut fsm, mut secs) = bootstrapped(Point2::new(2.0, 0.0));
    let t0 = secs;
    let leader_at = |t: f64| Point2::new(2.0 + 1.0 * t, 0.0);
    while secs - t0 < 1.0 {
        let at = leader_at(secs - t0);
        still(&mut fsm, secs, &[at], Some(at));
        secs += 0.05;
    }
    for _ in 0..10 {
        let at = leader_at(secs - t0);
        let companion_leg = at + Point2::new(-0.3, 0.33);
        let out = still(
            &mut fsm,
            secs,
            &[at, companion_leg],
            Some(companion_leg + Point2::new(-0.1, 0.05)),
        );
        assert_eq!(out.measurement_in_lidar, Some(at));
        assert_eq!(out.state, FusionState::LidarOnly);
        secs += 0.05;
    }
    // With the box back on the leader, the two agree again.
    let at = leader_at(secs - t0);
    let out = still(
        &mut fsm,
        secs,
        &[at, at + Point2::new(-0.3, 0.33)],
        Some(at),
    );
    assert_eq!(out.state, FusionState::Fused);
    assert_eq!(out.measurement_in_lidar, Some(at));
}

/// Someone who walked beside the leader, seen in the same scans more than a stride away,
/// drifts into the grown gate while the leader is hidden, moving much like the leader: the
/// velocity test alone would take them, but the leader cannot have been in two places at
/// once, so they are refused and the leader is taken back when seen again.
#[test]
fn a_bystander_seen_beside_the_leader_is_not_taken_for_the_hidden_leader() {
    let run = |params: FusionParams| {
        let mut fsm = LeaderFusion::new(params).unwrap();
        let mut secs = 0.0;
        let start = Point2::new(2.0, 0.0);
        while fsm.state() == FusionState::Confirming {
            still(&mut fsm, secs, &[start], Some(start));
            secs += 0.1;
            assert!(secs < 2.0, "bootstrap never finished");
        }
        let t0 = secs;
        let leader_at = |t: f64| Point2::new(2.0 + t, 0.0);
        // One metre to the side for 2 s, then (while the leader is hidden, from t = 2 s)
        // closing in to 0.6 m at 0.5 m/s and walking on beside the leader's line.
        let bystander_at = |t: f64| {
            let closing = (t - 2.0).clamp(0.0, 0.8);
            Point2::new(2.0 + t, 1.0 - 0.5 * closing)
        };
        let mut took_bystander = false;
        let mut back = None;
        while secs - t0 < 3.5 {
            let t = secs - t0;
            let hidden = (2.0..3.2).contains(&t);
            let mut clusters = vec![bystander_at(t)];
            if !hidden {
                clusters.push(leader_at(t));
            }
            let out = still(&mut fsm, secs, &clusters, None);
            if out.measurement_in_lidar == Some(bystander_at(t)) {
                took_bystander = true;
            }
            if t >= 3.2 && back.is_none() && out.measurement_in_lidar == Some(leader_at(t)) {
                back = Some(t - 3.2);
            }
            secs += 0.05;
        }
        (took_bystander, back, fsm.stats().reassociations_refused)
    };
    let (took, back, refused) = run(FusionParams::default());
    assert!(!took, "the bystander was taken for the hidden leader");
    assert!(refused >= 1);
    let back = back.expect("the leader was never taken back");
    assert!(back < 0.2, "the leader was taken back only after {back} s");
    // The same walk without the rule (nobody is ever far enough to count as someone else):
    // the velocity test takes the bystander, so the rule is what refuses them.
    let blind = FusionParams {
        others_separation_m: 100.0,
        ..FusionParams::default()
    };
    let (took, _, _) = run(blind);
    assert!(
        took,
        "without the rule the bystander should have been taken"
    );
}

/// A bystander stepping out from behind furniture while the leader is hidden: half behind
/// it, the centroid of their returns slides along their body, so over the first sightings
/// they seem to move like the leader. Judged only on sightings in full view, they are
/// refused; judged on all of them, they are taken for the leader.
#[test]
fn a_bystander_half_behind_furniture_is_judged_only_in_full_view() {
    let run = |flag_partly_hidden: bool| -> (bool, u64) {
        let (mut fsm, mut secs) = bootstrapped(Point2::new(2.0, 0.0));
        let t0 = secs;
        while secs - t0 < 2.0 {
            still(&mut fsm, secs, &[Point2::new(2.0 + (secs - t0), 0.0)], None);
            secs += 0.05;
        }
        let hidden_from = secs - t0;
        // The bystander's body walks (−0.3, −0.8) m/s, a velocity gap of 1.53 m/s from the
        // leader's (1, 0); while half hidden (the first 0.4 s) the centroid's bias slides
        // at (0.6, 0.1) m/s, so the centroid seems to walk (0.3, −0.7): a gap of 0.99.
        let body = |tau: f64| Point2::new(5.0 - 0.3 * (tau - 0.5), -0.3 - 0.8 * (tau - 0.5));
        let mut taken = false;
        while secs - t0 < hidden_from + 2.0 {
            let tau = secs - t0 - hidden_from;
            let mut clusters = Vec::new();
            let mut hidden = Vec::new();
            if tau >= 0.5 {
                let half_hidden = tau < 0.9;
                let bias = if half_hidden {
                    Point2::new(0.6, 0.1) * (tau - 0.9)
                } else {
                    Point2::ORIGIN
                };
                clusters.push(body(tau) + bias);
                hidden.push(flag_partly_hidden && half_hidden);
            }
            let out = fsm
                .step(&FusionInput {
                    stamp: t(secs),
                    clusters_in_lidar: &clusters,
                    clusters_partly_hidden: &hidden,
                    camera_in_lidar: None,
                    prev_lidar_from_lidar: Pose2::IDENTITY,
                    prior_in_lidar: None,
                })
                .unwrap();
            if out.measurement_in_lidar.is_some() {
                taken = true;
            }
            secs += 0.05;
        }
        (taken, fsm.stats().reassociations_refused)
    };
    let (taken, refused) = run(true);
    assert!(!taken, "the bystander was taken for the hidden leader");
    assert!(refused >= 1, "the bystander was never judged");
    // The control: with every sighting counted, the sliding centroid passes the test.
    let (taken_blind, _) = run(false);
    assert!(
        taken_blind,
        "the velocity test alone should have been fooled"
    );
}
