//! One filter step (predict + update) of each estimator (goal: < 5 µs per step).
#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use footsteps_core::{Point2, Timestamp};
use footsteps_estimation::filter::{FilterMethod, LeaderFilter, LeaderFilterParams};
use std::hint::black_box;

/// A filter that has tracked a gently turning walk for 2 s at 20 Hz.
fn warmed(method: FilterMethod) -> (LeaderFilter, Timestamp) {
    let mut f = LeaderFilter::new(LeaderFilterParams {
        method,
        ..LeaderFilterParams::default()
    })
    .unwrap();
    let mut t = Timestamp::from_secs_f64(1.0);
    for k in 0..40 {
        let a = 0.02 * k as f64;
        f.update(t, Point2::new(2.0 * a.sin(), 2.0 * (1.0 - a.cos())))
            .unwrap();
        t = t.add_secs(0.05);
    }
    (f, t)
}

fn bench_filters(c: &mut Criterion) {
    for (name, method) in [
        ("step_cv_kf", FilterMethod::ConstantVelocity),
        ("step_unicycle_ekf", FilterMethod::Unicycle),
        ("step_gpb1", FilterMethod::Gpb1),
        ("step_imm", FilterMethod::Imm),
    ] {
        let (filter, t) = warmed(method);
        let z = Point2::new(1.6, 0.7);
        c.bench_function(name, |b| {
            b.iter_batched_ref(
                || filter.clone(),
                |f| f.update(black_box(t), black_box(z)).unwrap(),
                BatchSize::SmallInput,
            )
        });
        c.bench_function(&format!("{name}_predict_only"), |b| {
            b.iter_batched_ref(
                || filter.clone(),
                |f| f.predict(black_box(t)).unwrap(),
                BatchSize::SmallInput,
            )
        });
    }
}

criterion_group!(benches, bench_filters);
criterion_main!(benches);
