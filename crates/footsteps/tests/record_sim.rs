//! `footsteps sim --record` and `footsteps demo --record` write MCAP files that open with
//! our own reader and (when `FOOTSTEPS_PY_MCAP` names a python with `mcap` and
//! `mcap-ros2-support`, as `.ci/run` sets up) with the Python reference reader; a
//! recorded sim run replays through `footsteps replay`; `sim --driver pipeline` lets the
//! Follower drive.
#![allow(clippy::unwrap_used)]

use footsteps_io::mcap_log::{McapReader, Ros2Message};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("footsteps-record-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn footsteps_json(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "footsteps {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// One 14 s hallway run with the pipeline driving, recorded; shared by the tests.
fn pipeline_run() -> &'static (serde_json::Value, PathBuf) {
    static RUN: OnceLock<(serde_json::Value, PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = temp();
        let mcap = dir.join("pipeline.mcap");
        let scenario = repo().join("scenarios/hallway.toml");
        let report = footsteps_json(&[
            "sim",
            scenario.to_str().unwrap(),
            "--driver",
            "pipeline",
            "--no-cnn",
            "--duration",
            "14",
            "--seed",
            "3",
            "--out",
            dir.join("pipeline").to_str().unwrap(),
            "--record",
            mcap.to_str().unwrap(),
            "--json",
        ]);
        (report, mcap)
    })
}

fn counts(reader: &McapReader) -> BTreeMap<String, u64> {
    reader
        .channels()
        .iter()
        .map(|c| (c.topic.clone(), c.message_count))
        .collect()
}

#[test]
fn the_pipeline_drives_the_simulated_robot_and_reports_like_demo() {
    let (report, _) = pipeline_run();
    assert_eq!(report["driver"], "pipeline");
    assert_eq!(report["collisions"], 0);
    let pipeline = &report["pipeline"];
    assert_eq!(pipeline["scenario"], "hallway");
    assert_eq!(pipeline["identity_switches"], 0);
    let rms = report["error_rms_m"].as_f64().unwrap();
    let max = report["error_max_m"].as_f64().unwrap();
    assert_eq!(rms, pipeline["error_rms_m"].as_f64().unwrap());
    assert!(report["error_samples"].as_u64().unwrap() > 100);
    // The pipeline follows the leader's footsteps closely on the hallway (issue #6 bar:
    // max 0.2 m); the robot moved: it is not standing at the start.
    assert!(max < 0.2, "max following error {max}");
    assert!(report["final_gap_m"].as_f64().unwrap() < 4.0);
    assert!(pipeline["path_length_m"].as_f64().unwrap() > 3.0);
    assert_eq!(report["messages"]["scans"], 280);
    for f in ["log", "svg", "png"] {
        assert!(Path::new(report[f].as_str().unwrap()).exists(), "{f}");
    }
}

#[test]
fn a_pipeline_recording_holds_every_stream_with_ros2_schemas() {
    let (report, mcap) = pipeline_run();
    let reader = McapReader::open(mcap).unwrap();
    let counts = counts(&reader);
    assert_eq!(
        counts["/scan"],
        report["messages"]["scans"].as_u64().unwrap()
    );
    assert_eq!(
        counts["/odom"],
        report["messages"]["odometry"].as_u64().unwrap()
    );
    // Odometry runs the controller: one command per odometry message.
    assert_eq!(counts["/cmd_vel"], counts["/odom"]);
    assert_eq!(counts["/footsteps/robot_pose"], counts["/scan"]);
    assert_eq!(
        counts["/ground_truth/robot_pose"],
        counts["/ground_truth/leader_pose"]
    );
    assert!(counts["/footsteps/leader"] > 200, "{counts:?}");
    assert!(counts["/footsteps/path"] > 10, "{counts:?}");
    assert!(counts["/footsteps/state"] >= 14, "{counts:?}");
    assert!(counts["/footsteps/events"] >= 2, "{counts:?}");
    assert!(counts["/footsteps/boxes"] > 100, "{counts:?}");
    // Every scan the tracker took, with the people it tracks.
    assert_eq!(counts["/footsteps/tracked_people"], counts["/scan"]);
    assert_eq!(counts["/tf_static"], 1);
    // The oncoming pedestrian's truth, from the step it appears on.
    assert!(counts["/ground_truth/people/1"] > 100, "{counts:?}");
    let schema = |topic: &str| {
        reader
            .channels()
            .iter()
            .find(|c| c.topic == topic)
            .map(|c| c.schema_name.clone())
            .unwrap()
    };
    assert_eq!(
        schema("/footsteps/leader"),
        "geometry_msgs/msg/PoseWithCovarianceStamped"
    );
    assert_eq!(schema("/footsteps/path"), "nav_msgs/msg/Path");
    assert_eq!(
        schema("/footsteps/tracked_people"),
        "visualization_msgs/msg/MarkerArray"
    );
    assert_eq!(
        schema("/footsteps/boxes"),
        "visualization_msgs/msg/MarkerArray"
    );
    // The states tell the run's story: the bootstrap, then following.
    let mut states = Vec::new();
    let mut leader_sigma = Vec::new();
    for record in reader.messages(&[]).unwrap() {
        match record.unwrap().message {
            Ros2Message::String(s) if states.last() != Some(&s.data) => states.push(s.data),
            Ros2Message::PoseWithCovarianceStamped(p) => {
                leader_sigma.push(p.pose.covariance.0[0].sqrt());
            }
            _ => {}
        }
    }
    assert!(states.iter().any(|s| s == "bootstrap"), "{states:?}");
    assert!(states.iter().any(|s| s == "following"), "{states:?}");
    let median = {
        leader_sigma.sort_by(f64::total_cmp);
        leader_sigma[leader_sigma.len() / 2]
    };
    assert!(median > 0.0 && median < 0.2, "median leader sigma {median}");
}

#[test]
fn a_recorded_sim_run_replays_with_the_leader_tracked() {
    let (_, mcap) = pipeline_run();
    let report = footsteps_json(&["replay", mcap.to_str().unwrap(), "--json"]);
    assert_eq!(report["format"], "mcap");
    assert_eq!(report["mode"], "follower");
    assert_eq!(report["camera"], "virtual");
    assert_eq!(report["scans"], 280);
    let tracked = report["tracked_fraction"].as_f64().unwrap();
    let rmse = report["rmse_m"].as_f64().unwrap();
    assert!(tracked > 0.9, "tracked fraction {tracked}");
    assert!(rmse < 0.2, "rmse {rmse}");
    assert_eq!(report["identity_switches"], 0);
    assert!(report["scored_scans"].as_u64().unwrap() >= 270);

    let lidar = footsteps_json(&["replay", mcap.to_str().unwrap(), "--json", "--lidar-only"]);
    assert_eq!(lidar["mode"], "lidar_only");
    let tracked = lidar["tracked_fraction"].as_f64().unwrap();
    let rmse = lidar["rmse_m"].as_f64().unwrap();
    assert!(tracked > 0.9, "lidar-only tracked fraction {tracked}");
    assert!(rmse < 0.2, "lidar-only rmse {rmse}");
}

#[test]
fn ground_truth_driver_runs_record_and_report_json() {
    let dir = temp();
    let mcap = dir.join("gt.mcap");
    let scenario = repo().join("scenarios/hallway.toml");
    let report = footsteps_json(&[
        "sim",
        scenario.to_str().unwrap(),
        "--duration",
        "6",
        "--out",
        dir.join("gt").to_str().unwrap(),
        "--record",
        mcap.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(report["driver"], "ground_truth");
    assert!(report["pipeline"].is_null());
    let reader = McapReader::open(&mcap).unwrap();
    let counts = counts(&reader);
    assert_eq!(
        counts["/scan"],
        report["messages"]["scans"].as_u64().unwrap()
    );
    assert_eq!(counts["/scan"], 120);
    assert!(counts["/cmd_vel"] > 0);
    assert!(
        !counts.contains_key("/footsteps/leader"),
        "no follower, no estimate"
    );

    // The same seed writes the same bytes.
    let again = dir.join("gt_again.mcap");
    footsteps_json(&[
        "sim",
        scenario.to_str().unwrap(),
        "--duration",
        "6",
        "--out",
        dir.join("gt_again").to_str().unwrap(),
        "--record",
        again.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        std::fs::read(&mcap).unwrap() == std::fs::read(&again).unwrap(),
        "two recordings of the same seed differ"
    );
}

#[test]
fn demo_records_too() {
    let dir = temp();
    let mcap = dir.join("demo.mcap");
    let scenario = repo().join("scenarios/hallway.toml");
    // A short scenario copy keeps the demo quick; its relative paths point back into
    // the repository.
    let text = std::fs::read_to_string(&scenario).unwrap();
    let short = dir.join("hallway_short.toml");
    let scenarios = repo().join("scenarios");
    let text =
        with_duration(&text, 8.0).replace("\"../", &format!("\"{}/../", scenarios.display()));
    std::fs::write(&short, text).unwrap();
    let report = footsteps_json(&[
        "demo",
        "--scenario",
        short.to_str().unwrap(),
        "--no-cnn",
        "--out",
        dir.join("demo").to_str().unwrap(),
        "--record",
        mcap.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(report["scenario"], "hallway");
    let reader = McapReader::open(&mcap).unwrap();
    let counts = counts(&reader);
    assert_eq!(counts["/scan"], 160);
    assert!(counts["/footsteps/leader"] > 100, "{counts:?}");
    assert_eq!(counts["/cmd_vel"], counts["/odom"]);
}

/// The scenario text with its `duration_s` replaced.
fn with_duration(text: &str, seconds: f64) -> String {
    let mut replaced = false;
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            if !replaced && l.trim_start().starts_with("duration_s") {
                replaced = true;
                format!("duration_s = {seconds}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(replaced, "the scenario has no duration_s line");
    lines.join("\n")
}

#[test]
fn recordings_read_with_the_python_reference_reader() {
    let Ok(python) = std::env::var("FOOTSTEPS_PY_MCAP") else {
        eprintln!("FOOTSTEPS_PY_MCAP not set: skipping the Python mcap-ros2-support check");
        return;
    };
    let (_, mcap) = pipeline_run();
    let script = repo().join("testdata/io/check_mcap.py");
    let out = Command::new(python).arg(script).arg(mcap).output().unwrap();
    assert!(
        out.status.success(),
        "python reader failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ours = counts(&McapReader::open(mcap).unwrap());
    for (topic, n) in &ours {
        assert_eq!(
            report["topics"][topic]["count"].as_u64(),
            Some(*n),
            "{topic}"
        );
    }
    assert_eq!(report["ordered"], true);
    assert_eq!(
        report["topics"]["/footsteps/path"]["schema"],
        "nav_msgs/msg/Path"
    );
    assert_eq!(report["first"]["/scan"]["header"]["frame_id"], "laser");
}
