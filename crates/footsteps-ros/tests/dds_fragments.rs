//! Issue 22 item 1: a DDS packet must not make the node allocate what it claims.
//!
//! Crafted RTPS DATA_FRAG submessages go to the node's discovery ports while a simulated
//! robot plays into it: 200 that claim a 4 GiB sample (sampleSize 0xFFFFFFF0, the
//! issue's packet: before the patch in `vendor/rustdds`, three of them took a node from
//! 21 MB to 6.8 GB), then 200 that claim 8 MiB samples each under a new writer and
//! sequence number and never complete. The test asserts that the node's resident memory
//! stays within 64 MB of what it was before, that it counted the oversized fragments,
//! that it kept commanding the robot through the attack, and that every receive socket
//! of the node is bound to 127.0.0.1 (so the packets could only come from this host).
//! As root it runs in its own network namespace.

mod support;

use std::net::UdpSocket;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use footsteps_ros::{NetworkScope, TopicNames};
use footsteps_sim::Scenario;
use support::player::{PlayOptions, PlayerThread, RustDdsTransport};
use support::{
    Children, NODE_EXE, domain_id, lines_of, log_file, passed_in_own_netns, read_log, repo_root,
    rss_bytes,
};

const FILE: u16 = 3;

/// The SPDP builtin participant reader and writer entity ids (RTPS 2.5 §9.3.1.4).
const SPDP_READER: [u8; 4] = [0x00, 0x01, 0x00, 0xc7];
const SPDP_WRITER: [u8; 4] = [0x00, 0x01, 0x00, 0xc2];

/// One RTPS message with one DATA_FRAG submessage (little-endian), the first of
/// `sample_size` bytes in 1024-byte fragments, from writer `prefix`/SPDP at `sn`.
fn data_frag(prefix: [u8; 12], sn: u32, sample_size: u32) -> Vec<u8> {
    let mut m = Vec::with_capacity(1100);
    m.extend_from_slice(b"RTPS");
    m.extend_from_slice(&[2, 4, 0x01, 0x99]);
    m.extend_from_slice(&prefix);
    let payload = vec![0x5a_u8; 1024];
    let body_len = 2 + 2 + 28 + payload.len();
    m.push(0x16);
    m.push(0x01);
    m.extend_from_slice(&(body_len as u16).to_le_bytes());
    m.extend_from_slice(&0u16.to_le_bytes()); // extraFlags
    m.extend_from_slice(&28u16.to_le_bytes()); // octetsToInlineQos
    m.extend_from_slice(&SPDP_READER);
    m.extend_from_slice(&SPDP_WRITER);
    m.extend_from_slice(&0i32.to_le_bytes()); // writerSN high
    m.extend_from_slice(&sn.to_le_bytes()); // writerSN low
    m.extend_from_slice(&1u32.to_le_bytes()); // fragmentStartingNum
    m.extend_from_slice(&1u16.to_le_bytes()); // fragmentsInSubmessage
    m.extend_from_slice(&1024u16.to_le_bytes()); // fragmentSize
    m.extend_from_slice(&sample_size.to_le_bytes());
    m.extend_from_slice(&payload);
    m
}

/// The local addresses of the UDP sockets process `pid` holds, from /proc.
fn udp_bindings(pid: u32) -> Vec<String> {
    let inodes: Vec<String> = std::fs::read_dir(format!("/proc/{pid}/fd"))
        .map(|dir| {
            dir.flatten()
                .filter_map(|e| std::fs::read_link(e.path()).ok())
                .filter_map(|l| {
                    let l = l.to_string_lossy().into_owned();
                    l.strip_prefix("socket:[")
                        .map(|s| s.trim_end_matches(']').to_string())
                })
                .collect()
        })
        .unwrap_or_default();
    let table = std::fs::read_to_string(format!("/proc/{pid}/net/udp")).unwrap_or_default();
    table
        .lines()
        .skip(1)
        .filter_map(|line| {
            let cols: Vec<&str> = line.split_whitespace().collect();
            let inode = cols.get(9)?;
            inodes
                .contains(&inode.to_string())
                .then(|| cols[1].to_string())
        })
        .collect()
}

#[test]
fn crafted_data_frags_leave_the_node_bounded_and_commanding() {
    if !passed_in_own_netns("crafted_data_frags_leave_the_node_bounded_and_commanding") {
        attack();
    }
}

fn attack() {
    let domain = domain_id(FILE, 0);
    let mut children = Children::default();
    let node = Command::new(NODE_EXE)
        .args([
            "--no-cnn",
            "--domain-id",
            &domain.to_string(),
            "--stale-after-s",
            "0.3",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(log_file("dds_fragments_node.log"))
        .spawn()
        .expect("starting footsteps-node");
    let pid = node.id();
    children.0.push(node);
    let node_lines = lines_of(&mut children.0[0]);

    let scenario = Scenario::load(&repo_root().join("scenarios/hallway.toml")).expect("scenario");
    let options = PlayOptions {
        report_at_s: 20.0,
        ..PlayOptions::default()
    };
    let mut player = PlayerThread::start(scenario, 2, options, move || {
        RustDdsTransport::new(
            domain,
            &NetworkScope::Loopback,
            &TopicNames::default(),
            true,
        )
    });
    // Let discovery finish and the robot start following.
    std::thread::sleep(Duration::from_secs(8));
    let before = rss_bytes(pid).expect("node RSS");

    // Every socket the node receives on is bound to loopback.
    let bindings = udp_bindings(pid);
    assert!(!bindings.is_empty(), "no UDP sockets found for the node");
    for b in &bindings {
        assert!(
            b.starts_with("0100007F:"),
            "a node socket is bound to {b} (not 127.0.0.1): {bindings:?}"
        );
    }

    // The discovery ports of participant ids 0..4 of this domain (RTPS 2.5 §9.6.2.3).
    let base = 7400 + 250 * u32::from(domain);
    let ports: Vec<u16> = (0..4).map(|id| (base + 10 + 2 * id) as u16).collect();
    let socket = UdpSocket::bind("127.0.0.1:0").expect("attacker socket");
    let mut max_rss = before;
    let attack_started = Instant::now();
    for (round, sample_size) in [(0u32, 0xFFFF_FFF0_u32), (1, 8 << 20)] {
        for k in 0..200u32 {
            let mut prefix = [0u8; 12];
            prefix[..4].copy_from_slice(&(round * 1000 + k).to_le_bytes());
            prefix[4] = 0xee;
            for &port in &ports {
                let _ = socket.send_to(&data_frag(prefix, k + 1, sample_size), ("127.0.0.1", port));
            }
            if k % 20 == 0 {
                std::thread::sleep(Duration::from_millis(20));
                max_rss = max_rss.max(rss_bytes(pid).unwrap_or(0));
            }
        }
    }
    // Watch the node for two seconds after the last packet.
    while attack_started.elapsed() < Duration::from_secs(4) {
        max_rss = max_rss.max(rss_bytes(pid).expect("the node is alive"));
        std::thread::sleep(Duration::from_millis(50));
    }
    let grew = max_rss.saturating_sub(before);
    eprintln!(
        "node RSS {:.1} MB before, {:.1} MB at most during and after the attack (+{:.1} MB)",
        before as f64 / 1e6,
        max_rss as f64 / 1e6,
        grew as f64 / 1e6
    );
    assert!(grew < 64 << 20, "the node grew by {grew} bytes");

    // It kept following through the attack.
    let report = player
        .report
        .recv_timeout(Duration::from_secs(40))
        .expect("the player's report");
    let report = serde_json::to_value(&report).expect("JSON");
    eprintln!("player report: {report}");
    assert!(report["nonzero_commands"].as_u64() > Some(100), "{report}");
    assert!(
        report["following_error"]["max_m"]
            .as_f64()
            .is_some_and(|m| m < 0.25),
        "{report}"
    );
    assert_eq!(report["moved_along_path"], true, "{report}");
    player.kill();

    assert!(
        Command::new("kill")
            .args(["-TERM", &pid.to_string()])
            .status()
            .is_ok_and(|s| s.success())
    );
    let line = node_lines
        .recv_timeout(Duration::from_secs(10))
        .unwrap_or_else(|_| panic!("no counters; log:\n{}", read_log("dds_fragments_node.log")));
    let stats: serde_json::Value = serde_json::from_str(&line).expect("JSON counters");
    eprintln!("node counters: {stats}");
    assert!(stats["oversized_fragments"].as_u64() >= Some(1), "{stats}");
    assert!(stats["commands"].as_u64() > Some(200), "{stats}");
    assert_eq!(stats["shutdown_zeros"], 3, "{stats}");
}
