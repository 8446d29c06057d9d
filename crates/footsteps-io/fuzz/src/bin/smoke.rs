//! A bounded, seeded mutation fuzzer on stable Rust: mutates the committed fixtures
//! (bit flips, overwritten runs, truncation, spliced bytes) and feeds them to the same
//! target bodies as the libFuzzer binaries, catching panics.
//!
//! `cargo run --release --no-default-features --bin smoke -- [SECONDS] [SEED]`
//! (defaults 30 s, seed 1). A panicking input is saved under `artifacts/smoke-*` and the
//! runner exits with status 1.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The message of the last panic, for the report.
static LAST_PANIC: std::sync::Mutex<String> = std::sync::Mutex::new(String::new());

/// xorshift64*: tiny, deterministic, good enough to pick mutations.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        match rng.below(5) {
            0 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
            1 if !b.is_empty() => {
                let i = rng.below(b.len());
                let n = (1 + rng.below(16)).min(b.len() - i);
                let v = [0x00, 0xff, 0x7f, 0x80][rng.below(4)];
                b[i..i + n].fill(v);
            }
            2 => b.truncate(rng.below(b.len() + 1)),
            3 if !b.is_empty() => {
                let i = rng.below(b.len());
                let j = rng.below(b.len());
                let n = (1 + rng.below(64)).min(b.len() - j);
                let chunk = b[j..j + n].to_vec();
                b.splice(i..i, chunk);
            }
            _ if b.len() >= 4 => {
                // A plausible-looking but wrong length field.
                let i = rng.below(b.len() - 3);
                let v = [0u32, 1, 0xffff_ffff, 0x7fff_ffff, 4096][rng.below(5)];
                b[i..i + 4].copy_from_slice(&v.to_le_bytes());
            }
            _ => {}
        }
    }
    b
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seconds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(30);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let testdata = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../testdata/io");
    let read = |name: &str| std::fs::read(testdata.join(name)).unwrap_or_default();
    let mcap = read("ros2_python.mcap");
    let bag = read("tracking_moving_1_excerpt.bag");
    // CDR seeds: every message of the Python fixture, tagged with its type selector.
    let mut cdr_seeds: Vec<Vec<u8>> = Vec::new();
    if let Ok(r) = footsteps_io::mcap_log::McapReader::from_bytes("seed.mcap".into(), &mcap) {
        for m in r.raw_messages() {
            let schema = r
                .channel(m.channel_id)
                .map(|c| c.schema_name.as_str())
                .unwrap_or("");
            let tag = [
                "sensor_msgs/msg/LaserScan",
                "nav_msgs/msg/Odometry",
                "sensor_msgs/msg/Image",
                "sensor_msgs/msg/CompressedImage",
                "sensor_msgs/msg/CameraInfo",
                "geometry_msgs/msg/Twist",
                "geometry_msgs/msg/PoseWithCovarianceStamped",
                "nav_msgs/msg/Path",
                "visualization_msgs/msg/MarkerArray",
                "std_msgs/msg/String",
                "tf2_msgs/msg/TFMessage",
            ]
            .iter()
            .position(|s| *s == schema)
            .unwrap_or(11) as u8;
            let mut v = vec![tag];
            v.extend_from_slice(&m.data);
            cdr_seeds.push(v);
        }
    }
    // ROS 1 seeds: a few raw messages of each topic of the bag excerpt, tagged likewise.
    let mut ros1_seeds: Vec<Vec<u8>> = Vec::new();
    if let Ok(b) = footsteps_io::ros1::Bag::open(testdata.join("tracking_moving_1_excerpt.bag")) {
        for (tag, topic) in [
            (0u8, "/scan"),
            (1, "/odom"),
            (2, "/tf"),
            (3, "/map"),
            (4, "/ground_truth_people_tracks"),
        ] {
            for m in b
                .raw_messages(&[topic])
                .unwrap_or_default()
                .into_iter()
                .take(3)
            {
                let mut v = vec![tag];
                v.extend_from_slice(&m.data);
                ros1_seeds.push(v);
            }
        }
    }
    let bag_path =
        std::env::temp_dir().join(format!("footsteps-io-smoke-{}.bag", std::process::id()));
    // Panics are caught and reported below with the message the hook keeps.
    std::panic::set_hook(Box::new(|info| {
        if let Ok(mut last) = LAST_PANIC.lock() {
            *last = info.to_string();
        }
    }));
    let mut rng = Rng(seed.max(1));
    let deadline = Instant::now() + Duration::from_secs(seconds);
    let mut counts = [0u64; 4];
    while Instant::now() < deadline {
        let target = rng.below(10);
        let (name, input): (&str, Vec<u8>) = match target {
            0..=3 => ("mcap", mutate(&mut rng, &mcap)),
            4..=7 if !cdr_seeds.is_empty() => {
                let s = cdr_seeds[rng.below(cdr_seeds.len())].clone();
                ("cdr", mutate(&mut rng, &s))
            }
            8 if !ros1_seeds.is_empty() => {
                let s = ros1_seeds[rng.below(ros1_seeds.len())].clone();
                ("ros1_message", mutate(&mut rng, &s))
            }
            _ => ("ros1_bag", mutate(&mut rng, &bag)),
        };
        let result = catch_unwind(AssertUnwindSafe(|| match name {
            "mcap" => footsteps_io_fuzz::mcap(&input),
            "cdr" => footsteps_io_fuzz::cdr(&input),
            "ros1_message" => footsteps_io_fuzz::ros1_message(&input),
            _ => footsteps_io_fuzz::ros1_bag(&input, &bag_path),
        }));
        let k = ["mcap", "cdr", "ros1_message", "ros1_bag"]
            .iter()
            .position(|n| *n == name)
            .unwrap_or(0);
        counts[k] += 1;
        if result.is_err() {
            let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("artifacts");
            let _ = std::fs::create_dir_all(&dir);
            let file = dir.join(format!(
                "smoke-{name}-{seed}-{}",
                counts.iter().sum::<u64>()
            ));
            let _ = std::fs::write(&file, &input);
            let message = LAST_PANIC.lock().map(|m| m.clone()).unwrap_or_default();
            eprintln!(
                "PANIC in target `{name}`: {message}\ninput saved to {}",
                file.display()
            );
            let _ = std::fs::remove_file(&bag_path);
            std::process::exit(1);
        }
    }
    let _ = std::fs::remove_file(&bag_path);
    println!(
        "smoke fuzz: {} s, seed {seed}: mcap {} / cdr {} / ros1 message {} / ros1 bag {} inputs, no panic",
        seconds, counts[0], counts[1], counts[2], counts[3]
    );
}
