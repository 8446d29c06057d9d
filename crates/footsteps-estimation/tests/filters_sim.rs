//! The filters on seeded simulated unicycle walkers: consistency (NEES within its 95 %
//! chi-square bounds) and model probabilities in turns.
#![allow(clippy::unwrap_used)]

use footsteps_core::{Point2, Timestamp, angle_diff};
use footsteps_estimation::filter::{
    FilterMethod, LeaderFilter, LeaderFilterParams, UnicycleEkf, UnicycleParams, Vector5,
};
use nalgebra::{Matrix4, Vector4};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

const SIGMA_Z: f64 = 0.05;

/// One simulated step: time, true state [x, y, θ, v, ω], measurement.
struct Sample {
    t: f64,
    truth: Vector5,
    z: Point2,
}

/// A walker that follows the unicycle EKF's own process model exactly: piecewise-constant
/// random accelerations (σa, σω̇) along the CTRV arc, sampled at jittered 20 Hz.
fn matched_walker(seed: u64, steps: usize) -> Vec<Sample> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let params = UnicycleParams::default();
    let accel = Normal::new(0.0, params.sigma_accel).unwrap();
    let alpha = Normal::new(0.0, params.sigma_omega_dot).unwrap();
    let noise = Normal::new(0.0, SIGMA_Z).unwrap();
    let mut x = Vector5::new(0.0, 0.0, rng.random_range(-3.0..3.0), 1.2, 0.0);
    let mut t = 0.0;
    let mut out = Vec::with_capacity(steps);
    for k in 0..steps {
        if k > 0 {
            let dt = rng.random_range(0.04..0.06);
            let (next, _) = UnicycleEkf::motion(&x, dt);
            let (a, w) = (accel.sample(&mut rng), alpha.sample(&mut rng));
            let (s, c) = x[2].sin_cos();
            let half = 0.5 * dt * dt;
            x = next + Vector5::new(half * c * a, half * s * a, half * w, dt * a, dt * w);
            t += dt;
        }
        let z = Point2::new(x[0] + noise.sample(&mut rng), x[1] + noise.sample(&mut rng));
        out.push(Sample { t, truth: x, z });
    }
    out
}

/// The chi-square quantile by the Wilson–Hilferty approximation (accurate to <1 % for
/// the hundreds of degrees of freedom used here).
fn chi2_quantile(dof: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * dof);
    dof * (1.0 - a + z * a.sqrt()).powi(3)
}

/// 95 % two-sided bounds of the average of `runs` NEES values of dimension `dim`.
fn anees_bounds(runs: usize, dim: usize) -> (f64, f64) {
    let dof = (runs * dim) as f64;
    (
        chi2_quantile(dof, -1.959_964) / runs as f64,
        chi2_quantile(dof, 1.959_964) / runs as f64,
    )
}

struct NeesReport {
    /// Average NEES at each step over the runs.
    per_step: Vec<f64>,
    /// Fraction of steps whose average lies inside the 95 % bounds.
    inside: f64,
    /// Average over all runs and steps.
    overall: f64,
}

/// Monte Carlo NEES of `method`, from step `skip` on, in the unicycle space for the
/// unicycle EKF (dim 5) and in CV space for the others (dim 4).
fn nees(method: FilterMethod, runs: usize, steps: usize, skip: usize) -> NeesReport {
    nees_in(method, runs, steps, skip, false)
}

/// As [`nees`]; with `position_only` the NEES of the fused position alone (dim 2).
fn nees_in(
    method: FilterMethod,
    runs: usize,
    steps: usize,
    skip: usize,
    position_only: bool,
) -> NeesReport {
    let params = LeaderFilterParams {
        method,
        init_cross_covariance: true,
        ..LeaderFilterParams::default()
    };
    let dim = if position_only {
        2
    } else if method == FilterMethod::Unicycle {
        5
    } else {
        4
    };
    let mut sum = vec![0.0; steps];
    for run in 0..runs {
        let mut filter = LeaderFilter::new(params).unwrap();
        for (k, s) in matched_walker(1000 + run as u64, steps).iter().enumerate() {
            let Some(e) = filter.update(Timestamp::from_secs_f64(s.t), s.z).unwrap() else {
                continue;
            };
            let value = if position_only {
                let d = e.position - Point2::new(s.truth[0], s.truth[1]);
                let d = nalgebra::Vector2::new(d.x, d.y);
                d.dot(&(e.position_covariance().try_inverse().unwrap() * d))
            } else if method == FilterMethod::Unicycle {
                let (_, uni, _) = filter.model_states().unwrap();
                let mut d = uni.state - s.truth;
                d[2] = angle_diff(uni.state[2], s.truth[2]);
                d.dot(&(uni.covariance.try_inverse().unwrap() * d))
            } else {
                let (st, ct) = s.truth[2].sin_cos();
                let truth = Vector4::new(s.truth[0], s.truth[1], s.truth[3] * ct, s.truth[3] * st);
                let d = e.state() - truth;
                let p: Matrix4<f64> = e.covariance;
                d.dot(&(p.try_inverse().unwrap() * d))
            };
            sum[k] += value;
        }
    }
    let per_step: Vec<f64> = sum.iter().map(|s| s / runs as f64).collect();
    let (lo, hi) = anees_bounds(runs, dim);
    let used = &per_step[skip..];
    let inside = used.iter().filter(|v| (lo..=hi).contains(*v)).count() as f64 / used.len() as f64;
    let overall = used.iter().sum::<f64>() / used.len() as f64;
    println!(
        "{method:?}: ANEES {overall:.2} (dim {dim}, {runs} runs, steps {skip}..{steps}), {:.0} % of steps inside [{lo:.2}, {hi:.2}]",
        inside * 100.0
    );
    NeesReport {
        per_step,
        inside,
        overall,
    }
}

#[test]
fn the_unicycle_ekf_is_consistent_on_matched_walkers() {
    let runs = 50;
    let r = nees(FilterMethod::Unicycle, runs, 120, 30);
    let (lo, hi) = anees_bounds(runs, 5);
    // 95 % bounds: about 5 % of the steps fall outside by chance.
    assert!(
        r.inside >= 0.85,
        "{:.2} inside; {:?}",
        r.inside,
        &r.per_step[..20]
    );
    // The time-average pools all steps: it must lie inside the bounds of one step (the
    // steps are correlated, so the pooled bounds would be too tight).
    assert!(r.overall > lo && r.overall < hi, "{}", r.overall);
}

#[test]
fn the_mixtures_are_consistent_in_position_and_not_overconfident_in_velocity() {
    let runs = 50;
    let (lo2, hi2) = anees_bounds(runs, 2);
    let (_, hi4) = anees_bounds(runs, 4);
    for method in [
        FilterMethod::Gpb1,
        FilterMethod::Imm,
        FilterMethod::Unicycle,
    ] {
        let r = nees_in(method, runs, 120, 30, true);
        assert!(r.inside >= 0.85, "{method:?}: {:.2} inside", r.inside);
        assert!(
            r.overall > lo2 && r.overall < hi2,
            "{method:?}: {}",
            r.overall
        );
    }
    // In CV space [x, y, vx, vy] the mixtures are conservative (ANEES ≈ 3.0 against the
    // ideal 4: the CV model's velocity spread and the mixture's spread term add
    // variance). Overconfidence would be the dangerous failure for the fault monitor.
    for method in [FilterMethod::Gpb1, FilterMethod::Imm] {
        let r = nees(method, runs, 120, 30);
        assert!(
            r.overall < hi4 && r.overall > 2.0,
            "{method:?}: {}",
            r.overall
        );
    }
}

#[test]
fn nees_is_reported_for_the_cv_model_too() {
    // The CV model is mismatched on turning walkers: it is reported, and bounded loosely.
    let r = nees(FilterMethod::ConstantVelocity, 50, 120, 30);
    assert!(r.overall < 3.0 * anees_bounds(50, 4).1, "{}", r.overall);
}

/// Straight 4 s, a tight left turn (ω = 1.2 rad/s) for 3 s, straight 4 s, at 1.2 m/s.
fn turning_walk(seed: u64) -> (Vec<Sample>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, SIGMA_Z).unwrap();
    let dt = 0.05;
    let mut x = Vector5::new(0.0, 0.0, 0.0, 1.2, 0.0);
    let mut out = Vec::new();
    let mut segment = Vec::new();
    for k in 0..220 {
        let seg = match k {
            0..80 => 0,
            80..140 => 1,
            _ => 2,
        };
        x[4] = if seg == 1 { 1.2 } else { 0.0 };
        if k > 0 {
            x = UnicycleEkf::motion(&x, dt).0;
        }
        let z = Point2::new(x[0] + noise.sample(&mut rng), x[1] + noise.sample(&mut rng));
        out.push(Sample {
            t: k as f64 * dt,
            truth: x,
            z,
        });
        segment.push(seg);
    }
    (out, segment)
}

#[test]
fn model_probabilities_favour_the_unicycle_in_turns() {
    for method in [FilterMethod::Gpb1, FilterMethod::Imm] {
        let mut means = [[0.0; 3]; 5];
        for seed in 0..5u64 {
            let (walk, segment) = turning_walk(seed);
            let mut filter = LeaderFilter::new(LeaderFilterParams {
                method,
                ..LeaderFilterParams::default()
            })
            .unwrap();
            let (mut sum, mut n) = ([0.0; 3], [0usize; 3]);
            for (s, &seg) in walk.iter().zip(&segment) {
                if let Some(e) = filter.update(Timestamp::from_secs_f64(s.t), s.z).unwrap() {
                    sum[seg] += e.model_probabilities.unicycle;
                    n[seg] += 1;
                }
            }
            means[seed as usize] = [0, 1, 2].map(|i| sum[i] / n[i] as f64);
        }
        for m in &means {
            println!(
                "{method:?}: mean mu_unicycle straight / turn / straight = {:.3} / {:.3} / {:.3}",
                m[0], m[1], m[2]
            );
        }
        for m in &means {
            assert!(m[1] > m[0] && m[1] > m[2], "{method:?}: {m:?}");
        }
        if method == FilterMethod::Imm {
            for m in &means {
                assert!(m[1] > 0.6 && m[1] > m[0] + 0.1, "{m:?}");
            }
        }
    }
}

#[test]
fn a_matched_walker_is_tracked_to_within_the_noise() {
    let walk = matched_walker(7, 200);
    let mut filter = LeaderFilter::new(LeaderFilterParams::default()).unwrap();
    let mut sq = 0.0;
    let mut n = 0;
    for s in &walk {
        if let Some(e) = filter.update(Timestamp::from_secs_f64(s.t), s.z).unwrap() {
            sq += (e.position - Point2::new(s.truth[0], s.truth[1])).norm_squared();
            n += 1;
        }
    }
    let rmse = (sq / n as f64).sqrt();
    // Raw measurements have sqrt(2)·σ = 0.071 m; filtering must do clearly better.
    assert!(rmse < 0.05, "{rmse}");
}
