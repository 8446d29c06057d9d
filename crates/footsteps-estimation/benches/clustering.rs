//! Clustering speed on 800-beam scans (goal: < 50 µs per scan).
#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use footsteps_core::{LaserScan, Point2, Timestamp};
use footsteps_estimation::cluster::{ClusterParams, LaserClusterer};
use std::hint::black_box;

/// A room (walls 4–6 m away) with four people (leg pairs), a pole and 5 % dropouts,
/// seen by an 800-beam 270° scanner.
fn scan() -> LaserScan {
    room_scan(800, -2.36, 4.72 / 799.0)
}

/// The same room seen by an RPLidar A3: 1200 beams of 0.3° over the full circle.
fn rplidar_scan() -> LaserScan {
    room_scan(1200, -std::f64::consts::PI, 0.3f64.to_radians())
}

fn room_scan(beams: usize, angle_min: f64, inc: f64) -> LaserScan {
    let legs: Vec<(Point2, f64)> = [(2.0, 0.5), (3.0, -1.0), (1.5, -0.3), (4.0, 2.0)]
        .iter()
        .flat_map(|&(x, y)| {
            [
                (Point2::new(x, y + 0.12), 0.06),
                (Point2::new(x, y - 0.12), 0.06),
            ]
        })
        .chain([(Point2::new(2.5, 2.0), 0.1)])
        .collect();
    let ranges = (0..beams)
        .map(|i| {
            let a = angle_min + i as f64 * inc;
            let d = Point2::from_angle(a);
            // Walls of a 10 m × 8 m room around the scanner.
            let mut r = f64::INFINITY;
            for (n, off) in [
                (Point2::new(1.0, 0.0), 6.0),
                (Point2::new(-1.0, 0.0), 4.0),
                (Point2::new(0.0, 1.0), 4.0),
                (Point2::new(0.0, -1.0), 4.0),
            ] {
                let den = d.dot(n);
                if den > 1e-9 {
                    r = r.min(off / den);
                }
            }
            for (c, rad) in &legs {
                let b = d.dot(*c);
                let disc = b * b - (c.norm_squared() - rad * rad);
                if disc >= 0.0 && b > disc.sqrt() {
                    r = r.min(b - disc.sqrt());
                }
            }
            if i % 20 == 7 { f32::NAN } else { r as f32 }
        })
        .collect();
    LaserScan {
        stamp: Timestamp::ZERO,
        angle_min,
        angle_increment: inc,
        range_min: 0.05,
        range_max: 11.0,
        ranges,
    }
}

fn bench_clustering(c: &mut Criterion) {
    let scan = scan();
    let mut clusterer = LaserClusterer::new(ClusterParams::default()).unwrap();
    let out = clusterer.cluster(&scan).unwrap();
    println!(
        "scan: {} beams, {} clusters, {} objects, {} leg pairs",
        scan.len(),
        out.clusters.len(),
        out.objects.len(),
        out.objects
            .iter()
            .filter(|o| o.second_cluster.is_some())
            .count()
    );
    c.bench_function("cluster_800_beams", |b| {
        b.iter(|| clusterer.cluster(black_box(&scan)).unwrap())
    });
    let full = rplidar_scan();
    let mut rplidar = LaserClusterer::new(ClusterParams::default()).unwrap();
    c.bench_function("cluster_1200_beams_360deg", |b| {
        b.iter(|| rplidar.cluster(black_box(&full)).unwrap())
    });
    let params = ClusterParams::default();
    c.bench_function("cluster_800_beams_cold", |b| {
        b.iter(|| footsteps_estimation::cluster::cluster_scan(black_box(&scan), &params).unwrap())
    });
}

criterion_group!(benches, bench_clustering);
criterion_main!(benches);
