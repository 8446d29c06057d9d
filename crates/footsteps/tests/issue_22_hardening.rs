//! Issue 22, hardening: untrusted sizes bounded, recordings that survive a crash, path
//! files a robot can trust. Each test is the regression test of one thing a hostile or
//! unlucky input did before: the CLI end to end, and the whole probe script.
#![allow(clippy::unwrap_used)]

use footsteps_core::{Odometry, Pose2, Timestamp, Twist};
use footsteps_io::mcap_log::McapWriter;
use footsteps_io::ros2::msgs::nav_msgs::Odometry as OdometryMsg;
use footsteps_io::ros2::msgs::sensor_msgs::LaserScan;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("footsteps-issue22-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn footsteps(args: &[&str], tmpdir: Option<&Path>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_footsteps"));
    c.args(args);
    if let Some(t) = tmpdir {
        c.env("TMPDIR", t);
    }
    c.output().unwrap()
}

fn json_of(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn error_of(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// An MCAP of `n` scans at 20 Hz with odometry; `odom_x` sets the odometry's x of scan
/// `k` (the others stand at the origin).
fn write_mcap(path: &Path, n: i64, odom_x: Option<(i64, f64)>) {
    let mut w = McapWriter::create(path).unwrap();
    for i in 0..n {
        let t = Timestamp::from_nanos(1_000_000_000 + i * 50_000_000);
        let scan = footsteps_core::LaserScan {
            stamp: t,
            angle_min: -1.5,
            angle_increment: 0.005,
            range_min: 0.1,
            range_max: 10.0,
            ranges: vec![3.0; 600],
        };
        w.write("/scan", t, &LaserScan::from_core(&scan, "laser"))
            .unwrap();
        let x = match odom_x {
            Some((k, x)) if k == i => x,
            _ => 0.0,
        };
        let odom = Odometry::new(t, Pose2::new(x, 0.0, 0.0), Twist::ZERO);
        w.write(
            "/odom",
            t,
            &OdometryMsg::from_core(&odom, "odom", "base_link"),
        )
        .unwrap();
    }
    w.finish().unwrap();
}

/// The byte range of the records of the first chunk of an MCAP.
fn first_chunk_records(bytes: &[u8]) -> std::ops::Range<usize> {
    let mut pos = 8;
    loop {
        let op = bytes[pos];
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
        if op == 0x06 {
            let body = pos + 9;
            let name = u32::from_le_bytes(bytes[body + 28..body + 32].try_into().unwrap()) as usize;
            let start = body + 32 + name + 8;
            return start..body + len;
        }
        pos += 9 + len;
    }
}

#[test]
fn a_flipped_bit_in_an_mcap_chunk_is_skipped_and_counted() {
    let path = temp("flip.mcap");
    // Three chunks; the channels are repeated in the summary section.
    write_mcap(&path, 1200, None);
    let mut bytes = std::fs::read(&path).unwrap();
    let records = first_chunk_records(&bytes);
    // An exponent bit of some number in the first chunk, as in the issue.
    bytes[records.start + records.len() / 2] ^= 0x40;
    let bad = temp("flipped.mcap");
    std::fs::write(&bad, &bytes).unwrap();
    let report = json_of(&footsteps(
        &["replay", bad.to_str().unwrap(), "--json"],
        None,
    ));
    assert_eq!(report["corrupt_chunks_skipped"], 1, "{report}");
    let scans = report["scans"].as_u64().unwrap();
    assert!(
        (300..1200).contains(&scans),
        "the corrupt chunk's scans, and only they, are not replayed: {scans}"
    );
}

#[test]
fn an_absurd_odometry_pose_is_refused_and_counted() {
    let path = temp("absurd.mcap");
    write_mcap(&path, 20, Some((7, 5e39)));
    let report = json_of(&footsteps(
        &["replay", path.to_str().unwrap(), "--json"],
        None,
    ));
    assert_eq!(report["refused_messages"], 1, "{report}");
    assert_eq!(report["scans"], 20);
    let report = json_of(&footsteps(
        &["replay", path.to_str().unwrap(), "--json", "--lidar-only"],
        None,
    ));
    assert_eq!(report["refused_messages"], 1, "--lidar-only: {report}");
}

#[test]
fn an_unfinished_recording_replays_up_to_its_last_complete_chunk() {
    let path = temp("long.mcap");
    // About 2.6 KB a scan: 1200 scans fill three 1 MiB chunks.
    write_mcap(&path, 1200, None);
    let bytes = std::fs::read(&path).unwrap();
    let cut = temp("unfinished.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 7 / 10]).unwrap();
    let report = json_of(&footsteps(
        &["replay", cut.to_str().unwrap(), "--json"],
        None,
    ));
    let scans = report["scans"].as_u64().unwrap();
    assert!((300..1200).contains(&scans), "{scans}");
    let warning = report["warnings"][0].as_str().unwrap_or_default();
    assert!(warning.contains("unfinished recording"), "{report}");
}

#[test]
fn a_recording_never_overwrites_its_input_or_an_existing_file_unforced() {
    let bag = repo().join("testdata/io/tracking_moving_1_excerpt.bag");
    let copy = temp("input.bag");
    std::fs::copy(&bag, &copy).unwrap();
    let before = std::fs::read(&copy).unwrap();
    // The input by another name too.
    let other_name = copy.parent().unwrap().join(".").join("input.bag");
    for out in [&copy, &other_name] {
        for force in [false, true] {
            let mut args = vec![
                "replay",
                copy.to_str().unwrap(),
                "--record",
                out.to_str().unwrap(),
            ];
            if force {
                args.push("--force");
            }
            let err = error_of(&footsteps(&args, None));
            assert!(err.contains("this run's input"), "{err}");
        }
    }
    assert_eq!(std::fs::read(&copy).unwrap(), before);
    let existing = temp("existing.mcap");
    std::fs::write(&existing, b"keep").unwrap();
    let args = [
        "replay",
        copy.to_str().unwrap(),
        "--json",
        "--record",
        existing.to_str().unwrap(),
    ];
    let err = error_of(&footsteps(&args, None));
    assert!(err.contains("--force"), "{err}");
    assert_eq!(std::fs::read(&existing).unwrap(), b"keep");
    let mut forced = args.to_vec();
    forced.push("--force");
    let report = json_of(&footsteps(&forced, None));
    assert_eq!(report["scans"], 41);
    assert!(std::fs::metadata(&existing).unwrap().len() > 1000);
}

#[test]
fn sigterm_closes_a_sim_recording() {
    let out = temp("sigterm.mcap");
    let child = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .args([
            "sim",
            repo().join("scenarios/hallway.toml").to_str().unwrap(),
            // Long enough that the signal, not the end, stops it.
            "--duration",
            "600",
            "--out",
            temp("sigterm_out").to_str().unwrap(),
            "--record",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run is under way (the first chunk reached the file).
    let started = std::time::Instant::now();
    while std::fs::metadata(&out).map_or(0, |m| m.len()) < 2 << 20
        && started.elapsed().as_secs() < 60
    {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let status = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{err}");
    assert!(err.contains("recording") && err.contains("closed"), "{err}");
    let report = json_of(&footsteps(
        &["replay", out.to_str().unwrap(), "--json"],
        None,
    ));
    assert!(report["scans"].as_u64().unwrap() > 10, "{report}");
    assert_eq!(report["warnings"], serde_json::json!([]), "{report}");
}

fn zip_of(path: &Path, name: &str, data: &[u8]) {
    use std::io::Write;
    let mut z = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .large_file(true);
    z.start_file(name, options).unwrap();
    z.write_all(data).unwrap();
    z.finish().unwrap();
}

#[test]
fn a_zipped_bag_is_unpacked_in_process_into_a_private_folder_removed_after() {
    let tmp = temp("tmp_zip");
    std::fs::create_dir_all(&tmp).unwrap();
    // A stale bag where the old predictable folder was: never read.
    let stale = tmp.join(format!("footsteps-replay-{}", std::process::id()));
    std::fs::create_dir_all(&stale).unwrap();
    std::fs::write(stale.join("a.bag"), b"#ROSBAG V2.0\nstale").unwrap();
    let bag = std::fs::read(repo().join("testdata/io/tracking_moving_1_excerpt.bag")).unwrap();
    let zipped = temp("excerpt.bag.zip");
    zip_of(&zipped, "excerpt.bag", &bag);
    let report = json_of(&footsteps(
        &["replay", zipped.to_str().unwrap(), "--json"],
        Some(&tmp),
    ));
    assert_eq!(report["scans"], 41);
    let left: Vec<_> = std::fs::read_dir(&tmp)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![stale.file_name().unwrap().to_owned()]);

    let bomb = temp("bomb.zip");
    zip_of(&bomb, "bomb.bag", &vec![0u8; 64 << 20]);
    let err = error_of(&footsteps(&["replay", bomb.to_str().unwrap()], Some(&tmp)));
    assert!(err.contains("zip bomb"), "{err}");
    let err = error_of(&footsteps(
        &["replay", zipped.to_str().unwrap(), "--max-unzipped-mb", "1"],
        Some(&tmp),
    ));
    assert!(err.contains("--max-unzipped-mb 1"), "{err}");
}

#[test]
fn a_path_taught_on_another_map_is_not_repeated() {
    use footsteps_path::{PathFile, PathMetadata, SplineEnds, SplineParams, fit_spline};
    let points: Vec<footsteps_core::Point2> = (0..6)
        .map(|i| footsteps_core::Point2::new(1.0 + 0.5 * i as f64, 1.0))
        .collect();
    let fit = fit_spline(
        &points,
        SplineEnds::Free { theta_start: None },
        &SplineParams::default(),
    )
    .unwrap();
    let file = temp("hallway_path.json");
    PathFile {
        metadata: PathMetadata {
            frame: footsteps_core::Frame::World,
            recorded_at: Timestamp::ZERO,
            map_id: Some("hallway".into()),
        },
        path: fit.path,
    }
    .save(&file)
    .unwrap();
    let scenario = repo().join("scenarios/g_teach_repeat.toml");
    let err = error_of(&footsteps(
        &[
            "repeat",
            file.to_str().unwrap(),
            "--scenario",
            scenario.to_str().unwrap(),
            "--place-at-start",
        ],
        None,
    ));
    assert!(
        err.contains("map_id") && err.contains("hallway") && err.contains("lab"),
        "{err}"
    );
}

#[test]
fn robot_config_values_no_robot_can_mean_are_refused_naming_the_key() {
    for (section, key, value) in [
        ("limits", "max_speed_m_s", "1e9"),
        ("recognition", "detect_every", "4294967295"),
        ("path", "waypoint_spacing_m", "1e-9"),
    ] {
        let cfg = temp(&format!("{key}.toml"));
        std::fs::write(&cfg, format!("[{section}]\n{key} = {value}\n")).unwrap();
        let err = error_of(&footsteps(
            &[
                "demo",
                "--no-cnn",
                "--config",
                cfg.to_str().unwrap(),
                "--out",
                temp("demo_out").to_str().unwrap(),
            ],
            None,
        ));
        assert!(
            err.contains(&format!("[{section}] {key}")) && err.contains("must be"),
            "{err}"
        );
    }
}

/// The whole probe set of `scripts/probe-bad-input.py` (bounded in time and memory) on
/// this build's binary: every probe refused or handled, no panic, hang or 1 GB.
#[test]
fn every_bad_input_probe_is_refused_or_handled_within_bounds() {
    let script = repo().join("scripts/probe-bad-input.py");
    let out = Command::new("python3")
        .arg(&script)
        .arg("--bin")
        .arg(env!("CARGO_BIN_EXE_footsteps"))
        .output()
        .unwrap();
    let table = String::from_utf8_lossy(&out.stdout);
    eprintln!("{table}");
    assert!(
        out.status.success(),
        "{table}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(table.contains(" 0 failed"), "{table}");
}
