//! G2 spline tests: the Bertolazzi reference, analytic cases, invariants, incremental mode.

use super::*;
use crate::clothoid::g1::fit_g1;
use footsteps_core::angle_diff;
use proptest::prelude::*;
use std::f64::consts::{PI, TAU};

fn reference() -> serde_json::Value {
    let text = include_str!("../../../../../testdata/path/clothoid_g2_spline.json");
    serde_json::from_str(text).expect("json")
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("f64"))
        .collect()
}

fn reference_points() -> (Vec<Point2>, serde_json::Value) {
    let r = reference();
    let xs = floats(&r["x"]);
    let ys = floats(&r["y"]);
    (
        xs.iter()
            .zip(&ys)
            .map(|(&x, &y)| Point2::new(x, y))
            .collect(),
        r,
    )
}

/// Checks G1 closure of every segment and the curvature continuity at interior nodes.
fn assert_g2(fit: &SplineFit, points: &[Point2], kappa_tol: f64) {
    let segs = fit.path.segments();
    assert_eq!(segs.len(), points.len() - 1);
    for (j, seg) in segs.iter().enumerate() {
        assert!(seg.start_point().distance(points[j]) == 0.0);
        let gap = seg.end_point().distance(points[j + 1]);
        assert!(gap < 1e-10, "segment {j}: end-point closure {gap:e}");
        assert!(
            (seg.theta0 - fit.theta[j]).abs() < 1e-12,
            "segment {j}: start heading"
        );
    }
    for j in 1..segs.len() {
        let jump = (segs[j - 1].kappa1() - segs[j].kappa0).abs();
        assert!(jump < kappa_tol, "node {j}: curvature jump {jump:e}");
        let dth = segs[j - 1].theta1() - segs[j].theta0;
        assert!(dth.abs() < 1e-12, "node {j}: heading jump {dth:e}");
    }
}

#[test]
fn p1_matches_the_bertolazzi_node_angles() {
    let (points, r) = reference_points();
    let ends = SplineEnds::Clamped {
        theta_start: r["theta_init"].as_f64(),
        theta_end: r["theta_end"].as_f64(),
    };
    let fit = fit_spline(&points, ends, &SplineParams::default()).expect("P1 fit");
    let want = floats(&r["P1_fixed_end_angles"]);
    for (j, (got, w)) in fit.theta.iter().zip(&want).enumerate() {
        assert!(angle_diff(*got, *w).abs() < 1e-4, "node {j}: {got} vs {w}");
    }
    assert!(
        fit.residual < 1e-12 && fit.iterations < 10,
        "{} iterations, residual {}",
        fit.iterations,
        fit.residual
    );
    assert_g2(&fit, &points, 1e-11);
}

#[test]
fn p2_matches_the_bertolazzi_node_angles() {
    let (points, r) = reference_points();
    let fit = fit_spline(&points, SplineEnds::Cyclic, &SplineParams::default()).expect("P2 fit");
    let want = floats(&r["P2_cyclic"]);
    for (j, (got, w)) in fit.theta.iter().zip(&want).enumerate() {
        assert!(angle_diff(*got, *w).abs() < 1e-4, "node {j}: {got} vs {w}");
    }
    assert_g2(&fit, &points, 1e-11);
    let segs = fit.path.segments();
    let closing = (segs[segs.len() - 1].kappa1() - segs[0].kappa0).abs();
    assert!(closing < 1e-11, "closing curvature jump {closing:e}");
    assert!(angle_diff(fit.theta[0], fit.theta[points.len() - 1]).abs() < 1e-12);
}

#[test]
fn cyclic_circle_is_the_circle() {
    // 12 points on a circle of radius 2, the first repeated at the end.
    let n = 12;
    let pts: Vec<Point2> = (0..=n)
        .map(|k| Point2::from_angle(TAU * k as f64 / n as f64) * 2.0 + Point2::new(1.0, -3.0))
        .collect();
    let fit = fit_spline(&pts, SplineEnds::Cyclic, &SplineParams::default()).expect("circle");
    assert!(
        (fit.path.length() - TAU * 2.0).abs() < 1e-12,
        "length {}",
        fit.path.length()
    );
    for seg in fit.path.segments() {
        assert!((seg.kappa0 - 0.5).abs() < 1e-12 && seg.dkappa.abs() < 1e-12);
    }
    assert!((fit.theta[n] - fit.theta[0] - TAU).abs() < 1e-12);
    assert_g2(&fit, &pts, 1e-12);
}

#[test]
fn collinear_points_give_a_straight_line() {
    let pts: Vec<Point2> = [0.0, 0.3, 1.1, 1.5, 3.0]
        .iter()
        .map(|&t| Point2::new(2.0 * t, t))
        .collect();
    let dir = 0.5f64.atan();
    for ends in [
        SplineEnds::Clamped {
            theta_start: None,
            theta_end: None,
        },
        SplineEnds::Free { theta_start: None },
        SplineEnds::Free {
            theta_start: Some(dir),
        },
    ] {
        let fit = fit_spline(&pts, ends, &SplineParams::default()).expect("line");
        for seg in fit.path.segments() {
            assert!(
                seg.kappa0.abs() < 1e-12
                    && seg.dkappa.abs() < 1e-12
                    && (seg.theta0 - dir).abs() < 1e-12
            );
        }
        assert!((fit.path.length() - 3.0 * 5f64.sqrt()).abs() < 1e-12);
    }
}

#[test]
fn a_circle_arc_with_tangent_end_angles_is_recovered() {
    let r = 3.0;
    let pts: Vec<Point2> = (0..7)
        .map(|k| {
            Point2::new(
                r * (0.2 * k as f64).sin(),
                r * (1.0 - (0.2 * k as f64).cos()),
            )
        })
        .collect();
    let ends = SplineEnds::Clamped {
        theta_start: Some(0.0),
        theta_end: Some(1.2),
    };
    let fit = fit_spline(&pts, ends, &SplineParams::default()).expect("arc");
    for seg in fit.path.segments() {
        assert!((seg.kappa0 - 1.0 / r).abs() < 1e-11 && seg.dkappa.abs() < 1e-10);
    }
}

#[test]
fn two_points_and_bad_input() {
    let a = Point2::new(0.0, 0.0);
    let b = Point2::new(1.0, 1.0);
    let fit = fit_spline(
        &[a, b],
        SplineEnds::Clamped {
            theta_start: Some(0.0),
            theta_end: Some(PI / 2.0),
        },
        &SplineParams::default(),
    )
    .expect("two points");
    let g1 = fit_g1(a, 0.0, b, PI / 2.0).expect("g1");
    assert!((fit.path.length() - g1.segment.length).abs() < 1e-15);
    let free = fit_spline(
        &[a, b],
        SplineEnds::Free {
            theta_start: Some(0.3),
        },
        &SplineParams::default(),
    )
    .expect("free 2");
    assert!(free.path.segments()[0].kappa1().abs() < 1e-12);
    let p = SplineParams::default();
    assert!(matches!(
        fit_spline(&[a], SplineEnds::Free { theta_start: None }, &p),
        Err(PathError::TooFewPoints { .. })
    ));
    assert!(matches!(
        fit_spline(&[a, b], SplineEnds::Cyclic, &p),
        Err(PathError::TooFewPoints { needed: 3, .. })
    ));
    assert!(matches!(
        fit_spline(&[a, b, b, a], SplineEnds::Free { theta_start: None }, &p),
        Err(PathError::DuplicatePoints { index: 1, .. })
    ));
    assert!(matches!(
        fit_spline(
            &[a, Point2::new(f64::NAN, 0.0)],
            SplineEnds::Free { theta_start: None },
            &p
        ),
        Err(PathError::NonFinite {
            what: "x",
            index: 1,
            ..
        })
    ));
    assert!(matches!(
        fit_spline(
            &[a, b],
            SplineEnds::Clamped {
                theta_start: Some(f64::INFINITY),
                theta_end: None
            },
            &p
        ),
        Err(PathError::NonFinite {
            what: "theta_start",
            ..
        })
    ));
}

/// Random walks of waypoints: steps of 0.05–1.5 m, turns up to ±1.2 rad, some nearly
/// collinear (turns scaled down to 1e-6).
fn waypoints() -> impl Strategy<Value = Vec<Point2>> {
    (
        3usize..25,
        prop::collection::vec((0.05f64..1.5, -1.2f64..1.2), 25),
        prop::bool::ANY,
        -PI..PI,
    )
        .prop_map(|(n, steps, nearly_straight, heading0)| {
            let mut pts = vec![Point2::new(0.0, 0.0)];
            let mut heading = heading0;
            for &(len, turn) in steps.iter().take(n - 1) {
                heading += if nearly_straight { turn * 1e-6 } else { turn };
                let last = pts[pts.len() - 1];
                pts.push(last + Point2::from_angle(heading) * len);
            }
            pts
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), ..ProptestConfig::default() })]

    #[test]
    fn splines_are_g2_on_random_waypoints(pts in waypoints(), free in prop::bool::ANY) {
        let ends = if free { SplineEnds::Free { theta_start: None } } else { SplineEnds::Clamped { theta_start: None, theta_end: None } };
        let fit = fit_spline(&pts, ends, &SplineParams::default()).expect("fit");
        assert_g2(&fit, &pts, 1e-9);
        prop_assert!(fit.iterations <= 20);
        if free {
            let last = fit.path.segments()[pts.len() - 2];
            prop_assert!(last.kappa1().abs() < 1e-9);
        }
    }

    #[test]
    fn very_short_segments_still_fit(scale in 1e-6f64..1e-3, pts in waypoints()) {
        // Shrink the whole walk: segments of micrometres to millimetres.
        let small: Vec<Point2> = pts.iter().map(|p| *p * scale).collect();
        let fit = fit_spline(&small, SplineEnds::Free { theta_start: None }, &SplineParams { tolerance: 1e-12 / scale, accept_tolerance: 1e-8 / scale, ..SplineParams::default() }).expect("fit");
        for (j, seg) in fit.path.segments().iter().enumerate() {
            prop_assert!(seg.end_point().distance(small[j + 1]) < 1e-10 * scale.max(1e-3));
        }
    }
}

#[test]
fn incremental_equals_the_batch_window_and_freezes_the_prefix() {
    let params = IncrementalSplineParams {
        window: 6,
        ..IncrementalSplineParams::default()
    };
    let mut inc = IncrementalSpline::new(params).expect("params");
    // A walk: straight, left bend, right bend, at 0.3 m spacing.
    let mut pts = Vec::new();
    let mut p = Point2::new(0.0, 0.0);
    let mut heading: f64 = 0.0;
    for k in 0..60 {
        pts.push(p);
        heading += 0.25 * (k as f64 * 0.15).sin();
        p = p + Point2::from_angle(heading) * 0.3;
    }
    let mut frozen_before: Vec<crate::ClothoidSegment> = Vec::new();
    for (k, &q) in pts.iter().enumerate() {
        inc.push(q).expect("push");
        let Some(path) = inc.path() else { continue };
        let n = k + 1;
        let w = inc.frozen_segments();
        assert_eq!(w, (n - 1).saturating_sub(6));
        // Frozen segments never change.
        assert_eq!(
            &path.segments()[..frozen_before.len().min(w)],
            &frozen_before[..frozen_before.len().min(w)]
        );
        // The window equals the batch fit of the same points from the frozen angle.
        let theta_start = if w == 0 { None } else { Some(inc.theta()[w]) };
        let batch = fit_spline(
            &pts[w..n],
            SplineEnds::Free { theta_start },
            &SplineParams::default(),
        )
        .expect("batch");
        assert_eq!(&path.segments()[w..], batch.path.segments());
        frozen_before = path.segments()[..w].to_vec();
    }
    let path = inc.path().expect("path");
    assert!(path.max_gap() < 1e-10);
    // The price of freezing: a small curvature jump where windows started.
    let jump = path.max_curvature_jump();
    assert!(jump < 1e-2, "max curvature jump {jump:e}");
    assert!(matches!(
        inc.push(pts[59]),
        Err(PathError::DuplicatePoints { .. })
    ));
    assert_eq!(inc.points().len(), 60);
}

#[test]
fn incremental_with_the_default_window_is_nearly_g2() {
    let mut inc = IncrementalSpline::new(IncrementalSplineParams::default()).expect("params");
    let mut p = Point2::new(0.0, 0.0);
    let mut heading: f64 = 0.0;
    for k in 0..80 {
        inc.push(p).expect("push");
        heading += 0.3 * (k as f64 * 0.1).sin();
        p = p + Point2::from_angle(heading) * 0.25;
    }
    let jump = inc.path().expect("path").max_curvature_jump();
    assert!(jump < 1e-5, "max curvature jump {jump:e}");
}
