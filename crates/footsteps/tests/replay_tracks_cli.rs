//! `footsteps replay --tracks`: every confirmed person track per scan as CSV, scored by
//! py-motmetrics through `scripts/score-tracks.py` when `FOOTSTEPS_PY_MOT` names a
//! python with `motmetrics` and `rosbags` (`.ci/run` makes one outside the repository).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "footsteps-replay-tracks-{name}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `(t, id, x, y)` rows of a tracks CSV, its header checked.
fn read_tracks(path: &Path) -> Vec<(f64, u64, f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,track_id,x,y"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 4, "{l}");
            (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
            )
        })
        .collect()
}

fn replay_tracks(mode: &[&str], out: &Path) {
    let status = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .arg("replay")
        .arg(repo("testdata/io/tracking_moving_1_excerpt.bag"))
        .args(mode)
        .arg("--json")
        .arg("--tracks")
        .arg(out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
}

#[test]
fn every_confirmed_person_is_written_once_per_scan_in_scan_order() {
    let dir = scratch("order");
    for (name, mode) in [("lidar", &["--lidar-only"][..]), ("follower", &[][..])] {
        let csv = dir.join(format!("{name}.csv"));
        replay_tracks(mode, &csv);
        let rows = read_tracks(&csv);
        assert!(!rows.is_empty(), "{name}: no track written");
        let mut per_scan: BTreeMap<u64, BTreeSet<u64>> = BTreeMap::new();
        let mut last_t = f64::NEG_INFINITY;
        for (t, id, x, y) in &rows {
            assert!(t.is_finite() && x.is_finite() && y.is_finite(), "{name}");
            assert!(*t >= last_t, "{name}: stamps out of order at {t}");
            last_t = *t;
            // Scan stamps of the bag are 2014 wall-clock seconds.
            assert!(*t > 1.4e9, "{name}: {t} is not the scan's stamp");
            let key = (t * 1e6).round() as u64;
            assert!(
                per_scan.entry(key).or_default().insert(*id),
                "{name}: track {id} twice at {t}"
            );
            assert!(x.hypot(*y) < 30.0, "{name}: ({x}, {y}) beyond the LIDAR");
        }
        // The excerpt's 41 scans: tracks on most of them (people walk past throughout).
        assert!(per_scan.len() >= 30, "{name}: {} scans", per_scan.len());
    }
}

#[test]
fn an_unwritable_tracks_file_is_an_error_naming_it() {
    let missing = scratch("unwritable").join("no-such-dir").join("tracks.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .arg("replay")
        .arg(repo("testdata/io/tracking_moving_1_excerpt.bag"))
        .args(["--lidar-only", "--tracks"])
        .arg(&missing)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--tracks") && stderr.contains("tracks.csv"),
        "{stderr}"
    );
}

#[test]
fn motmetrics_reads_the_written_tracks_at_the_annotated_scans() {
    let Ok(python) = std::env::var("FOOTSTEPS_PY_MOT") else {
        eprintln!("FOOTSTEPS_PY_MOT not set: skipping the py-motmetrics check");
        return;
    };
    let dir = scratch("mot");
    let csv = dir.join("lidar.csv");
    replay_tracks(&["--lidar-only"], &csv);
    let out = Command::new(python)
        .arg(repo("scripts/score-tracks.py"))
        .arg(repo("testdata/io/tracking_moving_1_excerpt.bag"))
        .arg(&csv)
        .args(["--names", "lidar", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let scores: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let all = &scores["lidar"]["all"];
    let objects = all["num_objects"].as_f64().unwrap();
    let misses = all["num_misses"].as_f64().unwrap();
    assert_eq!(objects, 19.0, "{all}");
    // The scorer read the excerpt's 19 annotations and the CSV's tracks at their scans:
    // at least half of the annotations are matched, within a few centimetres. (The
    // excerpt is 5.5 s long and a track is confirmed only after several scans, so
    // walkers coming into view are missed at first; docs/EVALUATION.md has the whole bag.)
    assert!(misses <= 0.5 * objects, "{all}");
    assert!(all["motp"].as_f64().unwrap() < 0.25, "{all}");
}
