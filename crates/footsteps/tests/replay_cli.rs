//! `footsteps replay` end to end on the committed 5.5 s excerpt of the real
//! `general_tracking_moving_1` bag (`testdata/io/tracking_moving_1_excerpt.bag`): 41
//! scans, the annotated person 1 on 10 of them, walking towards the robot.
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
    ]);
    assert_eq!(report["scans"], 41);
    assert_eq!(report["scored_scans"], 10);
    assert_eq!(report["leader_id"], 1);
    // Measured: RMSE 0.192 m, max 0.313 m, 9 of 10 annotated scans within 0.5 m, no
    // loss, no identity switch.
    let rmse = report["rmse_m"].as_f64().unwrap();
    let max = report["max_error_m"].as_f64().unwrap();
    let tracked = report["tracked_fraction"].as_f64().unwrap();
    assert!(rmse < 0.3, "rmse {rmse}");
    assert!(max < 0.5, "max error {max}");
    assert!(tracked >= 0.8, "tracked fraction {tracked}");
    assert_eq!(report["losses"], 0);
    assert_eq!(report["identity_switches"], 0);
    let duration = report["duration_s"].as_f64().unwrap();
    assert!((5.0..5.6).contains(&duration), "duration {duration}");
}

#[test]
fn the_front_rule_elects_someone_else_on_the_excerpt() {
    // The leader enters 5.5 m away, so the "person in front within 2 m" at the start is
    // not them: the replay must report that honestly as a large error, not as tracked.
    let bag = fixture();
    let report = replay_json(&[bag.to_str().unwrap(), "--json"]);
    assert_eq!(report["scans"], 41);
    assert_eq!(report["leader_id"], 1);
    let tracked = report["tracked_fraction"].as_f64().unwrap();
    let rmse = report["rmse_m"].as_f64().unwrap();
    assert!(tracked < 0.2, "tracked fraction {tracked}");
    assert!(rmse > 1.0, "rmse {rmse}");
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
