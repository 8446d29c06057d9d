use super::angle::{angle_diff, wrap_angle};
use crate::{Isometry3, Point2, Point3, Pose2, Twist, unicycle_step, unicycle_step_exact};
use proptest::prelude::*;
use std::f64::consts::PI;

fn coord() -> impl Strategy<Value = f64> {
    -100.0..100.0f64
}
fn angle() -> impl Strategy<Value = f64> {
    -10.0..10.0f64
}
fn pose() -> impl Strategy<Value = Pose2> {
    (coord(), coord(), angle()).prop_map(|(x, y, t)| Pose2::new(x, y, t))
}
fn point() -> impl Strategy<Value = Point2> {
    (coord(), coord()).prop_map(|(x, y)| Point2::new(x, y))
}

fn assert_pose_close(a: Pose2, b: Pose2, tol: f64) {
    assert!(
        (a.x - b.x).abs() < tol && (a.y - b.y).abs() < tol,
        "{a:?} vs {b:?}"
    );
    assert!(angle_diff(a.theta, b.theta).abs() < tol, "{a:?} vs {b:?}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha, ..ProptestConfig::default() })]

    #[test]
    fn wrapped_angles_lie_in_half_open_interval(a in -1e4..1e4f64) {
        let w = wrap_angle(a);
        prop_assert!(w > -PI && w <= PI);
        prop_assert!(((a - w) / (2.0 * PI) - ((a - w) / (2.0 * PI)).round()).abs() < 1e-9);
    }

    #[test]
    fn pose_times_inverse_is_identity(p in pose()) {
        assert_pose_close(p * p.inverse(), Pose2::IDENTITY, 1e-9);
        assert_pose_close(p.inverse() * p, Pose2::IDENTITY, 1e-9);
    }

    #[test]
    fn composition_is_associative(a in pose(), b in pose(), c in pose()) {
        assert_pose_close((a * b) * c, a * (b * c), 1e-8);
    }

    #[test]
    fn composition_acts_like_sequential_application(a in pose(), b in pose(), p in point()) {
        let lhs = (a * b) * p;
        let rhs = a * (b * p);
        prop_assert!(lhs.distance(rhs) < 1e-9);
    }

    #[test]
    fn precomputed_transform_is_bit_identical(a in pose(), p in point()) {
        let t = a.to_transform();
        let (q, r) = (t.transform_point(p), a.transform_point(p));
        prop_assert_eq!((q.x.to_bits(), q.y.to_bits()), (r.x.to_bits(), r.y.to_bits()));
        let (q, r) = (t.transform_vector(p), a.transform_vector(p));
        prop_assert_eq!((q.x.to_bits(), q.y.to_bits()), (r.x.to_bits(), r.y.to_bits()));
    }

    #[test]
    fn inverse_undoes_point_transform(a in pose(), p in point()) {
        prop_assert!((a.inverse() * (a * p)).distance(p) < 1e-9);
    }

    #[test]
    fn transforms_preserve_distances(a in pose(), p in point(), q in point()) {
        prop_assert!(((a * p).distance(a * q) - p.distance(q)).abs() < 1e-9);
    }

    #[test]
    fn between_recovers_relative_motion(a in pose(), b in pose()) {
        assert_pose_close(a * a.between(b), b, 1e-8);
    }

    #[test]
    fn euler_and_exact_unicycle_agree_for_small_steps(p in pose(), v in -2.0..2.0f64, w in -2.0..2.0f64) {
        let dt = 1e-3;
        let e = unicycle_step(p, Twist::new(v, w), dt);
        let x = unicycle_step_exact(p, Twist::new(v, w), dt);
        // The local error of Euler is O(v·ω·dt²).
        assert_pose_close(e, x, 4.0 * dt * dt + 1e-12);
    }

    #[test]
    fn exact_unicycle_composes_over_split_steps(p in pose(), v in -2.0..2.0f64, w in -2.0..2.0f64, dt in 0.0..1.0f64) {
        let t = Twist::new(v, w);
        let whole = unicycle_step_exact(p, t, dt);
        let halves = unicycle_step_exact(unicycle_step_exact(p, t, dt / 2.0), t, dt / 2.0);
        assert_pose_close(whole, halves, 1e-9);
    }

    #[test]
    fn isometry3_inverse_round_trips(tx in -2.0..2.0f64, ty in -2.0..2.0f64, tz in -2.0..2.0f64,
                                     r in -3.0..3.0f64, p in -1.5..1.5f64, y in -3.0..3.0f64,
                                     px in -5.0..5.0f64, py in -5.0..5.0f64, pz in -5.0..5.0f64) {
        let iso = Isometry3::from_translation_rpy([tx, ty, tz], r, p, y);
        let q = Point3::new(px, py, pz);
        let back = iso.inverse().transform_point(iso.transform_point(q));
        prop_assert!((back.x - q.x).abs() < 1e-9 && (back.y - q.y).abs() < 1e-9 && (back.z - q.z).abs() < 1e-9);
    }
}

#[test]
fn wrap_maps_minus_pi_to_pi() {
    assert_eq!(wrap_angle(-PI), PI);
    assert_eq!(wrap_angle(PI), PI);
    assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
    assert!(wrap_angle(f64::NAN).is_nan());
}

#[test]
fn quarter_turn_composition_matches_hand_computation() {
    let world_from_robot = Pose2::new(1.0, 2.0, PI / 2.0);
    let robot_from_lidar = Pose2::new(0.2, 0.0, 0.0);
    let world_from_lidar = world_from_robot * robot_from_lidar;
    assert_pose_close(world_from_lidar, Pose2::new(1.0, 2.2, PI / 2.0), 1e-12);
    let p = world_from_lidar * Point2::new(1.0, 0.0);
    assert!(p.distance(Point2::new(1.0, 3.2)) < 1e-12);
}

#[test]
fn forward_camera_maps_optical_axis_to_lidar_forward() {
    let lidar_from_camera = Isometry3::forward_camera([0.1, 0.0, 0.5], 0.0);
    let ahead = lidar_from_camera.transform_point(Point3::new(0.0, 0.0, 2.0));
    assert!(
        (ahead.x - 2.1).abs() < 1e-12 && ahead.y.abs() < 1e-12 && (ahead.z - 0.5).abs() < 1e-12
    );
    let right = lidar_from_camera.transform_point(Point3::new(1.0, 0.0, 0.0));
    assert!(
        (right.y + 1.0).abs() < 1e-12,
        "optical x (right) is lidar −y"
    );
    let down = lidar_from_camera.transform_point(Point3::new(0.0, 1.0, 0.0));
    assert!(
        (down.z - -0.5).abs() < 1e-12,
        "optical y (down) is lidar −z"
    );
}

#[test]
fn unicycle_euler_matches_equation_one() {
    let p = unicycle_step(Pose2::new(1.0, 1.0, 0.3), Twist::new(2.0, 0.5), 0.1);
    assert!((p.x - (1.0 + 0.3f64.cos() * 0.2)).abs() < 1e-15);
    assert!((p.y - (1.0 + 0.3f64.sin() * 0.2)).abs() < 1e-15);
    assert!((p.theta - 0.35).abs() < 1e-15);
}

#[test]
fn exact_unicycle_traces_a_circle() {
    // v = 1 m/s, ω = 1 rad/s: a unit circle; after π seconds the robot is at (0, 2) facing −x.
    let p = unicycle_step_exact(Pose2::IDENTITY, Twist::new(1.0, 1.0), PI);
    assert_pose_close(p, Pose2::new(0.0, 2.0, PI), 1e-12);
}
