//! One control step of the supervisor on a reconstructed clothoid path, with and without
//! a LIDAR scan to check for obstacles.

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use footsteps_control::{
    ControlInput, DriveMode, FrenetPath, FrenetState, Supervisor, SupervisorParams,
};
use footsteps_core::{Point2, Pose2, Timestamp};
use footsteps_path::{ClothoidPath, SplineEnds, SplineParams, fit_spline};
use std::hint::black_box;

/// A 30 m winding path: a G2 spline through 150 waypoints 0.2 m apart.
fn path() -> ClothoidPath {
    let points: Vec<Point2> = (0..150)
        .map(|i| {
            let x = 0.2 * i as f64;
            Point2::new(x, 0.8 * (0.35 * x).sin())
        })
        .collect();
    let ends = SplineEnds::Clamped {
        theta_start: None,
        theta_end: None,
    };
    fit_spline(&points, ends, &SplineParams::default())
        .unwrap()
        .path
}

/// A 1080-beam scan of a 2 m wide corridor along the path, in the robot frame.
fn corridor_scan(path: &ClothoidPath, world_from_robot: Pose2) -> Vec<Point2> {
    let robot_from_world = world_from_robot.inverse();
    (0..1080)
        .map(|i| {
            let s = 8.0 + 0.01 * i as f64;
            let side = if i % 2 == 0 { 1.0 } else { -1.0 };
            robot_from_world * (path.pose_at(s) * Point2::new(0.0, side))
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let path = path();
    let pose = FrenetPath::pose_at(&path, 10.0) * Pose2::new(0.0, 0.05, 0.02);
    let scan = corridor_scan(&path, pose);
    let params = SupervisorParams {
        scan_timeout_s: f64::INFINITY,
        ..SupervisorParams::default()
    };
    let mut group = c.benchmark_group("control");
    group.bench_function("frenet_state_with_hint", |b| {
        b.iter(|| black_box(FrenetState::of(&path, black_box(pose), Some(9.99))))
    });
    group.bench_function("path_crate_projection_with_hint", |b| {
        b.iter(|| black_box(path.project(black_box(pose), Some(9.99))))
    });
    let mut sup = Supervisor::new(params, DriveMode::Follow).unwrap();
    let mut stamp = Timestamp::ZERO;
    group.bench_function("step_without_scan", |b| {
        b.iter(|| {
            stamp = stamp.add_secs(0.02);
            let input = ControlInput::new(stamp, black_box(pose), Some(&path));
            black_box(sup.step(&input))
        })
    });
    let mut sup = Supervisor::new(params, DriveMode::Follow).unwrap();
    group.bench_function("step_with_1080_point_scan", |b| {
        b.iter(|| {
            stamp = stamp.add_secs(0.02);
            let input = ControlInput::new(stamp, black_box(pose), Some(&path)).with_scan(&scan);
            black_box(sup.step(&input))
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
