//! Detector, embedder and KNN timings, single thread (tract runs on the calling thread).
//!
//! `cargo bench -p footsteps-vision --bench vision_models -- --warm-up-time 1 --measurement-time 3`

#![allow(clippy::unwrap_used, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use footsteps_vision::detect::{
    DetectorParams, PersonDetector, SsdDetector, load_rgb, preprocess_ssd,
};
use footsteps_vision::embed::{AppearanceEmbedder, MobileNetEmbedder, l2_normalised};
use footsteps_vision::reid::{Gallery, KnnParams, KnnRecogniser};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn testdata(rel: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/vision")
        .join(rel)
}

fn detector(c: &mut Criterion) {
    footsteps_vision::models::ensure_models().unwrap();
    let mut det = SsdDetector::new(DetectorParams::default()).unwrap();
    let frame = load_rgb(&testdata("tennis/00000.jpg")).unwrap();
    c.bench_function(
        "detector/detect_854x480 (resize + network + decode + nms)",
        |b| b.iter(|| det.detect(&frame).unwrap()),
    );
    c.bench_function("detector/preprocess_854x480", |b| {
        b.iter(|| preprocess_ssd(&frame))
    });
    let input = preprocess_ssd(&frame);
    c.bench_function("detector/network_only", |b| {
        b.iter(|| det.run_raw(input.clone()).unwrap())
    });
}

fn embedder(c: &mut Criterion) {
    footsteps_vision::models::ensure_models().unwrap();
    let mut emb = MobileNetEmbedder::new(8).unwrap();
    let crop = load_rgb(&testdata("ccf/p01.jpg")).unwrap();
    c.bench_function("embedder/1_crop", |b| {
        b.iter(|| emb.embed(&[&crop]).unwrap())
    });
    let batch: Vec<_> = (0..8).map(|_| &crop).collect();
    c.bench_function("embedder/batch_of_8 (divide by 8 per crop)", |b| {
        b.iter(|| emb.embed(&batch).unwrap())
    });
}

fn knn(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut random =
        || l2_normalised((0..1280).map(|_| rng.random::<f32>() - 0.5).collect()).unwrap();
    let gallery = Gallery::from_embeddings((0..256).map(|_| random()).collect()).unwrap();
    let mut r = KnnRecogniser::new(KnnParams::default(), gallery).unwrap();
    for _ in 0..256 {
        r.add_positive(&random(), true).unwrap();
    }
    let q = random();
    c.bench_function("knn/classify_256+256x1280", |b| {
        b.iter(|| r.classify(&q).unwrap())
    });
}

criterion_group!(benches, detector, embedder, knn);
criterion_main!(benches);
