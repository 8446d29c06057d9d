//! Speed of map localisation per scan and of the whole `LeaderTracker` per scan, on the
//! simulator's hallway (1200-beam 360° scans).
#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use footsteps_core::{LaserScan, Message, Odometry, Pose2, Twist};
use footsteps_estimation::leader::{LeaderTracker, LeaderTrackerParams};
use footsteps_estimation::localization::{LocalizerParams, MapLocalizer};
use footsteps_sim::{Scenario, Simulator};
use std::hint::black_box;
use std::path::PathBuf;

/// The hallway simulator after `secs` of standing still, with its last scan and odometry.
fn hallway(secs: f64) -> (Simulator, LaserScan, Odometry) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/hallway.toml");
    let scenario = Scenario::load(&path).unwrap();
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let (mut scan, mut odom) = (None, None);
    while sim.time().as_secs_f64() < secs || scan.is_none() || odom.is_none() {
        for m in sim.step(Twist::ZERO).messages {
            match m {
                Message::Scan(s) => scan = Some(s),
                Message::Odometry(o) => odom = Some(o),
                _ => {}
            }
        }
    }
    (sim, scan.unwrap(), odom.unwrap())
}

fn bench(c: &mut Criterion) {
    let (sim, scan, odom) = hallway(1.0);
    let mounts = *sim.mounts();
    let grid = sim.map().to_occupancy_grid(0.05, 1.0).unwrap();
    let truth = sim.truth().robot;

    // Localisation: align one scan from a guess 5 cm / 1° off (a typical odometry error
    // between scans is far smaller, so this is a pessimistic per-scan cost).
    let mut loc = MapLocalizer::new(
        &grid,
        mounts.robot_from_lidar,
        truth,
        LocalizerParams::default(),
    )
    .unwrap();
    let guess = truth * Pose2::new(0.04, -0.03, 1f64.to_radians());
    c.bench_function("localization_update_1200_beams", |b| {
        b.iter(|| {
            loc.reset(guess).unwrap();
            black_box(loc.update(odom.pose, black_box(&scan)).unwrap())
        })
    });

    // The whole tracker per scan: clustering, localisation, the people tracker and GPB1.
    let localizer = MapLocalizer::new(
        &grid,
        mounts.robot_from_lidar,
        truth,
        LocalizerParams::default(),
    )
    .unwrap();
    let mut tracker = LeaderTracker::with_localizer(
        LeaderTrackerParams::default(),
        mounts.robot_from_lidar,
        localizer,
    )
    .unwrap();
    let leader_in_lidar = (truth * mounts.robot_from_lidar).inverse() * sim.truth().leader.body;
    tracker.start_at(leader_in_lidar).unwrap();
    let mut scan = scan.clone();
    let mut odom = odom.clone();
    c.bench_function("leader_tracker_on_scan_1200_beams", |b| {
        b.iter(|| {
            scan.stamp = scan.stamp.add_secs(0.05);
            odom.stamp = scan.stamp;
            tracker.on_odometry(&odom).unwrap();
            black_box(tracker.on_scan(black_box(&scan)).unwrap())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
