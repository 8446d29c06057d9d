//! `footsteps replay` end to end on the committed 5.5 s excerpt of the real
//! `general_tracking_moving_1` bag (`testdata/io/tracking_moving_1_excerpt.bag`): 41
//! scans, the annotated person 1 on 10 of them, walking towards the robot; and bad input
//! (truncated or corrupt ROS 1 bags and MCAP files, unknown topics, wrong types, an image
//! that disagrees with its CameraInfo): clear errors, never a panic.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::{Command, Output};

fn fixture() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/io/tracking_moving_1_excerpt.bag")
}

fn replay(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .arg("replay")
        .args(args)
        .output()
        .unwrap()
}

fn replay_json(args: &[&str]) -> serde_json::Value {
    let out = replay(args);
    assert!(
        out.status.success(),
        "replay failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_track_started_on_the_leader_follows_it_through_the_excerpt() {
    let bag = fixture();
    let report = replay_json(&[
        bag.to_str().unwrap(),
        "--json",
        "--leader-id",
        "1",
        "--start-on-truth",
        "--lidar-only",
    ]);
    assert_eq!(report["mode"], "lidar_only");
    assert_eq!(report["scans"], 41);
    assert_eq!(report["scored_scans"], 10);
    assert_eq!(report["leader_id"], 1);
    // Measured: RMSE 0.190 m, max 0.335 m, 9 of 10 annotated scans within 0.5 m, no
    // identity switch, and two losses after the last annotation but one. At 3.2 s the
    // leader, half seen, is among three other confirmed tracks 0.3–0.5 m around their own,
    // the belief is split among the four below `leader_min_belief`, and the replay starts
    // again by its front rule on someone standing 2.4 m away, who leaves the sweep at the
    // end of the excerpt.
    let rmse = report["rmse_m"].as_f64().unwrap();
    let max = report["max_error_m"].as_f64().unwrap();
    let tracked = report["tracked_fraction"].as_f64().unwrap();
    assert!(rmse < 0.3, "rmse {rmse}");
    assert!(max < 0.5, "max error {max}");
    assert!(tracked >= 0.8, "tracked fraction {tracked}");
    assert!(
        report["losses"].as_u64().unwrap() <= 2,
        "{}",
        report["losses"]
    );
    assert_eq!(report["identity_switches"], 0);
    let duration = report["duration_s"].as_f64().unwrap();
    assert!((5.0..5.6).contains(&duration), "duration {duration}");
}

#[test]
fn start_on_truth_infers_the_leader_the_run_would_score() {
    // The bag annotates several people; without --leader-id the one the score uses (the
    // annotated person nearest the front first) is the one elected, so the figure quoted
    // in --help needs two flags, not three.
    let bag = fixture();
    let report = replay_json(&[
        bag.to_str().unwrap(),
        "--json",
        "--start-on-truth",
        "--lidar-only",
    ]);
    assert_eq!(report["leader_id"], 1);
    let rmse = report["rmse_m"].as_f64().unwrap();
    assert!((rmse - 0.190).abs() < 0.01, "rmse {rmse}");
    assert!(report["not_scored_because"].is_null(), "{report}");
    let out = replay(&[bag.to_str().unwrap(), "--start-on-truth", "--lidar-only"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("leader: person 1 (annotated nearest the front first"),
        "{text}"
    );
    assert!(!text.contains("Some("), "{text}");
}

#[test]
fn a_replay_that_scores_nothing_says_why_and_reports_no_error() {
    let bag = fixture();
    let report = replay_json(&[bag.to_str().unwrap(), "--json"]);
    assert!(report["rmse_m"].is_null(), "{report}");
    assert!(report["max_error_m"].is_null(), "{report}");
    let why = report["not_scored_because"].as_str().unwrap();
    assert!(why.contains("no leader was ever reported"), "{why}");
    // Started on the truth, the Follower's bootstrap ends after the last annotation.
    let report = replay_json(&[bag.to_str().unwrap(), "--json", "--start-on-truth"]);
    let why = report["not_scored_because"].as_str().unwrap();
    assert!(
        why.contains("after person 1's last annotation") && why.contains("--lidar-only"),
        "{why}"
    );
    let out = replay(&[bag.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("not scored: "), "{text}");
    assert!(text.contains("rmse –, max –"), "{text}");
    assert!(!text.contains("NaN"), "{text}");
}

#[test]
fn the_front_rule_elects_someone_else_on_the_excerpt() {
    // The leader enters 5.5 m away, so the "person in front within 2 m" at the start is
    // not them: the replay must report that honestly as a large error, not as tracked.
    let bag = fixture();
    for mode in [None, Some("--lidar-only")] {
        let mut args = vec![bag.to_str().unwrap(), "--json"];
        args.extend(mode);
        let report = replay_json(&args);
        assert_eq!(report["scans"], 41);
        assert_eq!(report["leader_id"], 1);
        let tracked = report["tracked_fraction"].as_f64().unwrap();
        assert!(tracked < 0.2, "{mode:?}: tracked fraction {tracked}");
        if report["rmse_m"].is_number() {
            let rmse = report["rmse_m"].as_f64().unwrap();
            assert!(rmse > 1.0, "{mode:?}: rmse {rmse}");
        }
    }
}

#[test]
fn the_follower_bootstraps_on_the_annotated_leader_in_the_excerpt() {
    // The Follower mode: the virtual camera points at the annotated leader until the
    // Follower's own bootstrap (5 box-cluster agreements over 0.5 s) confirms it. The
    // leader's last annotation (scan 16) is at (1.29, 0.29) m in the LIDAR frame,
    // walking towards the robot; the bootstrap completes just after it.
    let bag = fixture();
    let csv = std::env::temp_dir().join(format!("replay_cli_follower_{}.csv", std::process::id()));
    let report = replay_json(&[
        bag.to_str().unwrap(),
        "--json",
        "--leader-id",
        "1",
        "--start-on-truth",
        "--estimates",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(report["mode"], "follower");
    assert_eq!(report["format"], "ros1");
    assert_eq!(report["camera"], "virtual");
    assert_eq!(report["scans"], 41);
    assert_eq!(report["identity_switches"], 0);
    let events: Vec<&str> = report["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["event"].as_str().unwrap())
        .collect();
    assert_eq!(events[0], "fusion confirming -> fused", "{events:?}");
    let states = report["state_seconds"].as_object().unwrap();
    assert!(states["bootstrap"].as_f64().unwrap() > 1.0, "{states:?}");
    let text = std::fs::read_to_string(&csv).unwrap();
    std::fs::remove_file(&csv).unwrap();
    let first_tracked = text
        .lines()
        .skip(1)
        .find(|l| l.ends_with(",1"))
        .unwrap()
        .split(',')
        .map(|f| f.parse::<f64>().unwrap())
        .collect::<Vec<_>>();
    // Measured: (0.78, 0.73) at 2.40 s, 0.67 m on from the last annotation the leader
    // walked away from at about 1.5 m/s; person 2 is then at (2.20, -0.30) m.
    let distance =
        |x: f64, y: f64| ((first_tracked[1] - x).powi(2) + (first_tracked[2] - y).powi(2)).sqrt();
    let gap = distance(1.29, 0.29);
    assert!(
        gap < 0.8,
        "first estimate {first_tracked:?}, {gap} m from the last annotation"
    );
    assert!(
        distance(2.20, -0.30) > 1.2,
        "first estimate {first_tracked:?} is on person 2"
    );
}

#[test]
fn estimates_are_written_one_row_per_scan() {
    let bag = fixture();
    let csv = std::env::temp_dir().join(format!("replay_cli_{}.csv", std::process::id()));
    replay_json(&[
        bag.to_str().unwrap(),
        "--json",
        "--leader-id",
        "1",
        "--start-on-truth",
        "--lidar-only",
        "--estimates",
        csv.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    std::fs::remove_file(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t,x,y,tracked");
    assert_eq!(lines.len(), 42);
    let tracked_rows = lines[1..].iter().filter(|l| l.ends_with(",1")).count();
    assert!(tracked_rows >= 30, "{tracked_rows} tracked rows");
    for l in &lines[1..] {
        let fields: Vec<&str> = l.split(',').collect();
        assert_eq!(fields.len(), 4, "{l}");
        let t: f64 = fields[0].parse().unwrap();
        assert!((0.0..6.0).contains(&t), "{l}");
    }
}

#[test]
fn bad_inputs_name_the_file_or_topic() {
    let out = replay(&["/nonexistent/nothing.bag", "--json"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/nonexistent/nothing.bag"), "{err}");

    let bag = fixture();
    let out = replay(&[bag.to_str().unwrap(), "--scan-topic", "/no_such_scan"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/no_such_scan"), "{err}");

    let junk = std::env::temp_dir().join(format!("replay_cli_junk_{}.bag", std::process::id()));
    std::fs::write(&junk, b"not a bag at all").unwrap();
    let out = replay(&[junk.to_str().unwrap()]);
    std::fs::remove_file(&junk).unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("replay_cli_junk_"), "{err}");
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("replay_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Runs a replay that must fail cleanly (exit status 1, not a panic's 101) and returns
/// its stderr.
fn replay_error(args: &[&str]) -> String {
    let out = replay(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn truncated_and_corrupt_ros1_bags_are_clear_errors() {
    let bytes = std::fs::read(fixture()).unwrap();
    for keep in [20, bytes.len() / 3, bytes.len() - 100] {
        let path = temp(&format!("truncated_{keep}.bag"));
        std::fs::write(&path, &bytes[..keep]).unwrap();
        let err = replay_error(&[path.to_str().unwrap(), "--json"]);
        assert!(err.contains(&format!("truncated_{keep}.bag")), "{err}");
    }
    // Bytes flipped in the middle of the chunks: an error or a replay, never a panic.
    for at in [bytes.len() / 4, bytes.len() / 2] {
        let mut corrupt = bytes.clone();
        for b in &mut corrupt[at..at + 64] {
            *b ^= 0xa5;
        }
        let path = temp(&format!("corrupt_{at}.bag"));
        std::fs::write(&path, &corrupt).unwrap();
        let out = replay(&[path.to_str().unwrap(), "--json"]);
        let code = out.status.code();
        assert!(
            matches!(code, Some(0 | 1)),
            "{code:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn unknown_topics_list_what_the_bag_has_and_wrong_types_name_both() {
    let bag = fixture();
    let err = replay_error(&[bag.to_str().unwrap(), "--scan-topic", "/no_such_scan"]);
    assert!(
        err.contains("/no_such_scan") && err.contains("it has:"),
        "{err}"
    );
    assert!(
        err.contains("/scan") && err.contains("/ground_truth_people_tracks"),
        "{err}"
    );
    let err = replay_error(&[bag.to_str().unwrap(), "--ground-truth", "/nobody"]);
    assert!(err.contains("/nobody") && err.contains("it has:"), "{err}");
    // The odometry topic as the scan: the wrong type, named.
    let err = replay_error(&[bag.to_str().unwrap(), "--scan-topic", "/odom"]);
    assert!(
        err.contains("/odom") && err.contains("nav_msgs/Odometry"),
        "{err}"
    );
}

/// A small MCAP with scans, odometry and one camera frame whose images are 8x6 pixels
/// while its CameraInfo says `info_width` x 6.
fn write_mcap(path: &PathBuf, info_width: u32, with_odom: bool) {
    use footsteps_core::{CameraIntrinsics, DepthImage, RgbImage, Timestamp};
    use footsteps_io::mcap_log::McapWriter;
    use footsteps_io::ros2::msgs::nav_msgs::Odometry;
    use footsteps_io::ros2::msgs::sensor_msgs::{CameraInfo, Image, LaserScan};
    let mut w = McapWriter::create(path).unwrap();
    for i in 0..10i64 {
        let t = Timestamp::from_nanos(1_000_000_000 + i * 50_000_000);
        let scan = footsteps_core::LaserScan {
            stamp: t,
            angle_min: -1.0,
            angle_increment: 0.01,
            range_min: 0.1,
            range_max: 10.0,
            ranges: vec![3.0; 200],
        };
        w.write("/scan", t, &LaserScan::from_core(&scan, "laser"))
            .unwrap();
        let odom = footsteps_core::Odometry::new(
            t,
            footsteps_core::Pose2::IDENTITY,
            footsteps_core::Twist::ZERO,
        );
        if with_odom {
            w.write("/odom", t, &Odometry::from_core(&odom, "odom", "base_link"))
                .unwrap();
        }
        if i == 5 {
            let k = CameraIntrinsics::from_hfov(info_width, 6, 1.2);
            let cam = "camera_optical";
            w.write(
                "/camera/color/camera_info",
                t,
                &CameraInfo::from_intrinsics(t, cam, &k),
            )
            .unwrap();
            w.write(
                "/camera/color/image_raw",
                t,
                &Image::from_rgb(t, cam, &RgbImage::new(8, 6)),
            )
            .unwrap();
            let depth = DepthImage {
                width_px: 8,
                height_px: 6,
                depth_m: vec![1.0; 48],
            };
            w.write(
                "/camera/aligned_depth_to_color/image_raw",
                t,
                &Image::from_depth(t, cam, &depth),
            )
            .unwrap();
        }
    }
    w.finish().unwrap();
}

#[test]
fn mcap_bags_replay_and_bad_ones_are_clear_errors() {
    let good = temp("good.mcap");
    write_mcap(&good, 8, true);
    // No ground truth: replayed, not scored.
    let report = replay_json(&[good.to_str().unwrap(), "--json", "--no-cnn"]);
    assert_eq!(report["format"], "mcap");
    assert_eq!(report["scans"], 10);
    assert_eq!(report["scored_scans"], 0);

    // A laser alone (no odometry, no /tf): the robot is taken to stand still.
    let laser_only = temp("laser_only.mcap");
    write_mcap(&laser_only, 8, false);
    let report = replay_json(&[laser_only.to_str().unwrap(), "--json", "--no-cnn"]);
    assert_eq!(report["scans"], 10);
    assert_eq!(report["refused_messages"], 0);
    // Asking for odometry it does not have is an error.
    let err = replay_error(&[laser_only.to_str().unwrap(), "--odom-topic", "/odom"]);
    assert!(err.contains("/odom") && err.contains("it has:"), "{err}");

    // The image is 8 px wide, its CameraInfo says 16: each such frame is refused and
    // counted, with a warning naming the file and the topic, and the scans replay.
    let mismatch = temp("mismatch.mcap");
    write_mcap(&mismatch, 16, true);
    let out = replay(&[mismatch.to_str().unwrap(), "--json", "--no-cnn"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("mismatch.mcap") && err.contains("/camera/") && err.contains("16x6"),
        "{err}"
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["scans"], 10);
    assert!(
        report["refused_messages"].as_u64().is_some_and(|n| n > 0),
        "{report}"
    );

    let bytes = std::fs::read(&good).unwrap();
    // Cut anywhere: an error naming the file when no chunk is complete (inside the magic,
    // the header or the first chunk), else (a recording that was killed) a replay up to
    // the last complete chunk with a warning naming the file.
    for keep in [4, 9, bytes.len() / 2, bytes.len() - 9] {
        let path = temp(&format!("truncated_{keep}.mcap"));
        std::fs::write(&path, &bytes[..keep]).unwrap();
        let out = replay(&[path.to_str().unwrap(), "--json"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("truncated_{keep}.mcap")), "{err}");
        assert!(!err.contains("panicked"), "{err}");
        match out.status.code() {
            Some(1) => assert!(err.contains("truncated"), "{err}"),
            Some(0) => {
                assert!(err.contains("unfinished"), "{err}");
                let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
                assert!(
                    report["scans"].as_u64().is_some_and(|n| n <= 10)
                        && report["warnings"][0]
                            .as_str()
                            .is_some_and(|w| w.contains("unfinished")),
                    "{report}"
                );
            }
            code => panic!("{code:?}: {err}"),
        }
    }
    let mut corrupt = bytes.clone();
    let mid = bytes.len() / 2;
    for b in &mut corrupt[mid..mid + 32] {
        *b ^= 0x5a;
    }
    let path = temp("corrupt.mcap");
    std::fs::write(&path, &corrupt).unwrap();
    let code = replay(&[path.to_str().unwrap(), "--json"]).status.code();
    assert!(matches!(code, Some(0 | 1)), "{code:?}");

    let err = replay_error(&[good.to_str().unwrap(), "--scan-topic", "/lidar"]);
    assert!(
        err.contains("/lidar") && err.contains("/scan [sensor_msgs/msg/LaserScan]"),
        "{err}"
    );
    let err = replay_error(&[good.to_str().unwrap(), "--odom-topic", "/scan"]);
    assert!(
        err.contains("/scan") && err.contains("nav_msgs/msg/Odometry"),
        "{err}"
    );
}

/// The whole real bag, when the shared data set is next to the repository (it is not
/// committed: 3.2 MB zipped); the test prints a note and passes without it.
fn real_bag() -> Option<PathBuf> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/laser/general_tracking_moving_1.bag.zip");
    let usable = path.exists()
        && Command::new("unzip")
            .arg("-v")
            .output()
            .is_ok_and(|o| o.status.success());
    if !usable {
        eprintln!(
            "{} (or unzip) missing: skipping the real-bag replay",
            path.display()
        );
    }
    usable.then_some(path)
}

#[test]
fn after_a_loss_the_follower_reacquires_only_by_the_front_rule() {
    let Some(bag) = real_bag() else { return };
    let csv = temp("real_follower.csv");
    let report = replay_json(&[
        bag.to_str().unwrap(),
        "--json",
        "--estimates",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(report["scans"], 873);
    let losses = report["losses"].as_u64().unwrap();
    assert!(losses >= 2, "{losses} losses");
    let events: Vec<(f64, String)> = report["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["t_s"].as_f64().unwrap(),
                e["event"].as_str().unwrap().to_owned(),
            )
        })
        .collect();
    let again: Vec<f64> = events
        .iter()
        .filter(|(_, e)| e == "bootstrap again after the loss")
        .map(|(t, _)| *t)
        .collect();
    assert_eq!(
        again.len() as u64,
        losses,
        "every loss restarts the bootstrap"
    );
    let starts: Vec<f64> = events
        .iter()
        .filter(|(_, e)| e.starts_with("fusion confirming ->"))
        .map(|(t, _)| *t)
        .collect();
    let rows: Vec<(f64, Option<(f64, f64)>)> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let t: f64 = f[0].parse().unwrap();
            let p = (f[3] == "1").then(|| (f[1].parse().unwrap(), f[2].parse().unwrap()));
            (t, p)
        })
        .collect();
    // The laser's mount on the robot, from the bag's /tf (x, y, yaw).
    let (mx, my, myaw) = (0.850326_f64, 0.235214_f64, 0.734808_f64);
    let in_robot = |(x, y): (f64, f64)| {
        (
            mx + myaw.cos() * x - myaw.sin() * y,
            my + myaw.sin() * x + myaw.cos() * y,
        )
    };
    for &lost_at in &again {
        // Nothing is tracked from the loss until the next bootstrap completes: the track
        // never jumps to whoever is nearest.
        let next_start = starts.iter().copied().find(|&t| t > lost_at);
        let until = next_start.unwrap_or(f64::INFINITY);
        let jumped = rows
            .iter()
            .filter(|(t, p)| *t > lost_at + 1e-6 && *t < until - 1e-6 && p.is_some())
            .count();
        assert_eq!(
            jumped, 0,
            "tracked between the loss at {lost_at} s and {until} s"
        );
        // A re-acquisition elects the person in front of the robot.
        if let Some(start) = next_start
            && let Some((_, Some(p))) = rows.iter().find(|(t, p)| *t >= start - 1e-6 && p.is_some())
        {
            let (x, y) = in_robot(*p);
            let range = x.hypot(y);
            let bearing = y.atan2(x).to_degrees();
            assert!(
                x > 0.0 && range < 2.5 && bearing.abs() < 40.0,
                "re-acquired at {start} s on ({x:.2}, {y:.2}) m in the robot frame"
            );
        }
    }
}

#[test]
fn a_replay_records_itself_and_the_recording_replays_again() {
    let bag = fixture();
    let mcap = temp("excerpt_replay.mcap");
    let first = replay_json(&[
        bag.to_str().unwrap(),
        "--json",
        "--record",
        mcap.to_str().unwrap(),
    ]);
    assert_eq!(first["recording"], mcap.to_str().unwrap());
    let reader = footsteps_io::mcap_log::McapReader::open(&mcap).unwrap();
    let count = |topic: &str| {
        reader
            .channels()
            .iter()
            .filter(|c| c.topic == topic)
            .map(|c| c.message_count)
            .sum::<u64>()
    };
    assert_eq!(count("/scan"), 41);
    assert!(count("/odom") > 0);
    assert_eq!(count("/footsteps/robot_pose"), 41);
    assert_eq!(count("/cmd_vel"), count("/odom"));
    assert!(count("/footsteps/state") >= 5);
    // The recording is a bag itself: the same 41 scans replay through the Follower.
    let again = replay_json(&[mcap.to_str().unwrap(), "--json"]);
    assert_eq!(again["format"], "mcap");
    assert_eq!(again["scans"], 41);
    assert_eq!(
        again["scored_scans"], 0,
        "a replay recording carries no ground truth"
    );
}

#[test]
fn camera_frames_of_an_mcap_go_through_the_cnn() {
    // Fetches the networks when they are missing, as the other model tests do.
    footsteps_vision::models::ensure_models().unwrap();
    // The Python-written fixture: one scan, odometry and one colour + depth + CameraInfo.
    let mcap = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../testdata/io/ros2_python.mcap");
    let report = replay_json(&[mcap.to_str().unwrap(), "--json"]);
    assert_eq!(report["camera"], "cnn");
    assert_eq!(report["camera_frames"], 1);
    assert_eq!(report["refused_messages"], 0);
    let report = replay_json(&[mcap.to_str().unwrap(), "--json", "--no-cnn"]);
    assert_eq!(report["camera"], "virtual");
    assert_eq!(report["camera_frames"], 0);
}
