//! docs/CLI.md's `footsteps node` section and the node's `--help` cannot drift apart:
//! every flag the section names (ROS arguments included) is in the help, and every flag
//! the help lists is in the section.
#![allow(clippy::unwrap_used)]

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::Command;

/// `--flag` words in `text` (cargo's own, in `cargo …` spans, left out).
fn flags_in(text: &str) -> BTreeSet<String> {
    let mut flags = BTreeSet::new();
    for (i, span) in text.split('`').enumerate() {
        if i % 2 == 1 && span.starts_with("cargo ") {
            continue;
        }
        let mut rest = span;
        while let Some(at) = rest.find("--") {
            let before = rest[..at].chars().last();
            let name: String = rest[at + 2..]
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '-')
                .collect();
            let boundary = before.is_none_or(|c| !(c.is_ascii_alphanumeric() || c == '-'));
            if boundary && name.starts_with(|c: char| c.is_ascii_lowercase()) {
                flags.insert(format!("--{}", name.trim_end_matches('-')));
            }
            rest = &rest[at + 2 + name.len()..];
        }
    }
    flags
}

#[test]
fn the_node_section_of_docs_cli_and_the_node_help_name_the_same_flags() {
    let doc = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/CLI.md"),
    )
    .unwrap();
    let section = doc
        .split("\n## ")
        .find(|s| s.starts_with("`footsteps node`"))
        .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_footsteps-node"))
        .arg("--help")
        .output()
        .unwrap();
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    let mut documented = flags_in(section);
    let mut listed = flags_in(&help);
    // The section names the output topics' flags as one row, `--…-topic`.
    documented.retain(|f| f != "--");
    let topics: BTreeSet<String> = listed
        .iter()
        .filter(|f| f.ends_with("-topic"))
        .cloned()
        .collect();
    assert!(
        section.contains("`--…-topic`"),
        "the topic flags row is gone"
    );
    for t in &topics {
        let role = t.trim_start_matches("--").trim_end_matches("-topic");
        assert!(
            section.contains(&format!("`{role}`")),
            "{t}: its role `{role}` is not in the topic flags row"
        );
    }
    listed.retain(|f| !topics.contains(f) && f != "--help" && f != "--version");
    documented.retain(|f| !topics.contains(f));
    let undocumented: Vec<&String> = listed.difference(&documented).collect();
    let gone: Vec<&String> = documented.difference(&listed).collect();
    assert!(
        undocumented.is_empty() && gone.is_empty(),
        "in --help but not in docs/CLI.md: {undocumented:?}; in docs/CLI.md but not in --help: {gone:?}"
    );
}
