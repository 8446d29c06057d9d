//! The leader in simulation, through the whole [`LeaderTracker`] (clustering, map
//! localisation, the tracker of every person with its leader belief and the GPB1 world
//! filter), over several seeds:
//!
//! - `c_right_turn`: the leader turns sharply right around a corner and leaves the
//!   camera's 69° cone; the LIDAR must carry the track until the camera sees the leader
//!   again, and the bystander in the new corridor must not be taken for the leader.
//! - `b_crossing`: a pedestrian crosses between the robot and the leader; the track must
//!   not switch to the pedestrian.
//!
//! The camera stage is emulated by a perfect identifier (the observation the simulator
//! labels as the leader, projected by `camera::CameraProjector`), so these tests isolate
//! the tracking: the LIDAR side (clusters of simulated legs) is real code on real geometry.

#![allow(clippy::unwrap_used)]

#[path = "fusion_support/mod.rs"]
mod support;

use footsteps_core::{Message, Point2};
use footsteps_estimation::fusion::FusionState;
use footsteps_estimation::leader::{LeaderTracker, LeaderTrackerParams};
use footsteps_estimation::localization::{LocalizerParams, MapLocalizer};
use footsteps_sim::Simulator;

/// What one run measured, from the first scan the leader was tracked on.
#[derive(Debug, Default)]
struct Run {
    tracked_scans: usize,
    lost_scans: usize,
    /// Scans on which the leader estimate was nearer a pedestrian than the leader.
    switched_scans: usize,
    /// The longest run of such consecutive scans: a switch of the track, as opposed to a
    /// single scan where the occluded leader's place is taken by a merged leg pair.
    longest_switch_scans: usize,
    /// Largest distance between the leader track's local estimate and the true leader (m).
    max_local_error_m: f64,
    /// RMS distance between the world filter's estimate and the true leader (m).
    rms_world_error_m: f64,
    /// Seconds spent in LidarOnly while the camera had no leader observation.
    lidar_only_without_camera_s: f64,
    /// Seconds the true leader was outside the camera's horizontal field of view while
    /// the leader track still followed it within 0.5 m.
    tracked_outside_cone_s: f64,
    /// Closest a moving pedestrian (one with a route) came to the line of sight from the
    /// LIDAR to the leader (m), and when (s).
    closest_to_line_of_sight_m: f64,
    closest_at_s: f64,
    seconds_in: Vec<(FusionState, f64)>,
}

fn run(name: &str, seed: u64) -> Run {
    run_with(name, seed, |_| {})
}

fn run_with(name: &str, seed: u64, adjust: impl Fn(&mut footsteps_sim::Scenario)) -> Run {
    let mut scenario = support::scenario(name);
    adjust(&mut scenario);
    let mut sim = Simulator::new(&scenario, seed).unwrap();
    let mounts = *sim.mounts();
    let grid = sim.map().to_occupancy_grid(0.05, 1.0).unwrap();
    let start = sim.truth().robot;
    let localizer = MapLocalizer::new(
        &grid,
        mounts.robot_from_lidar,
        start,
        LocalizerParams::default(),
    )
    .unwrap();
    let mut tracker = LeaderTracker::with_localizer(
        LeaderTrackerParams::default(),
        mounts.robot_from_lidar,
        localizer,
    )
    .unwrap();
    let projector = support::projector(&sim);
    let mut follower = support::TrailFollower::default();
    let mut command = footsteps_core::Twist::ZERO;
    let mut r = Run {
        closest_to_line_of_sight_m: f64::INFINITY,
        ..Run::default()
    };
    let (mut sum_sq, mut world_n) = (0.0, 0usize);
    let mut last_camera_s = f64::NEG_INFINITY;
    let mut started = false;
    let mut switch_run = 0usize;
    let half_fov = 0.5 * sim.intrinsics().hfov();
    let camera_in_lidar = mounts.camera_in_lidar();
    while !sim.is_finished() {
        let out = sim.step(command);
        let camera_points = support::leader_camera_points(&projector, &out);
        for message in &out.messages {
            match message {
                Message::Odometry(o) => tracker.on_odometry(o).unwrap(),
                Message::People(p) => {
                    if let Some(&(_, point)) = camera_points.iter().find(|(t, _)| *t == p.stamp) {
                        tracker.on_camera_point(p.stamp, point).unwrap();
                        last_camera_s = p.stamp.as_secs_f64();
                    }
                }
                Message::Scan(scan) => {
                    let update = tracker.on_scan(scan).unwrap();
                    let state = update.fusion.state;
                    started |= state.is_tracking();
                    if !started {
                        continue;
                    }
                    let truth = &out.truth;
                    let lidar_from_world = (truth.robot * mounts.robot_from_lidar).inverse();
                    let leader_in_lidar = lidar_from_world * truth.leader.body;
                    for (p, spec) in truth.pedestrians.iter().zip(&scenario.pedestrians) {
                        if matches!(&spec.behaviour, footsteps_sim::Behaviour::Route(w) if w.is_empty())
                        {
                            continue;
                        }
                        let d = distance_to_segment(
                            lidar_from_world * p.body,
                            Point2::ORIGIN,
                            leader_in_lidar,
                        );
                        if d < r.closest_to_line_of_sight_m {
                            r.closest_to_line_of_sight_m = d;
                            r.closest_at_s = scan.stamp.as_secs_f64();
                        }
                    }
                    match update.fusion.leader_in_lidar {
                        Some(estimate) => {
                            r.tracked_scans += 1;
                            let to_leader = estimate.distance(leader_in_lidar);
                            r.max_local_error_m = r.max_local_error_m.max(to_leader);
                            let to_pedestrian = truth
                                .pedestrians
                                .iter()
                                .map(|p| estimate.distance(lidar_from_world * p.body))
                                .fold(f64::INFINITY, f64::min);
                            if to_pedestrian < to_leader {
                                r.switched_scans += 1;
                                switch_run += 1;
                                r.longest_switch_scans = r.longest_switch_scans.max(switch_run);
                            } else {
                                switch_run = 0;
                            }
                            let from_camera =
                                leader_in_lidar - Point2::new(camera_in_lidar.x, camera_in_lidar.y);
                            if from_camera.angle().abs() > half_fov && to_leader < 0.5 {
                                r.tracked_outside_cone_s += 1.0 / scenario.sensors.lidar.rate_hz;
                            }
                        }
                        None => r.lost_scans += 1,
                    }
                    if let Some(w) = update.leader_in_world() {
                        sum_sq += w.distance(truth.leader.body).powi(2);
                        world_n += 1;
                    }
                    if state == FusionState::LidarOnly
                        && scan.stamp.as_secs_f64() - last_camera_s > 0.5
                    {
                        r.lidar_only_without_camera_s += 1.0 / scenario.sensors.lidar.rate_hz;
                    }
                }
                Message::Camera(_) => {}
            }
        }
        command = follower.command(out.truth.robot, out.truth.leader.body);
    }
    r.rms_world_error_m = (sum_sq / world_n.max(1) as f64).sqrt();
    r.seconds_in = FusionState::ALL
        .iter()
        .map(|&s| (s, tracker.fusion_stats().seconds_in(s)))
        .collect();
    r
}

/// Distance from `p` to the segment `a`–`b`.
fn distance_to_segment(p: Point2, a: Point2, b: Point2) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.norm_squared().max(1e-12)).clamp(0.0, 1.0);
    p.distance(a + ab * t)
}

fn report(name: &str, seed: u64, r: &Run) {
    let states: Vec<String> = r
        .seconds_in
        .iter()
        .map(|(s, t)| format!("{} {:.1} s", s.name(), t))
        .collect();
    println!(
        "{name} seed {seed}: tracked {} scans, lost {}, switched {} (longest run {}), max local error {:.3} m, world RMS {:.3} m, \
         LIDAR-only without camera {:.1} s, tracked outside the camera cone {:.1} s, closest pedestrian to the line of sight {:.2} m at {:.1} s; {}",
        r.tracked_scans,
        r.lost_scans,
        r.switched_scans,
        r.longest_switch_scans,
        r.max_local_error_m,
        r.rms_world_error_m,
        r.lidar_only_without_camera_s,
        r.tracked_outside_cone_s,
        r.closest_to_line_of_sight_m,
        r.closest_at_s,
        states.join(", ")
    );
}

#[test]
fn right_turn_keeps_the_leader_tracked_outside_the_camera_cone() {
    for seed in [13, 14, 15] {
        let r = run("c_right_turn", seed);
        report("c_right_turn", seed, &r);
        assert!(r.tracked_scans > 400, "seed {seed}: {r:?}");
        assert_eq!(r.lost_scans, 0, "seed {seed}: {r:?}");
        assert_eq!(r.switched_scans, 0, "seed {seed}: {r:?}");
        assert!(r.max_local_error_m < 0.5, "seed {seed}: {r:?}");
        assert!(
            r.tracked_outside_cone_s > 0.5,
            "seed {seed}: the leader never left the camera cone: {r:?}"
        );
        assert!(
            r.lidar_only_without_camera_s > 0.5,
            "seed {seed}: no LIDAR-only stretch: {r:?}"
        );
        assert!(r.rms_world_error_m < 0.15, "seed {seed}: {r:?}");
    }
}

#[test]
fn crossing_pedestrian_does_not_steal_the_track() {
    // As scripted, the crosser walks through the cross corridor ≈ 2 m ahead of the leader
    // when the robot follows at 1.4 m; later starts (17.2–17.8 s instead of 16.5 s) send it through the 1.4 m gap between
    // the robot and the leader, right across the line of sight.
    for (seed, start_s) in [
        (12, None),
        (22, Some(17.2)),
        (32, Some(17.5)),
        (42, Some(17.8)),
    ] {
        let r = run_with("b_crossing", seed, |s| {
            if let Some(t) = start_s {
                s.pedestrians
                    .iter_mut()
                    .filter(|p| p.name == "crosser")
                    .for_each(|p| p.start_time_s = t);
            }
        });
        report("b_crossing", seed, &r);
        assert!(r.tracked_scans > 400, "seed {seed}: {r:?}");
        assert_eq!(r.lost_scans, 0, "seed {seed}: {r:?}");
        if start_s.is_some() {
            assert!(
                r.closest_to_line_of_sight_m < 0.3,
                "seed {seed}: the pedestrian never crossed: {r:?}"
            );
        }
        // While the crosser occludes the leader, a merged leg pair (one leg of each) or
        // the crosser's front leg may be taken for a scan or two (< 0.25 s, never 0.5 m
        // off the leader); a switch would hold on to the crosser as it walks away.
        assert!(r.longest_switch_scans < 5, "seed {seed}: {r:?}");
        assert!(r.max_local_error_m < 0.5, "seed {seed}: {r:?}");
        assert!(r.rms_world_error_m < 0.15, "seed {seed}: {r:?}");
    }
}

/// The leader's own start: the tracker elects the person standing in front, not a bystander.
#[test]
fn bootstrap_elects_the_leader_within_the_first_seconds() {
    let scenario = support::scenario("c_right_turn");
    let mut sim = Simulator::new(&scenario, 13).unwrap();
    let mounts = *sim.mounts();
    let mut tracker = LeaderTracker::new(
        LeaderTrackerParams::default(),
        mounts.robot_from_lidar,
        sim.truth().robot,
    )
    .unwrap();
    let projector = support::projector(&sim);
    let mut elected_at = None;
    while elected_at.is_none() && sim.time().as_secs_f64() < 5.0 {
        let out = sim.step(footsteps_core::Twist::ZERO);
        let camera_points = support::leader_camera_points(&projector, &out);
        for message in &out.messages {
            match message {
                Message::Odometry(o) => tracker.on_odometry(o).unwrap(),
                Message::People(p) => {
                    if let Some(&(_, point)) = camera_points.iter().find(|(t, _)| *t == p.stamp) {
                        tracker.on_camera_point(p.stamp, point).unwrap();
                    }
                }
                Message::Scan(scan) => {
                    let update = tracker.on_scan(scan).unwrap();
                    if update.fusion.state == FusionState::Fused {
                        let leader: Point2 = (out.truth.robot * mounts.robot_from_lidar).inverse()
                            * out.truth.leader.body;
                        let estimate = update.fusion.leader_in_lidar.unwrap();
                        assert!(
                            estimate.distance(leader) < 0.3,
                            "elected {estimate:?}, leader at {leader:?}"
                        );
                        elected_at = Some(scan.stamp.as_secs_f64());
                    }
                }
                Message::Camera(_) => {}
            }
        }
    }
    let t = elected_at.expect("never elected");
    assert!(t < 2.0, "elected only at {t} s");
}
