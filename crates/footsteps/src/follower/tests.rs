//! The follower's own glue: how leader positions are handed to the path.

use super::*;
use footsteps_estimation::filter::{LeaderFilter, LeaderFilterParams};

/// A filter's estimate moved to (x, 0) with velocity (vx, 0) at `t`.
fn estimate(t: f64, x: f64, vx: f64) -> LeaderEstimate {
    let mut filter = LeaderFilter::new(LeaderFilterParams::default()).unwrap();
    filter.update(Timestamp::ZERO, Point2::ORIGIN).unwrap();
    let mut e = filter
        .update(Timestamp::from_secs_f64(0.05), Point2::ORIGIN)
        .unwrap()
        .unwrap();
    e.stamp = Timestamp::from_secs_f64(t);
    e.position = Point2::new(x, 0.0);
    e.velocity = Point2::new(vx, 0.0);
    e
}

/// A leader walks 6 m along x at 1.1 m/s, slows down, stands for 30 s with a few
/// centimetres of jitter (the estimate at 20 Hz), then walks on 6 m. Scenario e_long_stop
/// in small: with real time as the LOESS axis the smoothed track ran past the standing
/// point and back, and the spline's waypoints folded into a loop there.
#[test]
fn a_long_stop_leaves_the_path_straight_and_monotone() {
    let mut follower =
        Follower::new(FollowerParams::default(), Pose2::IDENTITY, None, None).unwrap();
    let mut t = 0.0;
    let mut x = 1.0;
    let offer = |follower: &mut Follower, t: f64, x: f64, v: f64| {
        follower
            .offer_to_path(Timestamp::from_secs_f64(t), &estimate(t, x, v))
            .unwrap();
    };
    while x < 7.0 {
        // Slow down over the last metre.
        let v = if x > 6.0 { 1.1 * (7.05 - x) } else { 1.1 };
        x += v * 0.05;
        t += 0.05;
        offer(&mut follower, t, x, v);
    }
    let stand = x;
    for k in 0..600 {
        t += 0.05;
        let jitter = 0.04 * ((k as f64) * 1.7).sin();
        offer(
            &mut follower,
            t,
            stand + jitter,
            0.05 * ((k as f64) * 0.9).cos(),
        );
    }
    let mut v = 0.0;
    while x < stand + 6.0 {
        v = f64::min(v + 0.06, 1.1);
        x += v * 0.05;
        t += 0.05;
        offer(&mut follower, t, x, v);
    }
    let waypoints = follower.waypoints();
    assert!(waypoints.len() > 30, "{} waypoints", waypoints.len());
    for pair in waypoints.windows(2) {
        assert!(
            pair[1].x > pair[0].x + 0.1,
            "the path goes back or stalls: {pair:?}"
        );
        assert!(pair[1].y.abs() < 0.02, "the path leaves the line: {pair:?}");
    }
    let path = follower.path().unwrap();
    let span = waypoints.last().unwrap().x - waypoints[0].x;
    assert!(
        (path.length() - span).abs() < 0.05,
        "path length {} for a {span} m straight walk",
        path.length()
    );
}
