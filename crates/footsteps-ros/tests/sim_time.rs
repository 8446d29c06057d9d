//! `use_sim_time`: the node's watchdog runs on `/clock`.
//!
//! The node runs in this process; a peer publishes the simulated hallway's scans and
//! odometry with `/clock` at every physics step. It asserts that the node starts on sim
//! time; that a paused simulation (no `/clock`, no sensors) pauses the watchdog instead
//! of tripping it; that sensors dying while `/clock` runs on give a zero command stamped
//! within 0.5 s of sim time of the last sensor message; and that a `/clock` going
//! backwards (a simulator reset) holds the robot still and starts the follower over.

mod support;

use std::time::{Duration, Instant};

use footsteps::follower::{FollowerParams, Recognition};
use footsteps_core::{Message, Pose2, Timestamp, Twist};
use footsteps_io::ros2::msgs::geometry_msgs::TwistStamped;
use footsteps_io::ros2::msgs::nav_msgs::Odometry as OdometryMsg;
use footsteps_io::ros2::msgs::rosgraph_msgs::Clock;
use footsteps_io::ros2::msgs::sensor_msgs::LaserScan as LaserScanMsg;
use footsteps_ros::node::{advertise, subscribe};
use footsteps_ros::{
    FollowerSpec, FootstepsNode, NetworkScope, NodeParams, dds_node, reliable_qos, sensor_qos,
};
use footsteps_sim::{Scenario, Simulator};
use support::{domain_id, passed_in_own_netns, repo_root};

const FILE: u16 = 2;

#[test]
fn the_watchdog_runs_on_sim_time_and_a_clock_reset_starts_over() {
    if !passed_in_own_netns("the_watchdog_runs_on_sim_time_and_a_clock_reset_starts_over") {
        sim_time();
    }
}

fn sim_time() {
    let domain = domain_id(FILE, 0);
    let spec = FollowerSpec {
        params: FollowerParams {
            recognition: Recognition::Geometric,
            ..FollowerParams::default()
        },
        initial_pose: Pose2::IDENTITY,
        grid: None,
        identifier: None,
        rebuild_identifier: None,
    };
    let params = NodeParams {
        domain_id: domain,
        use_sim_time: true,
        stale_after_s: 0.3,
        tf_wait_s: 0.0,
        subscribe_images: false,
        ..NodeParams::default()
    };
    let mut node = FootstepsNode::new(params, spec).expect("node");
    let (mut peer, _peer_context) =
        dds_node(domain, &NetworkScope::Loopback, "/", "sim_time_peer").expect("peer");
    let scan = advertise::<LaserScanMsg>(&mut peer, "/scan", sensor_qos()).expect("scan");
    let odom = advertise::<OdometryMsg>(&mut peer, "/odom", sensor_qos()).expect("odom");
    let clock = advertise::<Clock>(&mut peer, "/clock", sensor_qos()).expect("clock");
    let cmd = subscribe::<TwistStamped>(&mut peer, "/cmd_vel", reliable_qos()).expect("cmd");

    let scenario = Scenario::load(&repo_root().join("scenarios/hallway.toml")).expect("scenario");
    let mut sim = Simulator::new(&scenario, 3).expect("simulator");
    let mut last_sensor = Timestamp::ZERO;
    // Plays `seconds` of simulation (paced to the wall clock), with or without sensors.
    let mut play = |node: &mut FootstepsNode, seconds: f64, sensors: bool, last: &mut Timestamp| {
        let wall = Instant::now();
        let start = sim.time();
        while sim.time().secs_since(start) < seconds {
            let out = sim.step(Twist::ZERO);
            let _ = clock.publish(Clock {
                clock: out.stamp.into(),
            });
            if sensors {
                for m in &out.messages {
                    match m {
                        Message::Scan(s) => {
                            let _ = scan.publish(LaserScanMsg::from_core(s, "laser"));
                            *last = out.stamp;
                        }
                        Message::Odometry(o) => {
                            let _ = odom.publish(OdometryMsg::from_core(o, "odom", "base_link"));
                            *last = out.stamp;
                        }
                        _ => {}
                    }
                }
            }
            node.spin_once(Instant::now());
            let ahead = Duration::from_secs_f64(sim.time().secs_since(start));
            if let Some(wait) = ahead.checked_sub(wall.elapsed()) {
                std::thread::sleep(wait);
            }
        }
    };
    let spin_for = |node: &mut FootstepsNode, wall: Duration| {
        let until = Instant::now() + wall;
        while Instant::now() < until {
            node.spin_once(Instant::now());
            std::thread::sleep(Duration::from_millis(2));
        }
    };

    // Discovery, then the node starts on sim time and commands.
    play(&mut node, 6.0, true, &mut last_sensor);
    assert!(node.follower().is_some(), "not started: {:?}", node.stats());
    assert!(node.stats().commands > 50, "{:?}", node.stats());
    let episodes = node.stats().stale_episodes;

    // Paused: nothing for 1.5 s of wall time. Sim time stands still, so nothing is stale.
    while let Ok(Some(_)) = cmd.take() {}
    spin_for(&mut node, Duration::from_millis(1500));
    assert_eq!(
        node.stats().stale_episodes,
        episodes,
        "a paused simulation tripped the watchdog"
    );

    // The sensors die while /clock runs on.
    let died_at = last_sensor;
    while let Ok(Some(_)) = cmd.take() {}
    play(&mut node, 1.0, false, &mut last_sensor);
    spin_for(&mut node, Duration::from_millis(200));
    let mut zero_stamps = Vec::new();
    while let Ok(Some((t, _))) = cmd.take() {
        if t.twist.linear.x == 0.0 && t.twist.angular.z == 0.0 {
            zero_stamps.push(Timestamp::from(t.header.stamp));
        }
    }
    let first = zero_stamps
        .iter()
        .find(|&&s| s > died_at)
        .copied()
        .unwrap_or_else(|| panic!("no zero after the sensors died: {zero_stamps:?}"));
    let delay = first.secs_since(died_at);
    eprintln!("zero {delay:.3} s of sim time after the sensors died");
    assert!(
        delay <= 0.5,
        "zero came {delay} s (sim) after the sensors died"
    );
    assert_eq!(
        node.stats().stale_episodes,
        episodes + 1,
        "{:?}",
        node.stats()
    );

    // /clock jumps back 5 s: the node holds still and starts over at the new time.
    let back = sim.time().add_secs(-5.0);
    let _ = clock.publish(Clock { clock: back.into() });
    let until = Instant::now() + Duration::from_secs(5);
    while node.stats().clock_resets == 0 && Instant::now() < until {
        node.spin_once(Instant::now());
        std::thread::sleep(Duration::from_millis(2));
    }
    assert_eq!(node.stats().clock_resets, 1, "{:?}", node.stats());
    assert!(
        node.follower().is_none(),
        "the follower was not started over"
    );
    assert_eq!(node.stats().state, "starting");
}
