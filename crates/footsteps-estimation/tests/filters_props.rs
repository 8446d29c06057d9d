//! Invariants and bad input of the filters: covariances stay symmetric positive definite
//! over random measurement sequences and time steps; bad input is a typed error that
//! leaves the filter unchanged; the fault monitor latches.
#![allow(clippy::unwrap_used)]

use footsteps_core::{Point2, Timestamp};
use footsteps_estimation::filter::{
    CvKalman, CvParams, FaultMonitor, FaultParams, FilterError, FilterMethod, LeaderFilter,
    LeaderFilterParams, Matrix5, UnicycleEkf, UnicycleParams, Vector5, max_position_sigma,
};
use nalgebra::{Matrix2, Matrix4, SMatrix, Vector2, Vector4};
use proptest::prelude::*;

const METHODS: [FilterMethod; 4] = [
    FilterMethod::ConstantVelocity,
    FilterMethod::Unicycle,
    FilterMethod::Gpb1,
    FilterMethod::Imm,
];

fn filter(method: FilterMethod) -> LeaderFilter {
    LeaderFilter::new(LeaderFilterParams {
        method,
        ..LeaderFilterParams::default()
    })
    .unwrap()
}

fn is_spd<const N: usize>(m: &SMatrix<f64, N, N>) -> bool {
    m.iter().all(|v| v.is_finite())
        && (m - m.transpose()).abs().max() <= 1e-12 * m.abs().max()
        && m.cholesky().is_some()
}

fn is_psd(m: &Matrix4<f64>) -> bool {
    let e = m.symmetric_eigenvalues();
    e.iter().all(|v| *v >= -1e-9 * m.abs().max())
}

/// One step of a random sequence: time step, and an optional measurement.
#[derive(Debug, Clone)]
struct Step {
    dt: f64,
    z: Option<(f64, f64)>,
    sigma: f64,
}

fn step_strategy() -> impl Strategy<Value = Step> {
    (
        prop_oneof![4 => 0.01..0.2f64, 1 => 1e-4..0.01f64, 1 => 0.2..3.0f64],
        prop_oneof![5 => (-30.0..30.0f64, -30.0..30.0f64).prop_map(Some), 1 => Just(None)],
        prop_oneof![3 => Just(0.05), 1 => 0.001..1.0f64],
    )
        .prop_map(|(dt, z, sigma)| Step { dt, z, sigma })
}

/// Found by the property test below: a 44 m jump within 0.1 ms, then 2.45 s without a
/// measurement, drove the unicycle's heading and turn-rate variances to a near-perfect
/// correlation (its process noise reaches both through one turn-acceleration term), and
/// the covariance lost its Cholesky factor.
#[test]
fn an_absurd_jump_leaves_every_covariance_positive_definite() {
    let steps = [
        (0.01, -18.971176301110415, 0.05),
        (0.0001, 25.53619255741636, 0.01071573446859907),
        (2.4512895230830076, 0.0, 0.05),
    ];
    for method in METHODS {
        let mut f = filter(method);
        let mut t = Timestamp::from_secs_f64(100.0);
        for (k, (dt, y, sigma)) in steps.into_iter().enumerate() {
            t = t.add_secs(dt);
            let r = Matrix2::identity() * sigma * sigma;
            f.update_with_covariance(t, Point2::new(0.0, y), r).unwrap();
            if let Some((cv, uni, _)) = f.model_states() {
                assert!(
                    is_spd(&cv.covariance),
                    "{method:?} step {k}: {}",
                    cv.covariance
                );
                assert!(
                    is_spd(&uni.covariance),
                    "{method:?} step {k}: {}",
                    uni.covariance
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha, ..ProptestConfig::default() })]

    #[test]
    fn covariances_stay_symmetric_positive_definite(steps in proptest::collection::vec(step_strategy(), 2..80), walk in any::<bool>()) {
        for method in METHODS {
            let mut f = filter(method);
            let mut t = Timestamp::from_secs_f64(100.0);
            let mut p = Point2::new(0.0, 0.0);
            for (k, s) in steps.iter().enumerate() {
                t = t.add_secs(s.dt);
                let e = match s.z {
                    // Either a plausible walk (small moves) or arbitrary jumps.
                    Some((x, y)) => {
                        p = if walk { p + Point2::new(x, y) * 0.01 } else { Point2::new(x, y) };
                        let r = Matrix2::identity() * s.sigma * s.sigma;
                        f.update_with_covariance(t, p, r).unwrap()
                    }
                    None => f.predict(t).unwrap(),
                };
                let Some(e) = e else { continue };
                prop_assert!(e.position.is_finite() && e.velocity.is_finite(), "{method:?} step {k}");
                let pos = e.position_covariance();
                prop_assert!(is_spd(&pos), "{method:?} step {k}: {pos}");
                // The unicycle's CV-space covariance is singular at standstill (no speed
                // uncertainty across the heading), so it is only semi-definite there.
                if method == FilterMethod::Unicycle {
                    prop_assert!(is_psd(&e.covariance), "{method:?} step {k}: {}", e.covariance);
                } else {
                    prop_assert!(is_spd(&e.covariance), "{method:?} step {k}: {}", e.covariance);
                }
                let (cv, uni, mu) = f.model_states().unwrap();
                prop_assert!(is_spd(&cv.covariance), "{method:?} step {k}: {}", cv.covariance);
                prop_assert!(is_spd(&uni.covariance), "{method:?} step {k}: {}", uni.covariance);
                prop_assert!((mu[0] + mu[1] - 1.0).abs() < 1e-12 && mu.iter().all(|m| (0.0..=1.0).contains(m)));
                prop_assert!((e.model_probabilities.cv + e.model_probabilities.unicycle - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn single_filters_stay_spd_over_random_steps(dts in proptest::collection::vec(1e-4..2.0f64, 1..60), zs in proptest::collection::vec((-5.0..5.0f64, -5.0..5.0f64), 60)) {
        let mut cv = CvKalman::new(Vector4::zeros(), Matrix4::identity(), CvParams::default());
        let mut p0 = Matrix5::identity();
        p0[(3, 3)] = 0.5;
        let mut uni = UnicycleEkf::new(Vector5::new(0.0, 0.0, 0.3, 1.0, 0.2), p0, UnicycleParams::default());
        let r = Matrix2::identity() * 0.0025;
        for (dt, (x, y)) in dts.iter().zip(&zs) {
            cv.predict(*dt).unwrap();
            uni.predict(*dt).unwrap();
            prop_assert!(is_spd(&cv.covariance) && is_spd(&uni.covariance));
            cv.update(Vector2::new(*x, *y), r).unwrap();
            uni.update(Vector2::new(*x, *y), r).unwrap();
            prop_assert!(is_spd(&cv.covariance) && is_spd(&uni.covariance));
            prop_assert!(uni.state[3] >= 0.0 && uni.state[2].abs() <= std::f64::consts::PI);
        }
    }
}

/// A filter tracking a straight walk for 1 s.
fn tracking(method: FilterMethod) -> (LeaderFilter, Timestamp) {
    let mut f = filter(method);
    let mut t = Timestamp::from_secs_f64(5.0);
    for k in 0..20 {
        f.update(t, Point2::new(0.06 * k as f64, 0.0)).unwrap();
        t = t.add_secs(0.05);
    }
    (f, t)
}

#[test]
fn nan_and_infinite_measurements_are_typed_errors_and_change_nothing() {
    for method in METHODS {
        let (mut f, t) = tracking(method);
        let before = f.clone();
        for bad in [Point2::new(f64::NAN, 0.0), Point2::new(0.0, f64::INFINITY)] {
            let err = f.update(t, bad).unwrap_err();
            assert!(
                matches!(err, FilterError::NonFiniteMeasurement { .. }),
                "{err}"
            );
        }
        assert_eq!(f, before);
        let err = f
            .update_with_covariance(
                t,
                Point2::new(1.2, 0.0),
                Matrix2::new(0.01, 0.0, 0.0, f64::NAN),
            )
            .unwrap_err();
        assert!(
            matches!(err, FilterError::InvalidMeasurementNoise { .. }),
            "{err}"
        );
        let err = f
            .update_with_covariance(
                t,
                Point2::new(1.2, 0.0),
                Matrix2::new(0.01, 0.02, 0.02, 0.01),
            )
            .unwrap_err();
        assert!(
            matches!(err, FilterError::InvalidMeasurementNoise { .. }),
            "{err}"
        );
        assert_eq!(f, before);
        // A good measurement afterwards works as if the bad ones never came.
        let mut reference = before.clone();
        assert_eq!(
            f.update(t, Point2::new(1.2, 0.0)).unwrap(),
            reference.update(t, Point2::new(1.2, 0.0)).unwrap()
        );
    }
    // Before initialisation too.
    let mut f = filter(FilterMethod::Gpb1);
    assert!(matches!(
        f.update(Timestamp::ZERO, Point2::new(f64::NAN, 1.0)),
        Err(FilterError::NonFiniteMeasurement { .. })
    ));
    assert!(!f.is_initialised());
}

#[test]
fn time_going_backwards_or_standing_still_is_a_typed_error() {
    for method in METHODS {
        let (mut f, t) = tracking(method);
        let last = f.estimate().unwrap().stamp;
        let before = f.clone();
        for stamp in [last, last.add_secs(-0.01), Timestamp::ZERO] {
            let err = f.update(stamp, Point2::new(1.2, 0.0)).unwrap_err();
            assert_eq!(err, FilterError::TimeNotIncreasing { stamp, last });
            assert!(err.to_string().contains("not after"), "{err}");
            assert!(f.predict(stamp).is_err());
            assert!(f.peek(stamp).is_err());
        }
        assert_eq!(f, before);
        assert!(f.update(t, Point2::new(1.2, 0.0)).unwrap().is_some());
    }
    // The second (initialising) measurement at the first one's time.
    let mut f = filter(FilterMethod::Imm);
    f.update(Timestamp::from_nanos(10), Point2::new(0.0, 0.0))
        .unwrap();
    assert!(matches!(
        f.update(Timestamp::from_nanos(10), Point2::new(0.0, 0.0)),
        Err(FilterError::TimeNotIncreasing { .. })
    ));
    assert!(matches!(
        f.predict(Timestamp::from_nanos(5)),
        Err(FilterError::TimeNotIncreasing { .. })
    ));
}

#[test]
fn single_filters_refuse_non_positive_time_steps() {
    let mut cv = CvKalman::new(Vector4::zeros(), Matrix4::identity(), CvParams::default());
    let mut uni = UnicycleEkf::new(
        Vector5::zeros(),
        Matrix5::identity(),
        UnicycleParams::default(),
    );
    for dt in [0.0, -0.05, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(cv.predict(dt), Err(FilterError::InvalidTimeStep { .. })),
            "{dt}"
        );
        assert!(
            matches!(uni.predict(dt), Err(FilterError::InvalidTimeStep { .. })),
            "{dt}"
        );
    }
    assert_eq!(cv.state, Vector4::zeros());
    assert!(matches!(
        cv.update(Vector2::new(f64::NAN, 0.0), Matrix2::identity()),
        Err(FilterError::NonFiniteMeasurement { .. })
    ));
    assert!(matches!(
        uni.update(Vector2::new(0.0, f64::NEG_INFINITY), Matrix2::identity()),
        Err(FilterError::NonFiniteMeasurement { .. })
    ));
}

#[test]
fn bad_parameters_name_their_field() {
    for (params, field) in [
        (
            LeaderFilterParams {
                p_stay: 1.0,
                ..LeaderFilterParams::default()
            },
            "p_stay",
        ),
        (
            LeaderFilterParams {
                measurement_sigma_m: -1.0,
                ..LeaderFilterParams::default()
            },
            "measurement_sigma_m",
        ),
        (
            LeaderFilterParams {
                cv: CvParams { q: f64::NAN },
                ..LeaderFilterParams::default()
            },
            "cv.q",
        ),
        (
            LeaderFilterParams {
                initial_cv_probability: 0.0,
                ..LeaderFilterParams::default()
            },
            "initial_cv_probability",
        ),
    ] {
        let err = LeaderFilter::new(params).unwrap_err().to_string();
        assert!(err.contains(field), "{err}");
    }
}

#[test]
fn the_first_measurement_only_waits_and_a_long_gap_restarts_initialisation() {
    let mut f = filter(FilterMethod::Gpb1);
    assert_eq!(f.predict(Timestamp::from_secs_f64(0.5)).unwrap(), None);
    assert_eq!(
        f.update(Timestamp::from_secs_f64(1.0), Point2::new(0.0, 0.0))
            .unwrap(),
        None
    );
    // 5 s later: the difference would be meaningless, so this becomes the first point.
    assert_eq!(
        f.update(Timestamp::from_secs_f64(6.0), Point2::new(3.0, 0.0))
            .unwrap(),
        None
    );
    let e = f
        .update(Timestamp::from_secs_f64(6.1), Point2::new(3.1, 0.0))
        .unwrap()
        .unwrap();
    assert!((e.velocity.x - 1.0).abs() < 1e-9 && e.velocity.y.abs() < 1e-9);
    assert_eq!(e.position, Point2::new(3.1, 0.0));
    assert_eq!(e.model_probabilities.cv, 0.5);
}

#[test]
fn peek_predicts_without_changing_the_filter() {
    let (f, t) = tracking(FilterMethod::Imm);
    let before = f.clone();
    let ahead = f.peek(t.add_secs(1.0)).unwrap().unwrap();
    assert_eq!(f, before);
    let now = f.estimate().unwrap();
    // About 1.2 m/s along +x.
    assert!(
        (ahead.position.x - now.position.x - 1.2).abs() < 0.15,
        "{ahead:?}"
    );
    assert!(ahead.position_sigma_m > now.position_sigma_m);
    assert!(!ahead.measured);
}

#[test]
fn direct_initialisation_sets_the_state() {
    let mut f = filter(FilterMethod::Gpb1);
    let p = Matrix4::from_diagonal(&Vector4::new(0.01, 0.01, 0.1, 0.1));
    let e = f
        .initialise(
            Timestamp::from_secs_f64(2.0),
            Point2::new(1.0, 2.0),
            Point2::new(0.0, 1.0),
            p,
        )
        .unwrap();
    assert_eq!(e.position, Point2::new(1.0, 2.0));
    assert!((e.heading() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    let (_, uni, _) = f.model_states().unwrap();
    assert!(
        (uni.state[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-9
            && (uni.state[3] - 1.0).abs() < 1e-9
    );
    let bad = Matrix4::from_diagonal(&Vector4::new(0.01, -0.01, 0.1, 0.1));
    let err = f
        .initialise(
            Timestamp::from_secs_f64(2.0),
            Point2::new(1.0, 2.0),
            Point2::new(0.0, 1.0),
            bad,
        )
        .unwrap_err();
    assert!(
        matches!(err, FilterError::InvalidInitialState { .. }),
        "{err}"
    );
}

#[test]
fn the_fault_is_raised_after_the_bound_is_exceeded_long_enough_and_latches() {
    for method in METHODS {
        let (mut f, mut t) = tracking(method);
        let mut first_exceeding = None;
        let mut faulted_at = None;
        // A long dropout: predict at 20 Hz for 10 s.
        for _ in 0..200 {
            let e = f.predict(t).unwrap().unwrap();
            if e.position_sigma_m > 0.5 && first_exceeding.is_none() {
                first_exceeding = Some(t);
            }
            if e.fault && faulted_at.is_none() {
                faulted_at = Some(t);
            }
            t = t.add_secs(0.05);
        }
        let (first, faulted) = (first_exceeding.unwrap(), faulted_at.unwrap());
        let delay = faulted.secs_since(first);
        assert!(delay > 1.0 && delay <= 1.0 + 0.051, "{method:?}: {delay}");
        // Measurements come back: the uncertainty shrinks but the fault stays latched.
        for k in 0..20 {
            let e = f
                .update(t, Point2::new(10.0 + 0.06 * k as f64, 0.0))
                .unwrap()
                .unwrap();
            assert!(e.fault);
            t = t.add_secs(0.05);
        }
        assert!(f.estimate().unwrap().position_sigma_m < 0.1);
        f.reset();
        assert!(!f.is_faulted() && !f.is_initialised() && f.estimate().is_none());
    }
}

#[test]
fn a_short_excursion_above_the_bound_is_tolerated() {
    let mut m = FaultMonitor::new(FaultParams {
        max_position_sigma_m: 0.5,
        max_duration_s: 1.0,
    });
    let big = Matrix2::new(0.36, 0.0, 0.0, 0.01);
    let small = Matrix2::identity() * 0.01;
    let t0 = Timestamp::from_secs_f64(1.0);
    assert!(!m.observe(t0, &big));
    assert!(!m.observe(t0.add_secs(0.9), &big));
    assert!(!m.observe(t0.add_secs(1.0), &small));
    assert_eq!(m.exceeding_since(), None);
    assert!(!m.observe(t0.add_secs(1.5), &big));
    assert!(!m.observe(t0.add_secs(2.5), &big));
    assert!(m.observe(t0.add_secs(2.51), &big));
    assert_eq!(m.faulted_at(), Some(t0.add_secs(2.51)));
    // NaN covariances count as exceeding.
    let mut m = FaultMonitor::new(FaultParams::default());
    assert!(!m.observe(t0, &Matrix2::from_element(f64::NAN)));
    assert!(m.observe(t0.add_secs(1.1), &Matrix2::from_element(f64::NAN)));
}

#[test]
fn max_position_sigma_is_the_largest_axis() {
    assert!((max_position_sigma(&Matrix2::new(0.04, 0.0, 0.0, 0.01)) - 0.2).abs() < 1e-12);
    // Rotated by 45°: eigenvalues 0.05 ± 0.03.
    assert!(
        (max_position_sigma(&Matrix2::new(0.05, 0.03, 0.03, 0.05)) - 0.08f64.sqrt()).abs() < 1e-12
    );
}

#[test]
fn estimates_serialise_for_run_logs() {
    let (f, _) = tracking(FilterMethod::Gpb1);
    let e = f.estimate().unwrap();
    let json = serde_json::to_string(e).unwrap();
    let back: footsteps_estimation::filter::LeaderEstimate = serde_json::from_str(&json).unwrap();
    // serde_json's default float parsing may differ in the last bit.
    assert_eq!(
        (back.stamp, back.fault, back.measured),
        (e.stamp, e.fault, e.measured)
    );
    assert!(
        back.position.distance(e.position) < 1e-12
            && (back.covariance - e.covariance).abs().max() < 1e-15
    );
    assert!((back.model_probabilities.cv - e.model_probabilities.cv).abs() < 1e-12);
}
