//! The supervisor in the simulator's closed loop, with a perfect leader path (a clothoid
//! spline through the leader's true walking poses) and the robot's true pose: accuracy on
//! the leader's footsteps, no collisions, no corner cutting, obstacle, alarm and fault.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::sim::{SimRun, deviation_from_footsteps, follow, scenario};
use footsteps_control::{
    EstimatorStatus, EventKind, FrenetState, MotionState, Reason, SupervisorParams,
};
use footsteps_core::{Point2, Twist};

fn check_accuracy(name: &str) -> SimRun {
    let run = follow(&scenario(name), SupervisorParams::default(), |_, _| {});
    let (rms, max) = deviation_from_footsteps(&run.leader, &run.robot);
    let travelled: f64 = run
        .robot
        .windows(2)
        .map(|w| w[0].1.position().distance(w[1].1.position()))
        .sum();
    eprintln!("{name}: deviation rms {rms:.4} m, max {max:.4} m over {travelled:.1} m");
    assert!(
        run.collisions.is_empty(),
        "{name}: collisions {:?}",
        run.collisions
    );
    assert!(
        rms <= 0.03 && max <= 0.10,
        "{name}: rms {rms:.4} max {max:.4}"
    );
    assert!(travelled > 10.0, "{name}: only {travelled} m driven");
    // Every command within the limits (no emergency stop happens in these runs).
    let lim = SupervisorParams::default().limits;
    for w in run.twists.windows(2) {
        assert!(lim.admits(w[0], w[1], 0.02), "{name}: {w:?}");
    }
    run
}

#[test]
fn hallway_on_the_footsteps() {
    check_accuracy("hallway.toml");
}

#[test]
fn sharp_right_turn_on_the_footsteps_without_cutting_the_corner() {
    let run = check_accuracy("c_right_turn.toml");
    // The robot went round the corner (the corridor turns to −y at x = 10–12 m)...
    assert!(
        run.robot.iter().any(|(_, p)| p.y < -6.0),
        "did not get round the corner"
    );
    // ...on the inside no nearer to the path's right than a centimetre...
    let path = run.final_path.as_ref().unwrap();
    let mut hint = Some(0.0);
    let mut inside = 0.0_f64;
    for (_, pose) in &run.robot {
        let f = FrenetState::of(path, *pose, hint).unwrap();
        hint = Some(f.s.max(0.0));
        if f.s > 0.0 {
            inside = inside.max(-f.lateral_m);
        }
    }
    assert!(inside <= 0.01, "cut the corner by {inside:.4} m");
    // ...and with its footprint (0.3 m) clear of the wall's inner corner at (10, −1).
    let corner = Point2::new(10.0, -1.0);
    let nearest = run
        .robot
        .iter()
        .map(|(_, p)| p.position().distance(corner))
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest > 0.35,
        "passed {nearest:.3} m from the inner corner"
    );
}

#[test]
fn lab_on_the_footsteps() {
    check_accuracy("control/lab_clear.toml");
}

#[test]
fn a_leader_walking_through_an_obstacle_is_not_followed_into_it() {
    // Simulated people walk through anything that is not a wall: a crate put on the lab
    // leader's leg from (6.0, 4.4) to (4.6, 4.6) lies on their footsteps, and on them the
    // robot must stop short of it rather than hit it.
    let mut lab = scenario("lab.toml");
    let (x0, x1, y0, y1) = (5.1, 5.5, 4.3, 4.7);
    lab.obstacles.push(footsteps_sim::ObstacleSpec {
        name: "crate".into(),
        shape: footsteps_sim::ObstacleShape::Polygon(vec![
            Point2::new(x0, y0),
            Point2::new(x1, y0),
            Point2::new(x1, y1),
            Point2::new(x0, y1),
        ]),
        appear_s: 0.0,
        vanish_s: None,
    });
    let run = follow(&lab, SupervisorParams::default(), |_, _| {});
    assert!(run.collisions.is_empty(), "{:?}", run.collisions);
    let blocked = run
        .states
        .iter()
        .filter(|s| s.1 == MotionState::Blocked)
        .count();
    assert!(blocked > 100, "blocked for {blocked} steps");
    let pillar = |p: Point2| {
        let dx = (x0 - p.x).max(p.x - x1).max(0.0);
        let dy = (y0 - p.y).max(p.y - y1).max(0.0);
        dx.hypot(dy)
    };
    let nearest = run
        .robot
        .iter()
        .map(|(_, p)| pillar(p.position()))
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest - 0.3 >= 0.3,
        "footprint {:.3} m from the crate",
        nearest - 0.3
    );
    // One stop, not a flicker between slowing and blocked.
    let stops = run
        .events
        .iter()
        .filter(|e| matches!(e.reason, Reason::StoppedForObstacle { .. }))
        .count();
    assert_eq!(stops, 1, "{:?}", run.events);
}

#[test]
fn obstacle_scenario_slows_stops_short_and_resumes() {
    // Case (d): a door closes across the hallway at x = 10 m from 13.8 s to 21.8 s.
    let run = follow(
        &scenario("d_obstacle.toml"),
        SupervisorParams::default(),
        |_, _| {},
    );
    assert!(run.collisions.is_empty(), "{:?}", run.collisions);
    let at = |kind: MotionState| {
        run.states
            .iter()
            .find(|s| s.1 == kind)
            .map(|s| s.0.as_secs_f64())
    };
    let slowing = at(MotionState::Slowing).expect("slowed for the door");
    let blocked = at(MotionState::Blocked).expect("stopped for the door");
    assert!(
        (13.8..15.0).contains(&slowing) && blocked > slowing,
        "{slowing} {blocked}"
    );
    // Stopped with the footprint (0.3 m) at least 0.3 m before the door's face at x = 10.
    let stopped_x = run
        .robot
        .iter()
        .zip(&run.states)
        .filter(|(_, s)| s.1 == MotionState::Blocked)
        .map(|((_, p), _)| p.x)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        10.0 - (stopped_x + 0.3) >= 0.3,
        "front at {}",
        stopped_x + 0.3
    );
    // Resumed after the door opened and went on past it.
    let resumed = run
        .events
        .iter()
        .find(|e| e.reason == Reason::ObstacleCleared)
        .expect("resumed");
    assert!(resumed.stamp.as_secs_f64() > 21.8, "{resumed:?}");
    assert!(
        run.robot.last().unwrap().1.x > 14.0,
        "{:?}",
        run.robot.last()
    );
}

#[test]
fn leader_too_fast_raises_the_alarm_within_half_a_second() {
    let params = SupervisorParams::default();
    let run = follow(&scenario("f_too_fast.toml"), params, |_, _| {});
    let crossed = run
        .gaps
        .iter()
        .find(|g| g.1 > params.alarm_distance_m)
        .expect("the leader got too far")
        .0;
    let on = run
        .events
        .iter()
        .find(|e| e.kind == EventKind::AlarmOn)
        .expect("an alarm");
    let delay = on.stamp.secs_since(crossed);
    assert!(
        (0.0..=0.5).contains(&delay),
        "alarm {delay} s after crossing"
    );
    assert!(matches!(on.reason, Reason::LeaderTooFar { .. }), "{on:?}");
    assert!(run.collisions.is_empty());
}

#[test]
fn estimator_fault_stops_within_one_control_period() {
    let fault = 12.0..16.0;
    let run = follow(
        &scenario("hallway.toml"),
        SupervisorParams::default(),
        |t, input| {
            if fault.contains(&t) {
                input.estimator = EstimatorStatus::Fault;
            }
        },
    );
    // The first step in the fault window commands v = 0, and so does every one after.
    let in_fault: Vec<_> = run
        .robot
        .iter()
        .zip(&run.twists)
        .filter(|((t, _), _)| fault.contains(&t.as_secs_f64()))
        .collect();
    assert!(!in_fault.is_empty());
    assert!(in_fault.iter().all(|(_, tw)| **tw == Twist::ZERO));
    let before = run
        .robot
        .iter()
        .zip(&run.twists)
        .rfind(|((t, _), _)| t.as_secs_f64() < fault.start)
        .unwrap();
    assert!(before.1.v > 0.5, "it was driving before the fault");
    // It waits for re-initialisation, then follows again.
    assert!(
        run.events
            .iter()
            .any(|e| e.reason == Reason::EstimatorRecovered)
    );
    let (rms, max) = deviation_from_footsteps(&run.leader, &run.robot);
    assert!(rms <= 0.03 && max <= 0.10, "rms {rms} max {max}");
}

#[test]
fn leader_standing_still_for_long_the_robot_holds_behind_and_follows_on() {
    // Case (e): the leader stands at x = 12 m for 30 s.
    let run = follow(
        &scenario("e_long_stop.toml"),
        SupervisorParams::default(),
        |_, _| {},
    );
    assert!(run.collisions.is_empty(), "{:?}", run.collisions);
    // While the leader stands (well inside 15.5..45.5 s), the robot holds 1.5 m behind,
    // at rest, and the alarm stays off.
    let window = 25.0..44.0;
    let standing: Vec<_> = run
        .states
        .iter()
        .zip(&run.twists)
        .filter(|(s, _)| window.contains(&s.0.as_secs_f64()))
        .collect();
    assert!(!standing.is_empty());
    for (state, twist) in &standing {
        assert_eq!(state.1, MotionState::Holding, "{state:?}");
        assert!(!state.2, "alarm while the leader waits");
        assert_eq!(twist.v, 0.0);
    }
    // The gap stays within the holding band: the stop point, up to the resume gap (0.2 m)
    // plus one waypoint of path growth beyond it.
    for gap in run
        .gaps
        .iter()
        .filter(|g| window.contains(&g.0.as_secs_f64()))
    {
        assert!((1.45..=1.9).contains(&gap.1), "gap {}", gap.1);
    }
    // It follows on when the leader walks again, on the footsteps.
    let moved_on = run
        .events
        .iter()
        .find(|e| e.reason == Reason::LeaderMovedOn)
        .expect("followed on");
    assert!(moved_on.stamp.as_secs_f64() > 44.0, "{moved_on:?}");
    assert!(run.robot.last().unwrap().1.x > 20.0);
    let (rms, max) = deviation_from_footsteps(&run.leader, &run.robot);
    assert!(rms <= 0.03 && max <= 0.10, "rms {rms} max {max}");
}
