//! Bad inputs get errors a user can act on: each names the file, the key as the file
//! writes it, the value and what is allowed, and the command exits non-zero without a
//! panic (issue 23 item 12).
#![allow(clippy::unwrap_used)]

use footsteps_core::{Frame, Timestamp};
use footsteps_path::{ClothoidPath, ClothoidSegment, PathFile, PathMetadata};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("footsteps-clear-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn repo(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
}

fn footsteps(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .env("FOOTSTEPS_NO_FETCH", "1")
        .output()
        .unwrap()
}

/// The command failed cleanly and its stderr holds every one of `parts`; returns stderr.
fn fails_naming(out: &Output, parts: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "succeeded: {stderr}");
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for part in parts {
        assert!(stderr.contains(part), "no {part:?} in: {stderr}");
    }
    stderr
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn loess_neighbours_beyond_the_window_names_the_file_key_value_and_bound() {
    let dir = scratch();
    let config = dir.join("loess.toml");
    std::fs::write(&config, "[path]\nloess_neighbours = 100\n").unwrap();
    let out = footsteps(&[
        "demo",
        "--no-cnn",
        "--config",
        s(&config),
        "--scenario",
        s(&repo("scenarios/e_long_stop.toml")),
        "--out",
        s(&dir.join("loess-out")),
    ]);
    let stderr = fails_naming(
        &out,
        &[
            s(&config),
            "[path] loess_neighbours = 100",
            "must be from 3 to 60",
        ],
    );
    assert!(!stderr.contains("parameter window"), "{stderr}");
}

/// A scenario on a map with one short wall behind the robot: nothing bounds the walk.
fn write_open_scenario(dir: &Path) -> PathBuf {
    std::fs::write(
        dir.join("open.toml"),
        "name = \"open\"\n[[wall]]\npoints = [[-2.0, -3.0], [-2.0, 3.0]]\n",
    )
    .unwrap();
    let scenario = dir.join("open_scenario.toml");
    std::fs::write(
        &scenario,
        "name = \"open_scenario\"\nmap = \"open.toml\"\nduration_s = 30.0\n\
         [leader]\nroute = [{ to = [8.0, 0.0] }]\n",
    )
    .unwrap();
    scenario
}

#[test]
fn a_bad_leader_bootstrap_names_bootstrap_s() {
    let dir = scratch();
    write_open_scenario(&dir);
    let scenario = dir.join("bootstrap.toml");
    std::fs::write(
        &scenario,
        "name = \"bootstrap\"\nmap = \"open.toml\"\nduration_s = 30.0\n\
         [leader]\nbootstrap_s = -2.5\nroute = [{ to = [8.0, 0.0] }]\n",
    )
    .unwrap();
    let out = footsteps(&[
        "demo",
        "--no-cnn",
        "--scenario",
        s(&scenario),
        "--out",
        s(&dir.join("bootstrap-out")),
    ]);
    let stderr = fails_naming(
        &out,
        &[s(&scenario), "leader.bootstrap_s", "-2.5", "non-negative"],
    );
    assert!(!stderr.contains("start_time_s"), "{stderr}");
}

/// A path file with a 5 m straight and then a 1e9 m one, in the world of `open.toml`.
fn write_long_path(dir: &Path) -> PathBuf {
    let straight = |x0: f64, length: f64| ClothoidSegment {
        x0,
        y0: 0.0,
        theta0: 0.0,
        kappa0: 0.0,
        dkappa: 0.0,
        length,
    };
    let path = ClothoidPath::new(vec![straight(0.0, 5.0), straight(5.0, 1e9)]).unwrap();
    let metadata = PathMetadata {
        frame: Frame::World,
        recorded_at: Timestamp::ZERO,
        map_id: Some("open".into()),
    };
    let file = dir.join("long.json");
    PathFile { metadata, path }.save(&file).unwrap();
    file
}

#[test]
fn a_path_segment_too_long_to_repeat_is_blamed_not_the_scenario_duration() {
    let dir = scratch();
    let path_file = write_long_path(&dir);
    let scenario = write_open_scenario(&dir);
    let out = footsteps(&["repeat", s(&path_file), "--scenario", s(&scenario)]);
    let stderr = fails_naming(
        &out,
        &[
            s(&path_file),
            "segments[1].length = 1000000000 m",
            "at most 25914 m",
            "--duration",
        ],
    );
    assert!(!stderr.contains("duration_s"), "{stderr}");
    // A time limit past a day is the flag's fault, not the scenario's.
    let out = footsteps(&[
        "repeat",
        s(&path_file),
        "--scenario",
        s(&scenario),
        "--duration",
        "1e9",
    ]);
    let stderr = fails_naming(&out, &["--duration 1000000000", "at most a day (86400 s)"]);
    assert!(!stderr.contains("duration_s"), "{stderr}");
}

#[test]
fn a_file_that_is_no_bag_shows_its_first_bytes_once() {
    let dir = scratch();
    let file = dir.join("notes.txt");
    std::fs::write(
        &file,
        b"say \"hi\"\\n\x89\x00\nmore text after the first sixteen",
    )
    .unwrap();
    let out = footsteps(&["replay", s(&file)]);
    fails_naming(
        &out,
        &[
            s(&file),
            "neither a ROS 1 bag nor an MCAP file",
            "73 61 79 20 22 68 69 22 5c 6e 89 00 0a 6d 6f 72",
            r#"(`say \"hi\"\\n\x89\x00\nmor`)"#,
            r"a bag starts with `#ROSBAG V2.0\n`",
            r"an MCAP file with `\x89MCAP0\r\n`",
        ],
    );
    let empty = dir.join("empty.bag");
    std::fs::write(&empty, b"").unwrap();
    fails_naming(&footsteps(&["replay", s(&empty)]), &[s(&empty), "is empty"]);
}

#[test]
fn estimates_to_a_full_disk_name_the_file() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let bag = repo("testdata/io/tracking_moving_1_excerpt.bag");
    let out = footsteps(&["replay", s(&bag), "--estimates", "/dev/full"]);
    fails_naming(&out, &["writing /dev/full", "No space left"]);
    // A replay long enough that the CSV outgrows the write buffer fails on a write
    // before the last flush.
    let dir = scratch();
    let recording = dir.join("stand.mcap");
    let sim = footsteps(&[
        "sim",
        s(&repo("scenarios/hallway.toml")),
        "--driver",
        "stand",
        "--duration",
        "40",
        "--no-truth",
        "--out",
        s(&dir.join("stand-out")),
        "--record",
        s(&recording),
        "--force",
    ]);
    assert!(
        sim.status.success(),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    let out = footsteps(&["replay", s(&recording), "--estimates", "/dev/full"]);
    fails_naming(&out, &["writing /dev/full", "No space left"]);
}

#[test]
fn rendered_frames_without_the_cnn_are_refused_naming_both_flags() {
    let out = footsteps(&["demo", "--camera", "images", "--no-cnn", "--json"]);
    fails_naming(&out, &["--camera images", "--no-cnn"]);
    // A value clap cannot parse is a usage error (exit status 2), naming the choices.
    let out = footsteps(&["eval", "--camera", "pixels", "--seeds", "1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for part in ["pixels", "boxes", "images"] {
        assert!(stderr.contains(part), "no {part:?} in: {stderr}");
    }
}
