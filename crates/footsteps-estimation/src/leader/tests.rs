use super::*;
use footsteps_core::Twist;

fn t(secs: f64) -> Timestamp {
    Timestamp::from_secs_f64(secs)
}

/// A 720-beam full-circle scan of a round room of radius 8 m with circular legs in it
/// (centres in ⟨L⟩, radius 6 cm), cast analytically.
fn scan_with_legs(stamp: Timestamp, legs_in_lidar: &[Point2]) -> LaserScan {
    let n = 720;
    let inc = std::f64::consts::TAU / n as f64;
    let ranges = (0..n)
        .map(|i| {
            let dir = Point2::from_angle(-std::f64::consts::PI + i as f64 * inc);
            let mut r = 8.0f64;
            for &c in legs_in_lidar {
                // Ray–circle intersection: |s·dir − c|² = ρ².
                let b = dir.dot(c);
                let disc = b * b - (c.norm_squared() - 0.06 * 0.06);
                if disc >= 0.0 && b - disc.sqrt() > 0.0 {
                    r = r.min(b - disc.sqrt());
                }
            }
            r as f32
        })
        .collect();
    LaserScan {
        stamp,
        angle_min: -std::f64::consts::PI,
        angle_increment: inc,
        range_min: 0.1,
        range_max: 12.0,
        ranges,
    }
}

fn person(at: Point2) -> [Point2; 2] {
    [at + Point2::new(0.0, 0.12), at - Point2::new(0.0, 0.12)]
}

fn tracker(start: Pose2) -> LeaderTracker {
    LeaderTracker::new(
        LeaderTrackerParams::default(),
        Pose2::new(0.2, 0.0, 0.0),
        start,
    )
    .unwrap()
}

/// Feeds `secs` of a standing leader at `leader_in_lidar` with camera points.
fn bootstrap(tr: &mut LeaderTracker, leader_in_lidar: Point2, secs: f64) -> LeaderUpdate {
    let mut last = None;
    let mut k = 0;
    while (k as f64) * 0.1 < secs {
        let stamp = t(k as f64 * 0.1);
        tr.on_odometry(&Odometry::new(stamp, Pose2::IDENTITY, Twist::ZERO))
            .unwrap();
        tr.on_camera_point(stamp, leader_in_lidar + Point2::new(0.15, 0.0))
            .unwrap();
        last = Some(
            tr.on_scan(&scan_with_legs(stamp, &person(leader_in_lidar)))
                .unwrap(),
        );
        k += 1;
    }
    last.unwrap()
}

#[test]
fn a_standing_leader_is_elected_and_placed_in_the_world() {
    let start = Pose2::new(10.0, -2.0, std::f64::consts::FRAC_PI_2);
    let mut tr = tracker(start);
    let leader_in_lidar = Point2::new(1.8, 0.0);
    let update = bootstrap(&mut tr, leader_in_lidar, 1.5);
    assert_eq!(update.fusion.state, FusionState::Fused);
    // The robot faces +y in the world, the LIDAR is 0.2 m ahead of its centre.
    let expected = Point2::new(10.0, -2.0 + 0.2 + 1.8);
    // Leg centroids are means of returns on the legs' near surfaces, so the person sits
    // up to a leg radius (6 cm) behind the measurement; sideways there is no bias.
    let measured = update.measurement_in_world.unwrap();
    assert!(
        (measured.x - expected.x).abs() < 0.01 && (measured.y - expected.y).abs() < 0.07,
        "{measured:?}"
    );
    let filtered = update.leader_in_world().unwrap();
    assert!(filtered.distance(measured) < 0.03, "{filtered:?}");
    let prior = tr.prior_in_lidar(t(1.6)).unwrap();
    assert!(prior.distance(leader_in_lidar) < 0.08, "{prior:?}");
    assert!(!update.fault);
}

#[test]
fn the_robot_motion_from_odometry_keeps_the_world_estimate_fixed() {
    let mut tr = tracker(Pose2::IDENTITY);
    let leader_in_world = Point2::new(2.2, 0.0);
    bootstrap(&mut tr, Point2::new(2.0, 0.0), 1.0);
    // The robot drives 1 m towards the standing leader, turning a little; no camera.
    let mut robot = Pose2::IDENTITY;
    let mut stamp = 1.0;
    for _ in 0..20 {
        robot = unicycle_step(robot, Twist::new(0.5, 0.1), 0.1);
        stamp += 0.1;
        tr.on_odometry(&Odometry::new(t(stamp), robot, Twist::new(0.5, 0.1)))
            .unwrap();
        let leader_in_lidar = (robot * Pose2::new(0.2, 0.0, 0.0)).inverse() * leader_in_world;
        let update = tr
            .on_scan(&scan_with_legs(t(stamp), &person(leader_in_lidar)))
            .unwrap();
        assert_eq!(update.fusion.state, FusionState::LidarOnly);
        let w = update.leader_in_world().unwrap();
        assert!(w.distance(leader_in_world) < 0.05, "at {stamp}: {w:?}");
    }
}

#[test]
fn empty_nan_and_resized_scans_are_handled_without_error() {
    let mut tr = tracker(Pose2::IDENTITY);
    bootstrap(&mut tr, Point2::new(1.5, 0.0), 1.0);
    let mut empty = scan_with_legs(t(1.1), &[]);
    empty.ranges.clear();
    let update = tr.on_scan(&empty).unwrap();
    assert_eq!(update.fusion.state, FusionState::Coasting);
    assert!(update.candidates_in_lidar.is_empty());
    let mut nan = scan_with_legs(t(1.2), &[]);
    nan.ranges.iter_mut().for_each(|r| *r = f32::NAN);
    assert_eq!(
        tr.on_scan(&nan).unwrap().fusion.state,
        FusionState::Coasting
    );
    // Half the beams: the leader is found again in the coarser scan.
    let mut coarse = scan_with_legs(t(1.3), &person(Point2::new(1.5, 0.0)));
    coarse.ranges = coarse.ranges.iter().step_by(2).copied().collect();
    coarse.angle_increment *= 2.0;
    let update = tr.on_scan(&coarse).unwrap();
    assert_eq!(update.fusion.state, FusionState::LidarOnly, "{update:?}");
}

#[test]
fn messages_going_back_in_time_are_refused_and_change_nothing() {
    let mut tr = tracker(Pose2::IDENTITY);
    bootstrap(&mut tr, Point2::new(1.5, 0.0), 1.0);
    let state = tr.state();
    let err = tr
        .on_scan(&scan_with_legs(t(0.5), &person(Point2::new(1.5, 0.0))))
        .unwrap_err();
    assert!(
        matches!(err, LeaderError::TimeWentBackwards { input: "scan", .. }),
        "{err}"
    );
    let err = tr
        .on_odometry(&Odometry::new(t(0.2), Pose2::IDENTITY, Twist::ZERO))
        .unwrap_err();
    assert!(
        matches!(
            err,
            LeaderError::TimeWentBackwards {
                input: "odometry",
                ..
            }
        ),
        "{err}"
    );
    let err = tr
        .on_camera_point(t(0.3), Point2::new(1.0, 0.0))
        .unwrap_err();
    assert!(
        matches!(
            err,
            LeaderError::TimeWentBackwards {
                input: "camera",
                ..
            }
        ),
        "{err}"
    );
    let err = tr
        .on_odometry(&Odometry::new(
            t(2.0),
            Pose2::new(f64::NAN, 0.0, 0.0),
            Twist::ZERO,
        ))
        .unwrap_err();
    assert!(matches!(err, LeaderError::InvalidOdometry(_)), "{err}");
    assert!(matches!(
        tr.on_camera_point(t(2.0), Point2::new(f64::NAN, 1.0)),
        Err(LeaderError::NonFiniteCamera { .. })
    ));
    let mut broken = scan_with_legs(t(2.0), &[]);
    broken.range_max = f64::NAN;
    assert!(matches!(tr.on_scan(&broken), Err(LeaderError::Cluster(_))));
    assert_eq!(tr.state(), state);
}

#[test]
fn a_stale_camera_point_does_not_elect_the_leader() {
    let mut tr = tracker(Pose2::IDENTITY);
    tr.on_camera_point(t(0.0), Point2::new(1.5, 0.0)).unwrap();
    let update = tr
        .on_scan(&scan_with_legs(t(1.0), &person(Point2::new(1.5, 0.0))))
        .unwrap();
    assert_eq!(update.fusion.state, FusionState::Confirming);
}

/// Runs 20 s of empty scans after a bootstrap and returns the last update.
fn long_loss(method: crate::filter::FilterMethod) -> (LeaderTracker, LeaderUpdate) {
    let mut params = LeaderTrackerParams::default();
    params.filter.method = method;
    let mut tr = LeaderTracker::new(params, Pose2::new(0.2, 0.0, 0.0), Pose2::IDENTITY).unwrap();
    bootstrap(&mut tr, Point2::new(1.5, 0.0), 1.0);
    let mut last = None;
    for k in 0..200 {
        let stamp = t(1.0 + 0.1 * k as f64);
        last = Some(tr.on_scan(&scan_with_legs(stamp, &[])).unwrap());
    }
    (tr, last.unwrap())
}

#[test]
fn a_long_loss_raises_the_world_filters_fault() {
    let (tr, last) = long_loss(crate::filter::FilterMethod::ConstantVelocity);
    assert_eq!(last.fusion.state, FusionState::Lost);
    assert!(last.fault, "{:?}", last.estimate);
    assert!(tr.prior_in_lidar(t(30.0)).is_none());
}

/// The default GPB1 filter must grow its uncertainty during a long loss too (an earlier
/// version grew it to only 0.34 m in 20 s and never faulted).
#[test]
fn a_long_loss_raises_the_fault_with_the_default_gpb1_filter() {
    let (_, last) = long_loss(crate::filter::FilterMethod::Gpb1);
    assert!(last.fault, "{:?}", last.estimate);
}

#[test]
fn scans_before_the_first_odometry_do_not_anchor_the_localiser_at_the_identity() {
    use crate::localization::{LocalizerParams, MapLocalizer};
    use footsteps_core::OccupancyGrid;
    // A 6 m × 6 m walled room at 5 cm, the robot in its middle.
    let (w, h) = (120u32, 120u32);
    let cells = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            if x < 2 || y < 2 || x >= w - 2 || y >= h - 2 {
                100
            } else {
                0
            }
        })
        .collect();
    let grid = OccupancyGrid::new(0.05, Pose2::new(-3.0, -3.0, 0.0), w, h, cells).unwrap();
    let start = Pose2::IDENTITY;
    let loc = MapLocalizer::new(&grid, Pose2::IDENTITY, start, LocalizerParams::default()).unwrap();
    let mut tr =
        LeaderTracker::with_localizer(LeaderTrackerParams::default(), Pose2::IDENTITY, loc)
            .unwrap();
    let room_scan = |stamp| {
        let n = 720;
        let inc = std::f64::consts::TAU / n as f64;
        let ranges = (0..n)
            .map(|i| {
                let d = Point2::from_angle(-std::f64::consts::PI + i as f64 * inc);
                // Inner wall surfaces at ±2.9 m.
                let tx = if d.x.abs() > 1e-9 {
                    2.9 / d.x.abs()
                } else {
                    f64::INFINITY
                };
                let ty = if d.y.abs() > 1e-9 {
                    2.9 / d.y.abs()
                } else {
                    f64::INFINITY
                };
                tx.min(ty) as f32
            })
            .collect();
        LaserScan {
            stamp,
            angle_min: -std::f64::consts::PI,
            angle_increment: inc,
            range_min: 0.1,
            range_max: 12.0,
            ranges,
        }
    };
    tr.on_scan(&room_scan(t(0.0))).unwrap();
    // Odometry starts far from the identity (as a real odometry frame does).
    tr.on_odometry(&Odometry::new(
        t(0.05),
        Pose2::new(37.7, 0.1, 2.0),
        Twist::ZERO,
    ))
    .unwrap();
    let update = tr.on_scan(&room_scan(t(0.1))).unwrap();
    assert!(
        update.world_from_robot.position().norm() < 0.02,
        "{:?}",
        update.world_from_robot
    );
    assert_eq!(
        update.localization.unwrap().status,
        crate::localization::LocalizationStatus::Matched
    );
}

/// A pillar of the map is clustered like a person (a 0.2 m object), but its returns lie
/// on the map's walls: with a map localiser it is not offered as a person candidate,
/// while a real person standing 0.5 m from it still is.
#[test]
fn mapped_structure_is_not_a_person_candidate() {
    use crate::localization::{LocalizerParams, MapLocalizer};
    use footsteps_core::OccupancyGrid;
    // A 6 m × 6 m walled room at 5 cm with a 0.2 m square pillar at (1.5..1.7, 0.9..1.1).
    let (w, h) = (120u32, 120u32);
    let cells = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let wall = x < 2 || y < 2 || x >= w - 2 || y >= h - 2;
            let pillar = (90..94).contains(&x) && (78..82).contains(&y);
            if wall || pillar { 100 } else { 0 }
        })
        .collect();
    let grid = OccupancyGrid::new(0.05, Pose2::new(-3.0, -3.0, 0.0), w, h, cells).unwrap();
    let pillar = (Point2::new(1.5, 0.9), Point2::new(1.7, 1.1));
    let legs = person(Point2::new(1.6, 0.35));
    let scan = |stamp| {
        let n = 720;
        let inc = std::f64::consts::TAU / n as f64;
        let ranges = (0..n)
            .map(|i| {
                let d = Point2::from_angle(-std::f64::consts::PI + i as f64 * inc);
                let axis = |v: f64| {
                    if v.abs() > 1e-9 {
                        2.9 / v.abs()
                    } else {
                        f64::INFINITY
                    }
                };
                let mut r = axis(d.x).min(axis(d.y));
                // Ray–box intersection (slabs).
                let slab = |o: f64, lo: f64, hi: f64| {
                    if o.abs() < 1e-12 {
                        (f64::NEG_INFINITY, f64::INFINITY)
                    } else {
                        let (a, b) = (lo / o, hi / o);
                        (a.min(b), a.max(b))
                    }
                };
                let (x0, x1) = slab(d.x, pillar.0.x, pillar.1.x);
                let (y0, y1) = slab(d.y, pillar.0.y, pillar.1.y);
                let (near, far) = (x0.max(y0), x1.min(y1));
                if near <= far && near > 0.0 {
                    r = r.min(near);
                }
                for &c in &legs {
                    let b = d.dot(c);
                    let disc = b * b - (c.norm_squared() - 0.06 * 0.06);
                    if disc >= 0.0 && b - disc.sqrt() > 0.0 {
                        r = r.min(b - disc.sqrt());
                    }
                }
                r as f32
            })
            .collect();
        LaserScan {
            stamp,
            angle_min: -std::f64::consts::PI,
            angle_increment: inc,
            range_min: 0.1,
            range_max: 12.0,
            ranges,
        }
    };
    let candidates = |structure_m: f64| {
        let params = LeaderTrackerParams {
            map_structure_distance_m: structure_m,
            ..LeaderTrackerParams::default()
        };
        let loc = MapLocalizer::new(
            &grid,
            Pose2::IDENTITY,
            Pose2::IDENTITY,
            LocalizerParams::default(),
        )
        .unwrap();
        let mut tr = LeaderTracker::with_localizer(params, Pose2::IDENTITY, loc).unwrap();
        tr.on_odometry(&Odometry::new(t(0.0), Pose2::IDENTITY, Twist::ZERO))
            .unwrap();
        tr.on_scan(&scan(t(0.05))).unwrap().candidates_in_lidar
    };
    let near = |list: &[Point2], p: Point2| list.iter().any(|c| c.distance(p) < 0.2);
    let pillar_centre = Point2::new(1.6, 1.0);
    let person_centre = Point2::new(1.6, 0.35);
    let unfiltered = candidates(0.0);
    assert!(near(&unfiltered, pillar_centre), "{unfiltered:?}");
    assert!(near(&unfiltered, person_centre), "{unfiltered:?}");
    let filtered = candidates(LeaderTrackerParams::default().map_structure_distance_m);
    assert!(!near(&filtered, pillar_centre), "{filtered:?}");
    assert!(near(&filtered, person_centre), "{filtered:?}");
}

#[test]
fn a_negative_map_structure_distance_is_refused() {
    let params = LeaderTrackerParams {
        map_structure_distance_m: -0.1,
        ..LeaderTrackerParams::default()
    };
    let err = LeaderTracker::new(params, Pose2::IDENTITY, Pose2::IDENTITY).unwrap_err();
    assert!(
        err.to_string().contains("map_structure_distance_m"),
        "{err}"
    );
}

#[test]
fn everyone_around_is_tracked_with_their_velocity_and_the_leader_is_marked() {
    let mut tr = tracker(Pose2::IDENTITY);
    let leader_in_lidar = Point2::new(2.0, 0.0);
    bootstrap(&mut tr, leader_in_lidar, 1.5);
    // Someone walks across at 1 m/s, 3 m ahead, while the leader stands.
    let mut last = None;
    for k in 0..30 {
        let secs = 1.5 + f64::from(k) * 0.1;
        let stamp = t(secs);
        tr.on_odometry(&Odometry::new(stamp, Pose2::IDENTITY, Twist::ZERO))
            .unwrap();
        let walker = Point2::new(3.5, -1.5 + 0.1 * f64::from(k));
        let legs: Vec<Point2> = person(leader_in_lidar)
            .into_iter()
            .chain(person(walker))
            .collect();
        last = Some((tr.on_scan(&scan_with_legs(stamp, &legs)).unwrap(), walker));
    }
    let (update, walker_in_lidar) = last.unwrap();
    let lidar_in_world = Point2::new(0.2, 0.0);
    let leaders: Vec<_> = update.people.iter().filter(|p| p.is_leader).collect();
    assert_eq!(leaders.len(), 1, "{:#?}", update.people);
    let leader = leaders[0];
    assert!(leader.position.distance(leader_in_lidar + lidar_in_world) < 0.1);
    assert!(leader.velocity.norm() < 0.2, "{leader:?}");
    // The nearest track to the walker (the round room's wall, cut into strips by the
    // legs' shadows, may hold tracks of its own).
    let walker_in_world = walker_in_lidar + lidar_in_world;
    let walker = update
        .people
        .iter()
        .filter(|p| !p.is_leader)
        .min_by(|a, b| {
            a.position
                .distance(walker_in_world)
                .total_cmp(&b.position.distance(walker_in_world))
        })
        .expect("the walker is tracked");
    assert!(
        walker.position.distance(walker_in_world) < 0.15,
        "{walker:?}"
    );
    assert!(
        walker.velocity.distance(Point2::new(0.0, 1.0)) < 0.25,
        "{walker:?}"
    );
    assert!(walker.confirmed && walker.is_well_formed());
}

#[test]
fn a_leader_waiting_out_of_sight_is_no_fault_while_their_track_knows_where_they_stand() {
    // Asked to wait (the alarm sounds), the leader stands behind a pillar for 12 s. The
    // tracker's waiting model keeps them where they stopped; the world filter's constant
    // velocity, which does not know they stand, would fault after a few seconds.
    let mut tr = tracker(Pose2::IDENTITY);
    let leader = Point2::new(2.5, 0.0);
    bootstrap(&mut tr, leader, 3.0);
    tr.set_leader_asked_to_wait(true);
    let mut pillar: Vec<Point2> = (0..9)
        .map(|i| Point2::new(1.2, -0.24 + 0.06 * f64::from(i)))
        .collect();
    pillar.extend(person(leader));
    let mut world_sigma_max_m: f64 = 0.0;
    for k in 0..120 {
        let stamp = t(3.0 + 0.1 * f64::from(k));
        tr.on_odometry(&Odometry::new(stamp, Pose2::IDENTITY, Twist::ZERO))
            .unwrap();
        let update = tr.on_scan(&scan_with_legs(stamp, &pillar)).unwrap();
        if k < 5 {
            // The bootstrap's last camera point still counts.
            continue;
        }
        assert_eq!(update.fusion.state, FusionState::Coasting, "at {stamp}");
        assert!(!update.fault, "at {stamp}");
        let estimate = update.estimate.unwrap();
        let covariance = estimate.covariance.fixed_view::<2, 2>(0, 0).into_owned();
        world_sigma_max_m = world_sigma_max_m.max(crate::filter::max_position_sigma(&covariance));
        let at = update.people.iter().find(|p| p.is_leader).unwrap();
        assert!(
            at.position.distance(leader + Point2::new(0.2, 0.0)) < 0.2,
            "{at:?}"
        );
    }
    // The world filter alone was past its bound.
    assert!(world_sigma_max_m > 0.5, "{world_sigma_max_m}");
}
