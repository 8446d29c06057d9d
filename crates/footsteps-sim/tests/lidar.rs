//! LIDAR ray casting against analytic geometry, and its noise statistics.
#![allow(clippy::unwrap_used)]

mod support;

use footsteps_core::{Message, Point2, Pose2, Twist};
use footsteps_sim::{Circle, ObstacleShape, ObstacleSpec, Simulator};
use std::f64::consts::PI;

/// Beam index nearest to angle `a` in ⟨L⟩ for the default 1200-beam scan from −π.
fn beam(a: f64) -> usize {
    (((a + PI) / (2.0 * PI / 1200.0)).round() as usize) % 1200
}

#[test]
fn a_wall_at_a_known_distance_reads_d_over_cos() {
    // Room of half-size 4 m; the LIDAR sits 0.15 m ahead of the robot at the origin, so the
    // east wall is 3.85 m away along its x axis. The leader stands far behind, west.
    let scenario = support::quiet(support::room(4.0), Pose2::new(-3.0, 3.0, 0.0));
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let ranges = sim.true_lidar_ranges();
    for deg in [-40.0f64, -20.0, 0.0, 10.0, 30.0, 44.0] {
        let k = beam(deg.to_radians());
        let a = -PI + k as f64 * 2.0 * PI / 1200.0;
        let expected = 3.85 / a.cos();
        assert!(
            (ranges[k] - expected).abs() < 1e-9,
            "{deg}°: {} vs {expected}",
            ranges[k]
        );
    }
    // Straight back: the west wall at 4.15 m.
    assert!((ranges[0] - 4.15).abs() < 1e-9);
}

#[test]
fn a_cylinder_and_an_occluder_in_front_of_a_wall() {
    let mut scenario = support::quiet(support::room(4.0), Pose2::new(-3.0, 3.0, 0.0));
    // A pole of radius 0.2 m, 2 m ahead of the LIDAR.
    let centre = Point2::new(2.15, 0.0);
    scenario.obstacles.push(ObstacleSpec {
        name: "pole".into(),
        shape: ObstacleShape::Circle(Circle::new(centre, 0.2)),
        appear_s: 0.0,
        vanish_s: None,
    });
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let ranges = sim.true_lidar_ranges();
    // Beam through the centre: d − r.
    assert!((ranges[beam(0.0)] - 1.8).abs() < 1e-9);
    // An oblique beam that still hits: the analytic ray–circle distance.
    let half_width = (0.2f64 / 2.0).asin();
    for (k, &range) in ranges.iter().enumerate() {
        let a = -PI + k as f64 * 2.0 * PI / 1200.0;
        if a.abs() < half_width - 1e-6 {
            let along = 2.0 * a.cos();
            let perp = 2.0 * a.sin();
            let expected = along - (0.04 - perp * perp).sqrt();
            assert!((range - expected).abs() < 1e-9, "beam {k}");
        } else if a.abs() > half_width + 1e-6 && a.abs() < 0.7 {
            // Outside the pole's shadow the wall shows again.
            assert!((range - 3.85 / a.cos()).abs() < 1e-9, "beam {k}");
        }
    }
}

#[test]
fn legs_are_two_circles_that_occlude_the_wall_behind() {
    // The leader stands 2.15 m ahead, facing away: legs at y = ±0.1, radius 0.06.
    let scenario = support::quiet(support::room(4.0), Pose2::new(2.3, 0.0, 0.0));
    let mut sim = Simulator::new(&scenario, 1).unwrap();
    let ranges = sim.true_lidar_ranges();
    let leg_angle = (0.1f64 / 2.15).atan();
    assert!((ranges[beam(leg_angle)] - (2.15f64.hypot(0.1) - 0.06)).abs() < 0.01);
    assert!((ranges[beam(-leg_angle)] - (2.15f64.hypot(0.1) - 0.06)).abs() < 0.01);
    // Between the legs the beam passes to the wall.
    assert!((ranges[beam(0.0)] - 3.85).abs() < 1e-9);
}

#[test]
fn range_noise_and_dropouts_match_their_parameters() {
    let mut scenario = support::quiet(support::room(4.0), Pose2::new(-3.0, 3.0, 0.0));
    scenario.sensors.camera.enabled = false;
    let l = &mut scenario.sensors.lidar;
    l.range_noise_m = 0.01;
    l.range_noise_fraction = 0.002;
    l.dropout_probability = 0.02;
    let sigma = 0.01 + 0.002 * 3.85;
    let mut sim = Simulator::new(&scenario, 9).unwrap();
    let k = beam(0.0);
    let (mut errors, mut dropouts, mut beams) = (Vec::new(), 0usize, 0usize);
    while errors.len() < 3000 {
        for m in sim.step(Twist::ZERO).messages {
            if let Message::Scan(scan) = m {
                errors.push(scan.ranges[k] as f64 - 3.85);
                dropouts += scan.ranges.iter().filter(|r| r.is_nan()).count();
                beams += scan.ranges.len();
            }
        }
    }
    let valid: Vec<f64> = errors.iter().copied().filter(|e| e.is_finite()).collect();
    let mean = valid.iter().sum::<f64>() / valid.len() as f64;
    let std = (valid.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / valid.len() as f64).sqrt();
    assert!(
        mean.abs() < 3.0 * sigma / (valid.len() as f64).sqrt() + 1e-6,
        "bias {mean}"
    );
    assert!((std / sigma - 1.0).abs() < 0.06, "std {std} vs {sigma}");
    let rate = dropouts as f64 / beams as f64;
    assert!((rate - 0.02).abs() < 0.002, "dropout rate {rate}");
}
