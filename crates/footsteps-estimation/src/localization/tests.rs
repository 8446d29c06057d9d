use super::*;
use footsteps_core::Point2;

/// Exact range along a ray to the first occupied cell (Amanatides–Woo grid traversal).
pub(crate) fn cast(
    grid: &OccupancyGrid,
    origin_in_world: Point2,
    angle: f64,
    max_range: f64,
) -> f64 {
    let o = grid.world_from_grid.inverse() * origin_in_world;
    let dir = Point2::from_angle(angle - grid.world_from_grid.theta);
    let res = grid.resolution_m;
    let (mut ix, mut iy) = ((o.x / res).floor() as i64, (o.y / res).floor() as i64);
    let step_x = if dir.x > 0.0 { 1 } else { -1 };
    let step_y = if dir.y > 0.0 { 1 } else { -1 };
    let next = |i: i64, step: i64| {
        if step > 0 {
            (i + 1) as f64 * res
        } else {
            i as f64 * res
        }
    };
    let mut t_x = if dir.x.abs() < 1e-12 {
        f64::INFINITY
    } else {
        (next(ix, step_x) - o.x) / dir.x
    };
    let mut t_y = if dir.y.abs() < 1e-12 {
        f64::INFINITY
    } else {
        (next(iy, step_y) - o.y) / dir.y
    };
    let (dt_x, dt_y) = (res / dir.x.abs(), res / dir.y.abs());
    loop {
        let t = if t_x < t_y {
            ix += step_x;
            t_x += dt_x;
            t_x - dt_x
        } else {
            iy += step_y;
            t_y += dt_y;
            t_y - dt_y
        };
        if t > max_range || ix < 0 || iy < 0 || ix >= grid.width as i64 || iy >= grid.height as i64
        {
            return f64::INFINITY;
        }
        if grid.is_occupied(ix as u32, iy as u32) {
            return t;
        }
    }
}

/// A 10 m × 4 m room with walls one cell thick, a pillar and an alcove, at 5 cm.
pub(crate) fn room() -> OccupancyGrid {
    let (w, h) = (200u32, 80u32);
    let mut cells = vec![0i8; (w * h) as usize];
    let mut set = |x0: u32, y0: u32, x1: u32, y1: u32| {
        for y in y0..y1 {
            for x in x0..x1 {
                cells[(y * w + x) as usize] = 100;
            }
        }
    };
    set(0, 0, w, 2);
    set(0, h - 2, w, h);
    set(0, 0, 2, h);
    set(w - 2, 0, w, h);
    set(60, 30, 66, 36);
    set(120, 60, 140, 78);
    OccupancyGrid::new(0.05, Pose2::new(-1.0, -2.0, 0.0), w, h, cells).unwrap()
}

pub(crate) fn scan_from(
    grid: &OccupancyGrid,
    world_from_lidar: Pose2,
    stamp: Timestamp,
) -> LaserScan {
    let n = 360;
    let inc = std::f64::consts::TAU / n as f64;
    let ranges = (0..n)
        .map(|i| {
            cast(
                grid,
                world_from_lidar.position(),
                world_from_lidar.theta - std::f64::consts::PI + i as f64 * inc,
                12.0,
            ) as f32
        })
        .collect();
    LaserScan {
        stamp,
        angle_min: -std::f64::consts::PI,
        angle_increment: inc,
        range_min: 0.05,
        range_max: 12.0,
        ranges,
    }
}

fn pose_error(a: Pose2, b: Pose2) -> (f64, f64) {
    (
        a.position().distance(b.position()),
        angle_diff(a.theta, b.theta).abs(),
    )
}

use footsteps_core::angle_diff;

#[test]
fn one_scan_pulls_an_offset_guess_onto_the_true_pose() {
    let grid = room();
    let robot_from_lidar = Pose2::new(0.2, 0.0, 0.0);
    let truth = Pose2::new(3.0, 0.3, 0.4);
    let scan = scan_from(&grid, truth * robot_from_lidar, Timestamp::ZERO);
    let guess = truth * Pose2::new(0.12, -0.08, 0.05);
    let mut loc =
        MapLocalizer::new(&grid, robot_from_lidar, guess, LocalizerParams::default()).unwrap();
    let update = loc.update(Pose2::IDENTITY, &scan).unwrap();
    assert_eq!(update.status, LocalizationStatus::Matched);
    let (d, a) = pose_error(update.world_from_robot, truth);
    assert!(
        d < 0.01 && a < 0.2f64.to_radians(),
        "error {d} m {a} rad after {} iterations",
        update.iterations
    );
    assert!(update.inlier_fraction > 0.9, "{update:?}");
}

#[test]
fn drifting_odometry_is_corrected_scan_by_scan() {
    let grid = room();
    let robot_from_lidar = Pose2::new(0.2, 0.0, 0.0);
    let mut truth = Pose2::new(0.0, -1.0, 0.0);
    let mut odom = Pose2::IDENTITY;
    let mut loc =
        MapLocalizer::new(&grid, robot_from_lidar, truth, LocalizerParams::default()).unwrap();
    let mut worst = (0.0f64, 0.0f64);
    for k in 0..120 {
        let step = Pose2::new(0.06, 0.0, if k < 60 { 0.01 } else { -0.012 });
        truth = truth * step;
        // Odometry over-reads distance by 5 % and turns 0.3° too far per step.
        odom = odom * Pose2::new(step.x * 1.05, 0.0, step.theta + 0.005);
        let stamp = Timestamp::from_secs_f64(0.1 * k as f64);
        let update = loc
            .update(odom, &scan_from(&grid, truth * robot_from_lidar, stamp))
            .unwrap();
        let (d, a) = pose_error(update.world_from_robot, truth);
        worst = (worst.0.max(d), worst.1.max(a));
    }
    let (drift, _) = pose_error(odom, truth);
    assert!(drift > 0.5, "the test's odometry must drift: {drift}");
    assert!(
        worst.0 < 0.03 && worst.1 < 1f64.to_radians(),
        "worst error {worst:?}"
    );
    assert_eq!(loc.stats().odometry_only, 0);
}

#[test]
fn empty_and_nan_scans_keep_the_odometry_prediction() {
    let grid = room();
    let mut loc = MapLocalizer::new(
        &grid,
        Pose2::IDENTITY,
        Pose2::new(1.0, 0.0, 0.0),
        LocalizerParams::default(),
    )
    .unwrap();
    loc.predict(Timestamp::ZERO, Pose2::IDENTITY).unwrap();
    let mut scan = scan_from(
        &grid,
        Pose2::new(1.0, 0.0, 0.0),
        Timestamp::from_secs_f64(0.1),
    );
    scan.ranges.iter_mut().for_each(|r| *r = f32::NAN);
    let update = loc.update(Pose2::new(0.1, 0.0, 0.0), &scan).unwrap();
    assert_eq!(update.status, LocalizationStatus::TooFewPoints { count: 0 });
    assert!(
        update
            .world_from_robot
            .position()
            .distance(Point2::new(1.1, 0.0))
            < 1e-12
    );
    scan.ranges.clear();
    scan.stamp = Timestamp::from_secs_f64(0.2);
    let update = loc.update(Pose2::new(0.2, 0.0, 0.0), &scan).unwrap();
    assert_eq!(update.status, LocalizationStatus::TooFewPoints { count: 0 });
    assert_eq!(loc.stats().odometry_only, 2);
}

#[test]
fn time_going_backwards_and_nan_odometry_are_errors_that_change_nothing() {
    let grid = room();
    let start = Pose2::new(1.0, 0.0, 0.0);
    let mut loc =
        MapLocalizer::new(&grid, Pose2::IDENTITY, start, LocalizerParams::default()).unwrap();
    let scan = scan_from(&grid, start, Timestamp::from_secs_f64(1.0));
    loc.update(Pose2::IDENTITY, &scan).unwrap();
    let before = loc.world_from_robot();
    let mut old = scan.clone();
    old.stamp = Timestamp::from_secs_f64(0.5);
    assert!(matches!(
        loc.update(Pose2::IDENTITY, &old),
        Err(LocalizationError::TimeWentBackwards { .. })
    ));
    let err = loc
        .update(Pose2::new(f64::NAN, 0.0, 0.0), &scan)
        .unwrap_err();
    assert!(
        matches!(
            err,
            LocalizationError::NonFinitePose {
                what: "odometry",
                ..
            }
        ),
        "{err}"
    );
    let mut broken = scan.clone();
    broken.angle_increment = f64::NAN;
    assert!(matches!(
        loc.update(Pose2::IDENTITY, &broken),
        Err(LocalizationError::InvalidScan(_))
    ));
    assert_eq!(loc.world_from_robot(), before);
}

#[test]
fn beam_count_may_change_between_scans() {
    let grid = room();
    let truth = Pose2::new(2.0, 0.5, -0.3);
    let mut loc = MapLocalizer::new(
        &grid,
        Pose2::IDENTITY,
        truth * Pose2::new(0.05, 0.03, 0.02),
        LocalizerParams::default(),
    )
    .unwrap();
    let mut scan = scan_from(&grid, truth, Timestamp::ZERO);
    loc.update(Pose2::IDENTITY, &scan).unwrap();
    // Keep every other beam: a different sensor mode.
    scan.ranges = scan.ranges.iter().step_by(2).copied().collect();
    scan.angle_increment *= 2.0;
    scan.stamp = Timestamp::from_secs_f64(0.1);
    let update = loc.update(Pose2::IDENTITY, &scan).unwrap();
    assert_eq!(update.status, LocalizationStatus::Matched);
    assert!(pose_error(update.world_from_robot, truth).0 < 0.01);
}

#[test]
fn a_scan_of_somewhere_else_is_rejected_not_believed() {
    let grid = room();
    let truth = Pose2::new(2.0, 0.0, 0.0);
    let mut loc =
        MapLocalizer::new(&grid, Pose2::IDENTITY, truth, LocalizerParams::default()).unwrap();
    // A scan of an open field: two distant returns cannot support a match.
    let mut scan = scan_from(&grid, truth, Timestamp::ZERO);
    let n = scan.ranges.len();
    scan.ranges = (0..n)
        .map(|i| if i % 7 == 0 { 0.7 } else { f32::INFINITY })
        .collect();
    let update = loc.update(Pose2::IDENTITY, &scan).unwrap();
    assert!(
        matches!(update.status, LocalizationStatus::PoorMatch { .. }),
        "{update:?}"
    );
    assert_eq!(update.world_from_robot, truth);
}

#[test]
fn bad_parameters_name_the_field() {
    let grid = room();
    let params = LocalizerParams {
        hit_sigma_m: -1.0,
        ..LocalizerParams::default()
    };
    let err = MapLocalizer::new(&grid, Pose2::IDENTITY, Pose2::IDENTITY, params).unwrap_err();
    assert_eq!(
        err,
        LocalizationError::InvalidParameter {
            name: "hit_sigma_m",
            value: -1.0
        }
    );
    let params = LocalizerParams {
        outlier_distance_m: 0.6,
        ..LocalizerParams::default()
    };
    assert!(MapLocalizer::new(&grid, Pose2::IDENTITY, Pose2::IDENTITY, params).is_err());
}
