//! Where the detector and the embedder spend their time, and how optimisation variants
//! compare, all in one process so that the machine's load affects every variant alike.
//!
//! `cargo bench -p footsteps-vision --bench model_profile` (prints a report; not criterion:
//! it times each node of the plan). `PROFILE_RUNS=N` sets the runs per variant (default 10);
//! `PROFILE_FIGURES_ONLY=1` prints only the headline figures. Every time is given as wall
//! time and as on-CPU time of the calling thread (see `on_cpu_ns`).

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::time::Instant;

use footsteps_vision::detect::{
    DetectorParams, PersonDetector, SsdDetector, load_rgb, preprocess_ssd, ssd_typed_model,
};
use footsteps_vision::embed::{
    AppearanceEmbedder, EMBEDDER_INPUT_SIDE, MobileNetEmbedder, preprocess_embedder,
};
use footsteps_vision::models::{DETECTOR_ONNX_FILE, ensure_models, model_path};
use footsteps_vision::profile::{by_op, multiply_adds, op_counts, profile_plan};
use tract_onnx::prelude::*;
use tract_onnx::tract_core::transform::get_transform;

fn testdata(rel: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/vision")
        .join(rel)
}

fn runs() -> usize {
    std::env::var("PROFILE_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10)
}

/// Nanoseconds this thread has spent on a CPU (the first field of
/// `/proc/thread-self/schedstat`): unlike wall time, it leaves out the time other
/// processes held the core, so it estimates what an idle machine would take.
fn on_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(0)
}

/// Mean wall and on-CPU time per run (ms).
#[derive(Debug, Clone, Copy)]
struct Timing {
    wall_ms: f64,
    cpu_ms: f64,
}

impl std::fmt::Display for Timing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.2} (on-CPU {:.2})", self.wall_ms, self.cpu_ms)
    }
}

impl std::ops::Div<f64> for Timing {
    type Output = Timing;
    fn div(self, k: f64) -> Timing {
        Timing {
            wall_ms: self.wall_ms / k,
            cpu_ms: self.cpu_ms / k,
        }
    }
}

/// Times a closure: one untimed warm-up call, then `runs` calls.
fn time_ms(runs: usize, mut f: impl FnMut()) -> Timing {
    f();
    let (t, c) = (Instant::now(), on_cpu_ns());
    for _ in 0..runs {
        f();
    }
    let k = runs.max(1) as f64;
    Timing {
        wall_ms: t.elapsed().as_secs_f64() * 1e3 / k,
        cpu_ms: (on_cpu_ns().saturating_sub(c)) as f64 / 1e6 / k,
    }
}

/// `plan.run`, which spawns a fresh state per run.
fn time_plan_spawning(
    plan: &Arc<TypedRunnableModel>,
    inputs: &TVec<TValue>,
    runs: usize,
) -> Timing {
    time_ms(runs, || {
        plan.run(inputs.clone()).unwrap();
    })
}

/// The preprocessing as it was before `resample`: the `image` crate's Triangle resize to
/// `u8`, then the affine map.
fn preprocess_with_image_crate(frame: &image::RgbImage) -> Vec<f32> {
    let resized = image::imageops::resize(frame, 300, 300, image::imageops::FilterType::Triangle);
    resized
        .as_raw()
        .iter()
        .map(|&p| f32::from(p) * (2.0 / 255.0) - 1.0)
        .collect()
}

/// `plan.run` with a reused state.
fn time_plan(plan: &Arc<TypedRunnableModel>, inputs: &TVec<TValue>, runs: usize) -> Timing {
    let mut state = plan.spawn().unwrap();
    time_ms(runs, || {
        state.run(inputs.clone()).unwrap();
    })
}

fn report(label: &str, plan: &Arc<TypedRunnableModel>, inputs: &TVec<TValue>) {
    let (nodes, total_ms) =
        profile_plan(plan, inputs, runs(), &footsteps_vision::profile::wall_clock).unwrap();
    let macs: f64 = nodes.iter().map(|n| n.multiply_adds).sum();
    let mm: Vec<_> = nodes.iter().filter(|n| n.op == "OptMatMul").collect();
    let mm_ms: f64 = mm.iter().map(|n| n.mean_ms).sum();
    let mm_macs: f64 = mm.iter().map(|n| n.multiply_adds).sum();
    println!(
        "\n== {label}: {total_ms:.2} ms per run (profiled, wall time per node), {:.0} M multiply-adds = {:.1} GFLOP/s overall, matrix products {:.1} GFLOP/s",
        macs / 1e6,
        2.0 * macs / (total_ms * 1e6),
        2.0 * mm_macs / (mm_ms * 1e6)
    );
    println!("-- per operator kind:");
    for c in by_op(&nodes).iter().take(12) {
        println!("{:>9.3} ms  {:4} nodes  {}", c.mean_ms, c.nodes, c.op);
    }
    println!("-- top nodes:");
    for n in nodes.iter().take(12) {
        let facts = plan.model().node_input_facts(n.id).unwrap();
        let shape = facts
            .first()
            .map(|f| format!("{:?}", f.shape))
            .unwrap_or_default();
        let gflops = 2.0 * n.multiply_adds / (n.mean_ms * 1e6);
        println!(
            "{:>9.3} ms  {:>6.1} GFLOP/s  {:<14} {} in {}",
            n.mean_ms, gflops, n.op, n.name, shape
        );
    }
}

fn counts(label: &str, model: &TypedModel) {
    let list: Vec<String> = op_counts(model)
        .into_iter()
        .map(|(op, n)| format!("{op}×{n}"))
        .collect();
    println!("\n== {label} op counts: {}", list.join(", "));
}

fn detector() {
    let file = model_path(DETECTOR_ONNX_FILE).unwrap();
    let frame = load_rgb(&testdata("tennis/00000.jpg")).unwrap();
    let input: TVec<TValue> = tvec!(preprocess_ssd(&frame).into());
    let typed = ssd_typed_model(&file).unwrap();
    let optimised = typed.clone().into_optimized().unwrap();
    counts("detector (optimised)", &optimised);
    show(&optimised);
    let plan = optimised.into_runnable().unwrap();
    report("detector f32, optimised", &plan, &input);

    let decluttered = typed.clone().into_decluttered().unwrap();
    println!(
        "detector multiply-adds (decluttered model): {:.0} M",
        multiply_adds(&decluttered) / 1e6
    );
    let plain = decluttered.into_runnable().unwrap();

    let mut half = typed.clone();
    half.transform(&*get_transform("f32_to_f16").unwrap().unwrap())
        .unwrap();
    let half_plan = half.into_optimized().unwrap().into_runnable().unwrap();
    let half_input: TVec<TValue> = tvec!(
        preprocess_ssd(&frame)
            .cast_to::<f16>()
            .unwrap()
            .into_owned()
            .into()
    );
    let r = runs();
    println!("\n== detector variants, same process, {r} runs each (ms per run):");
    for round in 0..3 {
        println!(
            "round {round}: preprocess 854x480 -> 300x300: resample {}, image crate {}; network: kept state {}, a state per run {}",
            time_ms(4 * r, || {
                std::hint::black_box(preprocess_ssd(&frame));
            }),
            time_ms(4 * r, || {
                std::hint::black_box(preprocess_with_image_crate(&frame));
            }),
            time_plan(&plan, &input, r),
            time_plan_spawning(&plan, &input, r),
        );
    }
    println!(
        "once: not optimised (decluttered only) {}, f16 {}",
        time_plan(&plain, &input, 2),
        time_plan(&half_plan, &half_input, 2)
    );
}

/// Prints the nodes whose names contain `$PROFILE_SHOW`, with their inputs' operators, to
/// see why something was not fused.
fn show(model: &TypedModel) {
    let Ok(pattern) = std::env::var("PROFILE_SHOW") else {
        return;
    };
    for node in model.nodes() {
        if node.name.contains(&pattern) || node.op().name() == pattern.as_str() {
            let inputs: Vec<String> = node
                .inputs
                .iter()
                .map(|i| {
                    let n = model.node(i.node);
                    format!("{}:{}", n.op().name(), n.name)
                })
                .collect();
            println!(
                "  {} [{}] <- {}",
                node.name,
                node.op().name(),
                inputs.join(", ")
            );
        }
    }
}

fn embedder() {
    let mut emb = MobileNetEmbedder::new(8).unwrap();
    let crop = load_rgb(&testdata("ccf/p01.jpg")).unwrap();
    let side = EMBEDDER_INPUT_SIDE as usize;
    let per = 3 * side * side;
    let batch_input = |n: usize| -> TVec<TValue> {
        let mut data = vec![0.0f32; per * n];
        for slot in data.chunks_exact_mut(per) {
            preprocess_embedder(&crop, slot);
        }
        let a = tract_ndarray::Array4::from_shape_vec((n, 3, side, side), data).unwrap();
        tvec!(Tensor::from(a).into())
    };
    counts(
        "embedder batch 1 (optimised)",
        &emb.typed_model(1).unwrap().into_optimized().unwrap(),
    );
    println!(
        "embedder multiply-adds (decluttered model): {:.0} M",
        multiply_adds(&emb.typed_model(1).unwrap().into_decluttered().unwrap()) / 1e6
    );
    let one = emb.plan(1).unwrap();
    let eight = emb.plan(8).unwrap();
    report("embedder batch 1", &one, &batch_input(1));
    report("embedder batch 8", &eight, &batch_input(8));
    let mut half = emb.typed_model(1).unwrap();
    half.transform(&*get_transform("f32_to_f16").unwrap().unwrap())
        .unwrap();
    let half_plan = half.into_optimized().unwrap().into_runnable().unwrap();
    let half_input: TVec<TValue> = tvec!(
        batch_input(1)[0]
            .cast_to::<f16>()
            .unwrap()
            .into_owned()
            .into()
    );
    let r = runs();
    println!("\n== embedder variants, same process, {r} runs each (ms per run):");
    for round in 0..3 {
        println!(
            "round {round}: batch 1 {}, batch 1 with a state per run {}, batch 8 per crop {}",
            time_plan(&one, &batch_input(1), r),
            time_plan_spawning(&one, &batch_input(1), r),
            time_plan(&eight, &batch_input(8), r) / 8.0,
        );
    }
    println!(
        "once: f16 batch 1 {}",
        time_plan(&half_plan, &half_input, 2)
    );
}

/// The figures of docs/benchmarks/vision.md: the public API as the CLI and the follower
/// call it, wall and on-CPU time.
fn figures() {
    let r = runs();
    let frame = load_rgb(&testdata("tennis/00000.jpg")).unwrap();
    let mut det = SsdDetector::new(DetectorParams::default()).unwrap();
    let input = preprocess_ssd(&frame);
    println!("\n== figures, {r} runs each, ms per call: wall (on-CPU)");
    println!(
        "detector detect() 854x480: {}",
        time_ms(r, || {
            det.detect(&frame).unwrap();
        })
    );
    println!(
        "detector preprocess_ssd 854x480: {}",
        time_ms(4 * r, || {
            std::hint::black_box(preprocess_ssd(&frame));
        })
    );
    println!(
        "detector network (run_raw_mut): {}",
        time_ms(r, || {
            det.run_raw_mut(input.clone()).unwrap();
        })
    );
    let crop = load_rgb(&testdata("ccf/p01.jpg")).unwrap();
    let mut one = MobileNetEmbedder::new(1).unwrap();
    println!(
        "embedder embed() 1 crop {}x{}: {}",
        crop.width(),
        crop.height(),
        time_ms(r, || {
            one.embed(&[&crop]).unwrap();
        })
    );
    for (w, h) in [(128, 256), (96, 192), (96, 160)] {
        let mut small = MobileNetEmbedder::new(1)
            .unwrap()
            .with_input_size(w, h)
            .unwrap();
        println!(
            "embedder embed() 1 crop at {w}x{h} input: {}",
            time_ms(r, || {
                small.embed(&[&crop]).unwrap();
            })
        );
    }
    let mut slot = vec![0.0f32; 3 * 224 * 224];
    println!(
        "embedder preprocess_embedder 1 crop: {}",
        time_ms(4 * r, || preprocess_embedder(&crop, &mut slot))
    );
    let eight: Vec<_> = (0..8).map(|_| &crop).collect();
    println!(
        "embedder 8 crops one by one, per crop: {}",
        time_ms(r.div_ceil(4), || {
            one.embed(&eight).unwrap();
        }) / 8.0
    );
    for n in [4usize, 8] {
        let mut emb = MobileNetEmbedder::new(n).unwrap();
        let batch: Vec<_> = (0..n).map(|_| &crop).collect();
        println!(
            "embedder batch of {n}, per crop: {}",
            time_ms(r.div_ceil(4), || {
                emb.embed(&batch).unwrap();
            }) / n as f64
        );
    }
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else to parse.
    ensure_models().unwrap();
    println!(
        "load: {}",
        std::fs::read_to_string("/proc/loadavg").unwrap_or_default()
    );
    figures();
    if std::env::var_os("PROFILE_FIGURES_ONLY").is_none() {
        detector();
        embedder();
    }
    println!(
        "load: {}",
        std::fs::read_to_string("/proc/loadavg").unwrap_or_default()
    );
}
