//! The filters on the reference walk (anchors §3): 5 m straight, a 90° left turn of radius
//! 1.5 m, 5 m straight, 1.2 m/s, 20 Hz, σ = 0.05 m. Reference RMSEs (m): raw 0.0659,
//! CV 0.0342, unicycle 0.0321, GPB1 0.0333, IMM 0.0320.
#![allow(clippy::unwrap_used)]

use footsteps_core::{Point2, Timestamp};
use footsteps_estimation::filter::{
    FilterMethod, LeaderEstimate, LeaderFilter, LeaderFilterParams,
};

struct Row {
    t: f64,
    meas: Point2,
    truth: Point2,
    segment: String,
}

fn walk() -> Vec<Row> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../testdata/estimation/filters/walk.csv"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[..3], ["t", "x_meas", "y_meas"]);
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let n = |i: usize| f[i].parse::<f64>().unwrap();
            Row {
                t: n(0),
                meas: Point2::new(n(1), n(2)),
                truth: Point2::new(n(3), n(4)),
                segment: f[8].to_string(),
            }
        })
        .collect()
}

/// Runs a method over the walk; the estimates of rows 2..n−1 (rows 0 and 1 initialise).
fn run(method: FilterMethod) -> Vec<LeaderEstimate> {
    let mut filter = LeaderFilter::new(LeaderFilterParams {
        method,
        ..LeaderFilterParams::default()
    })
    .unwrap();
    let rows = walk();
    let mut out = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let e = filter
            .update(Timestamp::from_secs_f64(r.t), r.meas)
            .unwrap();
        match i {
            0 => assert!(e.is_none()),
            1 => assert!(e.is_some()),
            _ => out.push(e.unwrap()),
        }
    }
    out
}

fn rmse(pairs: impl Iterator<Item = (Point2, Point2)>) -> f64 {
    let (sum, n) = pairs.fold((0.0, 0usize), |(s, n), (a, b)| {
        (s + (a - b).norm_squared(), n + 1)
    });
    (sum / n as f64).sqrt()
}

fn rmse_of(est: &[LeaderEstimate], segment: Option<&str>) -> f64 {
    let rows = walk();
    rmse(
        est.iter()
            .zip(&rows[2..])
            .filter(|(_, r)| segment.is_none_or(|s| r.segment == s))
            .map(|(e, r)| (e.position, r.truth)),
    )
}

fn mean_mu_unicycle(est: &[LeaderEstimate], segment: &str) -> f64 {
    let rows = walk();
    let v: Vec<f64> = est
        .iter()
        .zip(&rows[2..])
        .filter(|(_, r)| r.segment == segment)
        .map(|(e, _)| e.model_probabilities.unicycle)
        .collect();
    v.iter().sum::<f64>() / v.len() as f64
}

struct Report {
    total: f64,
    segments: [f64; 3],
    mu_unicycle: [f64; 3],
}

const SEGMENTS: [&str; 3] = ["straight1", "turn", "straight2"];

fn report(method: FilterMethod) -> Report {
    let e = run(method);
    let r = Report {
        total: rmse_of(&e, None),
        segments: SEGMENTS.map(|s| rmse_of(&e, Some(s))),
        mu_unicycle: SEGMENTS.map(|s| mean_mu_unicycle(&e, s)),
    };
    println!(
        "{method:?}: RMSE {:.4} m; per segment {:.4} / {:.4} / {:.4}; mean mu_unicycle {:.3} / {:.3} / {:.3}",
        r.total,
        r.segments[0],
        r.segments[1],
        r.segments[2],
        r.mu_unicycle[0],
        r.mu_unicycle[1],
        r.mu_unicycle[2]
    );
    r
}

#[test]
fn raw_measurements_have_the_reference_error() {
    let rows = walk();
    assert_eq!(rows.len(), 206);
    let raw = rmse(rows[2..].iter().map(|r| (r.meas, r.truth)));
    assert!((raw - 0.0659).abs() < 5e-4, "{raw}");
}

#[test]
fn cv_kalman_reproduces_the_reference() {
    let r = report(FilterMethod::ConstantVelocity);
    assert!(r.total <= 0.035, "{}", r.total);
    assert!((r.total - 0.0342).abs() < 1e-4, "{}", r.total);
}

#[test]
fn unicycle_ekf_reproduces_the_reference() {
    let r = report(FilterMethod::Unicycle);
    assert!((r.total - 0.0321).abs() < 1e-4, "{}", r.total);
}

#[test]
fn gpb1_beats_the_bound_and_stays_near_the_better_model() {
    let cv = report(FilterMethod::ConstantVelocity).total;
    let uni = report(FilterMethod::Unicycle).total;
    let g = report(FilterMethod::Gpb1);
    assert!(g.total <= 0.034, "{}", g.total);
    assert!(
        g.total <= 1.05 * cv.min(uni),
        "GPB1 {} vs CV {cv} / unicycle {uni}",
        g.total
    );
    // The reference's GPB1 gives 0.0333; ours mixes the unicycle start in its own space.
    assert!((g.total - 0.0333).abs() < 1e-3, "{}", g.total);
    // GPB1 restarts both models from one Gaussian, so their likelihoods differ little and
    // the probabilities barely move (reference 0.50 / 0.51 / 0.50); only their order
    // and their staying near one half are robust.
    assert!(
        g.mu_unicycle[1] > g.mu_unicycle[0] && g.mu_unicycle[1] > g.mu_unicycle[2],
        "{:?}",
        g.mu_unicycle
    );
    assert!(
        g.mu_unicycle.iter().all(|m| (m - 0.5).abs() < 0.05),
        "{:?}",
        g.mu_unicycle
    );
}

#[test]
fn imm_reproduces_the_reference_and_favours_the_unicycle_in_the_turn() {
    let r = report(FilterMethod::Imm);
    assert!((r.total - 0.0320).abs() < 1e-4, "{}", r.total);
    for (got, want) in r.segments.iter().zip([0.0351, 0.0358, 0.0265]) {
        assert!((got - want).abs() < 3e-4, "{:?}", r.segments);
    }
    // Reference means of mu_unicycle: 0.46 / 0.65 / 0.48.
    let [s1, turn, s2] = r.mu_unicycle;
    assert!(
        turn > 0.6 && turn > s1 + 0.1 && turn > s2 + 0.1,
        "{:?}",
        r.mu_unicycle
    );
    assert!(s1 < 0.5 && s2 < 0.5, "{:?}", r.mu_unicycle);
}

#[test]
fn the_exact_init_covariance_is_an_option() {
    let params = LeaderFilterParams {
        method: FilterMethod::ConstantVelocity,
        init_cross_covariance: true,
        ..LeaderFilterParams::default()
    };
    let mut filter = LeaderFilter::new(params).unwrap();
    let rows = walk();
    let est: Vec<_> = rows
        .iter()
        .filter_map(|r| {
            filter
                .update(Timestamp::from_secs_f64(r.t), r.meas)
                .unwrap()
        })
        .skip(1)
        .collect();
    let total = rmse_of(&est, None);
    assert!((total - 0.0341).abs() < 1e-4, "{total}");
}

#[test]
fn a_dropout_is_bridged_by_prediction_only_steps() {
    let rows = walk();
    for method in [
        FilterMethod::ConstantVelocity,
        FilterMethod::Unicycle,
        FilterMethod::Gpb1,
        FilterMethod::Imm,
    ] {
        let mut filter = LeaderFilter::new(LeaderFilterParams {
            method,
            ..LeaderFilterParams::default()
        })
        .unwrap();
        let (mut sigma_before, mut sigma_end, mut worst) = (0.0, 0.0, 0.0f64);
        for (i, r) in rows.iter().enumerate() {
            let stamp = Timestamp::from_secs_f64(r.t);
            // 1 s without measurements in the middle of the turn.
            let dropout = (100..120).contains(&i);
            let e = if dropout {
                filter.predict(stamp)
            } else {
                filter.update(stamp, r.meas)
            }
            .unwrap();
            let Some(e) = e else { continue };
            assert_eq!(e.measured, !dropout);
            if i == 99 {
                sigma_before = e.position_sigma_m;
            }
            if i == 119 {
                sigma_end = e.position_sigma_m;
            }
            if dropout {
                worst = worst.max(e.position.distance(r.truth));
            }
            assert!(!e.fault, "{method:?} faulted at row {i}");
        }
        println!(
            "{method:?}: sigma {sigma_before:.3} -> {sigma_end:.3} m over the dropout, worst error {worst:.3} m"
        );
        assert!(sigma_end > 3.0 * sigma_before, "{method:?}");
        // The CV model runs straight on through the turn (0.70 m off); the unicycle
        // carries the turn (0.09 m), the mixtures lie in between, and only they stay
        // within twice their own predicted uncertainty.
        let bound = match method {
            FilterMethod::ConstantVelocity => 0.8,
            FilterMethod::Unicycle => 0.15,
            FilterMethod::Imm => 0.3,
            FilterMethod::Gpb1 => 0.45,
        };
        assert!(worst < bound, "{method:?}: {worst}");
        if method != FilterMethod::ConstantVelocity {
            assert!(
                worst < 2.0 * sigma_end,
                "{method:?}: {worst} vs sigma {sigma_end}"
            );
        }
        let last = filter.estimate().unwrap();
        assert!(last.position.distance(rows[205].truth) < 0.1);
    }
}

#[test]
fn irregular_sampling_is_handled_from_the_timestamps() {
    // Keep a deterministic, irregular subset of the rows (dt from 0.05 to 0.2 s).
    let rows = walk();
    let kept: Vec<&Row> = rows
        .iter()
        .enumerate()
        .filter(|(i, _)| i < &2 || (i * 7) % 10 < 6)
        .map(|(_, r)| r)
        .collect();
    assert!(kept.len() < 140);
    for method in [
        FilterMethod::ConstantVelocity,
        FilterMethod::Unicycle,
        FilterMethod::Gpb1,
        FilterMethod::Imm,
    ] {
        let mut filter = LeaderFilter::new(LeaderFilterParams {
            method,
            ..LeaderFilterParams::default()
        })
        .unwrap();
        let mut pairs = Vec::new();
        for r in &kept {
            if let Some(e) = filter
                .update(Timestamp::from_secs_f64(r.t), r.meas)
                .unwrap()
            {
                pairs.push((e.position, r.truth));
            }
        }
        let raw = rmse(kept[2..].iter().map(|r| (r.meas, r.truth)));
        let got = rmse(pairs.into_iter().skip(1));
        println!("{method:?}: irregular RMSE {got:.4} m (raw {raw:.4} m)");
        assert!(
            got < 0.7 * raw && got < 0.045,
            "{method:?}: {got} vs raw {raw}"
        );
    }
}
