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

/// Walks the leader along x from 1 m to `to` at 1.1 m/s (20 Hz), offering each estimate.
fn walk(follower: &mut Follower, to: f64) -> f64 {
    let mut t = 0.0;
    let mut x = 1.0;
    while x < to {
        x += 1.1 * 0.05;
        t += 0.05;
        follower
            .offer_to_path(Timestamp::from_secs_f64(t), &estimate(t, x, 1.1))
            .unwrap();
    }
    t
}

/// Predictions made while the leader was hidden join the path only if the leader came
/// back where they pointed: a prediction that ran off sideways (the leader turned behind
/// a table) is dropped, one that was right is kept.
#[test]
fn coasted_predictions_join_the_path_only_when_the_leader_reappears_where_they_led() {
    for (back_y, kept) in [(0.0, true), (0.8, false)] {
        let mut follower =
            Follower::new(FollowerParams::default(), Pose2::IDENTITY, None, None).unwrap();
        let t0 = walk(&mut follower, 5.0);
        let recorded_before = follower.reconstructor.recorder().recorded();
        // 1 s of predictions straight on along x.
        for k in 1..=20 {
            let t = t0 + 0.05 * k as f64;
            follower
                .coasted
                .push(estimate(t, 5.0 + 1.1 * 0.05 * k as f64, 1.1));
        }
        let t_back = t0 + 1.05;
        let mut back = estimate(t_back, 5.0 + 1.1 * 1.05, 1.1);
        back.position.y = back_y;
        follower.commit_coasted(&back).unwrap();
        assert!(follower.coasted.is_empty());
        let recorded = follower.reconstructor.recorder().recorded() - recorded_before;
        if kept {
            assert!(recorded >= 15, "only {recorded} predictions recorded");
        } else {
            assert_eq!(recorded, 0, "predictions that led astray were recorded");
        }
        // Predictions that led astray leave a hole, bridged like a loss.
        assert_eq!(follower.bridge_pending, !kept);
    }
}

/// An estimate at `p` walking with velocity `v` at `t`.
fn estimate_at(t: f64, p: Point2, v: Point2) -> LeaderEstimate {
    let mut e = estimate(t, p.x, v.x);
    e.position = p;
    e.velocity = v;
    e
}

/// Walking east along y = 0, the leader turns north at (6.5, 0) out of sight and is
/// seen again at (6.5, 1.5) walking north. The bridge waits for 0.4 m of the new walk
/// to know the heading, then runs round the corner (the quarter circle tangent to both
/// legs, 0.62 m from it) instead of cutting it (the chord passes 1.06 m away); for a
/// leader found standing it waits a second and lays the arc from the old heading.
#[test]
fn a_corner_turned_out_of_sight_is_bridged_round_it() {
    let corner = Point2::new(6.5, 0.0);
    let run = |known_heading: bool| {
        let mut follower =
            Follower::new(FollowerParams::default(), Pose2::IDENTITY, None, None).unwrap();
        let t0 = walk(&mut follower, 5.0);
        follower.bridge_pending = true;
        let north = Point2::new(0.0, 1.1);
        let mut t = t0 + 1.4;
        let mut y = 1.5;
        let mut shown_after = None;
        for k in 0..60 {
            // A leader who stands where they are seen again shows no heading.
            let (p, v) = if known_heading {
                (Point2::new(6.5, y), north)
            } else {
                (Point2::new(6.5, 1.5), Point2::ORIGIN)
            };
            let e = estimate_at(t, p, v);
            if follower.bridge_pending {
                follower.reacquired.push(e);
                if follower.reacquired_shows_heading() {
                    shown_after.get_or_insert(k);
                    follower.flush_reacquired().unwrap();
                }
            } else {
                follower.offer_to_path(e.stamp, &e).unwrap();
            }
            t += 0.05;
            y += 1.1 * 0.05;
        }
        let nearest = follower
            .waypoints()
            .iter()
            .map(|w| w.distance(corner))
            .fold(f64::INFINITY, f64::min);
        (nearest, shown_after, follower.bridges())
    };
    let (nearest, shown_after, bridges) = run(true);
    // 0.4 m of walking at 5.5 cm a sample: eight steps after the first.
    assert_eq!(shown_after, Some(8));
    assert_eq!((bridges.clothoid, bridges.straight), (1, 0));
    assert!(nearest < 0.7, "the path passes {nearest} m from the corner");
    let (nearest, shown_after, bridges) = run(false);
    // The standing leader's heading is waited for a second; then the arc leaving along
    // the heading they were lost with is laid, here the same quarter circle (the chord
    // would pass 1.06 m from the corner).
    assert_eq!(shown_after, Some(20));
    assert_eq!((bridges.clothoid, bridges.straight), (1, 0));
    assert!(nearest < 0.7, "the arc passes {nearest} m from the corner");
}

/// A leader re-acquired 4 m on, standing still, gives the path one position and then
/// nothing (standing jitter is not offered): without a bridge the LOESS, which lags its
/// newest samples, would never reach them; the bridge lays the straight run in between.
#[test]
fn a_leader_reacquired_far_on_is_bridged_to_the_path() {
    let end_after = |bridge: bool| {
        let mut follower =
            Follower::new(FollowerParams::default(), Pose2::IDENTITY, None, None).unwrap();
        let t0 = walk(&mut follower, 5.0);
        let standing = estimate(t0 + 5.0, 9.0, 0.0);
        if bridge {
            follower.bridge_to(&standing, None).unwrap();
        }
        for k in 0..40 {
            let mut e = standing;
            e.stamp = standing.stamp.add_secs(0.05 * k as f64);
            e.position.x += 0.01 * ((k as f64) * 1.3).sin();
            follower.offer_to_path(e.stamp, &e).unwrap();
        }
        let last = *follower.waypoints().last().unwrap();
        assert!(
            follower.waypoints().iter().all(|w| w.y.abs() < 0.02),
            "the bridge leaves the line"
        );
        last.x
    };
    let without = end_after(false);
    let with = end_after(true);
    assert!(
        without < 6.0,
        "the path reached {without} m without a bridge"
    );
    // Within the LOESS lag (10 samples of the 0.1 m bridge) plus a resampling step.
    assert!(with > 7.5, "the bridged path ends at {with} m");
}

/// Lost while hidden: the predictions join the path up to the first one too uncertain
/// to be a footstep (the sideways drift of a long dead reckoning stays out), and of a
/// leader who heeds the alarm only those of the coast's first quarter second: asked to
/// wait, they stood soon after.
#[test]
fn on_a_loss_only_the_confident_predictions_join_the_path() {
    let recorded_after = |alarm_for_s: Option<f64>| {
        let mut follower =
            Follower::new(FollowerParams::default(), Pose2::IDENTITY, None, None).unwrap();
        let t0 = walk(&mut follower, 5.0);
        let hidden_from = t0 + 0.05;
        follower.alarm_since = alarm_for_s.map(|a| Timestamp::from_secs_f64(hidden_from - a));
        let before = follower.reconstructor.recorder().recorded();
        for k in 1..=40 {
            let t = t0 + 0.05 * k as f64;
            let mut e = estimate(t, 5.0 + 1.1 * 0.05 * k as f64, 1.1);
            // The uncertainty grows by 1.5 cm per step: past 0.3 m after 20 steps.
            e.position_sigma_m = 0.015 * k as f64;
            // And the prediction drifts sideways once it is uncertain.
            e.position.y = if k > 20 { 0.02 * (k - 20) as f64 } else { 0.0 };
            follower.coasted.push(e);
        }
        follower.commit_coasted_on_loss().unwrap();
        assert!(follower.coasted.is_empty());
        follower.reconstructor.recorder().recorded() - before
    };
    // Walking on through 2 s of alarm, the leader does not heed it.
    let recorded = recorded_after(Some(2.0));
    assert!(
        (15..=20).contains(&recorded),
        "{recorded} predictions recorded"
    );
    // Hidden with no alarm yet (or one that just went on): 0.25 s, six predictions.
    for alarm in [None, Some(0.5)] {
        let recorded = recorded_after(alarm);
        assert!(
            (4..=6).contains(&recorded),
            "{alarm:?}: {recorded} predictions recorded"
        );
    }
}
