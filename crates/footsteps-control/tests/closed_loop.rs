//! Closed-loop tests on exact analytic paths with an exact unicycle (no simulator): path
//! accuracy, velocity independence, following distance, obstacles, alarm, fault.

#![allow(clippy::unwrap_used)]

mod common;

use common::{DT, Loop, Prefix, deviation, distance_to_polyline};
use footsteps_control::{
    DriveMode, EstimatorStatus, EventKind, FrenetPath, FrenetState, MotionLimits, MotionState,
    PiecewisePath, Reason, SupervisorParams,
};
use footsteps_core::{Point2, Pose2, Twist};
use std::f64::consts::FRAC_PI_2;

fn corner() -> PiecewisePath {
    // A corridor's sharp right turn: 4 m, a quarter circle of radius 0.8 m, 4 m.
    PiecewisePath::corner(Pose2::new(0.0, 0.0, 0.0), 4.0, 0.8, -FRAC_PI_2, 4.0).unwrap()
}

fn repeat_to_end(path: &PiecewisePath, params: SupervisorParams, start: Pose2, max_s: f64) -> Loop {
    let mut run = Loop::new(params, DriveMode::Repeat, start);
    let steps = (max_s / DT) as usize;
    for _ in 0..steps {
        run.step(path);
        if run.sup.state() == MotionState::Arrived {
            break;
        }
    }
    run
}

#[test]
fn sharp_corner_is_driven_on_the_footsteps_without_cutting_it() {
    let path = corner();
    let run = repeat_to_end(&path, SupervisorParams::default(), path.pose_at(0.0), 60.0);
    assert_eq!(
        run.sup.state(),
        MotionState::Arrived,
        "events: {:?}",
        run.events
    );
    let (rms, max) = deviation(&path, &run.poses);
    assert!(rms <= 0.03 && max <= 0.10, "rms {rms:.4} max {max:.4}");
    // Cutting the corner means being inside the turn (to the right of a right turn).
    let mut hint = Some(0.0);
    let mut inside = 0.0_f64;
    for pose in &run.poses {
        let f = FrenetState::of(&path, *pose, hint).unwrap();
        hint = Some(f.s.max(0.0));
        inside = inside.max(-f.lateral_m);
    }
    assert!(inside <= 0.03, "the robot cut the corner by {inside:.4} m");
    // It arrives at the end of the path.
    let end = path.pose_at(path.length());
    assert!(
        run.pose.position().distance(end.position()) < 0.06,
        "{:?}",
        run.pose
    );
}

#[test]
fn the_traced_path_does_not_depend_on_the_speed_profile() {
    // An S-bend with continuous curvature (as the clothoid splines of the leader's path),
    // starting 0.3 m off the path and turned away from it: the approach and the bends must
    // be traced identically at a walking pace and at a crawl.
    let pieces = [(0.0, 2.0), (0.8, 2.0), (-0.8, 2.0), (0.0, 3.0)];
    let path = PiecewisePath::with_transitions(Pose2::IDENTITY, &pieces, 0.6, 12).unwrap();
    let start = Pose2::new(0.0, 0.3, 0.3);
    let fast = SupervisorParams::default();
    let slow = SupervisorParams {
        limits: MotionLimits {
            v_max: 0.3,
            accel_max: 0.2,
            ..MotionLimits::default()
        },
        ..SupervisorParams::default()
    };
    let a = repeat_to_end(&path, fast, start, 60.0);
    let b = repeat_to_end(&path, slow, start, 120.0);
    let pa: Vec<Point2> = a.poses.iter().map(|p| p.position()).collect();
    let pb: Vec<Point2> = b.poses.iter().map(|p| p.position()).collect();
    let worst = pa
        .iter()
        .map(|&p| distance_to_polyline(p, &pb))
        .fold(0.0, f64::max);
    let worst_back = pb
        .iter()
        .map(|&p| distance_to_polyline(p, &pa))
        .fold(0.0, f64::max);
    assert!(
        worst <= 0.02 && worst_back <= 0.02,
        "{worst:.4} {worst_back:.4}"
    );
    // The two speed profiles really differ.
    let vmax = |run: &Loop| run.twists.iter().map(|t| t.v).fold(0.0, f64::max);
    assert!(vmax(&a) > 2.0 * vmax(&b), "{} {}", vmax(&a), vmax(&b));
}

/// A leader walking `full` at `speed` m/s from `t_start`, pausing `pause` (from, to) in s.
fn leader_length(t: f64, speed: f64, pause: (f64, f64)) -> f64 {
    let walking = t.min(pause.0) + (t - pause.1).max(0.0);
    (speed * walking).max(0.0)
}

#[test]
fn keeps_the_following_distance_stops_behind_a_standing_leader_and_restarts_smoothly() {
    let full = corner();
    let params = SupervisorParams {
        scan_timeout_s: f64::INFINITY,
        ..SupervisorParams::default()
    };
    let mut run = Loop::new(params, DriveMode::Follow, Pose2::IDENTITY);
    let mut gaps = Vec::new();
    for k in 0..(30.0 / DT) as usize {
        let t = k as f64 * DT;
        // The leader stands 2 m ahead at the start, walks, stops for 6 s, walks on.
        let length = (2.0 + leader_length(t, 1.0, (6.0, 12.0))).min(full.length());
        let path = Prefix {
            full: &full,
            length,
        };
        run.step(&path);
        if let Some(f) = run.sup.report().frenet {
            gaps.push((t, length - f.s, run.sup.state()));
        }
    }
    // Never closer than the following distance (minus the holding tolerance).
    let closest = gaps.iter().map(|g| g.1).fold(f64::INFINITY, f64::min);
    assert!(closest >= 1.5 - 0.06, "closest {closest}");
    // While the leader stands (6..12 s) the robot comes to rest 1.5 m behind and holds.
    let held: Vec<_> = gaps.iter().filter(|g| g.0 > 10.0 && g.0 < 12.0).collect();
    assert!(held.iter().all(|g| g.2 == MotionState::Holding), "{held:?}");
    assert!(held.iter().all(|g| (g.1 - 1.5).abs() < 0.06), "{held:?}");
    let reasons: Vec<_> = run.events.iter().map(|e| e.reason).collect();
    assert!(
        reasons.contains(&Reason::ReachedFollowDistance)
            && reasons.contains(&Reason::LeaderMovedOn),
        "{reasons:?}"
    );
    // No jumps: speed and yaw rate change within the acceleration limits at every step.
    let lim = MotionLimits::default();
    for w in run.twists.windows(2) {
        assert!(lim.admits(w[0], w[1], DT), "{:?}", w);
    }
    let (rms, max) = deviation(&full, &run.poses);
    assert!(rms <= 0.03 && max <= 0.10, "rms {rms} max {max}");
}

#[test]
fn an_obstacle_slows_then_stops_the_robot_short_of_it_and_it_resumes_when_cleared() {
    let path = PiecewisePath::line(Pose2::IDENTITY, 14.0).unwrap();
    // The front face of a box across the path at x = 7 m, present for the first 25 s.
    let face: Vec<Point2> = (0..9)
        .map(|i| Point2::new(7.0, -0.2 + 0.05 * i as f64))
        .collect();
    let params = SupervisorParams::default();
    let mut run = Loop::new(params, DriveMode::Repeat, Pose2::IDENTITY);
    let mut blocked_x = Vec::new();
    let mut v_at_detection = None;
    for k in 0..(60.0 / DT) as usize {
        let t = k as f64 * DT;
        let obstacles: &[Point2] = if t < 25.0 { &face } else { &[] };
        let v_before = run.twists.last().map_or(0.0, |tw| tw.v);
        run.step_with(Some(&path), obstacles);
        let state = run.sup.state();
        if state == MotionState::Slowing && v_at_detection.is_none() {
            v_at_detection = Some(v_before);
        }
        if state == MotionState::Blocked {
            blocked_x.push(run.pose.x);
        }
        if state == MotionState::Arrived {
            break;
        }
    }
    let v_det = v_at_detection.expect("the obstacle was seen");
    assert!(v_det > 0.5, "detected at {v_det} m/s, should be at cruise");
    // Slowing: the speed falls to the slow cap before the stop.
    let slow_cap = params.slow_speed_m_s;
    let kinds: Vec<_> = run.events.iter().map(|e| (e.kind, e.reason)).collect();
    assert!(
        matches!(
            kinds[..],
            [
                ..,
                (
                    EventKind::State {
                        to: MotionState::Slowing,
                        ..
                    },
                    Reason::ObstacleAhead { .. }
                ),
                (
                    EventKind::State {
                        to: MotionState::Blocked,
                        ..
                    },
                    Reason::StoppedForObstacle { .. }
                ),
                (
                    EventKind::State {
                        to: MotionState::Following,
                        ..
                    },
                    Reason::ObstacleCleared
                ),
                (
                    EventKind::State {
                        to: MotionState::Arrived,
                        ..
                    },
                    Reason::EndOfPath
                )
            ]
        ),
        "{kinds:?}"
    );
    // While the obstacle is there, within 2 m of it the robot is at the slow cap at most.
    let max_v_while_near = run
        .poses
        .iter()
        .zip(&run.twists)
        .take((25.0 / DT) as usize)
        .filter(|(p, _)| p.x > 5.0)
        .map(|(_, t)| t.v)
        .fold(0.0, f64::max);
    assert!(max_v_while_near <= slow_cap + 1e-9, "{max_v_while_near}");
    // Stopped with the footprint's front at least 0.3 m before the face, for a while.
    assert!(
        blocked_x.len() > 100,
        "blocked for {} steps",
        blocked_x.len()
    );
    let front = blocked_x.iter().fold(f64::NEG_INFINITY, |a, &x| a.max(x)) + params.front_extent_m;
    assert!(7.0 - front >= 0.3, "front at {front}");
    // It resumed and finished the path.
    assert_eq!(run.sup.state(), MotionState::Arrived);
    assert!(run.pose.x > 13.9, "{:?}", run.pose);
}

#[test]
fn alarm_within_half_a_second_of_the_leader_getting_too_far() {
    let full = PiecewisePath::line(Pose2::IDENTITY, 60.0).unwrap();
    let params = SupervisorParams::default();
    let mut run = Loop::new(params, DriveMode::Follow, Pose2::IDENTITY);
    let mut crossed = None;
    let mut alarm_at = None;
    for k in 0..(20.0 / DT) as usize {
        let t = k as f64 * DT;
        // A leader walking away at 2 m/s, faster than the robot's 1.2 m/s.
        let path = Prefix {
            full: &full,
            length: (2.0 * t).min(60.0),
        };
        run.step(&path);
        let gap = path.length - run.sup.report().frenet.map_or(0.0, |f| f.s);
        if crossed.is_none() && gap > params.alarm_distance_m {
            crossed = Some(t);
        }
        if alarm_at.is_none() && run.sup.alarm() {
            alarm_at = Some(t);
        }
    }
    let (crossed, alarm_at) = (
        crossed.expect("the leader got too far"),
        alarm_at.expect("an alarm"),
    );
    assert!(
        alarm_at >= crossed && alarm_at - crossed <= 0.5,
        "crossed {crossed}, alarm {alarm_at}"
    );
    let on = run
        .events
        .iter()
        .find(|e| e.kind == EventKind::AlarmOn)
        .unwrap();
    assert!(
        matches!(on.reason, Reason::LeaderTooFar { distance_m } if distance_m > 4.0),
        "{on:?}"
    );
    // The robot keeps following at its top speed meanwhile.
    assert!(run.twists.last().unwrap().v > 1.1);
}

#[test]
fn an_estimator_fault_stops_the_robot_in_the_same_step_until_reinitialised() {
    let path = PiecewisePath::line(Pose2::IDENTITY, 30.0).unwrap();
    let mut run = Loop::new(
        SupervisorParams::default(),
        DriveMode::Repeat,
        Pose2::IDENTITY,
    );
    for _ in 0..60 {
        run.step(&path);
    }
    assert!(run.twists.last().unwrap().v > 0.5);
    let scan: [Point2; 0] = [];
    for k in 0..40 {
        let mut input = run.input(Some(&path)).with_scan(&scan);
        input.estimator = EstimatorStatus::Fault;
        let twist = run.step_input(&input);
        assert_eq!(twist, Twist::ZERO, "step {k} after the fault");
        assert_eq!(run.sup.state(), MotionState::Fault);
    }
    let faults = run
        .events
        .iter()
        .filter(|e| e.reason == Reason::EstimatorFault)
        .count();
    assert_eq!(faults, 1);
    // Re-initialised: it drives again, from rest within the acceleration limit.
    let twist = run.step(&path);
    assert!(
        twist.v > 0.0 && twist.v <= MotionLimits::default().accel_max * DT + 1e-12,
        "{twist:?}"
    );
    assert!(
        run.events
            .iter()
            .any(|e| e.reason == Reason::EstimatorRecovered)
    );
    assert_eq!(run.sup.state(), MotionState::Following);
}

#[test]
fn no_path_no_motion() {
    let path = PiecewisePath::line(Pose2::IDENTITY, 30.0).unwrap();
    let mut run = Loop::new(
        SupervisorParams::default(),
        DriveMode::Repeat,
        Pose2::IDENTITY,
    );
    for _ in 0..40 {
        run.step(&path);
    }
    // The path disappears: an emergency stop in the same step.
    let twist = run.step_with::<PiecewisePath>(None, &[]);
    assert_eq!(twist, Twist::ZERO);
    assert_eq!(run.sup.state(), MotionState::Idle);
    assert_eq!(run.events.last().unwrap().reason, Reason::NoPath);
    // A robot far off the path does not move either.
    let mut run = Loop::new(
        SupervisorParams::default(),
        DriveMode::Repeat,
        Pose2::new(0.0, 2.0, 0.0),
    );
    assert_eq!(run.step(&path), Twist::ZERO);
    assert!(
        matches!(run.sup.reason(), Reason::OffPath { .. }),
        "{:?}",
        run.sup.reason()
    );
    // Without LIDAR scans (none for longer than the timeout) it does not start.
    let mut run = Loop::new(
        SupervisorParams::default(),
        DriveMode::Repeat,
        Pose2::IDENTITY,
    );
    for _ in 0..40 {
        let input = run.input(Some(&path));
        run.step_input(&input);
    }
    assert!(run.twists.iter().all(|t| t.v == 0.0));
    assert!(
        matches!(run.sup.reason(), Reason::NoScan { .. }),
        "{:?}",
        run.sup.reason()
    );
}

#[test]
fn a_step_back_in_time_is_rejected_and_repeats_the_last_command() {
    let path = PiecewisePath::line(Pose2::IDENTITY, 30.0).unwrap();
    let mut run = Loop::new(
        SupervisorParams::default(),
        DriveMode::Repeat,
        Pose2::IDENTITY,
    );
    for _ in 0..20 {
        run.step(&path);
    }
    let last = run.sup.last_command();
    let mut input = run.input(Some(&path));
    input.stamp = input.stamp.add_secs(-1.0);
    let (twist, events) = run.sup.step(&input);
    assert_eq!(twist, last);
    assert_eq!(events.len(), 1);
    assert!(matches!(events[0].reason, Reason::TimeNotIncreasing { .. }));
}

#[test]
fn a_lost_leader_raises_the_alarm_and_finding_it_near_switches_it_off() {
    let full = PiecewisePath::line(Pose2::IDENTITY, 60.0).unwrap();
    let mut run = Loop::new(
        SupervisorParams::default(),
        DriveMode::Follow,
        Pose2::IDENTITY,
    );
    let scan: [Point2; 0] = [];
    for k in 0..120 {
        let path = Prefix {
            full: &full,
            length: 3.0 + 0.02 * k as f64,
        };
        let mut input = run.input(Some(&path)).with_scan(&scan);
        if (40..80).contains(&k) {
            input.leader = footsteps_control::LeaderStatus::Lost;
        }
        run.step_input(&input);
        assert_eq!(run.sup.alarm(), (40..80).contains(&k), "step {k}");
    }
    let alarms: Vec<_> = run
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::AlarmOn | EventKind::AlarmOff))
        .map(|e| (e.kind, e.reason))
        .collect();
    assert!(
        matches!(
            alarms[..],
            [
                (EventKind::AlarmOn, Reason::LeaderLost),
                (EventKind::AlarmOff, Reason::LeaderBack { .. })
            ]
        ),
        "{alarms:?}"
    );
    // Losing the leader does not stop the robot: it keeps to the footsteps it has.
    assert!(run.twists[79].v > 0.0);
}

/// Out of sight for `alarm_hidden_s` the leader is asked to wait: the alarm sounds while
/// the estimator still coasts, and goes off once they are seen again near enough, even
/// before the path reaches them.
#[test]
fn a_leader_out_of_sight_for_half_a_second_raises_the_alarm() {
    use footsteps_control::LeaderStatus;
    let full = PiecewisePath::line(Pose2::IDENTITY, 60.0).unwrap();
    let params = SupervisorParams::default();
    let steps_to_alarm = (params.alarm_hidden_s / common::DT).round() as usize;
    assert_eq!(steps_to_alarm, 10, "the test assumes the 0.5 s default");
    let mut run = Loop::new(params, DriveMode::Follow, Pose2::IDENTITY);
    let scan: [Point2; 0] = [];
    let hidden = 40..70;
    for k in 0..100 {
        let path = Prefix {
            full: &full,
            length: 3.0 + 0.02 * k as f64,
        };
        let mut input = run.input(Some(&path)).with_scan(&scan);
        if hidden.contains(&k) {
            input.leader = LeaderStatus::Hidden;
        } else if (hidden.end..hidden.end + 10).contains(&k) {
            // Seen again before the path reaches them: the alarm lets them walk on.
            input.leader = LeaderStatus::Reacquired;
        }
        run.step_input(&input);
        let expected = (hidden.start + steps_to_alarm..hidden.end).contains(&k);
        assert_eq!(run.sup.alarm(), expected, "step {k}");
    }
    let alarms: Vec<_> = run
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::AlarmOn | EventKind::AlarmOff))
        .map(|e| (e.kind, e.reason))
        .collect();
    match alarms[..] {
        [
            (EventKind::AlarmOn, Reason::LeaderHidden { hidden_s }),
            (EventKind::AlarmOff, Reason::LeaderBack { .. }),
        ] => assert!((hidden_s - 0.5).abs() < 1e-9, "{hidden_s}"),
        _ => panic!("{alarms:?}"),
    }
    // Briefly hidden (a pedestrian passing in between) is no reason to call the leader.
    let mut quiet = Loop::new(params, DriveMode::Follow, Pose2::IDENTITY);
    for k in 0..100 {
        let path = Prefix {
            full: &full,
            length: 3.0 + 0.02 * k as f64,
        };
        let mut input = quiet.input(Some(&path)).with_scan(&scan);
        if k % 12 < 9 {
            input.leader = LeaderStatus::Hidden;
        }
        quiet.step_input(&input);
        assert!(!quiet.sup.alarm(), "step {k}");
    }
}

/// A straight 60 m path, and the default parameters without the scan timeout (these loops
/// hand over only the scans that matter to them).
fn straight_without_scan_timeout() -> (PiecewisePath, SupervisorParams) {
    let params = SupervisorParams {
        scan_timeout_s: f64::INFINITY,
        ..SupervisorParams::default()
    };
    (PiecewisePath::line(Pose2::IDENTITY, 60.0).unwrap(), params)
}

/// Re-acquiring a lost leader needs the camera, which sees ±35° ahead only: a robot
/// holding for one turns on the spot to face where they were last seen (at most
/// `search_turn_max_rad` off the path's heading), and once the leader is back it turns
/// onto the path before it drives on. Something inside the footprint's sweep forbids it.
#[test]
fn a_robot_holding_for_a_lost_leader_turns_to_look_for_them_and_back_before_driving() {
    use footsteps_control::LeaderStatus;
    let (full, params) = straight_without_scan_timeout();
    let short = Prefix {
        full: &full,
        length: 2.0,
    };
    let long = Prefix {
        full: &full,
        length: 6.0,
    };
    // Last seen straight to the left of the path: beyond the turn limit.
    let look = Point2::new(1.4, 3.0);
    let mut run = Loop::new(params, DriveMode::Follow, Pose2::IDENTITY);
    let scan: [Point2; 0] = [];
    let mut turned = false;
    for _ in 0..(12.0 / DT) as usize {
        let mut input = run.input(Some(&short)).with_scan(&scan);
        input.leader = LeaderStatus::Lost;
        input.look_at = Some(look);
        let twist = run.step_input(&input);
        assert!(twist.omega.abs() <= params.spot_turn_rate_rad_s + 1e-12);
        if twist.omega.abs() > 0.0 {
            assert_eq!(twist.v, 0.0, "a turn on the spot does not drive");
            assert_eq!(run.sup.state(), MotionState::Turning);
            turned = true;
        }
    }
    assert!(turned);
    let at = run.pose;
    assert!(
        (at.x - 1.4).abs() < 0.06,
        "rests at the last footstep: {at:?}"
    );
    assert!(
        (at.theta - params.search_turn_max_rad).abs() < 0.03,
        "faces the leader as far as allowed: {at:?}"
    );
    assert_eq!(run.sup.state(), MotionState::Holding);
    // The leader is back and the path grows: first the turn back, then the drive.
    let mut drove_at = None;
    for k in 0..(12.0 / DT) as usize {
        let input = run.input(Some(&long)).with_scan(&scan);
        let heading_before = run.pose.theta;
        let twist = run.step_input(&input);
        if twist.v > 0.0 && drove_at.is_none() {
            drove_at = Some(k);
            assert!(
                heading_before.abs() < 0.03,
                "drove off at {heading_before} rad"
            );
        }
    }
    assert!(drove_at.is_some_and(|k| k > 10), "{drove_at:?}");
    let end = run.pose;
    assert!((end.x - 4.5).abs() < 0.06 && end.y.abs() < 0.01, "{end:?}");
    // A wall beside the robot, inside the footprint's sweep: no turn.
    let mut cramped = Loop::new(params, DriveMode::Follow, Pose2::new(1.4, 0.0, 0.0));
    let wall = [Point2::new(0.0, 0.38)];
    for _ in 0..(5.0 / DT) as usize {
        let mut input = cramped.input(Some(&short)).with_scan(&wall);
        input.leader = LeaderStatus::Lost;
        input.look_at = Some(look);
        let twist = cramped.step_input(&input);
        assert_eq!(twist.omega, 0.0);
    }
}

/// A hidden leader's footsteps are known free: the robot closes up to
/// `hidden_follow_distance_m` behind the path's end to look round whatever hid them, and
/// keeps the following distance while the leader is seen. Anything at the path's end is
/// an obstacle then (no leader's legs to exclude).
#[test]
fn a_hidden_leader_is_approached_to_the_last_footstep_and_an_obstacle_there_stops_it() {
    use footsteps_control::LeaderStatus;
    let (full, params) = straight_without_scan_timeout();
    let path = Prefix {
        full: &full,
        length: 5.0,
    };
    // `world` are obstacle points in ⟨W⟩, handed over in the robot frame each step.
    let gap_after = |status: LeaderStatus, world: &[Point2]| {
        let mut run = Loop::new(params, DriveMode::Follow, Pose2::IDENTITY);
        // Long enough to creep up at the obstacle's slow speed.
        for _ in 0..(25.0 / DT) as usize {
            let scan: Vec<Point2> = world.iter().map(|&p| run.pose.inverse() * p).collect();
            let mut input = run.input(Some(&path)).with_scan(&scan);
            input.leader = status;
            run.step_input(&input);
        }
        let s = run.sup.report().frenet.unwrap().s;
        (5.0 - s, run.sup.state())
    };
    let (tracked, _) = gap_after(LeaderStatus::Tracked, &[]);
    assert!((tracked - 1.5).abs() < 0.06, "tracked: {tracked} m behind");
    for status in [LeaderStatus::Hidden, LeaderStatus::Lost] {
        let (gap, state) = gap_after(status, &[]);
        assert!((gap - 0.6).abs() < 0.06, "{status:?}: {gap} m behind");
        assert_eq!(state, MotionState::Holding, "{status:?}");
    }
    // Something 0.3 m before the path's end, where a seen leader's legs are ignored.
    let near_end = [Point2::new(4.7, 0.0), Point2::new(4.7, 0.1)];
    let (gap, state) = gap_after(LeaderStatus::Tracked, &near_end);
    assert!(
        (gap - 1.5).abs() < 0.06,
        "tracked: {gap} m behind, {state:?}"
    );
    let (gap, state) = gap_after(LeaderStatus::Hidden, &near_end);
    assert_eq!(state, MotionState::Blocked);
    assert!(gap > 0.6 + 0.3, "hidden: {gap} m behind");
}

/// The path ends short of a standing leader by its smoothing latency: the robot rests
/// `follow_distance_m` from the leader, measured along the path's end heading, and never
/// drives past the path's end to get there.
#[test]
fn a_standing_leader_beyond_the_path_end_is_followed_at_the_following_distance() {
    let (full, params) = straight_without_scan_timeout();
    let path = Prefix {
        full: &full,
        length: 5.0,
    };
    let gap_after = |standing_at: Option<Point2>| {
        let mut run = Loop::new(params, DriveMode::Follow, Pose2::IDENTITY);
        for _ in 0..(15.0 / DT) as usize {
            let mut input = run.input(Some(&path));
            input.leader_standing_at = standing_at;
            run.step_input(&input);
        }
        assert_eq!(run.sup.state(), MotionState::Holding, "{standing_at:?}");
        5.0 - run.sup.report().frenet.unwrap().s
    };
    for (leader, expected_gap) in [
        (None, 1.5),
        (Some(Point2::new(5.6, 0.0)), 0.9),
        // Off to the side: only the part along the end heading counts.
        (Some(Point2::new(5.4, 0.5)), 1.1),
        // Farther than the following distance: up to the path's end, no farther.
        (Some(Point2::new(8.0, 0.0)), 0.0),
        // Behind the path's end: the path's end counts.
        (Some(Point2::new(4.5, 0.0)), 1.5),
    ] {
        let gap = gap_after(leader);
        assert!(
            (gap - expected_gap).abs() < 0.06,
            "{leader:?}: {gap} m behind the path's end, expected {expected_gap}"
        );
    }
}
