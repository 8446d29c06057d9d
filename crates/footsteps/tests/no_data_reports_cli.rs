//! A run with nothing to score reports no score, never a perfect one: a robot that stood
//! still followed nothing, and an evaluation of zero seeds is refused.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::Command;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("footsteps-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sim_stand(json: bool) -> std::process::Output {
    let dir = scratch("no-data-stand");
    let mut command = Command::new(env!("CARGO_BIN_EXE_footsteps"));
    command
        .arg("sim")
        .arg(repo("scenarios/hallway.toml"))
        .args([
            "--driver",
            "stand",
            "--duration",
            "12",
            "--seed",
            "1",
            "--out",
        ])
        .arg(dir.join(if json { "json" } else { "text" }));
    if json {
        command.arg("--json");
    }
    command.output().unwrap()
}

#[test]
fn a_robot_that_never_moved_has_no_following_error() {
    let out = sim_stand(true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["error_samples"], 0, "{report}");
    for key in ["error_rms_m", "error_p95_m", "error_max_m"] {
        assert!(report[key].is_null(), "{key} should be null: {report}");
    }
    assert!(report["final_gap_m"].as_f64().unwrap() > 5.0, "{report}");

    let out = sim_stand(false);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("not scored: the robot never moved"), "{text}");
}

#[test]
fn eval_with_zero_seeds_is_an_error_not_a_perfect_score() {
    for flags in [["--seeds", "0"], ["--random", "0"]] {
        let out = Command::new(env!("CARGO_BIN_EXE_footsteps"))
            .arg("eval")
            .args(flags)
            .args(["--no-cnn", "--json"])
            .output()
            .unwrap();
        assert!(!out.status.success(), "{flags:?} exited 0");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains(flags[0]) && stderr.contains('0'),
            "{stderr}"
        );
        assert!(out.stdout.is_empty(), "{flags:?} printed a report");
    }
}
