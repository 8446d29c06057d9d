//! The SSD detector, on both engines, against TensorFlow's full graph on the reference
//! images; the engines' raw outputs against each other.

#![allow(clippy::unwrap_used)]

mod common;

use footsteps_core::BoxPx;
use footsteps_vision::detect::{
    DetectorParams, OrtSsdDetector, PersonDetector, SsdDetector, load_detector, load_rgb,
    preprocess_ssd, preprocess_ssd_values,
};
use footsteps_vision::engine::InferenceEngine;
use serde_json::Value;

fn reference() -> Value {
    let text =
        std::fs::read_to_string(common::testdata("ssd/detections.json")).expect("reference json");
    serde_json::from_str(&text).expect("valid json")
}

fn image_path(name: &str) -> std::path::PathBuf {
    let in_ssd = common::testdata(&format!("ssd/{name}"));
    if in_ssd.is_file() {
        in_ssd
    } else {
        common::testdata(&format!("tennis/{name}"))
    }
}

#[test]
fn tract_detections_match_tensorflow_on_the_reference_images() {
    common::ensure_models();
    let params = DetectorParams {
        score_threshold: 0.3,
        ..DetectorParams::default()
    };
    matches_tensorflow(&mut SsdDetector::new(params).expect("detector loads"));
}

#[test]
fn onnxruntime_detections_match_tensorflow_on_the_reference_images() {
    common::ensure_models();
    let params = DetectorParams {
        score_threshold: 0.3,
        ..DetectorParams::default()
    };
    matches_tensorflow(&mut OrtSsdDetector::new(params).expect("ONNX Runtime detector loads"));
}

#[test]
fn the_default_engine_is_onnxruntime_when_its_files_are_fetched() {
    common::ensure_models();
    let loaded = load_detector(InferenceEngine::default(), DetectorParams::default()).unwrap();
    assert_eq!(
        loaded.engine,
        InferenceEngine::OnnxRuntime,
        "{:?}",
        loaded.fallback
    );
    assert!(loaded.fallback.is_none());
    let tract = load_detector(InferenceEngine::Tract, DetectorParams::default()).unwrap();
    assert_eq!(tract.engine, InferenceEngine::Tract);
    let bad = DetectorParams {
        nms_iou: 1.5,
        ..DetectorParams::default()
    };
    let Err(err) = load_detector(InferenceEngine::OnnxRuntime, bad) else {
        panic!("nms_iou 1.5 was accepted");
    };
    assert!(err.to_string().contains("nms_iou"), "{err}");
}

#[test]
fn the_engines_raw_outputs_agree() {
    common::ensure_models();
    let mut tract = SsdDetector::new(DetectorParams::default()).unwrap();
    let mut ort = OrtSsdDetector::new(DetectorParams::default()).unwrap();
    for name in ["astronaut.png", "00020.jpg"] {
        let frame = load_rgb(&image_path(name)).unwrap();
        let (tb, ts) = tract.run_raw_mut(preprocess_ssd(&frame)).unwrap();
        let (ob, os) = ort.run_raw(preprocess_ssd_values(&frame)).unwrap();
        let scale = tb.iter().flatten().fold(0.0f32, |m, v| m.max(v.abs()));
        let box_diff = tb
            .iter()
            .flatten()
            .zip(ob.iter().flatten())
            .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
        let score_diff = ts
            .iter()
            .zip(&os)
            .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
        eprintln!(
            "{name}: box encodings differ by {box_diff:.2e} (scale {scale:.1}), scores by {score_diff:.2e}"
        );
        assert!(scale > 1.0, "trivial outputs");
        assert!(
            box_diff < 1e-4 * scale,
            "{name}: box encodings differ by {box_diff}"
        );
        assert!(score_diff < 1e-4, "{name}: scores differ by {score_diff}");
    }
}

/// Every reference image's confident person (TensorFlow score ≥ 0.5) is found with
/// IoU ≥ 0.9 and a score within 0.03.
fn matches_tensorflow(detector: &mut dyn PersonDetector) {
    let reference = reference();
    let images = reference["images"].as_object().expect("images");
    assert_eq!(images.len(), 5);
    let mut checked = 0;
    for (name, entry) in images {
        let frame = load_rgb(&image_path(name)).expect("image loads");
        let (w, h) = (
            entry["width"].as_f64().unwrap(),
            entry["height"].as_f64().unwrap(),
        );
        assert_eq!(
            (f64::from(frame.width()), f64::from(frame.height())),
            (w, h)
        );
        let ours = detector.detect(&frame).expect("detect");
        for det in entry["detections"].as_array().unwrap() {
            let score = det["score"].as_f64().unwrap();
            if score < 0.5 {
                continue;
            }
            let b: Vec<f64> = det["box_yxyx"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            let want = BoxPx::new(b[1] * w, b[0] * h, (b[3] - b[1]) * w, (b[2] - b[0]) * h);
            let best = ours
                .iter()
                .max_by(|a, c| a.bbox.iou(&want).total_cmp(&c.bbox.iou(&want)))
                .unwrap_or_else(|| panic!("{name}: no detection at all, expected {want:?}"));
            let iou = best.bbox.iou(&want);
            eprintln!("{name}: iou {iou:.4} score {:.4} vs {score:.4}", best.score);
            assert!(
                iou >= 0.9,
                "{name}: best IoU {iou} < 0.9 ({:?} vs {want:?})",
                best.bbox
            );
            assert!(
                (best.score - score).abs() <= 0.03,
                "{name}: score {} vs reference {score}",
                best.score
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 5, "every reference image has one confident person");
}

#[test]
fn detections_are_sorted_clipped_and_above_the_threshold() {
    common::ensure_models();
    let mut detector = SsdDetector::new(DetectorParams {
        score_threshold: 0.05,
        ..DetectorParams::default()
    })
    .unwrap();
    let frame = load_rgb(&common::testdata("ssd/astronaut.png")).unwrap();
    let dets = detector.detect(&frame).unwrap();
    assert!(!dets.is_empty());
    for pair in dets.windows(2) {
        assert!(pair[0].score >= pair[1].score);
    }
    for d in &dets {
        assert!(d.score >= 0.05 && d.score <= 1.0);
        assert!(d.bbox.is_valid());
        assert!(d.bbox.x >= 0.0 && d.bbox.y >= 0.0);
        assert!(d.bbox.x + d.bbox.w <= 512.0 + 1e-6 && d.bbox.y + d.bbox.h <= 512.0 + 1e-6);
    }
}

#[test]
fn an_empty_frame_is_an_error_and_a_tiny_frame_works() {
    common::ensure_models();
    let mut detector = SsdDetector::new(DetectorParams::default()).unwrap();
    let err = detector
        .detect(&footsteps_core::RgbImage::new(0, 10))
        .unwrap_err();
    assert!(err.to_string().contains("empty"), "{err}");
    // A uniform grey 3x3 frame has no person in it.
    let grey = footsteps_core::RgbImage::from_pixel(3, 3, image::Rgb([128, 128, 128]));
    assert!(detector.detect(&grey).unwrap().is_empty());
}

#[test]
fn a_corrupt_model_file_names_the_file_and_the_fetch_command() {
    let dir = std::env::temp_dir().join(format!("footsteps-vision-corrupt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("ssdlite_mobilenet_v2_person.onnx");
    std::fs::write(&file, b"not a graph").unwrap();
    let err = SsdDetector::from_file(&file, DetectorParams::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("ssdlite_mobilenet_v2_person.onnx") && err.contains("scripts/fetch-models.sh"),
        "{err}"
    );
    let missing = SsdDetector::from_file(&dir.join("nope.onnx"), DetectorParams::default())
        .unwrap_err()
        .to_string();
    assert!(
        missing.contains("nope.onnx") && missing.contains("missing"),
        "{missing}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
