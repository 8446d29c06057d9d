//! The dev profile's list of build-time-only packages (compiled unoptimised) against the
//! dependency graph that `cargo metadata` resolves for this machine: it must name every
//! package that only runs while building, and none that a test or a program runs, which
//! would then run unoptimised.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

/// The triple cargo builds for by default (`host:` in `cargo -vV`).
fn host_triple() -> String {
    let out = Command::new(cargo())
        .arg("-vV")
        .output()
        .expect("cargo -vV");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: "))
        .expect("cargo -vV names the host")
        .trim()
        .to_string()
}

/// Names of the packages that the workspace's code links (through normal and dev
/// dependencies, not through a proc macro) and of those that only build code uses.
fn target_and_host_only_packages() -> (BTreeSet<String>, BTreeSet<String>) {
    let out = Command::new(cargo())
        .args(["metadata", "--format-version", "1", "--offline"])
        .args(["--filter-platform", &host_triple()])
        .current_dir(workspace_root())
        .output()
        .expect("cargo metadata");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: Value = serde_json::from_slice(&out.stdout).unwrap();
    let packages: BTreeMap<&str, &Value> = meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["id"].as_str().unwrap(), p))
        .collect();
    let is_proc_macro = |id: &str| {
        packages[id]["targets"].as_array().unwrap().iter().any(|t| {
            t["kind"]
                .as_array()
                .unwrap()
                .iter()
                .any(|k| k == "proc-macro")
        })
    };
    let nodes: BTreeMap<&str, &Value> = meta["resolve"]["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| (n["id"].as_str().unwrap(), n))
        .collect();
    let mut linked: BTreeSet<&str> = BTreeSet::new();
    let mut stack: Vec<&str> = meta["workspace_members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    while let Some(id) = stack.pop() {
        if !linked.insert(id) {
            continue;
        }
        for dep in nodes[id]["deps"].as_array().unwrap() {
            let to = dep["pkg"].as_str().unwrap();
            let runs = dep["dep_kinds"]
                .as_array()
                .unwrap()
                .iter()
                .any(|k| k["kind"].is_null() || k["kind"] == "dev");
            if runs && !is_proc_macro(to) {
                stack.push(to);
            }
        }
    }
    let name = |id: &str| packages[id]["name"].as_str().unwrap().to_string();
    let target: BTreeSet<String> = linked.iter().map(|id| name(id)).collect();
    let host_only = nodes
        .keys()
        .filter(|id| !linked.contains(*id))
        .map(|id| name(id))
        .filter(|n| !target.contains(n))
        .collect();
    (target, host_only)
}

/// The packages that `[profile.dev.package]` in the workspace manifest builds at opt-level 0.
fn unoptimised_in_dev() -> BTreeSet<String> {
    let manifest = std::fs::read_to_string(workspace_root().join("Cargo.toml")).unwrap();
    let manifest: toml::Table = manifest.parse().unwrap();
    manifest["profile"]["dev"]["package"]
        .as_table()
        .expect("[profile.dev.package]")
        .iter()
        .filter(|(_, p)| p.get("opt-level").and_then(toml::Value::as_integer) == Some(0))
        .map(|(name, _)| name.clone())
        .collect()
}

#[test]
fn the_dev_profile_builds_exactly_the_build_time_only_packages_unoptimised() {
    let (target, host_only) = target_and_host_only_packages();
    let listed = unoptimised_in_dev();
    assert!(
        target.contains("tract-core") && host_only.contains("syn"),
        "the graph walk is wrong: {host_only:?}"
    );
    let runs_unoptimised: Vec<&String> = listed.intersection(&target).collect();
    assert!(
        runs_unoptimised.is_empty(),
        "Cargo.toml's [profile.dev.package] builds {runs_unoptimised:?} at opt-level 0, but \
         the tests and programs run them: remove them from the list"
    );
    let stale: Vec<&String> = listed
        .iter()
        .filter(|n| !target.contains(*n) && !host_only.contains(*n))
        .collect();
    assert!(
        stale.is_empty(),
        "Cargo.toml's [profile.dev.package] names {stale:?}, which the build no longer uses: \
         remove them"
    );
    let missing: Vec<&String> = host_only.difference(&listed).collect();
    assert!(
        missing.is_empty(),
        "{missing:?} only run while building: add `name = {{ opt-level = 0 }}` for each to \
         [profile.dev.package] in Cargo.toml"
    );
}
