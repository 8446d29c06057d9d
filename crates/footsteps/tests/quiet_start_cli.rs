//! What a run says before and after its work is true and needed: no "fetching" when
//! fetching is forbidden, a word when `--record-images` had no images to record, and the
//! fusion's confirmation not called the bootstrap the leader stands for.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::Command;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("footsteps-quiet-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn no_fetch_does_not_announce_a_fetch_it_will_not_run() {
    let dir = scratch("no-fetch");
    let out = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .args(["demo", "--out"])
        .arg(dir.join("out"))
        .env("FOOTSTEPS_MODELS", dir.join("no-models"))
        .env("FOOTSTEPS_NO_FETCH", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("is missing"), "{stderr}");
    assert!(!stderr.contains("fetching them"), "{stderr}");
}

#[test]
fn record_images_without_a_camera_says_there_were_none() {
    let dir = scratch("record-images");
    let mcap = dir.join("replay.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .arg("replay")
        .arg(repo("testdata/io/tracking_moving_1_excerpt.bag"))
        .arg("--record")
        .arg(&mcap)
        .args(["--record-images", "--force"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("--record-images") && stderr.contains("holds no images"),
        "{stderr}"
    );
}

#[test]
fn the_fusion_confirming_the_leader_is_not_called_the_bootstrap() {
    let dir = scratch("confirming");
    let out = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .args(["demo", "--no-cnn", "--json", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let fusion = report["fusion_seconds"].as_object().unwrap();
    assert!(fusion.contains_key("confirming"), "{fusion:?}");
    assert!(!fusion.contains_key("bootstrap"), "{fusion:?}");
    // Both state tables list every state, those never entered with 0 s.
    let states = report["state_seconds"].as_object().unwrap();
    for state in [
        "bootstrap",
        "following",
        "lidar_only",
        "lost",
        "obstacle_stop",
        "alarm",
        "fault",
    ] {
        assert!(states.contains_key(state), "{state} missing: {states:?}");
    }
    assert_eq!(fusion.len(), 6, "{fusion:?}");
}
