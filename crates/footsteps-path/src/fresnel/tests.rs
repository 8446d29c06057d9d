//! Fresnel integrals against 30-digit mpmath values (`testdata/path/fresnel_mpmath.json`).

use super::*;

fn reference() -> serde_json::Value {
    let text = include_str!("../../../../testdata/path/fresnel_mpmath.json");
    serde_json::from_str(text).expect("valid reference JSON")
}

fn rows(v: &serde_json::Value, key: &str) -> Vec<Vec<f64>> {
    v[key]
        .as_array()
        .expect("array")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("row")
                .iter()
                .map(|x| x.as_f64().expect("number"))
                .collect()
        })
        .collect()
}

#[test]
fn fresnel_cs_matches_mpmath() {
    let r = reference();
    for row in rows(&r, "fresnel_cs") {
        let (c, s) = fresnel_cs(row[0]);
        // The phase π x²/2 carries a relative rounding of 1e-16, so allow ~x² ulps.
        let tol = 2e-15 * (1.0 + row[0] * row[0]);
        assert!(
            (c - row[1]).abs() < tol,
            "C({}) = {c}, want {}",
            row[0],
            row[1]
        );
        assert!(
            (s - row[2]).abs() < tol,
            "S({}) = {s}, want {}",
            row[0],
            row[2]
        );
    }
}

#[test]
fn generalized_fresnel_matches_mpmath_in_both_regimes() {
    let r = reference();
    let mut worst: f64 = 0.0;
    for row in rows(&r, "generalized") {
        let (a, b, c) = (row[0], row[1], row[2]);
        let (xs, ys) = generalized_fresnel(a, b, c);
        let (x0, y0) = generalized_fresnel_0(a, b, c);
        // The phase b²/(2a) is only as exact as its inputs: scale the tolerance with it.
        let tol0 = 4e-15 * (1.0 + b * b / a.abs().max(1.0) + a.abs());
        for k in 0..3 {
            // In the large-a regime the recurrences for X_1, X_2 amplify by |b/a| per step.
            let amplification = if a.abs() >= 1.0 {
                (1.0 + (b / a).abs()).powi(k as i32)
            } else {
                1.0
            };
            let tol = tol0 * amplification;
            let ex = (xs[k] - row[3 + 2 * k]).abs();
            let ey = (ys[k] - row[4 + 2 * k]).abs();
            worst = worst.max(ex).max(ey);
            assert!(
                ex < tol && ey < tol,
                "a={a} b={b} c={c} k={k}: X {} vs {}, Y {} vs {}",
                xs[k],
                row[3 + 2 * k],
                ys[k],
                row[4 + 2 * k]
            );
        }
        assert!((x0 - xs[0]).abs() < 1e-15 && (y0 - ys[0]).abs() < 1e-15);
    }
    assert!(worst < 1e-9, "worst {worst}");
}

#[test]
fn taylor_table_agrees_with_the_series_and_the_continued_fraction() {
    for k in 0..=1250 {
        let x = 6.25 * k as f64 / 1250.0 * 0.99999;
        let (c1, s1) = fresnel_from_table(x);
        let (c2, s2) = if x < 1.5 {
            fresnel_series(x)
        } else {
            fresnel_continued_fraction(x)
        };
        assert!(
            (c1 - c2).abs() < 3e-15 && (s1 - s2).abs() < 3e-15,
            "x = {x}: {c1} {s1} vs {c2} {s2}"
        );
    }
}

#[test]
fn fresnel_limits_and_symmetry() {
    assert_eq!(fresnel_cs(0.0), (0.0, 0.0));
    let (c, s) = fresnel_cs(f64::INFINITY);
    assert_eq!((c, s), (0.5, 0.5));
    let (c1, s1) = fresnel_cs(2.7);
    let (c2, s2) = fresnel_cs(-2.7);
    assert_eq!((c1, s1), (-c2, -s2));
    let (c, _) = fresnel_cs(f64::NAN);
    assert!(c.is_nan());
}
