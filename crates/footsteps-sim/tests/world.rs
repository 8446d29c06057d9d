//! Determinism, odometry statistics and drift, collisions, and the ROS map's agreement with
//! its polygon source.
#![allow(clippy::unwrap_used)]

mod support;

use footsteps_core::{Message, Point2, Pose2, Twist};
use footsteps_sim::{CollisionTarget, Scenario, SimEvent, SimMap, Simulator};
use std::fmt::Write;
use std::path::PathBuf;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

/// Everything a run emits over `steps`, as text (floats printed exactly).
fn transcript(scenario: &Scenario, seed: u64, steps: usize) -> String {
    let mut sim = Simulator::new(scenario, seed).unwrap();
    let mut out = String::new();
    for k in 0..steps {
        let command = Twist::new(0.6, 0.2 * ((k as f64) * 0.01).sin());
        let step = sim.step(command);
        for m in &step.messages {
            match m {
                // Crops are shared pictures; compare their pixels through a checksum.
                Message::People(p) => {
                    for o in &p.observations {
                        let sum: u64 = o
                            .crop
                            .as_ref()
                            .map(|c| c.as_raw().iter().map(|&b| b as u64).sum())
                            .unwrap_or(0);
                        write!(out, "{:?} {:?} {:?} {sum};", o.bbox, o.depth_m, o.score).unwrap();
                    }
                }
                other => write!(out, "{other:?}").unwrap(),
            }
        }
        write!(
            out,
            "{:?}{:?}{:?}",
            step.truth, step.camera_truth, step.events
        )
        .unwrap();
    }
    out
}

#[test]
fn the_same_seed_gives_the_same_run_and_another_seed_another() {
    let scenario = Scenario::load(&repo("scenarios/a_occlusion.toml")).unwrap();
    let a = transcript(&scenario, 42, 800);
    let b = transcript(&scenario, 42, 800);
    assert_eq!(a, b);
    assert_ne!(a, transcript(&scenario, 43, 800));
    assert!(a.len() > 100_000);
}

#[test]
fn odometry_noise_and_drift_follow_their_parameters() {
    let mut scenario = support::quiet(support::room(200.0), Pose2::new(-5.0, 5.0, 0.0));
    scenario.sensors.lidar.enabled = false;
    scenario.sensors.camera.enabled = false;
    let o = &mut scenario.sensors.odometry;
    o.speed_scale_error = 0.02;
    o.yaw_rate_bias_rad_s = 0.003;
    o.speed_noise_m_s = 0.02;
    o.yaw_rate_noise_rad_s = 0.01;
    o.slip_fraction = 0.03;
    let mut sim = Simulator::new(&scenario, 5).unwrap();
    let (mut v, mut w, mut stamps) = (Vec::new(), Vec::new(), Vec::new());
    let mut last = None;
    for k in 0..20_000 {
        let out = sim.step(Twist::new(1.0, 0.0));
        for m in out.messages {
            if let Message::Odometry(odom) = m
                && k > 200
            {
                v.push(odom.twist.v);
                w.push(odom.twist.omega);
                stamps.push(odom.stamp);
            }
        }
        last = Some(out.truth);
    }
    let stats = |x: &[f64]| {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        (
            m,
            (x.iter().map(|e| (e - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt(),
        )
    };
    let (mv, sv) = stats(&v);
    let (mw, sw) = stats(&w);
    assert!((mv - 1.02).abs() < 0.002, "mean speed {mv}");
    let expected_sv = (0.03f64.powi(2) + 0.02f64.powi(2)).sqrt();
    assert!(
        (sv / expected_sv - 1.0).abs() < 0.07,
        "speed std {sv} vs {expected_sv}"
    );
    assert!((mw - 0.003).abs() < 0.0005, "yaw-rate bias {mw}");
    assert!((sw / 0.01 - 1.0).abs() < 0.07, "yaw-rate std {sw}");
    // 50 Hz, evenly spaced.
    for pair in stamps.windows(2) {
        assert_eq!(pair[1].nanos() - pair[0].nanos(), 20_000_000);
    }
    // The odometry frame drifts away from the world: metres after 200 s.
    let drift = last.unwrap().world_from_odom;
    assert!(drift.position().norm() > 0.5, "{drift:?}");
}

#[test]
fn ideal_odometry_matches_the_truth_and_the_default_drifts_over_a_hallway_run() {
    let run = |ideal: bool| {
        let mut scenario = support::quiet(support::room(100.0), Pose2::new(-5.0, 5.0, 0.0));
        if ideal {
            let o = &mut scenario.sensors.odometry;
            (
                o.speed_scale_error,
                o.yaw_rate_bias_rad_s,
                o.speed_noise_m_s,
                o.yaw_rate_noise_rad_s,
                o.slip_fraction,
            ) = (0.0, 0.0, 0.0, 0.0, 0.0);
        }
        let mut sim = Simulator::new(&scenario, 2).unwrap();
        let mut odom = None;
        for k in 0..4000 {
            let out = sim.step(Twist::new(1.0, if k > 2000 { 0.3 } else { 0.0 }));
            for m in out.messages {
                if let Message::Odometry(o) = m {
                    odom = Some(o);
                }
            }
        }
        let truth = sim.truth();
        let odom = odom.unwrap();
        // world_from_robot = world_from_odom · odom_from_robot.
        assert!(
            (truth.world_from_odom * odom.pose)
                .position()
                .distance(truth.robot.position())
                < 1e-9
        );
        (odom.pose, scenario.robot.start.inverse() * truth.robot)
    };
    // Ideal wheels integrate exactly the realised motion (an arc after t = 20 s).
    let (odom, truth) = run(true);
    assert!(
        odom.position().distance(truth.position()) < 1e-9
            && (odom.theta - truth.theta).abs() < 1e-9
    );
    let (odom, truth) = run(false);
    assert!(odom.position().distance(truth.position()) > 0.05);
    // With the defaults a 40 s run drifts more than half a metre.
    let mut scenario = support::quiet(support::room(100.0), Pose2::new(-5.0, 5.0, 0.0));
    scenario.sensors.lidar.enabled = false;
    let mut sim = Simulator::new(&scenario, 2).unwrap();
    for _ in 0..4000 {
        sim.step(Twist::new(1.0, 0.0));
    }
    let drift = sim.truth().world_from_odom.position().norm();
    assert!(drift > 0.5, "{drift}");
}

#[test]
fn the_robot_stops_at_a_wall_and_reports_the_contact_once() {
    let scenario = support::quiet(support::room(3.0), Pose2::new(-2.0, 2.0, 0.0));
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let mut collisions = Vec::new();
    for _ in 0..800 {
        let out = sim.step(Twist::new(1.0, 0.0));
        collisions.extend(
            out.events
                .into_iter()
                .filter(|e| matches!(e, SimEvent::Collision { .. })),
        );
    }
    assert_eq!(collisions.len(), 1, "{collisions:?}");
    assert!(matches!(
        &collisions[0],
        SimEvent::Collision {
            target: CollisionTarget::Wall,
            ..
        }
    ));
    let x = sim.truth().robot.x;
    assert!(
        x < 3.0 - 0.3 && x > 3.0 - 0.3 - 0.02,
        "stopped just before the wall: {x}"
    );
    assert_eq!(sim.truth().robot_twist, Twist::ZERO);
}

#[test]
fn driving_into_a_person_is_reported() {
    let scenario = support::quiet(support::room(10.0), Pose2::new(2.0, 0.0, 0.0));
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let mut hit = false;
    for _ in 0..400 {
        let out = sim.step(Twist::new(1.0, 0.0));
        hit |= out.events.iter().any(|e| {
            matches!(e, SimEvent::Collision { target: CollisionTarget::Person(id), .. } if id.is_leader())
        });
    }
    assert!(hit);
}

#[test]
fn the_ros_hallway_agrees_with_its_polygon_source() {
    let polygon = SimMap::load(&repo("maps/hallway.toml")).unwrap();
    let grid_map = SimMap::load(&repo("maps/hallway.yaml")).unwrap();
    let grid = grid_map.source_grid().unwrap();
    assert_eq!(grid.resolution_m, 0.05);
    // Every polygon wall point lies in (or next to) an occupied cell.
    for s in polygon.segments() {
        for k in 0..=10 {
            let p = s.a + (s.b - s.a) * (k as f64 / 10.0);
            let (ix, iy) = grid.cell_of(p).unwrap();
            let near = (-1i64..=1).any(|dx| {
                (-1i64..=1)
                    .any(|dy| grid.is_occupied((ix as i64 + dx) as u32, (iy as i64 + dy) as u32))
            });
            assert!(near, "{p:?}");
        }
    }
    // Rays from the robot's start hit the grid's outline within a cell or two of a wall,
    // never farther than the wall itself.
    for deg in (0..360).step_by(7) {
        let origin = Point2::new(0.15, 0.0);
        let dir = Point2::from_angle((deg as f64).to_radians());
        let a = polygon.cast_ray(origin, dir, 40.0).unwrap();
        let b = grid_map.cast_ray(origin, dir, 40.0).unwrap();
        let hit = origin + dir * b;
        assert!(
            polygon.distance_to_walls(hit) < 0.1,
            "{deg}°: grid hit {hit:?} is off the walls"
        );
        assert!(
            b < a + 0.1 / dir.x.abs().max(dir.y.abs()),
            "{deg}°: {a} vs {b}"
        );
    }
    // The polygon map rasterises to a grid for the localisation.
    let g = polygon.to_occupancy_grid(0.1, 0.5).unwrap();
    assert!(g.is_occupied(
        g.cell_of(Point2::new(5.0, 1.2)).unwrap().0,
        g.cell_of(Point2::new(5.0, 1.2)).unwrap().1
    ));
    assert!(!g.is_occupied(
        g.cell_of(Point2::new(5.0, 0.0)).unwrap().0,
        g.cell_of(Point2::new(5.0, 0.0)).unwrap().1
    ));
}

#[test]
fn the_leader_bootstraps_then_walks_at_human_speed_with_sway() {
    let scenario = Scenario::load(&repo("scenarios/hallway.toml")).unwrap();
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let mut speeds = Vec::new();
    let mut sway: f64 = 0.0;
    while !sim.is_finished() {
        let out = sim.step(Twist::ZERO);
        let t = out.stamp.as_secs_f64();
        let l = &out.truth.leader;
        if t < 5.0 {
            assert_eq!(l.speed_m_s, 0.0, "stands still during the bootstrap");
            assert!(l.pose.position().distance(Point2::new(1.8, 0.0)) < 1e-12);
        } else if t > 8.0 && t < 25.0 {
            speeds.push(l.speed_m_s);
            sway = sway.max(l.body.distance(l.pose.position()));
        }
    }
    let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
    assert!((0.8..=1.5).contains(&mean), "{mean}");
    assert!(speeds.iter().all(|&v| v <= 1.2 + 1e-9));
    assert!((0.02..=0.04).contains(&sway), "{sway}");
    assert!(sim.leader_finished());
    let steps = sim.leader_footsteps();
    // One footfall per ~0.65 m walked.
    assert!(steps.len() > 30 && steps.len() < 45, "{}", steps.len());
    assert_eq!(sim.leader_trajectory().len(), 4001);
}
