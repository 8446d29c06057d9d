#![allow(clippy::unwrap_used)]

use super::*;
use proptest::prelude::*;
use std::f64::consts::PI;

/// A circle (a leg, a pole) or a wall segment the synthetic scanner can see.
enum Shape {
    Circle { centre: Point2, radius: f64 },
    Wall { a: Point2, b: Point2 },
}

fn ray_hit(shape: &Shape, dir: Point2) -> Option<f64> {
    match shape {
        Shape::Circle { centre, radius } => {
            let b = dir.dot(*centre);
            let c = centre.norm_squared() - radius * radius;
            let disc = b * b - c;
            (disc >= 0.0 && b - disc.sqrt() > 0.0).then(|| b - disc.sqrt())
        }
        Shape::Wall { a, b } => {
            let e = *b - *a;
            let den = dir.cross(e);
            if den.abs() < 1e-12 {
                return None;
            }
            let t = a.cross(e) / den;
            let u = a.cross(dir) / den;
            (t > 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
        }
    }
}

fn cast(
    angle_min: f64,
    increment: f64,
    beams: usize,
    range_max: f64,
    shapes: &[Shape],
) -> LaserScan {
    let ranges = (0..beams)
        .map(|i| {
            let dir = Point2::from_angle(angle_min + i as f64 * increment);
            let hit = shapes
                .iter()
                .filter_map(|s| ray_hit(s, dir))
                .fold(f64::INFINITY, f64::min);
            if hit <= range_max {
                hit as f32
            } else {
                f32::INFINITY
            }
        })
        .collect();
    LaserScan {
        stamp: Timestamp::from_nanos(7),
        angle_min,
        angle_increment: increment,
        range_min: 0.05,
        range_max,
        ranges,
    }
}

/// The real bag's scanner: 768 beams over ±2.36 rad, 11 m.
fn bag_scan(shapes: &[Shape]) -> LaserScan {
    cast(-2.36, 4.72 / 767.0, 768, 11.0, shapes)
}

/// An RPLidar A3: 1200 beams of 0.3° over the full circle.
fn rplidar_scan(shapes: &[Shape]) -> LaserScan {
    let inc = 0.3f64.to_radians();
    cast(-PI, inc, 1200, 25.0, shapes)
}

fn legs_at(centre: Point2, spacing: f64) -> [Shape; 2] {
    let side = Point2::new(-centre.y, centre.x) * (0.5 * spacing / centre.norm());
    [
        Shape::Circle {
            centre: centre + side,
            radius: 0.06,
        },
        Shape::Circle {
            centre: centre - side,
            radius: 0.06,
        },
    ]
}

fn run(scan: &LaserScan) -> ClusterOutput {
    cluster_scan(scan, &ClusterParams::default()).unwrap()
}

#[test]
fn two_legs_become_two_clusters_and_one_person() {
    for scan in [
        bag_scan(&legs_at(Point2::new(2.5, 0.4), 0.25)),
        rplidar_scan(&legs_at(Point2::new(2.5, 0.4), 0.25)),
    ] {
        let out = run(&scan);
        assert_eq!(out.clusters.len(), 2, "{:?}", out.clusters);
        assert_eq!(out.objects.len(), 1);
        let person = out.objects[0];
        assert_eq!(person.kind, ObjectKind::LegPair);
        assert_eq!(person.second_cluster, Some(1));
        // The visible arcs lie on the near side of the legs: the centroid is ~4 cm short.
        assert!(
            person.centroid_in_lidar.distance(Point2::new(2.5, 0.4)) < 0.08,
            "{person:?}"
        );
        for c in &out.clusters {
            assert!(c.width_m > 0.05 && c.width_m < 0.13, "{c:?}");
            assert!(c.point_count >= 3);
        }
    }
}

#[test]
fn a_wall_behind_a_person_stays_separate_and_is_not_a_person() {
    let [l, r] = legs_at(Point2::new(2.0, 0.0), 0.22);
    let wall = Shape::Wall {
        a: Point2::new(4.0, -3.0),
        b: Point2::new(4.0, 3.0),
    };
    let out = run(&bag_scan(&[l, r, wall]));
    // A sliver of wall is visible between the legs; the leg merger looks past it.
    let persons: Vec<_> = out
        .objects
        .iter()
        .filter(|o| o.kind == ObjectKind::LegPair)
        .collect();
    assert_eq!(persons.len(), 1, "{:?}", out.objects);
    assert_eq!(
        persons[0].second_cluster,
        Some(persons[0].first_cluster + 2)
    );
    assert!(persons[0].centroid_in_lidar.distance(Point2::new(2.0, 0.0)) < 0.08);
    // The wall is cut into two pieces by the legs' shadow; both are far too wide for people.
    let walls: Vec<_> = out
        .objects
        .iter()
        .filter(|o| !o.is_person_candidate)
        .collect();
    assert_eq!(walls.len(), 2, "{:?}", out.objects);
    assert!(walls.iter().all(|o| o.width_m > 1.0));
}

#[test]
fn legs_far_apart_are_two_objects() {
    let mut shapes: Vec<Shape> = legs_at(Point2::new(3.0, 1.0), 0.2).into_iter().collect();
    shapes.extend(legs_at(Point2::new(3.0, -1.0), 0.2));
    let out = run(&bag_scan(&shapes));
    assert_eq!(out.clusters.len(), 4);
    let pairs: Vec<_> = out
        .objects
        .iter()
        .filter(|o| o.kind == ObjectKind::LegPair)
        .collect();
    assert_eq!(pairs.len(), 2, "{:?}", out.objects);
    assert!(
        pairs
            .iter()
            .any(|p| p.centroid_in_lidar.distance(Point2::new(3.0, 1.0)) < 0.08)
    );
    assert!(
        pairs
            .iter()
            .any(|p| p.centroid_in_lidar.distance(Point2::new(3.0, -1.0)) < 0.08)
    );
}

/// Scenario a_occlusion at 6.7 s (seed 2), in ⟨L⟩: the leader mid-stride (legs 0.40 m
/// apart) with a companion beside them whose near leg is 0.37 m from the leader's rear
/// leg. The rear leg prefers the companion's leg, which prefers its own partner; the
/// leader's legs must still pair up, or the leader shows as two single legs and the
/// track steps from leg to leg towards the companion.
#[test]
fn a_leader_mid_stride_beside_a_companion_is_one_pair() {
    let circle = |x: f64, y: f64| Shape::Circle {
        centre: Point2::new(x, y),
        radius: 0.06,
    };
    let (leader, companion) = (Point2::new(2.06, -0.025), Point2::new(1.71, 0.475));
    let shapes = [
        circle(1.89, 0.08),
        circle(2.23, -0.13),
        circle(1.75, 0.57),
        circle(1.67, 0.38),
    ];
    let out = run(&rplidar_scan(&shapes));
    assert_eq!(out.clusters.len(), 4, "{:?}", out.clusters);
    let pairs: Vec<_> = out
        .objects
        .iter()
        .filter(|o| o.kind == ObjectKind::LegPair)
        .collect();
    assert_eq!(pairs.len(), 2, "{:?}", out.objects);
    for person in [leader, companion] {
        assert!(
            pairs
                .iter()
                .any(|p| p.centroid_in_lidar.distance(person) < 0.08),
            "no pair at {person:?}: {pairs:?}"
        );
    }
}

#[test]
fn a_few_dropped_beams_do_not_split_a_cluster_but_many_do() {
    let wall = Shape::Wall {
        a: Point2::new(2.0, -1.0),
        b: Point2::new(2.0, 1.0),
    };
    let mut scan = bag_scan(&[wall]);
    assert_eq!(run(&scan).clusters.len(), 1);
    let mid = scan.len() / 2;
    for r in &mut scan.ranges[mid..mid + 3] {
        *r = f32::NAN;
    }
    let out = run(&scan);
    assert_eq!(out.clusters.len(), 1);
    assert_eq!(out.warnings.nan_returns, 3);
    for r in &mut scan.ranges[mid..mid + 6] {
        *r = f32::NAN;
    }
    assert_eq!(run(&scan).clusters.len(), 2);
}

#[test]
fn poor_segments_are_dropped_and_counted() {
    let mut scan = cast(0.0, 0.01, 50, 10.0, &[]);
    scan.ranges[10] = 1.0;
    scan.ranges[11] = 1.0;
    for r in &mut scan.ranges[30..34] {
        *r = 2.0;
    }
    let out = run(&scan);
    assert_eq!(out.clusters.len(), 1);
    assert_eq!(out.clusters[0].point_count, 4);
    assert_eq!(
        (out.clusters[0].first_beam, out.clusters[0].last_beam),
        (30, 33)
    );
    assert_eq!(out.warnings.poor_segments, 1);
    assert_eq!(out.warnings.infinite_returns, 44);
}

#[test]
fn out_of_range_and_non_finite_returns_are_counted_not_clustered() {
    let mut scan = cast(0.0, 0.01, 20, 10.0, &[]);
    scan.ranges = vec![1.0; 20];
    scan.ranges[0] = 0.01; // Below range_min.
    scan.ranges[1] = 12.0; // Beyond range_max.
    scan.ranges[2] = f32::NEG_INFINITY;
    scan.ranges[3] = f32::NAN;
    let out = run(&scan);
    let w = out.warnings;
    assert_eq!(
        (w.out_of_range_returns, w.infinite_returns, w.nan_returns),
        (2, 1, 1)
    );
    assert_eq!(w.dropped_returns(), 4);
    assert_eq!(out.clusters.len(), 1);
    assert_eq!(out.clusters[0].point_count, 16);
    // The parameters may tighten the scan's own limits.
    let params = ClusterParams {
        max_range_m: 0.5,
        ..ClusterParams::default()
    };
    let out = cluster_scan(&scan, &params).unwrap();
    assert!(out.clusters.is_empty());
    assert_eq!(out.warnings.out_of_range_returns, 18);
}

#[test]
fn empty_and_all_nan_scans_give_empty_results_not_errors() {
    let empty = cast(0.0, 0.01, 0, 10.0, &[]);
    let out = run(&empty);
    assert!(out.clusters.is_empty() && out.objects.is_empty());
    assert_eq!(out.warnings, ClusterWarnings::default());
    let mut nan = cast(0.0, 0.01, 768, 10.0, &[]);
    nan.ranges.fill(f32::NAN);
    let out = run(&nan);
    assert!(out.clusters.is_empty() && out.objects.is_empty());
    assert_eq!(out.warnings.nan_returns, 768);
}

#[test]
fn a_changed_beam_count_is_reported_and_the_scan_still_clustered() {
    let shapes = legs_at(Point2::new(2.0, 0.0), 0.2);
    let mut clusterer = LaserClusterer::new(ClusterParams::default()).unwrap();
    let a = clusterer.cluster(&bag_scan(&shapes)).unwrap();
    assert_eq!(a.warnings.beam_count_changed_from, None);
    let other = rplidar_scan(&shapes);
    let b = clusterer.cluster(&other).unwrap();
    assert_eq!(b.warnings.beam_count_changed_from, Some(768));
    // Same result as a fresh clusterer: nothing of the previous scan leaks in.
    let fresh = run(&other);
    assert_eq!((&b.clusters, &b.objects), (&fresh.clusters, &fresh.objects));
    assert_eq!(
        clusterer
            .cluster(&other)
            .unwrap()
            .warnings
            .beam_count_changed_from,
        None
    );
}

#[test]
fn a_broken_header_is_an_error_naming_the_field() {
    let mut scan = bag_scan(&[]);
    scan.angle_increment = f64::NAN;
    let err = run_err(&scan);
    assert!(err.contains("angle_increment"), "{err}");
    scan.angle_increment = 0.01;
    scan.range_max = -1.0;
    assert!(run_err(&scan).contains("range_max"));
    let bad = ClusterParams {
        min_points: 0,
        ..ClusterParams::default()
    };
    assert!(
        LaserClusterer::new(bad)
            .unwrap_err()
            .to_string()
            .contains("min_points")
    );
}

fn run_err(scan: &LaserScan) -> String {
    cluster_scan(scan, &ClusterParams::default())
        .unwrap_err()
        .to_string()
}

#[test]
fn an_object_on_the_seam_of_a_full_scan_is_one_cluster() {
    // The RPLidar's scan starts at −π: a pole straight behind straddles the seam.
    let pole = Shape::Circle {
        centre: Point2::new(-2.0, 0.0),
        radius: 0.15,
    };
    let out = run(&rplidar_scan(&[pole]));
    assert_eq!(out.clusters.len(), 1, "{:?}", out.clusters);
    assert!(out.warnings.merged_across_seam);
    let c = out.clusters[0];
    assert!(c.first_beam > c.last_beam, "{c:?}");
    assert!(
        c.centroid_in_lidar.distance(Point2::new(-1.87, 0.0)) < 0.03,
        "{c:?}"
    );
    // A partial scan (the bag's ±2.36 rad) never merges across its ends.
    let wall = Shape::Wall {
        a: Point2::new(-3.0, -3.0),
        b: Point2::new(-3.0, 3.0),
    };
    let mut all_round: Vec<Shape> = vec![wall];
    all_round.push(Shape::Wall {
        a: Point2::new(3.0, -3.0),
        b: Point2::new(3.0, 3.0),
    });
    let out = run(&bag_scan(&all_round));
    assert!(!out.warnings.merged_across_seam);
}

#[test]
fn legs_straddling_the_seam_pair_up() {
    let out = run(&rplidar_scan(&legs_at(Point2::new(-2.0, 0.0), 0.25)));
    assert_eq!(out.clusters.len(), 2, "{:?}", out.clusters);
    assert_eq!(out.objects.len(), 1, "{:?}", out.objects);
    assert_eq!(out.objects[0].kind, ObjectKind::LegPair);
    assert!(
        out.objects[0]
            .centroid_in_lidar
            .distance(Point2::new(-2.0, 0.0))
            < 0.08
    );
}

/// A person stepping out from behind a table's corner is partly hidden; the same person
/// in full view, in front of a wall, or with a leg half behind their own other leg is not.
#[test]
fn a_person_half_behind_a_corner_is_marked_partly_hidden() {
    // The table's edge ends on the line of sight just left of the person's right side.
    let corner = |y_end: f64| Shape::Wall {
        a: Point2::new(1.5, -1.0),
        b: Point2::new(1.5, y_end),
    };
    let person_at = Point2::new(3.0, 0.0);
    let single_person =
        |o: &&Object| o.is_person_candidate && o.centroid_in_lidar.distance(person_at) < 0.4;
    for scan_of in [bag_scan as fn(&[Shape]) -> LaserScan, rplidar_scan] {
        // The corner covers the right leg and half of the left one.
        let [left, right] = legs_at(person_at, 0.25);
        let behind = scan_of(&[left, right, corner(0.06)]);
        let out = run(&behind);
        let people: Vec<&Object> = out.objects.iter().filter(single_person).collect();
        assert_eq!(people.len(), 1, "{:?}", out.objects);
        assert!(people[0].partly_hidden, "{:?}", people[0]);

        // The corner well clear of the person: in full view.
        let [left, right] = legs_at(person_at, 0.25);
        let clear = scan_of(&[left, right, corner(-0.4)]);
        let out = run(&clear);
        let people: Vec<&Object> = out.objects.iter().filter(single_person).collect();
        assert_eq!(people.len(), 1, "{:?}", out.objects);
        assert!(!people[0].partly_hidden, "{:?}", people[0]);

        // A wall behind the person is no occluder.
        let [left, right] = legs_at(person_at, 0.25);
        let wall = Shape::Wall {
            a: Point2::new(3.4, -3.0),
            b: Point2::new(3.4, 3.0),
        };
        let out = run(&scan_of(&[left, right, wall]));
        assert!(
            out.objects
                .iter()
                .filter(|o| o.kind == ObjectKind::LegPair)
                .all(|o| !o.partly_hidden),
            "{:?}",
            out.objects
        );
    }
    // Switched off, nothing is marked.
    let [left, right] = legs_at(person_at, 0.25);
    let params = ClusterParams {
        occluder_beams: 0,
        ..ClusterParams::default()
    };
    let out = cluster_scan(&rplidar_scan(&[left, right, corner(0.06)]), &params).unwrap();
    assert!(out.objects.iter().all(|o| !o.partly_hidden));
}

#[test]
fn a_bad_occluder_margin_is_an_error_naming_the_field() {
    for value in [0.0, -0.1, f64::NAN] {
        let params = ClusterParams {
            occluder_margin_m: value,
            ..ClusterParams::default()
        };
        let err = LaserClusterer::new(params).unwrap_err().to_string();
        assert!(err.contains("occluder_margin_m"), "{err}");
    }
}

fn range_strategy() -> impl Strategy<Value = f32> {
    prop_oneof![
        6 => 0.0f32..12.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => 1.0f32..1.05,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha, ..ProptestConfig::default() })]

    #[test]
    fn every_return_is_accounted_for_and_objects_partition_clusters(
        ranges in proptest::collection::vec(range_strategy(), 0..400),
        full in any::<bool>(),
    ) {
        let n = ranges.len().max(1) as f64;
        let inc = if full { 2.0 * PI / n } else { 0.02 };
        let scan = LaserScan { stamp: Timestamp::ZERO, angle_min: -1.0, angle_increment: inc, range_min: 0.1, range_max: 11.0, ranges };
        let out = run(&scan);
        let clustered: usize = out.clusters.iter().map(|c| c.point_count).sum();
        let valid = scan.valid_points().count();
        prop_assert_eq!(valid + out.warnings.dropped_returns(), scan.len());
        prop_assert!(clustered <= valid);
        prop_assert!(clustered + 2 * out.warnings.poor_segments >= valid.saturating_sub(0).min(valid));
        let mut owner = vec![0usize; out.clusters.len()];
        for o in &out.objects {
            owner[o.first_cluster] += 1;
            if let Some(j) = o.second_cluster { owner[j] += 1; }
            prop_assert!(o.centroid_in_lidar.is_finite());
        }
        prop_assert!(owner.iter().all(|&k| k == 1));
        for c in &out.clusters {
            // Two returns make a cluster only far away: one of them beyond `far_range_m`.
            let (lo, hi) = (c.bounds_min_in_lidar, c.bounds_max_in_lidar);
            let farthest = [lo, hi, Point2::new(lo.x, hi.y), Point2::new(hi.x, lo.y)]
                .iter()
                .map(|p| p.norm())
                .fold(0.0, f64::max);
            prop_assert!(c.centroid_in_lidar.is_finite());
            prop_assert!(c.point_count >= 3 || (c.point_count == 2 && farthest >= 7.5), "{:?}", c);
            prop_assert!(c.centroid_in_lidar.x >= c.bounds_min_in_lidar.x - 1e-9 && c.centroid_in_lidar.x <= c.bounds_max_in_lidar.x + 1e-9);
        }
    }
}

#[test]
fn far_away_two_returns_are_a_cluster_but_nearer_they_are_too_poor() {
    let mut scan = cast(0.0, 0.005, 100, 25.0, &[]);
    scan.ranges[10] = 5.0;
    scan.ranges[11] = 5.0;
    scan.ranges[50] = 9.0;
    scan.ranges[51] = 9.0;
    let out = run(&scan);
    assert_eq!(out.clusters.len(), 1, "{:?}", out.clusters);
    assert_eq!(
        (out.clusters[0].first_beam, out.clusters[0].point_count),
        (50, 2)
    );
    assert_eq!(out.warnings.poor_segments, 1);
    // An infinite far range switches the rule off.
    let never = ClusterParams {
        far_range_m: f64::INFINITY,
        ..ClusterParams::default()
    };
    let out = cluster_scan(&scan, &never).unwrap();
    assert!(out.clusters.is_empty(), "{:?}", out.clusters);
    assert_eq!(out.warnings.poor_segments, 2);
}

/// Someone walking towards the robot far behind the leader shows through the gap between
/// the leader's legs as two poor clusters; they must not use up the leg search window.
#[test]
fn poor_clusters_seen_far_behind_between_two_legs_do_not_split_the_pair() {
    // The bag's partial scan: no wrap-around, so the pair can only form left to right.
    let inc = 4.72 / 767.0;
    // A 5 cm circle at 9 m centred midway between two beams gives exactly two returns.
    let poor_circle_at = |beam: f64| {
        let bearing = -2.36 + (beam + 0.5) * inc;
        Shape::Circle {
            centre: Point2::from_angle(bearing) * 9.0,
            radius: 0.05,
        }
    };
    let straight_ahead = (2.36 / inc).round();
    let [l, r] = legs_at(Point2::new(4.0, 0.0), 0.45);
    let shapes = [
        l,
        r,
        poor_circle_at(straight_ahead - 4.0),
        poor_circle_at(straight_ahead + 3.0),
    ];
    let out = run(&bag_scan(&shapes));
    assert_eq!(out.clusters.len(), 4, "{:?}", out.clusters);
    let far: Vec<_> = out.clusters.iter().filter(|c| c.range_m() > 8.0).collect();
    assert_eq!(far.len(), 2, "{far:?}");
    assert!(far.iter().all(|c| c.point_count == 2), "{far:?}");
    let leader = out
        .objects
        .iter()
        .find(|o| o.centroid_in_lidar.distance(Point2::new(4.0, 0.0)) < 0.1)
        .unwrap_or_else(|| panic!("no object at the leader: {:?}", out.objects));
    assert_eq!(leader.kind, ObjectKind::LegPair, "{leader:?}");
    assert!(leader.point_count > 4, "{leader:?}");
}

#[test]
fn a_leg_pair_centre_is_the_legs_centres_not_their_visible_fronts() {
    let truth = Point2::new(2.5, 0.4);
    let scan = rplidar_scan(&legs_at(truth, 0.25));
    let shin = ClusterParams {
        leg_radius_m: 0.06,
        ..ClusterParams::default()
    };
    let corrected = cluster_scan(&scan, &shin).unwrap().objects[0].centroid_in_lidar;
    let uncorrected = run(&scan).objects[0].centroid_in_lidar;
    // The mean of a leg's returns lies π/4 · r = 4.7 cm in front of its centre.
    let short_by = truth.norm() - uncorrected.norm();
    assert!((0.035..0.06).contains(&short_by), "{uncorrected:?}");
    assert!(corrected.distance(truth) < 0.012, "{corrected:?}");
    // Wider than a leg: no correction.
    let pole = Shape::Circle {
        centre: truth,
        radius: 0.2,
    };
    let out = cluster_scan(&rplidar_scan(&[pole]), &shin).unwrap();
    assert_eq!(
        out.clusters[0].centroid_in_lidar,
        out.objects[0].centroid_in_lidar
    );
}

#[test]
fn a_leg_radius_wider_than_half_a_leg_cluster_is_an_error_naming_the_field() {
    let params = ClusterParams {
        leg_radius_m: 0.2,
        ..ClusterParams::default()
    };
    let err = LaserClusterer::new(params).unwrap_err().to_string();
    assert!(err.contains("leg_radius_m") && err.contains("0.2"), "{err}");
    for params in [
        ClusterParams {
            far_min_points: 0,
            ..ClusterParams::default()
        },
        ClusterParams {
            far_range_m: f64::NAN,
            ..ClusterParams::default()
        },
    ] {
        let err = LaserClusterer::new(params).unwrap_err().to_string();
        assert!(err.contains("far_"), "{err}");
    }
}
