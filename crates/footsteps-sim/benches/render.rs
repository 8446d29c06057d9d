//! Rendered camera frames per second (640 × 480 colour and depth), on one core: the
//! hallway at the bootstrap (the leader and a pedestrian in view down a long corridor)
//! and the lab (a room with obstacles and several people).
//!
//! Criterion's "elements" are frames, so its throughput line reads as frames per second.

use criterion::{Criterion, Throughput, criterion_main};
use footsteps_core::Twist;
use footsteps_sim::{Scenario, Simulator};
use std::hint::black_box;
use std::path::PathBuf;

/// The simulator of `name` after `t_s` simulated seconds with the robot standing.
fn simulator_at(name: &str, t_s: f64) -> Simulator {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/{name}.toml"));
    let scenario = match Scenario::load(&path) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    let mut sim = match Simulator::new(&scenario, 1) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    while sim.time().as_secs_f64() < t_s {
        sim.step(Twist::ZERO);
    }
    sim
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("render");
    group.throughput(Throughput::Elements(1));
    for (name, t_s) in [("hallway", 2.0), ("lab", 8.0)] {
        let mut sim = simulator_at(name, t_s);
        group.bench_function(format!("{name}_640x480"), |b| {
            b.iter(|| match sim.render_camera() {
                Ok((frame, truth)) => black_box((frame.rgb.len(), truth.labels.len())),
                Err(e) => panic!("{e}"),
            })
        });
    }
    group.finish();
}

fn benches() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
}

criterion_main!(benches);
