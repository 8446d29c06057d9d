//! Clothoid segment, G1 fit and path query tests.

use super::g1::{fit_g1, fit_g1_with_derivatives};
use super::path::ClothoidPath;
use super::segment::ClothoidSegment;
use crate::error::PathError;
use footsteps_core::{Point2, Pose2};
use std::f64::consts::{FRAC_PI_2, PI};

fn rel_err(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs().max(1.0)
}

#[test]
fn g1_matches_bertolazzi_on_every_reference_case() {
    let text = include_str!("../../../../testdata/path/clothoid_g1.json");
    let v: serde_json::Value = serde_json::from_str(text).expect("json");
    let cases = v["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), 17);
    for (i, c) in cases.iter().enumerate() {
        let st: Vec<f64> = c["start"]
            .as_array()
            .expect("start")
            .iter()
            .map(|x| x.as_f64().expect("f64"))
            .collect();
        let en: Vec<f64> = c["end"]
            .as_array()
            .expect("end")
            .iter()
            .map(|x| x.as_f64().expect("f64"))
            .collect();
        let fit = fit_g1(
            Point2::new(st[0], st[1]),
            st[2],
            Point2::new(en[0], en[1]),
            en[2],
        )
        .expect("fit");
        let seg = fit.segment;
        let want_l = c["length"].as_f64().expect("length");
        let want_k = c["kappa0"].as_f64().expect("kappa0");
        let want_dk = c["dkappa"].as_f64().expect("dkappa");
        // The file prints 12 significant digits: 1e-9 relative (to max(|v|, 1)) is the bar.
        assert!(
            rel_err(seg.length, want_l) < 1e-9,
            "case {i}: length {} vs {want_l}",
            seg.length
        );
        assert!(
            rel_err(seg.kappa0, want_k) < 1e-9,
            "case {i}: kappa0 {} vs {want_k}",
            seg.kappa0
        );
        assert!(
            rel_err(seg.dkappa, want_dk) < 1e-9,
            "case {i}: dkappa {} vs {want_dk}",
            seg.dkappa
        );
        // End-point closure of the fitted segment.
        let end = seg.end_point();
        assert!(
            end.distance(Point2::new(en[0], en[1])) < 1e-10,
            "case {i}: closure {}",
            end.distance(Point2::new(en[0], en[1]))
        );
        let dth = footsteps_core::angle_diff(seg.theta1(), en[2]);
        assert!(dth.abs() < 1e-10, "case {i}: end heading off by {dth}");
        assert!(
            fit.iterations <= 8,
            "case {i}: {} iterations",
            fit.iterations
        );
    }
}

#[test]
fn g1_analytic_straight_and_circles() {
    let fit = fit_g1(
        Point2::new(1.0, 2.0),
        PI / 4.0,
        Point2::new(4.0, 5.0),
        PI / 4.0,
    )
    .expect("straight");
    assert!((fit.segment.length - 18f64.sqrt()).abs() < 1e-14);
    assert!(fit.segment.kappa0.abs() < 1e-14 && fit.segment.dkappa.abs() < 1e-14);
    for r in [0.1, 1.0, 7.5, 1000.0] {
        for sweep in [0.01, 1.0, FRAC_PI_2, 3.0] {
            let p1 = Point2::new(r * sweep.sin(), r * (1.0 - sweep.cos()));
            let fit = fit_g1(Point2::ORIGIN, 0.0, p1, sweep).expect("circle");
            assert!(
                rel_err(fit.segment.length, r * sweep) < 1e-12,
                "r {r} sweep {sweep}: L {}",
                fit.segment.length
            );
            let (k0, dk) = (fit.segment.kappa0, fit.segment.dkappa);
            assert!(
                (k0 - 1.0 / r).abs() < 1e-12 / r.min(1.0),
                "r {r} sweep {sweep}: kappa0 {k0}"
            );
            // κ′ scales as 1/r²: compare A = κ′L²/2, the dimensionless unknown.
            assert!(
                (dk * (r * sweep).powi(2)).abs() < 1e-12,
                "r {r} sweep {sweep}: dkappa {dk}"
            );
            assert!(fit.segment.end_point().distance(p1) < 1e-10 * r.max(1.0));
        }
    }
}

#[test]
fn g1_derivatives_match_finite_differences() {
    let p0 = Point2::new(0.3, -0.2);
    let p1 = Point2::new(2.1, 0.9);
    for (t0, t1) in [(0.1, 0.7), (-1.2, 2.0), (0.55, 0.55), (2.5, -2.9)] {
        let (fit, d) = fit_g1_with_derivatives(p0, t0, p1, t1).expect("fit");
        let h = 1e-6;
        let f = |a: f64, b: f64| {
            let s = fit_g1(p0, a, p1, b).expect("fd fit").segment;
            (s.kappa0, s.kappa1(), s.length)
        };
        let (k0p, k1p, lp) = f(t0 + h, t1);
        let (k0m, k1m, lm) = f(t0 - h, t1);
        let tol = 1e-6 * (1.0 + fit.segment.kappa0.abs());
        assert!((d.dkappa0_dtheta0 - (k0p - k0m) / (2.0 * h)).abs() < tol);
        assert!((d.dkappa1_dtheta0 - (k1p - k1m) / (2.0 * h)).abs() < tol);
        assert!((d.dlength_dtheta0 - (lp - lm) / (2.0 * h)).abs() < tol);
        let (k0p, k1p, lp) = f(t0, t1 + h);
        let (k0m, k1m, lm) = f(t0, t1 - h);
        assert!((d.dkappa0_dtheta1 - (k0p - k0m) / (2.0 * h)).abs() < tol);
        assert!((d.dkappa1_dtheta1 - (k1p - k1m) / (2.0 * h)).abs() < tol);
        assert!((d.dlength_dtheta1 - (lp - lm) / (2.0 * h)).abs() < tol);
    }
}

#[test]
fn g1_rejects_bad_input() {
    let p = Point2::new(1.0, 1.0);
    assert!(matches!(
        fit_g1(p, 0.0, p, 0.0),
        Err(PathError::DuplicatePoints { .. })
    ));
    assert!(matches!(
        fit_g1(p, f64::NAN, Point2::ORIGIN, 0.0),
        Err(PathError::NonFinite { what: "theta0", .. })
    ));
}

fn arc_path() -> ClothoidPath {
    // A straight metre, then a left quarter circle of radius 1.
    let s1 = ClothoidSegment {
        x0: 0.0,
        y0: 0.0,
        theta0: 0.0,
        kappa0: 0.0,
        dkappa: 0.0,
        length: 1.0,
    };
    let s2 = ClothoidSegment {
        x0: 1.0,
        y0: 0.0,
        theta0: 0.0,
        kappa0: 1.0,
        dkappa: 0.0,
        length: FRAC_PI_2,
    };
    ClothoidPath::new(vec![s1, s2]).expect("path")
}

#[test]
fn path_queries_on_a_line_and_an_arc() {
    let path = arc_path();
    assert!((path.length() - (1.0 + FRAC_PI_2)).abs() < 1e-15);
    let p = path.pose_at(1.0 + FRAC_PI_2);
    assert!(
        (p.x - 2.0).abs() < 1e-14
            && (p.y - 1.0).abs() < 1e-14
            && (p.theta - FRAC_PI_2).abs() < 1e-14
    );
    assert_eq!(path.curvature_at(0.5), 0.0);
    assert_eq!(path.curvature_at(1.5), 1.0);
    assert_eq!(path.remaining_length(1.0), FRAC_PI_2);
    assert_eq!(path.max_abs_curvature_ahead(0.0, 0.5), 0.0);
    assert_eq!(path.max_abs_curvature_ahead(0.5, 0.6), 1.0);
    assert!(path.max_gap() < 1e-15);
    // A pose 0.2 m to the right of the straight part, heading 0.1 rad left.
    let pr = path.project(Pose2::new(0.4, -0.2, 0.1), None);
    assert!((pr.s - 0.4).abs() < 1e-12 && (pr.lateral_error + 0.2).abs() < 1e-12);
    assert!((pr.heading_error - 0.1).abs() < 1e-12);
    // Inside the arc (towards its centre at (1, 1)), at 45°: lateral error +0.3 (left).
    let q = Pose2::new(
        1.0 + 0.7 * (PI / 4.0).sin(),
        1.0 - 0.7 * (PI / 4.0).cos(),
        PI / 4.0,
    );
    for hint in [None, Some(1.5), Some(0.0)] {
        let pr = path.project(q, hint);
        assert!(
            (pr.s - (1.0 + PI / 4.0)).abs() < 1e-9,
            "hint {hint:?}: s {}",
            pr.s
        );
        assert!((pr.lateral_error - 0.3).abs() < 1e-9 && pr.heading_error.abs() < 1e-9);
        assert_eq!(pr.segment, 1);
    }
    // Beyond the end: the end point.
    let pr = path.project(Pose2::new(2.0, 3.0, 0.0), None);
    assert!((pr.s - path.length()).abs() < 1e-12);
}

#[test]
fn path_rejects_empty_and_bad_segments() {
    assert!(matches!(
        ClothoidPath::new(vec![]),
        Err(PathError::EmptyPath)
    ));
    let bad = ClothoidSegment {
        x0: 0.0,
        y0: 0.0,
        theta0: 0.0,
        kappa0: f64::NAN,
        dkappa: 0.0,
        length: 1.0,
    };
    assert!(matches!(
        ClothoidPath::new(vec![bad]),
        Err(PathError::InvalidSegment { index: 0, .. })
    ));
    let zero = ClothoidSegment {
        length: 0.0,
        kappa0: 0.0,
        ..bad
    };
    assert!(matches!(
        ClothoidPath::new(vec![zero]),
        Err(PathError::InvalidSegment { .. })
    ));
}

#[test]
fn sampling_ends_at_the_path_end() {
    let path = arc_path();
    let samples = path.sample(0.25).expect("samples");
    assert_eq!(samples[0].s, 0.0);
    assert!((samples[samples.len() - 1].s - path.length()).abs() < 1e-15);
    assert!(samples.windows(2).all(|w| w[1].s > w[0].s));
    assert!(path.sample(0.0).is_err());
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), ..ProptestConfig::default() })]

        #[test]
        fn g1_closes_every_random_case(
            x0 in -5.0f64..5.0, y0 in -5.0f64..5.0, th0 in -PI..PI,
            x1 in -5.0f64..5.0, y1 in -5.0f64..5.0, th1 in -PI..PI,
        ) {
            let p0 = Point2::new(x0, y0);
            let p1 = Point2::new(x1, y1);
            prop_assume!(p0.distance(p1) > 1e-3);
            let fit = fit_g1(p0, th0, p1, th1).expect("fit");
            let seg = fit.segment;
            prop_assert!(seg.end_point().distance(p1) < 1e-10, "closure {}", seg.end_point().distance(p1));
            prop_assert!(footsteps_core::angle_diff(seg.theta1(), th1).abs() < 1e-10);
            prop_assert!(fit.iterations <= 10);
        }

        #[test]
        fn projection_recovers_s_and_lateral_offset(
            k0 in -1.0f64..1.0, dk in -0.5f64..0.5, len in 0.5f64..3.0,
            frac in 0.05f64..0.95, offset in -0.3f64..0.3, yaw in -0.5f64..0.5,
        ) {
            // Two joined segments; offset a point on the path along its normal.
            let a = ClothoidSegment { x0: 0.0, y0: 0.0, theta0: 0.2, kappa0: k0, dkappa: dk, length: len };
            let end = a.end_point();
            let b = ClothoidSegment { x0: end.x, y0: end.y, theta0: a.theta1(), kappa0: a.kappa1(), dkappa: -dk, length: len };
            let path = ClothoidPath::new(vec![a, b]).expect("path");
            let s = frac * path.length();
            // Stay inside the radius of curvature so the closest point is unique.
            let kmax = path.max_abs_curvature_ahead(0.0, path.length());
            prop_assume!(offset.abs() * kmax < 0.5);
            // And keep the path from curling back near itself (total turning < 2 rad).
            let turning: f64 = (0..100)
                .map(|k| (path.heading_at((k + 1) as f64 * path.length() / 100.0) - path.heading_at(k as f64 * path.length() / 100.0)).abs())
                .sum();
            prop_assume!(turning < 2.0);
            let on = path.pose_at(s);
            let q = on.position() + Point2::from_angle(path.heading_at(s) + FRAC_PI_2) * offset;
            for hint in [None, Some(s - 0.2), Some(s + 0.3)] {
                let pr = path.project(Pose2::from_point(q, on.theta + yaw), hint);
                prop_assert!((pr.s - s).abs() < 1e-8, "hint {:?}: s {} vs {}", hint, pr.s, s);
                prop_assert!((pr.lateral_error - offset).abs() < 1e-9);
                prop_assert!((pr.heading_error - yaw).abs() < 1e-8);
            }
        }
    }
}
