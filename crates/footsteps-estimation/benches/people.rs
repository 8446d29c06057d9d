//! Speed of the people tracker per scan with 20 people in view: 20 confirmed tracks, 20
//! leg-pair candidates moving at walking speed, a 1200-beam 360° scan for visibility, and
//! 20 camera points with appearance scores (the CNN's case) on every other scan.
#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use footsteps_core::{LaserScan, Point2, Pose2, Timestamp};
use footsteps_estimation::cluster::ObjectKind;
use footsteps_estimation::people::{
    CameraDetection, LidarDetection, PeopleInput, PeopleTracker, PeopleTrackerParams,
};
use std::hint::black_box;

const PEOPLE: usize = 20;

/// Where person `i` is at time `t`: spread over a 10 × 8 m area, each walking its own way.
fn person(i: usize, t: f64) -> Point2 {
    let start = Point2::new(1.5 + (i % 5) as f64 * 2.0, -4.0 + (i / 5) as f64 * 2.0);
    let heading = i as f64 * 2.4;
    start + Point2::from_angle(heading) * (0.2 * (t * 0.5).sin())
}

fn scan(stamp: Timestamp) -> LaserScan {
    let n = 1200;
    LaserScan {
        stamp,
        angle_min: -std::f64::consts::PI,
        angle_increment: std::f64::consts::TAU / n as f64,
        range_min: 0.15,
        range_max: 40.0,
        ranges: vec![12.0; n],
    }
}

fn bench(c: &mut Criterion) {
    let mut tracker = PeopleTracker::new(PeopleTrackerParams::default()).unwrap();
    let dt = 0.05;
    let mut k = 0u64;
    let step = |tracker: &mut PeopleTracker, k: u64| {
        let t = k as f64 * dt;
        let stamp = Timestamp::from_secs_f64(t);
        let detections: Vec<LidarDetection> = (0..PEOPLE)
            .map(|i| {
                let at = person(i, t);
                LidarDetection {
                    position_in_lidar: at,
                    kind: ObjectKind::LegPair,
                    partly_hidden: false,
                    legs_in_lidar: Some([
                        Point2::new(at.x, at.y - 0.12),
                        Point2::new(at.x, at.y + 0.12),
                    ]),
                }
            })
            .collect();
        if k.is_multiple_of(2) {
            let camera: Vec<CameraDetection> = (0..PEOPLE)
                .map(|i| CameraDetection {
                    position_in_lidar: person(i, t),
                    leader_probability: Some(if i == 3 { 0.9 } else { 0.2 }),
                    claims_leader: i == 3,
                })
                .collect();
            tracker.on_camera(stamp, Pose2::IDENTITY, &camera).unwrap();
        }
        let scan = scan(stamp);
        tracker
            .step(&PeopleInput {
                stamp,
                odom_from_lidar: Pose2::IDENTITY,
                detections: &detections,
                scan: &scan,
                merged_beams: &[],
                leader_asked_to_wait: false,
            })
            .unwrap()
    };
    // Settle: every person confirmed, the leader elected.
    for _ in 0..40 {
        step(&mut tracker, k);
        k += 1;
    }
    let settled = step(&mut tracker, k);
    assert_eq!(
        settled.tracks.iter().filter(|t| t.confirmed).count(),
        PEOPLE
    );
    c.bench_function("people_tracker_step_20_people", |b| {
        b.iter(|| {
            k += 1;
            black_box(step(&mut tracker, k))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
