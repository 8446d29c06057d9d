//! Tracker update cost, single thread, on the committed sequences.
//!
//! Frames are decoded before timing; each measured iteration is one `update()` call,
//! walking through the 80-frame synthetic subset (occlusion included) or the tennis
//! subset, re-initialising (untimed) at the end of the sequence. `init()` is timed
//! separately.
//!
//! `cargo bench -p footsteps-vision --bench track -- --warm-up-time 1 --measurement-time 3`

#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use footsteps_core::{BoxPx, RgbImage};
use footsteps_vision::track::TrackerKind;

fn testdata(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/track")
        .join(name)
}

fn frames(dir: &Path) -> Vec<RgbImage> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "jpg"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| image::open(f).unwrap().to_rgb8())
        .collect()
}

fn first_box(path: &Path) -> BoxPx {
    let text = std::fs::read_to_string(path).unwrap();
    let line = text
        .lines()
        .find(|l| !l.starts_with('#') && !l.trim().is_empty())
        .unwrap();
    let v: Vec<f64> = line.split(',').map(|s| s.trim().parse().unwrap()).collect();
    // groundtruth.txt has x,y,w,h; detections.txt has frame,x,y,w,h.
    let v = if v.len() == 5 { &v[1..] } else { &v[..] };
    BoxPx::new(v[0], v[1], v[2], v[3])
}

fn bench_sequence(c: &mut Criterion, label: &str, frames: &[RgbImage], init: BoxPx) {
    let mut group = c.benchmark_group(format!("track_{label}"));
    for kind in TrackerKind::ALL {
        group.bench_function(format!("{kind}_update"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut done = 0;
                while done < iters {
                    let mut t = kind.create();
                    t.init(&frames[0], init).unwrap();
                    for f in &frames[1..] {
                        if done == iters {
                            break;
                        }
                        let start = Instant::now();
                        black_box(t.update(black_box(f)).unwrap());
                        total += start.elapsed();
                        done += 1;
                    }
                }
                total
            })
        });
        group.bench_function(format!("{kind}_init"), |b| {
            b.iter(|| {
                let mut t = kind.create();
                t.init(black_box(&frames[0]), init).unwrap();
                t
            })
        });
    }
    group.finish();
}

fn trackers(c: &mut Criterion) {
    let synth = testdata("synth");
    bench_sequence(
        c,
        "synth",
        &frames(&synth),
        first_box(&synth.join("groundtruth.txt")),
    );
    let tennis = testdata("tennis");
    bench_sequence(
        c,
        "tennis",
        &frames(&tennis),
        first_box(&tennis.join("detections.txt")),
    );
}

criterion_group!(benches, trackers);
criterion_main!(benches);
