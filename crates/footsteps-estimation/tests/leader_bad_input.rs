//! Bad input through the public API of the localisation and leader stages: every
//! case has a defined outcome, a typed error or a documented skip, and none panics.
//!
//! | input | outcome |
//! | --- | --- |
//! | empty scan | clustered to nothing; the leader track coasts; localiser keeps the odometry prediction (`TooFewPoints`) |
//! | all-NaN scan | the same |
//! | beam count changes between scans | each scan is used on its own; the leader is found in the new scan |
//! | scan / odometry / camera stamp going backwards | `TimeWentBackwards` naming the input; state unchanged |
//! | NaN odometry pose | `InvalidOdometry` (tracker), `NonFinitePose` (localiser) |
//! | NaN camera point | `NonFiniteCamera` (tracker) |
//! | depth image of the wrong size | `CameraError::DepthSizeMismatch` from the projector; no camera point reaches fusion |

#![allow(clippy::unwrap_used)]

use footsteps_core::{
    BoxPx, CameraIntrinsics, DepthImage, Isometry3, LaserScan, OccupancyGrid, Odometry, Point2,
    Pose2, Timestamp, Twist,
};
use footsteps_estimation::camera::{CameraError, CameraParams, CameraProjector};
use footsteps_estimation::fusion::FusionState;
use footsteps_estimation::leader::{LeaderError, LeaderTracker, LeaderTrackerParams};
use footsteps_estimation::localization::{
    LocalizationError, LocalizationStatus, LocalizerParams, MapLocalizer,
};

fn t(secs: f64) -> Timestamp {
    Timestamp::from_secs_f64(secs)
}

/// A 540-beam, 270° scan of nothing but two legs of a person at `at` (⟨L⟩).
fn scan(stamp: Timestamp, beams: usize, at: Option<Point2>) -> LaserScan {
    let fov = 1.5 * std::f64::consts::PI;
    let inc = fov / beams as f64;
    let ranges = (0..beams)
        .map(|i| {
            let dir = Point2::from_angle(-0.5 * fov + i as f64 * inc);
            let mut r = f64::INFINITY;
            for c in at
                .iter()
                .flat_map(|p| [*p + Point2::new(0.0, 0.12), *p - Point2::new(0.0, 0.12)])
            {
                let b = dir.dot(c);
                let disc = b * b - (c.norm_squared() - 0.0036);
                if disc >= 0.0 {
                    r = r.min(b - disc.sqrt());
                }
            }
            r as f32
        })
        .collect();
    LaserScan {
        stamp,
        angle_min: -0.5 * fov,
        angle_increment: inc,
        range_min: 0.1,
        range_max: 10.0,
        ranges,
    }
}

/// A tracker already following a leader standing 1.5 m ahead, at t = 1 s.
fn tracking() -> LeaderTracker {
    let mut tr = LeaderTracker::new(
        LeaderTrackerParams::default(),
        Pose2::IDENTITY,
        Pose2::IDENTITY,
    )
    .unwrap();
    let leader = Point2::new(1.5, 0.0);
    for k in 0..=10 {
        let stamp = t(0.1 * k as f64);
        tr.on_odometry(&Odometry::new(stamp, Pose2::IDENTITY, Twist::ZERO))
            .unwrap();
        tr.on_camera_point(stamp, leader).unwrap();
        tr.on_scan(&scan(stamp, 540, Some(leader))).unwrap();
    }
    assert!(tr.state().is_tracking());
    tr
}

#[test]
fn empty_and_all_nan_scans_make_the_tracker_coast() {
    let mut tr = tracking();
    // The last camera point (t = 1.0 s) ages out after 0.15 s.
    let mut empty = scan(t(1.2), 540, None);
    empty.ranges.clear();
    assert_eq!(
        tr.on_scan(&empty).unwrap().fusion.state,
        FusionState::Coasting
    );
    let mut nan = scan(t(1.3), 540, None);
    nan.ranges.fill(f32::NAN);
    let update = tr.on_scan(&nan).unwrap();
    assert_eq!(update.fusion.state, FusionState::Coasting);
    assert!(
        update.fusion.leader_in_lidar.is_some(),
        "the track is kept while coasting"
    );
    assert_eq!(
        tr.on_scan(&scan(t(1.4), 540, Some(Point2::new(1.5, 0.0))))
            .unwrap()
            .fusion
            .state,
        FusionState::LidarOnly
    );
}

#[test]
fn a_changing_beam_count_is_used_scan_by_scan() {
    let mut tr = tracking();
    for (k, beams) in [720, 360, 541].into_iter().enumerate() {
        let update = tr
            .on_scan(&scan(
                t(1.2 + 0.1 * k as f64),
                beams,
                Some(Point2::new(1.5, 0.0)),
            ))
            .unwrap();
        assert_eq!(update.fusion.state, FusionState::LidarOnly, "{beams} beams");
        assert!(
            update
                .fusion
                .measurement_in_lidar
                .unwrap()
                .distance(Point2::new(1.45, 0.0))
                < 0.05
        );
    }
}

#[test]
fn timestamps_going_backwards_are_refused_on_every_input() {
    let mut tr = tracking();
    let before = tr.fusion_stats().steps;
    let e = tr.on_scan(&scan(t(0.5), 540, None)).unwrap_err();
    assert!(
        matches!(e, LeaderError::TimeWentBackwards { input: "scan", .. }),
        "{e}"
    );
    let e = tr
        .on_odometry(&Odometry::new(t(0.5), Pose2::IDENTITY, Twist::ZERO))
        .unwrap_err();
    assert!(
        matches!(
            e,
            LeaderError::TimeWentBackwards {
                input: "odometry",
                ..
            }
        ),
        "{e}"
    );
    let e = tr
        .on_camera_point(t(0.5), Point2::new(1.5, 0.0))
        .unwrap_err();
    assert!(
        matches!(
            e,
            LeaderError::TimeWentBackwards {
                input: "camera",
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(
        tr.fusion_stats().steps,
        before,
        "a refused call must not step the tracker"
    );
}

#[test]
fn non_finite_odometry_and_camera_points_are_typed_errors() {
    let mut tr = tracking();
    let e = tr
        .on_odometry(&Odometry::new(
            t(2.0),
            Pose2::new(0.0, f64::NAN, 0.0),
            Twist::ZERO,
        ))
        .unwrap_err();
    assert!(matches!(e, LeaderError::InvalidOdometry(_)), "{e}");
    let e = tr
        .on_odometry(&Odometry::new(
            t(2.0),
            Pose2::IDENTITY,
            Twist::new(f64::INFINITY, 0.0),
        ))
        .unwrap_err();
    assert!(matches!(e, LeaderError::InvalidOdometry(_)), "{e}");
    let e = tr
        .on_camera_point(t(2.0), Point2::new(f64::NAN, 0.0))
        .unwrap_err();
    assert!(matches!(e, LeaderError::NonFiniteCamera { .. }), "{e}");
}

#[test]
fn the_localiser_keeps_its_prediction_on_empty_scans_and_refuses_old_ones() {
    let cells = (0..40 * 40)
        .map(|i| if i % 40 == 0 || i / 40 == 0 { 100 } else { 0 })
        .collect();
    let grid = OccupancyGrid::new(0.1, Pose2::IDENTITY, 40, 40, cells).unwrap();
    let start = Pose2::new(2.0, 2.0, 0.0);
    let mut loc =
        MapLocalizer::new(&grid, Pose2::IDENTITY, start, LocalizerParams::default()).unwrap();
    let mut empty = scan(t(1.0), 540, None);
    let update = loc.update(Pose2::IDENTITY, &empty).unwrap();
    assert_eq!(update.status, LocalizationStatus::TooFewPoints { count: 0 });
    empty.ranges.clear();
    empty.stamp = t(1.1);
    let update = loc.update(Pose2::new(0.5, 0.0, 0.0), &empty).unwrap();
    assert!(
        update
            .world_from_robot
            .position()
            .distance(Point2::new(2.5, 2.0))
            < 1e-12,
        "dead reckoning"
    );
    empty.stamp = t(0.2);
    assert!(matches!(
        loc.update(Pose2::IDENTITY, &empty),
        Err(LocalizationError::TimeWentBackwards { .. })
    ));
}

#[test]
fn a_depth_image_of_the_wrong_size_is_refused_before_fusion() {
    let k = CameraIntrinsics::from_hfov(640, 480, 69f64.to_radians());
    let projector = CameraProjector::new(
        k,
        Isometry3::forward_camera([0.05, 0.0, 0.7], 0.0),
        CameraParams::default(),
    )
    .unwrap();
    let bbox = BoxPx {
        x: 300.0,
        y: 100.0,
        w: 60.0,
        h: 250.0,
    };
    let small = DepthImage {
        width_px: 320,
        height_px: 240,
        depth_m: vec![2.0; 320 * 240],
    };
    assert!(matches!(
        projector.project_box(&bbox, &small),
        Err(CameraError::DepthSizeMismatch { .. })
    ));
    let truncated = DepthImage {
        width_px: 640,
        height_px: 480,
        depth_m: vec![2.0; 1000],
    };
    assert!(matches!(
        projector.project_box(&bbox, &truncated),
        Err(CameraError::DepthSizeMismatch { .. })
    ));
    let good = DepthImage {
        width_px: 640,
        height_px: 480,
        depth_m: vec![2.0; 640 * 480],
    };
    let p = projector
        .project_box(&bbox, &good)
        .unwrap()
        .position_in_lidar();
    assert!(p.is_finite() && p.x > 1.9, "{p:?}");
}
