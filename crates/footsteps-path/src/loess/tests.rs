//! LOESS against statsmodels, and the incremental form against the batch form.

use super::*;

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("f64"))
        .collect()
}

#[test]
fn matches_statsmodels_on_the_walk() {
    let text = include_str!("../../../../testdata/path/loess_walk.json");
    let r: serde_json::Value = serde_json::from_str(text).expect("json");
    let (t, x, y) = (floats(&r["t"]), floats(&r["x"]), floats(&r["y"]));
    let params = LoessParams {
        frac: r["params"]["frac"].as_f64().expect("frac"),
        iterations: 3,
    };
    assert_eq!(neighbour_count(params.frac, t.len()), 20);
    let (sx, sy) = lowess_xy(&t, &x, &y, &params).expect("lowess");
    let (wx, wy) = (floats(&r["x_smooth"]), floats(&r["y_smooth"]));
    let mut worst: f64 = 0.0;
    for i in 0..t.len() {
        worst = worst.max((sx[i] - wx[i]).abs()).max((sy[i] - wy[i]).abs());
    }
    assert!(worst < 1e-9, "max deviation from statsmodels {worst:e}");
}

#[test]
fn a_straight_line_is_kept_and_bad_input_is_an_error() {
    let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
    let y: Vec<f64> = t.iter().map(|v| 3.0 - 2.0 * v).collect();
    let s = lowess(
        &t,
        &y,
        &LoessParams {
            frac: 0.3,
            iterations: 2,
        },
    )
    .expect("line");
    for (a, b) in s.iter().zip(&y) {
        assert!((a - b).abs() < 1e-12);
    }
    let p = LoessParams::default();
    assert!(matches!(
        lowess(&[0.0, 1.0], &[1.0], &p),
        Err(PathError::LengthMismatch { .. })
    ));
    assert!(matches!(
        lowess(&[0.0, 0.0], &[1.0, 2.0], &p),
        Err(PathError::TimeNotIncreasing { index: 1, .. })
    ));
    assert!(matches!(
        lowess(&[0.0, 1.0], &[1.0, f64::NAN], &p),
        Err(PathError::NonFinite {
            what: "y",
            index: 1,
            ..
        })
    ));
    assert!(matches!(
        lowess(&[], &[], &p),
        Err(PathError::TooFewPoints { .. })
    ));
    assert!(matches!(
        lowess(
            &[0.0],
            &[1.0],
            &LoessParams {
                frac: 1.5,
                iterations: 0
            }
        ),
        Err(PathError::InvalidParameter { .. })
    ));
    assert_eq!(lowess(&[0.0], &[4.0], &p).expect("one sample"), vec![4.0]);
}

#[test]
fn robustness_ignores_an_outlier() {
    let t: Vec<f64> = (0..40).map(|i| i as f64).collect();
    let mut y: Vec<f64> = t.iter().map(|v| 0.1 * v).collect();
    y[20] = 50.0;
    let plain = lowess(
        &t,
        &y,
        &LoessParams {
            frac: 0.3,
            iterations: 0,
        },
    )
    .expect("plain");
    let robust = lowess(
        &t,
        &y,
        &LoessParams {
            frac: 0.3,
            iterations: 3,
        },
    )
    .expect("robust");
    assert!((plain[21] - 2.1).abs() > 1.0);
    assert!((robust[21] - 2.1).abs() < 1e-9, "robust {}", robust[21]);
}

fn noisy_walk(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    // Deterministic pseudo-noise (no RNG needed for a smoothing test).
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.05).collect();
    let x = t
        .iter()
        .enumerate()
        .map(|(i, v)| 1.2 * v + 0.03 * ((i * 7919 % 101) as f64 / 50.0 - 1.0))
        .collect();
    let y = t
        .iter()
        .enumerate()
        .map(|(i, v)| (0.3 * v).sin() + 0.03 * ((i * 104729 % 97) as f64 / 48.0 - 1.0))
        .collect();
    (t, x, y)
}

#[test]
fn incremental_emits_its_window_batch_values() {
    let params = IncrementalLoessParams {
        neighbours: 12,
        iterations: 3,
        window: 40,
        lag: 6,
    };
    let mut inc = IncrementalLoess::new(params).expect("params");
    let (t, x, y) = noisy_walk(200);
    for n in 1..=t.len() {
        let out = inc.push(t[n - 1], x[n - 1], y[n - 1]).expect("push");
        let lo = n.saturating_sub(params.window);
        let bx = lowess_k(&t[lo..n], &x[lo..n], params.neighbours, params.iterations);
        let by = lowess_k(&t[lo..n], &y[lo..n], params.neighbours, params.iterations);
        if n > params.lag {
            let p = out.expect("one emitted per append");
            assert_eq!(p.index, n - 1 - params.lag);
            assert_eq!((p.x, p.y), (bx[p.index - lo], by[p.index - lo]));
        } else {
            assert!(out.is_none());
        }
        for p in inc.provisional() {
            assert_eq!((p.x, p.y), (bx[p.index - lo], by[p.index - lo]));
        }
        assert_eq!(inc.provisional().len(), n.min(params.lag));
        if n <= params.window {
            // While the window holds the whole series this is the whole-series batch fit.
            let full = lowess_k(&t[..n], &x[..n], params.neighbours, params.iterations);
            assert_eq!(bx, full);
        }
    }
}

#[test]
fn incremental_without_robustness_equals_the_whole_series_batch() {
    let k = 10;
    let params = IncrementalLoessParams {
        neighbours: k,
        iterations: 0,
        window: 2 * k,
        lag: k - 1,
    };
    let mut inc = IncrementalLoess::new(params).expect("params");
    let (t, x, y) = noisy_walk(300);
    let full_x = lowess_k(&t, &x, k, 0);
    let full_y = lowess_k(&t, &y, k, 0);
    let mut emitted = 0;
    for i in 0..t.len() {
        if let Some(p) = inc.push(t[i], x[i], y[i]).expect("push") {
            assert!(
                (p.x - full_x[p.index]).abs() < 1e-12 && (p.y - full_y[p.index]).abs() < 1e-12,
                "index {}",
                p.index
            );
            emitted += 1;
        }
    }
    assert_eq!(emitted, t.len() - (k - 1));
}

#[test]
fn incremental_with_robustness_stays_close_to_the_whole_series_batch() {
    let params = IncrementalLoessParams::default();
    let mut inc = IncrementalLoess::new(params).expect("params");
    let (t, x, y) = noisy_walk(400);
    let full = lowess_k(&t, &x, params.neighbours, params.iterations);
    let full_y = lowess_k(&t, &y, params.neighbours, params.iterations);
    let mut worst: f64 = 0.0;
    for i in 0..t.len() {
        if let Some(p) = inc.push(t[i], x[i], y[i]).expect("push") {
            worst = worst
                .max((p.x - full[p.index]).abs())
                .max((p.y - full_y[p.index]).abs());
        }
    }
    // Different medians, same neighbourhoods: millimetres at most on 3 cm noise.
    assert!(worst < 5e-3, "worst {worst:e}");
    assert!(matches!(
        inc.push(t[0], 0.0, 0.0),
        Err(PathError::TimeNotIncreasing { .. })
    ));
    assert!(IncrementalLoess::new(IncrementalLoessParams { lag: 60, ..params }).is_err());
}
