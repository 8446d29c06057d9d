//! Full-precision agreement with the Python anchors (Bertolazzi's Clothoids 2.0.33 via
//! `anchors/clothoid_g2.py testcases`), stored in `testdata/path/anchor/`.

use footsteps_core::Point2;
use footsteps_path::{SplineEnds, SplineParams, fit_g1, fit_spline};
use serde_json::Value;

fn load(name: &str) -> Value {
    let path = format!(
        "{}/../../testdata/path/anchor/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    serde_json::from_str(&std::fs::read_to_string(&path).expect("read anchor file")).expect("json")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("f64"))
        .collect()
}

#[test]
fn g1_agrees_with_the_library_to_1e12_on_all_27_cases() {
    let out = load("g1_cases_out.json");
    let results = out["results"].as_array().expect("results");
    assert_eq!(results.len(), 27);
    for r in results {
        let i = floats(&r["input"]);
        let fit =
            fit_g1(Point2::new(i[0], i[1]), i[2], Point2::new(i[3], i[4]), i[5]).expect("fit");
        let s = fit.segment;
        for (name, got) in [
            ("length", s.length),
            ("kappa0", s.kappa0),
            ("dkappa", s.dkappa),
            ("kappa1", s.kappa1()),
        ] {
            let want = r[name].as_f64().expect("value");
            let rel = (got - want).abs() / want.abs().max(1.0);
            assert!(rel < 1e-12, "{}: {name} {got} vs {want}", r["name"]);
        }
    }
}

fn spline_case(file: &str) -> (Value, Vec<Point2>) {
    let out = load(file);
    let xs = floats(&out["input"]["x"]);
    let ys = floats(&out["input"]["y"]);
    let pts = xs
        .iter()
        .zip(&ys)
        .map(|(&x, &y)| Point2::new(x, y))
        .collect();
    (out, pts)
}

fn check_spline(out: &Value, fit: &footsteps_path::SplineFit) {
    let want = floats(&out["theta"]);
    for (j, (a, b)) in fit.theta.iter().zip(&want).enumerate() {
        assert!((a - b).abs() < 1e-10, "node {j}: {a} vs {b}");
    }
    let total = out["total_length"].as_f64().expect("length");
    assert!((fit.path.length() - total).abs() < 1e-10);
    // Every sample [s, x, y, theta, kappa] of the library's evaluation.
    for row in out["samples"].as_array().expect("samples") {
        let r = floats(row);
        let p = fit.path.sample_at(r[0]);
        assert!(
            (p.x - r[1]).abs() < 1e-10 && (p.y - r[2]).abs() < 1e-10,
            "s = {}",
            r[0]
        );
        assert!(
            (p.theta - r[3]).abs() < 1e-10 && (p.kappa - r[4]).abs() < 1e-9,
            "s = {}",
            r[0]
        );
    }
}

#[test]
fn p1_splines_agree_with_the_library_on_angles_and_samples() {
    let (out, pts) = spline_case("spline_P1_th0_0_th1_0.3.json");
    let ends = SplineEnds::Clamped {
        theta_start: Some(0.0),
        theta_end: Some(0.3),
    };
    check_spline(
        &out,
        &fit_spline(&pts, ends, &SplineParams::default()).expect("fit"),
    );
    let (out, pts) = spline_case("spline_P1_guess_ends.json");
    let ends = SplineEnds::Clamped {
        theta_start: None,
        theta_end: None,
    };
    let fit = fit_spline(&pts, ends, &SplineParams::default()).expect("fit");
    let guess = floats(&out["theta_guess"]);
    for (a, b) in fit.theta_guess.iter().zip(&guess) {
        assert!((a - b).abs() < 1e-14);
    }
    check_spline(&out, &fit);
}

#[test]
fn p2_ellipse_agrees_with_the_library() {
    let (out, pts) = spline_case("spline_P2_ellipse.json");
    check_spline(
        &out,
        &fit_spline(&pts, SplineEnds::Cyclic, &SplineParams::default()).expect("fit"),
    );
}
