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
}
