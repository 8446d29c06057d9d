//! Simulated seconds per wall second: a 60 s run of the hallway scenario with every
//! sensor on (LIDAR 20 Hz × 1200 beams, camera 15 Hz with crops, odometry 50 Hz), the
//! robot chasing the leader with a naive pursuit law.
//!
//! Criterion's "elements" are simulated seconds, so its throughput line reads directly as
//! the real-time factor. Building the simulator (loading nothing, but resizing the
//! appearance crops into the jitter bank) is measured separately.

use criterion::{BatchSize, Criterion, Throughput, criterion_main};
use footsteps_core::Twist;
use footsteps_sim::{Scenario, Simulator};
use std::hint::black_box;
use std::path::PathBuf;

fn scenario(duration_s: f64) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/hallway.toml");
    let mut s = match Scenario::load(&path) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    s.duration_s = duration_s;
    s
}

/// A fresh simulator (built outside the timed part: the crop bank's resizing is a one-off).
fn build(scenario: &Scenario) -> Simulator {
    match Simulator::new(scenario, 1) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

/// Runs the whole scenario; returns the number of messages (so nothing is optimised away).
fn run(mut sim: Simulator) -> usize {
    let mut truth = sim.truth();
    let mut messages = 0;
    while !sim.is_finished() {
        let to = truth.robot.inverse() * truth.leader.pose.position();
        let v = (to.norm() - 1.5).clamp(0.0, 1.2);
        let command = Twist::new(v, 2.0 * to.y.atan2(to.x.max(1e-3)));
        let out = sim.step(command);
        messages += out.messages.len();
        truth = out.truth;
    }
    messages
}

fn bench(c: &mut Criterion) {
    let s = scenario(60.0);
    let mut group = c.benchmark_group("sim");
    group.sample_size(10);
    group.throughput(Throughput::Elements(60));
    let batched = |scenario: &Scenario| {
        let scenario = scenario.clone();
        move |b: &mut criterion::Bencher<'_>| {
            b.iter_batched(
                || build(&scenario),
                |sim| black_box(run(sim)),
                BatchSize::LargeInput,
            )
        }
    };
    group.bench_function("hallway_60s_all_sensors", batched(&s));
    let mut no_camera = s.clone();
    no_camera.sensors.camera.enabled = false;
    group.bench_function("hallway_60s_lidar_odometry", batched(&no_camera));
    let mut physics = s.clone();
    physics.sensors.camera.enabled = false;
    physics.sensors.lidar.enabled = false;
    physics.sensors.odometry.enabled = false;
    group.bench_function("hallway_60s_physics_only", batched(&physics));
    group.finish();
    c.bench_function("build_hallway_simulator", |b| {
        b.iter(|| black_box(build(&s)))
    });
}

// The macro generates an undocumented `pub fn benches`.
#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(benches, super::bench);
}
use group::benches;
criterion_main!(benches);
