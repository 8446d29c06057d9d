//! `footsteps repeat` end to end: teach by walking (the whole pipeline follows the leader
//! of `g_teach_repeat` and saves the path it reconstructed), then drive the stored path
//! with the leader gone; and the errors for a missing or corrupt path file.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::{Command, Output};

fn repo(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
}

fn repeat(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .arg("repeat")
        .args(args)
        .output()
        .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("footsteps-repeat-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn a_path_taught_by_walking_is_saved_and_repeated_closely() {
    let path_file = scratch("taught.json");
    let scenario = repo("scenarios/g_teach_repeat.toml");
    let out = repeat(&[
        path_file.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
        "--teach",
        "--place-at-start",
    ]);
    assert!(
        out.status.success(),
        "repeat failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let taught = &summary["taught"];
    // The loop is ~22 m; the reconstructed path ends where the leader was last seen.
    let taught_length = taught["path_length_m"].as_f64().unwrap();
    assert!(taught_length > 15.0, "taught only {taught_length} m");
    assert_eq!(taught["identity_switches"], 0);
    assert_eq!(taught["collisions"], 0);
    assert_eq!(summary["arrived"], true, "{summary}");
    assert_eq!(summary["collisions"], 0);
    let rms = summary["deviation_rms_m"].as_f64().unwrap();
    let max = summary["deviation_max_m"].as_f64().unwrap();
    assert!(
        rms < 0.02 && max < 0.10,
        "repeat deviation rms {rms} max {max}"
    );
    assert!(summary["final_distance_to_end_m"].as_f64().unwrap() < 0.3);

    // The saved file repeats again on its own, giving the same length.
    let again = repeat(&[
        path_file.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
        "--place-at-start",
    ]);
    assert!(again.status.success());
    let again: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    let length = again["path_length_m"].as_f64().unwrap();
    assert!((length - taught_length).abs() < 1e-9);
    assert!(again["taught"].is_null());
}

#[test]
fn a_missing_or_corrupt_path_file_is_a_clear_error() {
    let scenario = repo("scenarios/g_teach_repeat.toml");
    let missing = scratch("does-not-exist.json");
    let out = repeat(&[
        missing.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("does-not-exist.json"), "{stderr}");

    let corrupt = scratch("corrupt.json");
    std::fs::write(
        &corrupt,
        "{\"format\": \"footsteps-path\", \"version\": 1, \"segm",
    )
    .unwrap();
    let out = repeat(&[
        corrupt.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("corrupt.json"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
