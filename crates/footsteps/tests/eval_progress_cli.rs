//! `eval` with stderr redirected (CI, `2>log`) is never silent: it names the run, prints a
//! line per finished run with an ETA, and says where it wrote its Markdown and JSON. Its
//! report names expectation kinds as the scenario files write them.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::Command;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

#[test]
fn redirected_eval_prints_a_line_per_run_with_an_eta_and_the_output_paths() {
    let dir = std::env::temp_dir().join(format!("footsteps-eval-progress-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let markdown = dir.join("eval.md");
    let json = dir.join("eval.json");
    let out = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .args([
            "eval",
            "--seeds",
            "2",
            "--no-cnn",
            "--jobs",
            "2",
            "--markdown",
        ])
        .arg(&markdown)
        .arg("--json-out")
        .arg(&json)
        .arg(repo("scenarios/e_long_stop.toml"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("eval 1 scenario × 2 seeds: 2 runs"),
        "{stderr}"
    );
    for seed in [1, 2] {
        let line = stderr
            .lines()
            .find(|l| l.contains(&format!("e_long_stop seed {seed}:")))
            .unwrap_or_else(|| panic!("no line for seed {seed}: {stderr}"));
        assert!(line.contains("ETA"), "{line}");
        assert!(line.contains("/2 "), "{line}");
    }
    assert!(
        stderr.contains(&format!(
            "wrote {} and {}",
            markdown.display(),
            json.display()
        )),
        "{stderr}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(
        report["runs"][0]["expected"][0]["kind"], "leader_stops_long",
        "{}",
        report["runs"][0]["expected"]
    );
    std::fs::remove_dir_all(&dir).ok();
}
