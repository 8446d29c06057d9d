//! docs/CLI.md and the binary cannot drift apart: every flag a command's section names is
//! one of that command's flags, and every `--json` report key table lists exactly the
//! keys the command prints (no undocumented key, no documented key that is gone).
//! (`footsteps node` is checked by the footsteps-ros crate, which builds its binary.)
#![allow(clippy::unwrap_used)]

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::Command;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

fn cli_md() -> String {
    std::fs::read_to_string(repo("docs/CLI.md")).unwrap()
}

/// The `## ` sections of docs/CLI.md: (title, body).
fn sections(doc: &str) -> Vec<(String, String)> {
    doc.split("\n## ")
        .skip(1)
        .map(|s| {
            let (title, body) = s.split_once('\n').unwrap_or((s, ""));
            (title.to_string(), body.to_string())
        })
        .collect()
}

/// The commands a section documents: those its title names as `footsteps CMD` or `CMD`.
fn commands_of(title: &str) -> Vec<String> {
    let known = [
        "demo", "eval", "sim", "path", "repeat", "track", "detect", "reid", "identify", "replay",
    ];
    let mut out: Vec<String> = title
        .split('`')
        .skip(1)
        .step_by(2)
        .filter_map(|span| {
            let word = span.strip_prefix("footsteps ").unwrap_or(span);
            known.contains(&word).then(|| word.to_string())
        })
        .collect();
    if title.starts_with("Recording runs") {
        out = vec!["sim".into(), "demo".into(), "replay".into()];
    }
    out
}

/// Every `--flag` in `text`, leaving out `cargo …` command lines (cargo's own flags).
fn flags_in(text: &str) -> BTreeSet<String> {
    let mut flags = BTreeSet::new();
    for (i, span) in text.split('`').enumerate() {
        if i % 2 == 1 && span.starts_with("cargo ") {
            continue;
        }
        let bytes = span.as_bytes();
        let mut k = 0;
        while let Some(at) = span[k..].find("--") {
            let start = k + at;
            let boundary = start == 0
                || !(bytes[start - 1].is_ascii_alphanumeric() || bytes[start - 1] == b'-');
            let name: String = span[start + 2..]
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '-')
                .collect();
            if boundary && name.chars().next().is_some_and(|c| c.is_ascii_lowercase()) {
                flags.insert(format!("--{}", name.trim_end_matches('-')));
            }
            k = start + 2 + name.len();
        }
    }
    flags
}

fn help(command: &str) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .args(command.split(' '))
        .arg("--help")
        .output()
        .unwrap();
    assert!(out.status.success(), "footsteps {command} --help failed");
    String::from_utf8(out.stdout).unwrap()
}

/// Every flag clap lists in a help text.
fn help_flags(text: &str) -> BTreeSet<String> {
    text.lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let l = l.strip_prefix("-h, ").unwrap_or(l);
            let l = l.split_once(", ").map_or(
                l,
                |(short, long)| {
                    if short.len() == 2 { long } else { l }
                },
            );
            l.starts_with("--")
                .then(|| l.split([' ', '<', '=']).next().unwrap_or(l).to_string())
        })
        .collect()
}

#[test]
fn every_flag_docs_cli_names_is_a_flag_of_its_command() {
    let doc = cli_md();
    let mut missing = Vec::new();
    let mut checked = 0;
    for (title, body) in sections(&doc) {
        let commands = commands_of(&title);
        if commands.is_empty() {
            continue;
        }
        let mut known = BTreeSet::new();
        for c in &commands {
            if c == "path" {
                for sub in ["g1", "spline", "loess"] {
                    known.extend(help_flags(&help(&format!("path {sub}"))));
                }
            } else {
                known.extend(help_flags(&help(c)));
            }
        }
        for flag in flags_in(&body) {
            checked += 1;
            if !known.contains(&flag) {
                missing.push(format!(
                    "{flag} (section \"{title}\", commands {commands:?})"
                ));
            }
        }
    }
    assert!(checked > 40, "only {checked} flags found in docs/CLI.md");
    assert!(
        missing.is_empty(),
        "documented but not flags:\n{}",
        missing.join("\n")
    );
}

/// The keys a `| key | meaning |` table of `section` documents (first column only).
fn documented_keys(doc: &str, section_title_start: &str) -> BTreeSet<String> {
    let (_, body) = sections(doc)
        .into_iter()
        .find(|(t, _)| t.starts_with(section_title_start))
        .unwrap_or_else(|| panic!("no section {section_title_start}"));
    let mut keys = BTreeSet::new();
    let mut in_table = false;
    for line in body.lines() {
        if line.starts_with("| key |") {
            in_table = true;
            continue;
        }
        if !line.starts_with('|') {
            in_table = false;
            continue;
        }
        if in_table && let Some(cell) = line.split('|').nth(1) {
            for (i, span) in cell.split('`').enumerate() {
                if i % 2 == 1
                    && span
                        .chars()
                        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
                {
                    keys.insert(span.to_string());
                }
            }
        }
    }
    keys
}

fn json_keys(args: &[&str]) -> BTreeSet<String> {
    let out = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let value: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    value.as_object().unwrap().keys().cloned().collect()
}

fn assert_same_keys(what: &str, documented: &BTreeSet<String>, printed: &BTreeSet<String>) {
    let undocumented: Vec<&String> = printed.difference(documented).collect();
    let gone: Vec<&String> = documented.difference(printed).collect();
    assert!(
        undocumented.is_empty() && gone.is_empty(),
        "{what}: printed but not in docs/CLI.md: {undocumented:?}; documented but not printed: {gone:?}"
    );
}

#[test]
fn the_documented_report_keys_are_the_printed_ones() {
    let doc = cli_md();
    let dir = std::env::temp_dir().join(format!("footsteps-cli-docs-{}", std::process::id()));
    let out = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let hallway = repo("scenarios/hallway.toml");
    let hallway = hallway.to_str().unwrap();

    let demo = json_keys(&["demo", "--no-cnn", "--json", "--out", &out("demo")]);
    assert_same_keys(
        "demo --json",
        &documented_keys(&doc, "`footsteps demo` and"),
        &demo,
    );

    let sim = json_keys(&[
        "sim",
        hallway,
        "--driver",
        "stand",
        "--duration",
        "6",
        "--json",
        "--out",
        &out("sim"),
    ]);
    assert_same_keys(
        "sim --json",
        &documented_keys(&doc, "`footsteps sim`"),
        &sim,
    );

    let bag = repo("testdata/io/tracking_moving_1_excerpt.bag");
    let replay = json_keys(&["replay", bag.to_str().unwrap(), "--json"]);
    assert_same_keys(
        "replay --json",
        &documented_keys(&doc, "`footsteps replay`"),
        &replay,
    );
    let synth = repo("testdata/track/synth");
    let track = json_keys(&[
        "track",
        synth.to_str().unwrap(),
        "--tracker",
        "mosse",
        "--json",
    ]);
    assert_same_keys(
        "track --json",
        &documented_keys(&doc, "`footsteps path`"),
        &track,
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_commands_docs_cli_says_take_json_take_it() {
    let doc = cli_md();
    let intro = doc.split("\n## ").next().unwrap();
    let (listed, rest) = intro
        .split_once("print a\nhuman-readable report")
        .expect("the intro names the commands with a text report");
    let with_json: Vec<&str> = listed.split('`').skip(1).step_by(2).collect();
    assert!(with_json.len() >= 8, "{with_json:?}");
    for command in with_json {
        assert!(
            help_flags(&help(command)).contains("--json"),
            "docs/CLI.md says `{command}` takes --json"
        );
    }
    let json_only = rest.split_once("print JSON only").unwrap().0;
    let json_only = json_only
        .rsplit_once('.')
        .map_or(json_only, |(_, last)| last);
    for command in json_only.split('`').skip(1).step_by(2) {
        let flags = if command == "path" {
            help_flags(&help("path spline"))
        } else {
            help_flags(&help(command))
        };
        assert!(
            !flags.contains("--json"),
            "`{command}` is documented as JSON only"
        );
    }
}
