//! The ROS 2 node end to end, across processes, on loopback only.
//!
//! `footsteps-node` runs as a child process; the test plays the simulated hallway into
//! it from its own RustDDS participant (`support::player`) and drives the simulated
//! robot with the node's `/cmd_vel` (TwistStamped, the default). It asserts, once with
//! the node dead-reckoning and its mountings from `/tf_static` (the config file it is
//! given has them wrong on purpose), and once localised on a `map_server` map with no TF
//! (the config's mounting, after the TF wait), that the robot followed the leader's
//! footsteps, that every DDS writer announced only loopback locators, that the start-up
//! report names where each mounting came from, that the node publishes `map → odom` and
//! the leader frame on `/tf` and markers on `/footsteps/markers`, that the sensors dying
//! (the player stops) makes the node command zero within 0.5 s and keep it there, and
//! that SIGTERM stops the node cleanly with a final zero. Other tests feed the node
//! broken messages, and refuse bad parameters and parameter files.
//!
//! Isolation: when the test runs as root and `unshare` and `ip` exist, it re-runs itself
//! inside a fresh network namespace whose only interface is `lo`, so even a bug in the
//! loopback restriction could not put a packet on a real network. Otherwise it runs on
//! the host's loopback directly (every participant is limited to 127.0.0.1 anyway).

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use footsteps::follower::{FollowerParams, Recognition};
use footsteps_core::{CameraIntrinsics, DepthImage, Odometry, Pose2, RgbImage, Timestamp, Twist};
use footsteps_io::ros2::msgs::geometry_msgs::TwistStamped;
use footsteps_io::ros2::msgs::nav_msgs::Odometry as OdometryMsg;
use footsteps_io::ros2::msgs::sensor_msgs::{CameraInfo, Image};
use footsteps_io::ros2::msgs::std_msgs::StringMsg;
use footsteps_io::ros2::msgs::tf2_msgs::TFMessage;
use footsteps_io::ros2::msgs::visualization_msgs::MarkerArray;
use footsteps_ros::node::{advertise, subscribe};
use footsteps_ros::{
    FollowerSpec, FootstepsNode, NetworkScope, NodeParams, TopicNames, dds_context, dds_node,
    reliable_qos, sensor_qos, type_name,
};
use footsteps_sim::{Scenario, write_ros_map};
use ros2_client::{Name, NodeName, NodeOptions};
use support::player::{PlayOptions, PlayerThread, RustDdsTransport};
use support::{
    Children, NODE_EXE, domain_id, lines_of, log_file, passed_in_own_netns, read_log, repo_root,
};

/// This file's block of test domains.
const FILE: u16 = 0;

#[test]
fn node_follows_in_closed_loop_and_stops_when_inputs_go_stale() {
    if !passed_in_own_netns("node_follows_in_closed_loop_and_stops_when_inputs_go_stale") {
        closed_loop(0, None, Camera::Boxes);
    }
}

#[test]
fn node_localised_on_a_ros_map_follows_in_closed_loop() {
    if !passed_in_own_netns("node_localised_on_a_ros_map_follows_in_closed_loop") {
        // The hallway's walls as a map_server map, as a robot's saved SLAM map would be.
        let scenario =
            Scenario::load(&repo_root().join("scenarios/hallway.toml")).expect("scenario");
        let grid = scenario.map.to_occupancy_grid(0.05, 1.0).expect("grid");
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("node_loopback_map");
        std::fs::create_dir_all(&dir).expect("map dir");
        write_ros_map(&grid, &dir, "hallway").expect("writing the map");
        closed_loop(2, Some(dir.join("hallway.yaml")), Camera::Boxes);
    }
}

/// The CNN path: rendered colour and depth images over DDS, the node's SSD detector and
/// KNN recogniser on them. Needs the model files (`scripts/fetch-models.sh`) and most of
/// two cores: run with `cargo test -p footsteps-ros --test node_loopback -- --ignored`.
#[test]
#[ignore = "slow: the CNN on every frame the node keeps up with; needs the model files"]
fn node_with_the_cnn_follows_on_rendered_images() {
    if !passed_in_own_netns("node_with_the_cnn_follows_on_rendered_images") {
        closed_loop(4, None, Camera::Images);
    }
}

/// What the player sends for the camera.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Camera {
    /// `vision_msgs/Detection2DArray` boxes; the node runs the geometric recogniser.
    Boxes,
    /// Rendered colour + depth images; the node runs the CNN with its detector.
    Images,
}

/// A robot config whose mountings are wrong by 0.35 m and 0.3 rad: a node that used them
/// instead of TF would not follow within the bars.
fn wrong_mounting_config() -> PathBuf {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("node_loopback_wrong_mounting.toml");
    std::fs::write(
        &path,
        "[mounting]\nrobot_from_lidar = [0.5, 0.1, 0.3]\ncamera_in_lidar_m = [0.3, 0.2, 0.9]\n",
    )
    .expect("config file");
    path
}

/// Node and player in closed loop on test domain `k`; with `map`, the node localises
/// against it (the robot starts at the map's origin) and gets no TF.
fn closed_loop(k: u16, map: Option<PathBuf>, camera: Camera) {
    let root = repo_root();
    let domain = domain_id(FILE, k);
    let tag = match (&map, camera) {
        (_, Camera::Images) => "cnn",
        (Some(_), _) => "map",
        (None, _) => "odom",
    };
    let mut children = Children::default();

    // The test's own subscribers, on the same loopback-only participant code.
    let probe_context = dds_context(domain, &NetworkScope::Loopback).expect("test participant");
    let mut probe = probe_context
        .new_node(
            NodeName::new("/", "node_test_probe").expect("name"),
            NodeOptions::new().enable_rosout(false),
        )
        .expect("test node");
    let cmd = subscribe::<TwistStamped>(&mut probe, "/cmd_vel", reliable_qos()).expect("cmd");
    let tf = subscribe::<TFMessage>(&mut probe, "/tf", reliable_qos()).expect("tf");
    let markers = subscribe::<MarkerArray>(&mut probe, "/footsteps/markers", reliable_qos())
        .expect("markers");

    let node_log = format!("node_loopback_node_{tag}.log");
    let mut node = Command::new(NODE_EXE);
    node.args(["--domain-id", &domain.to_string()]);
    if camera == Camera::Boxes {
        node.arg("--no-cnn");
    }
    match &map {
        // No TF: the mounting comes from the (default) config once the wait is over.
        Some(map) => {
            node.arg("--map")
                .arg(map)
                .args(["--initial-pose", "0,0,0", "--tf-wait-s", "1"]);
        }
        None => {
            node.arg("--config").arg(wrong_mounting_config());
        }
    }
    let node = node
        // Stale after 0.3 s: zero reaches the robot within 0.5 s of the sensors'
        // death with room for a loaded machine's scheduling delays.
        .args(["--stale-after-s", "0.3"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(log_file(&node_log))
        .spawn()
        .expect("starting footsteps-node");
    children.0.push(node);
    let node_lines = lines_of(&mut children.0[0]);

    let scenario = Scenario::load(&root.join("scenarios/hallway.toml")).expect("scenario");
    let options = PlayOptions {
        // The leader stands for 5 s, then walks: 16 s gives about 10 m of following.
        report_at_s: 16.0,
        images: camera == Camera::Images,
        tf_static: map.is_none(),
        ..PlayOptions::default()
    };
    let mut player = PlayerThread::start(scenario, 1, options, move || {
        RustDdsTransport::new(
            domain,
            &NetworkScope::Loopback,
            &TopicNames::default(),
            true,
        )
    });

    // Discovery (≤ 30 s, the player's own limit) plus 16 s paced to the wall clock.
    let report = player
        .report
        .recv_timeout(Duration::from_secs(60))
        .expect("the player's report (see target/tmp/node_loopback_*.log)");
    let report = serde_json::to_value(&report).expect("report as JSON");
    eprintln!("player report ({tag}): {report}");
    let f = |key: &str| report[key].as_f64().unwrap_or(f64::NAN);
    let err = |key: &str| report["following_error"][key].as_f64().unwrap_or(f64::NAN);

    // The robot followed: the leader walked about 11 m in 11 s and the robot, which
    // keeps its following distance behind, drives most of it (about 10 m here). The
    // worst-case bound is the paper's ±0.25 m tolerance on the footsteps; the RMS bar is
    // the issue's 0.05 m (over DDS the loop measured 0.01 m on this run), so a robot
    // that cut the corners, trailed a pedestrian, stood still or used the wrong
    // mounting would break them.
    assert!(f("leader_walked_m") > 8.0, "{report}");
    assert!(
        f("travelled_m") > 7.0,
        "the robot did not follow far enough: {report}"
    );
    assert!(err("samples") > 300.0, "{report}");
    assert!(err("rms_m") < 0.05, "{report}");
    assert!(err("max_m") < 0.25, "{report}");
    assert_eq!(report["collisions"], 0, "{report}");
    assert_eq!(report["moved_along_path"], true, "{report}");
    assert!(f("nonzero_commands") > 100.0, "{report}");

    // The start-up report said where each mounting came from.
    let log = read_log(&node_log);
    if map.is_none() {
        assert!(
            log.contains("LIDAR mounting from TF (laser -> base_link)"),
            "{log}"
        );
        assert!(
            log.contains("camera mounting from TF (camera_color_optical_frame -> base_link)"),
            "{log}"
        );
        assert!(log.contains("world odom (dead reckoning)"), "{log}");
    } else {
        assert!(
            log.contains("LIDAR mounting from the robot config"),
            "{log}"
        );
        assert!(log.contains("publishing map -> odom"), "{log}");
    }

    // What the node and the player announced in discovery: every locator of every
    // writer of theirs is on the loopback interface, and none is multicast.
    let writers: Vec<_> = probe_context
        .domain_participant()
        .discovered_writers()
        .into_iter()
        .filter(|w| w.publication_topic_data.topic_name.starts_with("rt/"))
        .collect();
    let topics: Vec<&str> = writers
        .iter()
        .map(|w| w.publication_topic_data.topic_name.as_str())
        .collect();
    for topic in [
        "rt/cmd_vel",
        "rt/footsteps/leader",
        "rt/footsteps/markers",
        "rt/tf",
        "rt/scan",
        "rt/odom",
    ] {
        assert!(
            topics.contains(&topic),
            "{topic} not discovered: {topics:?}"
        );
    }
    for w in &writers {
        let proxy = &w.writer_proxy;
        assert!(proxy.multicast_locator_list.is_empty(), "{proxy:?}");
        assert!(!proxy.unicast_locator_list.is_empty(), "{proxy:?}");
        for locator in &proxy.unicast_locator_list {
            // RustDDS does not export its locator type; its Debug form names the address.
            let text = format!("{locator:?}");
            let on_loopback = text.starts_with("UdpV4(127.") || text.starts_with("UdpV6([::1]");
            assert!(
                on_loopback,
                "{} announces {locator:?}",
                w.publication_topic_data.topic_name
            );
        }
    }
    eprintln!("{} writers, all on loopback: {topics:?}", writers.len());

    // /tf carries the leader frame (and, localised, map -> odom); the markers show the
    // path and the leader.
    let mut edges = std::collections::BTreeSet::new();
    while let Ok(Some((m, _))) = tf.take() {
        for t in m.transforms {
            edges.insert((t.header.frame_id, t.child_frame_id));
        }
    }
    let world = if map.is_some() { "map" } else { "odom" };
    assert!(
        edges.contains(&(world.to_string(), "footsteps/leader".to_string())),
        "{edges:?}"
    );
    if map.is_some() {
        assert!(
            edges.contains(&("map".to_string(), "odom".to_string())),
            "{edges:?}"
        );
    }
    let mut namespaces = std::collections::BTreeSet::new();
    while let Ok(Some((m, _))) = markers.take() {
        namespaces.extend(m.markers.into_iter().map(|m| m.ns));
    }
    for ns in ["path", "leader", "state"] {
        assert!(namespaces.contains(ns), "{namespaces:?}");
    }

    // While the player plays on the robot is still driving: the probe sees motion.
    while let Ok(Some(_)) = cmd.take() {}
    let mut moving = false;
    let until = Instant::now() + Duration::from_secs(3);
    while Instant::now() < until && !moving {
        while let Ok(Some((t, _))) = cmd.take() {
            moving |= t.twist.linear.x.abs() > 0.05;
            assert_eq!(t.header.frame_id, "base_link");
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(
        moving,
        "the node was not commanding motion before the sensors died"
    );

    // Every sensor dies at once.
    player.kill();
    let killed = Instant::now();
    let mut seen: Vec<(Duration, f64, f64)> = Vec::new();
    while killed.elapsed() < Duration::from_millis(1500) {
        while let Ok(Some((t, _))) = cmd.take() {
            seen.push((killed.elapsed(), t.twist.linear.x, t.twist.angular.z));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let is_zero = |&(_, v, w): &(Duration, f64, f64)| v == 0.0 && w == 0.0;
    let first_zero_after_motion = seen.iter().rposition(|s| !is_zero(s)).map_or(0, |i| i + 1);
    let zeros = &seen[first_zero_after_motion..];
    assert!(
        !zeros.is_empty(),
        "no zero command after the sensors died: {seen:?}"
    );
    eprintln!("first zero {:?} after the sensors died", zeros[0].0);
    assert!(
        zeros[0].0 < Duration::from_millis(500),
        "zero came {:?} after the sensors died: {seen:?}",
        zeros[0].0
    );
    // It stays zero: repeated every 0.1 s while the inputs are silent.
    assert!(zeros.len() >= 5, "zero is not repeated: {seen:?}");

    // SIGTERM: the node publishes zero, prints its counters and exits 0.
    let pid = children.0[0].id().to_string();
    let signalled = Command::new("kill").args(["-TERM", &pid]).status();
    assert!(signalled.is_ok_and(|s| s.success()), "kill -TERM failed");
    let stats_line = node_lines
        .recv_timeout(Duration::from_secs(10))
        .expect("the node's counters after SIGTERM");
    let stats: serde_json::Value = serde_json::from_str(&stats_line).expect("JSON counters");
    eprintln!("node counters: {stats}");
    let status = children.0[0].wait().expect("node exit");
    assert!(status.success(), "node exited with {status}");
    assert_eq!(stats["shutdown_zeros"], 3, "{stats}");
    assert!(stats["stale_episodes"].as_u64() >= Some(1), "{stats}");
    assert!(stats["scans"].as_u64() > Some(250), "{stats}");
    match camera {
        Camera::Boxes => assert!(stats["detection_arrays"].as_u64() > Some(150), "{stats}"),
        // The node drops frames to keep half its time for the controller; the CNN in a
        // debug build manages a few frames a second.
        Camera::Images => assert!(stats["camera_frames"].as_u64() > Some(20), "{stats}"),
    }
    assert!(stats["commands"].as_u64() > Some(500), "{stats}");
    assert_eq!(stats["tf_problems"], 0, "{stats}");
}

#[test]
fn node_skips_wrong_types_bad_values_and_mismatched_images() {
    if !passed_in_own_netns("node_skips_wrong_types_bad_values_and_mismatched_images") {
        bad_input();
    }
}

/// Spins `node` until `done` holds or `limit` passes, calling `publish` every 20 ms.
fn spin_until(
    node: &mut FootstepsNode,
    limit: Duration,
    mut publish: impl FnMut(),
    done: impl Fn(&FootstepsNode) -> bool,
) -> bool {
    let start = Instant::now();
    let mut last = None::<Instant>;
    while start.elapsed() < limit {
        if last.is_none_or(|t| t.elapsed() >= Duration::from_millis(20)) {
            publish();
            last = Some(Instant::now());
        }
        node.spin_once(Instant::now());
        if done(node) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    false
}

/// The node in this process, a peer that publishes broken messages: every one is
/// counted and skipped, none reaches the follower, nothing panics, and the node keeps
/// commanding zero because no valid scan or odometry ever arrived.
fn bad_input() {
    let domain = domain_id(FILE, 1);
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
    let node_params = NodeParams {
        domain_id: domain,
        node_name: "footsteps_bad_input".into(),
        subscribe_images: true,
        stale_after_s: 0.2,
        ..NodeParams::default()
    };
    let mut node = FootstepsNode::new(node_params, spec).expect("node");
    let (mut peer, _peer_context) =
        dds_node(domain, &NetworkScope::Loopback, "/", "bad_input_peer").expect("peer");
    let qos = sensor_qos();
    let cmd = subscribe::<TwistStamped>(&mut peer, "/cmd_vel", reliable_qos()).expect("probe");

    // 1. A std_msgs/String published under LaserScan's type name: undecodable.
    let scan_topic = peer
        .create_topic(
            &Name::parse("/scan").expect("name"),
            type_name("sensor_msgs/msg/LaserScan"),
            &qos,
        )
        .expect("topic");
    let wrong = peer
        .create_publisher::<StringMsg>(&scan_topic, Some(qos.clone()))
        .expect("publisher");
    let rejected_before = node.stats().rejected;
    let got = spin_until(
        &mut node,
        Duration::from_secs(20),
        || {
            let _ = wrong.publish(StringMsg { data: "x".into() });
        },
        |n| n.stats().rejected > rejected_before + 2,
    );
    assert!(
        got,
        "undecodable scans were not counted: {:?}",
        node.stats()
    );

    // 2. Odometry with a NaN position: decodes, the converter refuses it.
    let odom = advertise::<OdometryMsg>(&mut peer, "/odom", qos.clone()).expect("odom");
    let mut bad_odom = OdometryMsg::from_core(
        &Odometry::new(Timestamp::from_nanos(1), Pose2::IDENTITY, Twist::ZERO),
        "odom",
        "base_link",
    );
    bad_odom.pose.pose.position.x = f64::NAN;
    let rejected_before = node.stats().rejected;
    let got = spin_until(
        &mut node,
        Duration::from_secs(20),
        || {
            let _ = odom.publish(bad_odom.clone());
        },
        |n| n.stats().rejected > rejected_before + 2,
    );
    assert!(got, "NaN odometry was not counted: {:?}", node.stats());

    // 3. A colour image wider than its CameraInfo says: the frame is refused.
    let info =
        advertise::<CameraInfo>(&mut peer, "/camera/color/camera_info", qos.clone()).expect("info");
    let rgb = advertise::<Image>(&mut peer, "/camera/color/image_raw", qos.clone()).expect("rgb");
    let depth = advertise::<Image>(&mut peer, "/camera/aligned_depth_to_color/image_raw", qos)
        .expect("depth");
    let k = CameraIntrinsics {
        width_px: 8,
        height_px: 6,
        fx: 5.0,
        fy: 5.0,
        cx: 4.0,
        cy: 3.0,
    };
    let depth_image = DepthImage {
        width_px: 8,
        height_px: 6,
        depth_m: vec![2.0; 48],
    };
    let mut stamp = 0;
    let rejected_before = node.stats().rejected;
    let got = spin_until(
        &mut node,
        Duration::from_secs(20),
        || {
            stamp += 50_000_000;
            let t = Timestamp::from_nanos(stamp);
            let _ = info.publish(CameraInfo::from_intrinsics(t, "cam", &k));
            let _ = depth.publish(Image::from_depth(t, "cam", &depth_image));
            let _ = rgb.publish(Image::from_rgb(t, "cam", &RgbImage::new(10, 6)));
        },
        |n| n.stats().rejected > rejected_before + 2,
    );
    assert!(
        got,
        "mismatched images were not counted: {:?}",
        node.stats()
    );

    let stats = node.stats().clone();
    eprintln!("node counters: {stats:?}");
    assert_eq!(stats.scans, 0, "{stats:?}");
    assert_eq!(stats.odometry, 0, "{stats:?}");
    assert_eq!(stats.camera_frames, 0, "{stats:?}");
    assert_eq!(stats.commands, 0, "{stats:?}");
    assert!(stats.stale_zeros > 0, "{stats:?}");
    // The peer only ever heard zero.
    let mut heard = 0;
    while let Ok(Some((t, _))) = cmd.take() {
        assert_eq!((t.twist.linear.x, t.twist.angular.z), (0.0, 0.0));
        heard += 1;
    }
    assert!(heard > 0, "no /cmd_vel reached the peer");
}

#[test]
fn node_cli_stops_on_stdin_close_and_refuses_bad_parameters() {
    if !passed_in_own_netns("node_cli_stops_on_stdin_close_and_refuses_bad_parameters") {
        cli_stop_and_errors();
    }
}

fn cli_stop_and_errors() {
    let domain = domain_id(FILE, 3).to_string();

    // Closing stdin stops the node: zero three times, counters, exit 0.
    let mut node = Command::new(NODE_EXE)
        .args(["--no-cnn", "--exit-on-stdin-close", "--domain-id", &domain])
        // As on a machine without ROS, with the node's own log filter.
        .env_remove("ROS_DISTRO")
        .env_remove("RUST_LOG")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(log_file("node_loopback_stdin.log"))
        .spawn()
        .expect("starting footsteps-node");
    let lines = lines_of(&mut node);
    std::thread::sleep(Duration::from_millis(500));
    drop(node.stdin.take());
    let line = lines
        .recv_timeout(Duration::from_secs(20))
        .expect("the node's counters after stdin closed");
    let stats: serde_json::Value = serde_json::from_str(&line).expect("JSON counters");
    assert_eq!(stats["shutdown_zeros"], 3, "{stats}");
    assert_eq!(stats["scans"], 0, "{stats}");
    assert_eq!(stats["state"], "starting", "{stats}");
    let status = node.wait().expect("node exit");
    assert!(status.success(), "node exited with {status}");
    let log = read_log("node_loopback_stdin.log");
    assert!(log.contains("loopback only (127.0.0.1)"), "{log}");
    assert!(
        log.contains("/cmd_vel (geometry_msgs/TwistStamped)"),
        "{log}"
    );
    // A clean start and stop without ROS installed is quiet: no warning that ROS_DISTRO
    // is unset, no DDS errors about writers removed after the event loop stopped.
    assert!(!log.contains("ROS_DISTRO"), "{log}");
    assert!(!log.contains("ERROR") && !log.contains("WARN"), "{log}");

    // Bad parameters are refused before any participant is created, naming the value.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let unknown_key = dir.join("node_params_unknown_key.yaml");
    std::fs::write(
        &unknown_key,
        "footsteps:\n  ros__parameters:\n    limits:\n      max_sped_m_s: 0.8\n",
    )
    .expect("params file");
    let wrong_type = dir.join("node_params_wrong_type.yaml");
    std::fs::write(
        &wrong_type,
        "footsteps:\n  ros__parameters:\n    stale_after_s: soon\n",
    )
    .expect("params file");
    let unknown = unknown_key.display().to_string();
    let wrong = wrong_type.display().to_string();
    for (args, expected) in [
        (vec!["--stale-after-s=-1"], "stale_after_s"),
        // A watchdog of 31 years is no watchdog.
        (vec!["--stale-after-s", "1e9"], "stale_after_s"),
        (vec!["--domain-id", "233"], "233"),
        (vec!["--initial-pose", "1,2"], "x,y,yaw"),
        (
            vec!["--map", "/nonexistent/map.yaml"],
            "/nonexistent/map.yaml",
        ),
        // The node would feed itself its own commands.
        (vec!["--scan-topic", "/cmd_vel"], "/cmd_vel"),
        (vec!["--ros-args", "-r", "/odom:=/cmd_vel"], "/cmd_vel"),
        (
            vec!["--ros-args", "--params-file", &unknown],
            "max_sped_m_s",
        ),
        (vec!["--ros-args", "--params-file", &wrong], "stale_after_s"),
        (
            vec!["--ros-args", "-p", "limits.max_speed_m_s:=-3"],
            "limits.max_speed_m_s",
        ),
        (vec!["--ros-args", "-p", "no_such_key:=1"], "no_such_key"),
        (vec!["--network-interface", "no-such-if0"], "no-such-if0"),
        (vec!["--odom-frame", "base_link"], "REP-105"),
    ] {
        let out = Command::new(NODE_EXE)
            .arg("--no-cnn")
            .args(&args)
            .stdin(Stdio::null())
            .output()
            .expect("running footsteps-node");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} was accepted");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}
