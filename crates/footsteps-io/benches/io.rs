//! Throughput of the readers and codecs on the committed fixtures:
//! `cargo bench -p footsteps-io --bench io -- --warm-up-time 1 --measurement-time 3`.
#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use footsteps_core::{LaserScan as CoreScan, Timestamp};
use footsteps_io::mcap_log::{McapReader, Recorder, RecorderConfig};
use footsteps_io::ros1::{Bag, Ros1Topics, TfParams};
use footsteps_io::ros2::{self, msgs::sensor_msgs::LaserScan};
use std::hint::black_box;
use std::path::PathBuf;

fn testdata(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/io")
        .join(name)
}

fn scan_768() -> CoreScan {
    CoreScan {
        stamp: Timestamp::from_nanos(1),
        angle_min: -2.356,
        angle_increment: 0.006_135,
        range_min: 0.03,
        range_max: 11.0,
        ranges: (0..768).map(|i| 1.0 + (i % 97) as f32 * 0.1).collect(),
    }
}

fn benches(c: &mut Criterion) {
    let bag_path = testdata("tracking_moving_1_excerpt.bag");
    c.bench_function("ros1: open + decode every role of the 5.5 s excerpt", |b| {
        b.iter(|| {
            let bag = Bag::open(&bag_path).unwrap();
            black_box(
                bag.messages(&Ros1Topics::laser_dataset())
                    .unwrap()
                    .filter(|m| m.is_ok())
                    .count(),
            )
        })
    });
    let bag = Bag::open(&bag_path).unwrap();
    let tf = bag
        .tf_buffer(&Ros1Topics::default(), TfParams::default())
        .unwrap();
    let (t0, _) = bag.time_range().unwrap();
    let t = t0.add_secs(3.0);
    c.bench_function("ros1: TfBuffer lookup odom <- left_laser", |b| {
        b.iter(|| black_box(tf.lookup_pose2("odom", "left_laser", black_box(t)).unwrap()))
    });
    let msg = LaserScan::from_core(&scan_768(), "laser");
    let bytes = ros2::encode(&msg).unwrap();
    c.bench_function("cdr: encode 768-beam LaserScan", |b| {
        b.iter(|| black_box(ros2::encode(black_box(&msg)).unwrap()))
    });
    c.bench_function("cdr: decode 768-beam LaserScan", |b| {
        b.iter(|| black_box(ros2::decode::<LaserScan>(black_box(&bytes)).unwrap()))
    });
    let out = std::env::temp_dir().join(format!("footsteps-io-bench-{}.mcap", std::process::id()));
    let scan = scan_768();
    c.bench_function("mcap: record 100 scans + odometry + poses", |b| {
        b.iter(|| {
            let mut rec = Recorder::create(&out, RecorderConfig::default()).unwrap();
            for i in 0..100 {
                let t = Timestamp::from_nanos(i * 100_000_000);
                rec.scan(&CoreScan {
                    stamp: t,
                    ..scan.clone()
                })
                .unwrap();
                let pose = footsteps_core::Pose2::new(0.1 * i as f64, 0.0, 0.0);
                rec.odometry(&footsteps_core::Odometry::new(
                    t,
                    pose,
                    footsteps_core::Twist::new(1.0, 0.0),
                ))
                .unwrap();
                rec.robot_pose(t, pose).unwrap();
            }
            black_box(rec.finish().unwrap())
        })
    });
    c.bench_function("mcap: read + decode the 100-scan recording", |b| {
        b.iter(|| {
            let r = McapReader::open(&out).unwrap();
            black_box(r.messages(&[]).unwrap().filter(|m| m.is_ok()).count())
        })
    });
}

criterion_group!(io, benches);
criterion_main!(io);
