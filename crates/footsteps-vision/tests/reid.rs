//! Re-identification on ccf_test: bootstrap on p01–p04 with the gallery (n01–n07) as
//! negatives; p05–p14 must be the leader and n08–n14 (never in the gallery) must not.

#![allow(clippy::unwrap_used)]

mod common;

use footsteps_vision::detect::{image_files_in, load_rgb};
use footsteps_vision::embed::{AppearanceEmbedder, MobileNetEmbedder};
use footsteps_vision::reid::{Gallery, KnnParams, KnnRecogniser};

struct Set {
    names: Vec<String>,
    embeddings: Vec<Vec<f32>>,
}

fn embed_ccf(embedder: &mut MobileNetEmbedder) -> Set {
    let files = image_files_in(&common::testdata("ccf")).unwrap();
    let images: Vec<_> = files.iter().map(|f| load_rgb(f).unwrap()).collect();
    let refs: Vec<_> = images.iter().collect();
    let names = files
        .iter()
        .map(|f| f.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    Set {
        names,
        embeddings: embedder.embed(&refs).unwrap(),
    }
}

fn accuracy(recogniser: &KnnRecogniser, set: &Set, bootstrap: &[&str]) -> (usize, usize) {
    let mut correct = 0;
    let mut total = 0;
    for (name, e) in set.names.iter().zip(&set.embeddings) {
        if bootstrap.contains(&name.as_str()) {
            continue;
        }
        let d = recogniser.classify(e).unwrap();
        let truth = name.starts_with('p');
        eprintln!(
            "{name}: leader {} p {:.3} confidence {:.3}",
            d.leader, d.leader_probability, d.confidence
        );
        correct += usize::from(d.leader == truth);
        total += 1;
    }
    (correct, total)
}

#[test]
fn ccf_test_accuracy_is_at_least_95_percent() {
    common::ensure_models();
    let mut embedder = MobileNetEmbedder::new(8).unwrap();
    let gallery = Gallery::from_dir(&common::testdata("gallery"), &mut embedder).unwrap();
    assert_eq!(gallery.len(), 14);
    let set = embed_ccf(&mut embedder);
    assert_eq!(set.names.len(), 28);
    let bootstrap = ["p01", "p02", "p03", "p04"];
    let mut recogniser = KnnRecogniser::new(KnnParams::default(), gallery).unwrap();
    for (name, e) in set.names.iter().zip(&set.embeddings) {
        if bootstrap.contains(&name.as_str()) {
            recogniser.add_positive(e, true).unwrap();
        }
    }
    let (correct, total) = accuracy(&recogniser, &set, &bootstrap);
    assert_eq!(total, 24);
    let acc = correct as f64 / total as f64;
    eprintln!("accuracy {correct}/{total} = {acc:.3}");
    assert!(acc >= 0.95, "accuracy {acc}");

    // Online learning: feed back p05–p09 as confirmed leader and n08–n09 as rejected, with
    // a small capacity so that eviction happens; the rest must still be classified right.
    let params = KnnParams {
        capacity: 8,
        ..KnnParams::default()
    };
    let mut online = KnnRecogniser::new(
        params,
        Gallery::from_dir(&common::testdata("gallery"), &mut embedder).unwrap(),
    )
    .unwrap();
    let feedback = ["p05", "p06", "p07", "p08", "p09"];
    let rejected = ["n08-01", "n08-02", "n09-01", "n09-02"];
    for (name, e) in set.names.iter().zip(&set.embeddings) {
        if bootstrap.contains(&name.as_str()) {
            online.add_positive(e, true).unwrap();
        }
    }
    for (name, e) in set.names.iter().zip(&set.embeddings) {
        if feedback.contains(&name.as_str()) {
            online.add_positive(e, false).unwrap();
        } else if rejected.contains(&name.as_str()) {
            online.add_negative(e).unwrap();
        }
    }
    assert_eq!(online.num_positives(), 8);
    assert_eq!(online.num_negatives(), 8);
    let seen: Vec<&str> = bootstrap
        .iter()
        .chain(&feedback)
        .chain(&rejected)
        .copied()
        .collect();
    let (correct, total) = accuracy(&online, &set, &seen);
    assert_eq!(total, 15);
    assert!(
        correct as f64 / total as f64 >= 0.95,
        "online accuracy {correct}/{total}"
    );
}

/// Accuracy on ccf_test (bootstrap p01–p04, gallery negatives) with a given embedder.
fn ccf_accuracy(embedder: &mut MobileNetEmbedder) -> (usize, usize) {
    let gallery = Gallery::from_dir(&common::testdata("gallery"), embedder).unwrap();
    let set = embed_ccf(embedder);
    let bootstrap = ["p01", "p02", "p03", "p04"];
    let mut recogniser = KnnRecogniser::new(KnnParams::default(), gallery).unwrap();
    for (name, e) in set.names.iter().zip(&set.embeddings) {
        if bootstrap.contains(&name.as_str()) {
            recogniser.add_positive(e, true).unwrap();
        }
    }
    accuracy(&recogniser, &set, &bootstrap)
}

#[test]
fn smaller_aspect_keeping_embedder_inputs_keep_the_accuracy() {
    common::ensure_models();
    // A person crop is about twice as tall as wide: 128×256 and 96×192 keep that shape
    // with 65 % and 37 % of the pixels of 224×224; 96×160 (31 %) is the smallest that
    // still answers all 24 (the embedder's per-crop goal, docs/benchmarks/vision.md).
    // (Square 128×128 drops to 20/24, 64×160 to 23/24 and 64×128 to 22/24: too small.)
    for (w, h) in [(128, 256), (96, 192), (96, 160)] {
        let mut e = MobileNetEmbedder::new(1)
            .unwrap()
            .with_input_size(w, h)
            .unwrap();
        assert_eq!(e.input_size(), (w, h));
        let (correct, total) = ccf_accuracy(&mut e);
        assert_eq!(total, 24);
        let acc = correct as f64 / total as f64;
        assert!(acc >= 0.95, "{w}x{h}: accuracy {acc}");
    }
    for (w, h) in [(100, 224), (0, 224), (224, 2048)] {
        let err = MobileNetEmbedder::new(1)
            .unwrap()
            .with_input_size(w, h)
            .unwrap_err();
        assert!(err.to_string().contains("input"), "{err}");
    }
}
