//! `scripts/compare-evals.py`: two `eval --json-out` files compared world by world, on
//! the JSON `footsteps eval --random` really writes.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

fn compare(files: &[&Path]) -> std::process::Output {
    Command::new("python3")
        .arg(repo("scripts/compare-evals.py"))
        .args(files)
        .output()
        .expect("python3 runs")
}

/// The table row of `outcome`: worlds before, after, only before, only after, p.
fn row(table: &str, outcome: &str) -> Vec<String> {
    let line = table
        .lines()
        .find(|l| l.starts_with(&format!("| {outcome} |")))
        .unwrap_or_else(|| panic!("no row {outcome} in\n{table}"));
    line.trim_matches('|')
        .split('|')
        .skip(1)
        .map(|c| c.trim().to_string())
        .collect()
}

#[test]
fn worlds_that_fail_on_one_side_only_are_counted_and_tested() {
    let dir = std::env::temp_dir().join(format!("footsteps-compare-evals-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let before = dir.join("before.json");
    let out = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .args([
            "eval", "--random", "3", "--seed", "1", "--no-cnn", "--jobs", "1",
        ])
        .arg("--json-out")
        .arg(&before)
        .arg("--markdown")
        .arg(dir.join("evaluation.md"))
        .arg("--worlds-dir")
        .arg(dir.join("worlds"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    // The same file on both sides: nothing discordant.
    let same = compare(&[&before, &before]);
    assert!(
        same.status.success(),
        "{}",
        String::from_utf8_lossy(&same.stderr)
    );
    let table = String::from_utf8(same.stdout).unwrap();
    assert!(
        table.starts_with("3 worlds in 1 pair(s) of files"),
        "{table}"
    );
    let switch = row(&table, "identity switch");
    assert_eq!(switch[0], switch[1]);
    assert_eq!(
        (switch[2].as_str(), switch[3].as_str(), switch[4].as_str()),
        ("0", "0", "1.000")
    );

    // Every world given a switch after and none before: all three discordant one way,
    // p = 2 / 2³.
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&before).unwrap()).unwrap();
    let mut without = json.clone();
    for run in json["runs"].as_array_mut().unwrap() {
        run["report"]["identity_switches"] = 2.into();
    }
    for run in without["runs"].as_array_mut().unwrap() {
        run["report"]["identity_switches"] = 0.into();
    }
    let (a, b) = (dir.join("a.json"), dir.join("b.json"));
    std::fs::write(&a, without.to_string()).unwrap();
    std::fs::write(&b, json.to_string()).unwrap();
    let flipped = compare(&[&a, &b]);
    let table = String::from_utf8(flipped.stdout).unwrap();
    assert_eq!(
        row(&table, "identity switch"),
        ["0", "3", "0", "3", "0.250"],
        "{table}"
    );

    // Bad input names the file; odd file counts are refused.
    let bad = compare(&[&repo("README.md"), &before]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("README.md: not an eval JSON file"));
    let odd = compare(&[&before]);
    assert!(!odd.status.success());
    assert!(String::from_utf8_lossy(&odd.stderr).contains("in pairs"));
    std::fs::remove_dir_all(&dir).ok();
}
