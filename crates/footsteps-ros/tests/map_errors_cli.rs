//! `footsteps-node --map` takes a ROS map_server map: a footsteps wall map (TOML) or any
//! other file given instead is refused naming the file and what a map_server map is,
//! before the node starts (issue 23 item 12).
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("footsteps-node-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn node(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_footsteps-node"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap()
}

fn fails_naming(out: &Output, parts: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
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
fn a_toml_map_is_refused_as_not_a_map_server_yaml() {
    let dir = scratch();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let toml = dir.join("hallway.toml");
    std::fs::copy(repo.join("maps/hallway.toml"), &toml).unwrap();
    let expected = "a ROS map_server map is a YAML file";
    let stderr = fails_naming(
        &node(&["--no-cnn", "--map", s(&toml)]),
        &["--map", s(&toml), "is TOML", expected],
    );
    assert!(!stderr.contains("key: value`, found"), "{stderr}");
    // Beside a map_server map of the same name, the error points to it.
    let shipped = repo.join("maps/lab.toml");
    fails_naming(
        &node(&["--no-cnn", "--map", s(&shipped)]),
        &["lab.toml", "is TOML", "lab.yaml is one"],
    );
    // A file named .yaml that is not one names its first line that is no `key: value`.
    let yaml = dir.join("walls.yaml");
    std::fs::copy(repo.join("maps/hallway.toml"), &yaml).unwrap();
    let param = format!("map:={}", s(&yaml));
    fails_naming(
        &node(&["--no-cnn", "--ros-args", "-p", &param]),
        &[
            "parameter `map`",
            s(&yaml),
            "line 5 is `name = \"hallway\"`",
            expected,
        ],
    );
}
