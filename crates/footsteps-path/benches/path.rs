//! Criterion benchmarks of footsteps-path: G1 fit, G2 spline, LOESS, incremental updates.
//!
//! `cargo bench -p footsteps-path -- --warm-up-time 1 --measurement-time 3`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use footsteps_core::{Point2, Timestamp};
use footsteps_path::{
    IncrementalLoess, IncrementalLoessParams, IncrementalSpline, IncrementalSplineParams,
    LoessParams, PathReconstructor, ReconstructorParams, SplineEnds, SplineParams, fit_g1,
    fit_spline, lowess_xy,
};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Deterministic noise in [-1, 1] (a small LCG; the benches need no statistics).
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// A walk of `n` waypoints 0.3 m apart with slowly varying curvature.
fn walk_waypoints(n: usize) -> Vec<Point2> {
    let mut p = Point2::new(0.0, 0.0);
    let mut heading: f64 = 0.0;
    (0..n)
        .map(|k| {
            let out = p;
            heading += 0.2 * (k as f64 * 0.07).sin();
            p = p + Point2::from_angle(heading) * 0.3;
            out
        })
        .collect()
}

/// The anchor's synthetic LOESS input: t = 0.05 i, x = 1.2t + 0.3 sin(0.5t), y = 0.8 sin(0.2t), noise ~5 cm.
fn loess_series(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut noise = Noise(7);
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.05).collect();
    let x = t
        .iter()
        .map(|&v| 1.2 * v + 0.3 * (0.5 * v).sin() + 0.05 * noise.next())
        .collect();
    let y = t
        .iter()
        .map(|&v| 0.8 * (0.2 * v).sin() + 0.05 * noise.next())
        .collect();
    (t, x, y)
}

fn g1(c: &mut Criterion) {
    // Three of the reference cases: a generic one, an S-curve and a near-straight one.
    let cases = [
        (
            Point2::new(0.0, 0.0),
            2.14676,
            Point2::new(3.0, 0.0),
            2.86234,
        ),
        (Point2::new(0.0, 0.0), 0.5, Point2::new(3.0, 0.0), 0.5),
        (Point2::new(1.0, 0.0), 0.0, Point2::new(2.0, 0.0), 0.000314),
    ];
    c.bench_function("g1_fit (mean of 3 cases)", |b| {
        b.iter(|| {
            for &(p0, t0, p1, t1) in &cases {
                black_box(fit_g1(black_box(p0), t0, p1, t1).ok());
            }
        })
    });
}

fn g2(c: &mut Criterion) {
    let mut group = c.benchmark_group("g2_spline");
    for n in [10usize, 100, 1000] {
        let pts = walk_waypoints(n);
        for (name, ends) in [
            (
                "p1",
                SplineEnds::Clamped {
                    theta_start: Some(0.0),
                    theta_end: None,
                },
            ),
            (
                "free",
                SplineEnds::Free {
                    theta_start: Some(0.0),
                },
            ),
        ] {
            group.bench_with_input(BenchmarkId::new(name, n), &pts, |b, pts| {
                b.iter(|| black_box(fit_spline(pts, ends, &SplineParams::default()).ok()))
            });
        }
    }
    let closed: Vec<Point2> = (0..=100)
        .map(|k| {
            Point2::new(
                2.0 * (k as f64 * 0.0628318).cos(),
                (k as f64 * 0.0628318).sin(),
            )
        })
        .collect();
    group.bench_function(BenchmarkId::new("p2", 101), |b| {
        b.iter(|| black_box(fit_spline(&closed, SplineEnds::Cyclic, &SplineParams::default()).ok()))
    });
    group.finish();
}

fn loess_batch(c: &mut Criterion) {
    let mut group = c.benchmark_group("loess_batch_xy");
    group.sample_size(10);
    for n in [1000usize, 10000] {
        let (t, x, y) = loess_series(n);
        let params = LoessParams {
            frac: 0.1,
            iterations: 3,
        };
        group.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter(|| black_box(lowess_xy(&t, &x, &y, &params).ok()))
        });
    }
    group.finish();
}

/// Times `pushes` appends to clones of a state already holding `n` items.
fn time_appends<S: Clone>(
    iters: u64,
    state: &S,
    pushes: usize,
    mut push: impl FnMut(&mut S, usize),
) -> Duration {
    let mut total = Duration::ZERO;
    let mut done = 0u64;
    while done < iters {
        let mut s = state.clone();
        let m = ((iters - done) as usize).min(pushes);
        let start = Instant::now();
        for j in 0..m {
            push(&mut s, j);
        }
        total += start.elapsed();
        done += m as u64;
        black_box(&s);
    }
    total
}

fn incremental(c: &mut Criterion) {
    let mut group = c.benchmark_group("incremental_update");
    for n in [100usize, 1000, 10000] {
        // LOESS: one append at series length n.
        let (t, x, y) = loess_series(n + 50);
        let mut loess = IncrementalLoess::new(IncrementalLoessParams::default()).expect("params");
        for i in 0..n {
            loess.push(t[i], x[i], y[i]).expect("push");
        }
        group.bench_function(BenchmarkId::new("loess_push", n), |b| {
            b.iter_custom(|iters| {
                time_appends(iters, &loess, 50, |s, j| {
                    black_box(s.push(t[n + j], x[n + j], y[n + j]).ok());
                })
            })
        });
        // Spline: one waypoint appended at n waypoints.
        let pts = walk_waypoints(n + 50);
        let mut spline =
            IncrementalSpline::new(IncrementalSplineParams::default()).expect("params");
        for &p in &pts[..n] {
            spline.push(p).expect("push");
        }
        group.bench_function(BenchmarkId::new("spline_push", n), |b| {
            b.iter_custom(|iters| {
                time_appends(iters, &spline, 50, |s, j| {
                    black_box(s.push(pts[n + j]).ok());
                })
            })
        });
        // The whole reconstructor: one leader position at n recorded positions.
        let positions: Vec<Point2> = (0..n + 50).map(|i| Point2::new(x[i], y[i])).collect();
        let mut rec = PathReconstructor::new(ReconstructorParams::default()).expect("params");
        for i in 0..n {
            rec.offer(Timestamp::from_secs_f64(t[i]), positions[i])
                .expect("offer");
        }
        group.bench_function(BenchmarkId::new("reconstructor_offer", n), |b| {
            b.iter_custom(|iters| {
                time_appends(iters, &rec, 50, |s, j| {
                    black_box(
                        s.offer(Timestamp::from_secs_f64(t[n + j]), positions[n + j])
                            .ok(),
                    );
                })
            })
        });
        // What the paper's text does on every new point: refit everything.
        if n <= 1000 {
            let params = LoessParams {
                frac: 0.1,
                iterations: 3,
            };
            let wps = walk_waypoints(n / 6 + 2);
            group.bench_function(BenchmarkId::new("full_refit_baseline", n), |b| {
                b.iter(|| {
                    black_box(lowess_xy(&t[..n], &x[..n], &y[..n], &params).ok());
                    black_box(
                        fit_spline(
                            &wps,
                            SplineEnds::Free {
                                theta_start: Some(0.0),
                            },
                            &SplineParams::default(),
                        )
                        .ok(),
                    );
                })
            });
        }
    }
    group.finish();
}

// The macros generate undocumented functions; the bench target needs no API docs.
#[allow(missing_docs)]
mod harness {
    use super::*;
    criterion_group!(benches, g1, g2, loess_batch, incremental);
}
criterion_main!(harness::benches);
