//! `footsteps detect`, `reid`, `identify` and `track` end to end: the built binary on the
//! repository's test data, checked against the references (TensorFlow's detections, the
//! ccf_test identities, the synthetic sequence's ground truth), and their bad input
//! (unreadable, truncated, grey or RGBA images, empty folders, zero-size or out-of-frame
//! boxes, missing or corrupt model files): clear errors naming the culprit, never a panic.
//!
//! The commands fetch the models themselves when they are missing (the first run on a
//! fresh machine needs the network once); the tests of missing and corrupt models point
//! `FOOTSTEPS_MODELS` at a scratch folder and set `FOOTSTEPS_NO_FETCH`, so they never
//! download.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use footsteps_core::BoxPx;
use serde_json::Value;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "footsteps-vision-cli-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn footsteps(args: &[&str]) -> Output {
    footsteps_with_env(args, &[])
}

fn footsteps_with_env(args: &[&str], env: &[(&str, &Path)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_footsteps"));
    cmd.args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().unwrap()
}

/// Runs a command that must succeed and parses its `--json` output.
fn json(args: &[&str]) -> Value {
    let out = footsteps(args);
    assert!(
        out.status.success(),
        "footsteps {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "footsteps {args:?}: stdout is not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// Runs a command that must fail cleanly (exit status 1, no panic) and returns its stderr.
fn failure(args: &[&str]) -> String {
    failure_with_env(args, &[])
}

fn failure_with_env(args: &[&str], env: &[(&str, &Path)]) -> String {
    let out = footsteps_with_env(args, env);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "footsteps {args:?} should fail");
    assert!(
        !stderr.contains("panicked"),
        "footsteps {args:?} panicked: {stderr}"
    );
    assert_eq!(out.status.code(), Some(1), "footsteps {args:?}: {stderr}");
    stderr
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The reference boxes (px) with score ≥ 0.5 of one image of TensorFlow's detections.
fn reference_boxes(image: &str) -> Vec<(BoxPx, f64)> {
    let text = std::fs::read_to_string(repo("testdata/vision/ssd/detections.json")).unwrap();
    let reference: Value = serde_json::from_str(&text).unwrap();
    let entry = &reference["images"][image];
    let (w, h) = (
        entry["width"].as_f64().unwrap(),
        entry["height"].as_f64().unwrap(),
    );
    entry["detections"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["score"].as_f64().unwrap() >= 0.5)
        .map(|d| {
            let b: Vec<f64> = d["box_yxyx"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            (
                BoxPx::new(b[1] * w, b[0] * h, (b[3] - b[1]) * w, (b[2] - b[0]) * h),
                d["score"].as_f64().unwrap(),
            )
        })
        .collect()
}

/// The boxes of one image of `footsteps detect --json`, checking the keys on the way.
fn detected_boxes(image: &Value) -> Vec<(BoxPx, f64)> {
    for key in ["image", "width", "height", "detections"] {
        assert!(image.get(key).is_some(), "no {key:?} in {image}");
    }
    image["detections"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            let get = |k: &str| {
                d[k].as_f64()
                    .unwrap_or_else(|| panic!("detection without {k:?}: {d}"))
            };
            (
                BoxPx::new(get("x"), get("y"), get("w"), get("h")),
                get("score"),
            )
        })
        .collect()
}

/// Every reference box is found with IoU ≥ 0.9 and a score within 0.03.
fn assert_matches_reference(name: &str, ours: &[(BoxPx, f64)], reference: &[(BoxPx, f64)]) {
    assert!(!reference.is_empty());
    for (want, score) in reference {
        let (best, best_score) = ours
            .iter()
            .max_by(|a, b| a.0.iou(want).total_cmp(&b.0.iou(want)))
            .unwrap_or_else(|| panic!("{name}: nothing detected, expected {want:?}"));
        let iou = best.iou(want);
        assert!(iou >= 0.9, "{name}: IoU {iou} ({best:?} vs {want:?})");
        assert!(
            (best_score - score).abs() <= 0.03,
            "{name}: score {best_score} vs {score}"
        );
    }
}

#[test]
fn detect_matches_tensorflow_on_the_reference_images() {
    let names = ["astronaut.png", "00020.jpg", "00040.jpg", "00069.jpg"];
    let mut args = vec!["detect".to_string(), "--json".to_string()];
    args.extend(
        names
            .iter()
            .map(|n| s(&repo(&format!("testdata/vision/ssd/{n}"))).to_string()),
    );
    args.push(s(&repo("testdata/vision/tennis/00000.jpg")).to_string());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = json(&args);
    let images = out.as_array().unwrap();
    assert_eq!(images.len(), 5);
    for (image, name) in images.iter().zip(names.iter().chain(["00000.jpg"].iter())) {
        assert!(image["image"].as_str().unwrap().ends_with(name));
        let boxes = detected_boxes(image);
        for (b, score) in &boxes {
            assert!((0.5..=1.0).contains(score), "{name}: score {score}");
            let (w, h) = (
                image["width"].as_f64().unwrap(),
                image["height"].as_f64().unwrap(),
            );
            assert!(b.x >= 0.0 && b.y >= 0.0 && b.x + b.w <= w + 1e-6 && b.y + b.h <= h + 1e-6);
        }
        assert_matches_reference(name, &boxes, &reference_boxes(name));
    }
    assert_eq!(images[0]["width"], 512);
    assert_eq!(images[4]["height"], 480);
}

#[test]
fn detect_text_output_lists_the_people() {
    let out = footsteps(&["detect", s(&repo("testdata/vision/ssd/astronaut.png"))]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("(512x512): 1 people"), "{text}");
}

/// Writes an image as binary PGM (grey) or PAM (RGBA): formats written by hand, so that the
/// test needs no image encoder.
fn write_grey_pgm(rgb: &footsteps_core::RgbImage, path: &Path) {
    let mut bytes = format!("P5\n{} {}\n255\n", rgb.width(), rgb.height()).into_bytes();
    bytes.extend(rgb.pixels().map(|p| {
        ((u32::from(p[0]) * 299 + u32::from(p[1]) * 587 + u32::from(p[2]) * 114) / 1000) as u8
    }));
    std::fs::write(path, bytes).unwrap();
}

fn write_rgba_pam(rgb: &footsteps_core::RgbImage, path: &Path) {
    let mut bytes = format!(
        "P7\nWIDTH {}\nHEIGHT {}\nDEPTH 4\nMAXVAL 255\nTUPLTYPE RGB_ALPHA\nENDHDR\n",
        rgb.width(),
        rgb.height()
    )
    .into_bytes();
    for p in rgb.pixels() {
        bytes.extend_from_slice(&[p[0], p[1], p[2], 128]);
    }
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn detect_reads_grey_and_rgba_images() {
    let dir = scratch("colour-types");
    let rgb =
        footsteps_vision::detect::load_rgb(&repo("testdata/vision/ssd/astronaut.png")).unwrap();
    let grey = dir.join("astronaut.pgm");
    let rgba = dir.join("astronaut.pam");
    write_grey_pgm(&rgb, &grey);
    write_rgba_pam(&rgb, &rgba);
    let out = json(&[
        "detect",
        "--json",
        s(&repo("testdata/vision/ssd/astronaut.png")),
        s(&rgba),
        s(&grey),
    ]);
    let images = out.as_array().unwrap();
    // Alpha is dropped, so RGBA gives exactly the RGB result.
    assert_eq!(images[1]["detections"], images[0]["detections"]);
    // Grey replicated to three channels: the astronaut is still found, in the same place.
    let grey_boxes = detected_boxes(&images[2]);
    let reference = reference_boxes("astronaut.png");
    let best = grey_boxes
        .iter()
        .map(|(b, _)| b.iou(&reference[0].0))
        .fold(0.0, f64::max);
    assert!(best >= 0.8, "grey astronaut: best IoU {best}");
}

#[test]
fn detect_refuses_missing_garbage_and_truncated_images() {
    let dir = scratch("bad-images");
    let missing = dir.join("nothing-here.jpg");
    let stderr = failure(&["detect", s(&missing)]);
    assert!(stderr.contains("nothing-here.jpg"), "{stderr}");

    let garbage = dir.join("garbage.png");
    std::fs::write(&garbage, b"this is not an image at all").unwrap();
    let stderr = failure(&["detect", s(&garbage)]);
    assert!(stderr.contains("garbage.png"), "{stderr}");

    let jpeg = std::fs::read(repo("testdata/vision/tennis/00000.jpg")).unwrap();
    let truncated = dir.join("truncated.jpg");
    std::fs::write(&truncated, &jpeg[..jpeg.len() / 2]).unwrap();
    let stderr = failure(&["detect", s(&truncated)]);
    assert!(
        stderr.contains("truncated.jpg") && stderr.contains("truncated"),
        "{stderr}"
    );

    let png = std::fs::read(repo("testdata/vision/ssd/astronaut.png")).unwrap();
    let cut_png = dir.join("cut.png");
    std::fs::write(&cut_png, &png[..png.len() / 3]).unwrap();
    let stderr = failure(&["detect", s(&cut_png)]);
    assert!(stderr.contains("cut.png"), "{stderr}");

    let stderr = failure(&[
        "detect",
        "--threshold",
        "1.5",
        s(&repo("testdata/vision/ssd/astronaut.png")),
    ]);
    assert!(stderr.contains("score_threshold"), "{stderr}");
}

#[test]
fn missing_and_corrupt_models_name_the_file_and_the_fetch_command() {
    let empty = scratch("no-models");
    let image = repo("testdata/vision/ssd/astronaut.png");
    let env = [
        ("FOOTSTEPS_MODELS", empty.as_path()),
        ("FOOTSTEPS_NO_FETCH", Path::new("1")),
    ];
    let stderr = failure_with_env(&["detect", s(&image)], &env);
    assert!(
        stderr.contains("ssdlite_mobilenet_v2_person.onnx")
            && stderr.contains("scripts/fetch-models.sh"),
        "{stderr}"
    );
    let stderr = failure_with_env(
        &[
            "reid",
            "--positives",
            s(&repo("testdata/vision/ccf")),
            "--negatives",
            s(&repo("testdata/vision/gallery")),
            s(&image),
        ],
        &env,
    );
    assert!(stderr.contains("scripts/fetch-models.sh"), "{stderr}");

    // A corrupt detector next to good embedder files.
    footsteps_vision::models::ensure_models().unwrap();
    let good = footsteps_vision::models::models_dir();
    let corrupt = scratch("corrupt-models");
    std::fs::write(
        corrupt.join("ssdlite_mobilenet_v2_person.onnx"),
        b"\x08\x07not a graph",
    )
    .unwrap();
    for f in [
        "mobilenetv2_features.onnx",
        "mobilenetv2_features.reference.json",
    ] {
        std::fs::copy(good.join(f), corrupt.join(f)).unwrap();
    }
    let env = [
        ("FOOTSTEPS_MODELS", corrupt.as_path()),
        ("FOOTSTEPS_NO_FETCH", Path::new("1")),
    ];
    let stderr = failure_with_env(&["detect", s(&image)], &env);
    assert!(
        stderr.contains("ssdlite_mobilenet_v2_person.onnx")
            && stderr.contains("corrupt")
            && stderr.contains("scripts/fetch-models.sh"),
        "{stderr}"
    );
}

/// Runs `footsteps detect --json` on the astronaut with `env` and the engine flags given;
/// it must succeed and match TensorFlow. Returns its stderr.
fn detect_with(env: &[(&str, &Path)], engine: &[&str]) -> String {
    let image = repo("testdata/vision/ssd/astronaut.png");
    let mut args = vec!["detect", "--json"];
    args.extend_from_slice(engine);
    args.push(s(&image));
    let out = footsteps_with_env(&args, env);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "footsteps {args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let images: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_matches_reference(
        "astronaut.png",
        &detected_boxes(&images[0]),
        &reference_boxes("astronaut.png"),
    );
    stderr
}

/// A warning that the detector runs on tract because of `file`, with the fetch command.
fn assert_tract_fallback(stderr: &str, file: &str, why: &str) {
    assert!(
        stderr.contains("runs on tract instead of ONNX Runtime")
            && stderr.contains(file)
            && stderr.contains(why)
            && stderr.contains("scripts/fetch-models.sh"),
        "expected a fallback warning naming {file} ({why}): {stderr}"
    );
}

#[test]
fn a_bad_onnxruntime_library_falls_back_to_tract_with_a_warning_naming_it() {
    footsteps_vision::models::ensure_models().unwrap();
    let good = footsteps_vision::models::models_dir();
    let lib = footsteps_vision::models::ORT_LIBRARY_FILE;
    let dir = scratch("bad-ort-library");
    // The default engine with every file fetched: ONNX Runtime, no warning.
    let quiet = detect_with(&[], &[]);
    assert!(!quiet.contains("warning"), "{quiet}");
    let quiet = detect_with(&[], &["--engine", "tract"]);
    assert!(!quiet.contains("warning"), "{quiet}");

    // Not a shared library at all.
    let garbage = dir.join("libonnxruntime.so.garbage");
    std::fs::write(&garbage, b"this is not a shared library").unwrap();
    let stderr = detect_with(&[("FOOTSTEPS_ORT_LIB", garbage.as_path())], &[]);
    assert_tract_fallback(&stderr, "libonnxruntime.so.garbage", "not an ELF");
    // The real library cut short.
    let bytes = std::fs::read(good.join(lib)).unwrap();
    let truncated = dir.join("libonnxruntime.so.truncated");
    std::fs::write(&truncated, &bytes[..bytes.len() / 3]).unwrap();
    let stderr = detect_with(&[("FOOTSTEPS_ORT_LIB", truncated.as_path())], &[]);
    assert_tract_fallback(&stderr, "libonnxruntime.so.truncated", "truncated");
    // An ONNX Runtime older than 1.17, and a shared library that is not ONNX Runtime: a
    // stub reporting version 1.10.0, built with and without its entry point by the C
    // compiler that links Rust programs.
    let build_stub = |name: &str, flags: &[&str]| {
        let stub = dir.join(name);
        let cc = std::process::Command::new("cc")
            .args(["-shared", "-fPIC", "-o", s(&stub)])
            .args(flags)
            .arg(repo("testdata/vision/onnxruntime/old_version_stub.c"))
            .output()
            .unwrap();
        assert!(
            cc.status.success(),
            "{}",
            String::from_utf8_lossy(&cc.stderr)
        );
        stub
    };
    let old = build_stub("libonnxruntime.so.1.10.0", &[]);
    let stderr = detect_with(&[("FOOTSTEPS_ORT_LIB", old.as_path())], &[]);
    assert_tract_fallback(&stderr, "libonnxruntime.so.1.10.0", "1.10.0");
    let foreign = build_stub("libnot_onnxruntime.so", &["-DWITHOUT_ENTRY_POINT"]);
    let stderr = detect_with(&[("FOOTSTEPS_ORT_LIB", foreign.as_path())], &[]);
    assert_tract_fallback(&stderr, "libnot_onnxruntime.so", "OrtGetApiBase");

    // The pinned library of the models folder with one byte changed: refused by its hash
    // before it is ever loaded.
    let models = scratch("bad-ort-models");
    for f in [
        "mobilenetv2_features.onnx",
        "mobilenetv2_features.reference.json",
        "ssdlite_mobilenet_v2_person.onnx",
    ] {
        std::fs::copy(good.join(f), models.join(f)).unwrap();
    }
    let mut flipped = bytes.clone();
    let middle = flipped.len() / 2;
    flipped[middle] ^= 0xff;
    std::fs::write(models.join(lib), &flipped).unwrap();
    let env = [
        ("FOOTSTEPS_MODELS", models.as_path()),
        ("FOOTSTEPS_NO_FETCH", Path::new("1")),
    ];
    let stderr = detect_with(&env, &[]);
    assert_tract_fallback(&stderr, lib, "SHA-256");
    // Missing altogether.
    std::fs::remove_file(models.join(lib)).unwrap();
    let stderr = detect_with(&env, &[]);
    assert_tract_fallback(&stderr, lib, "missing");
    // A good library next to a corrupt detector graph: both engines run that graph, so
    // there is nothing to fall back to and the error names it.
    std::fs::copy(good.join(lib), models.join(lib)).unwrap();
    std::fs::write(
        models.join("ssdlite_mobilenet_v2_person.onnx"),
        b"\x08\x07garbage",
    )
    .unwrap();
    let image = repo("testdata/vision/ssd/astronaut.png");
    let stderr = failure_with_env(&["detect", s(&image)], &env);
    assert!(
        stderr.contains("ssdlite_mobilenet_v2_person.onnx")
            && stderr.contains("corrupt")
            && stderr.contains("scripts/fetch-models.sh"),
        "{stderr}"
    );
    // An unknown engine name is a usage error.
    let out = footsteps(&[
        "detect",
        "--engine",
        "cuda",
        s(&repo("testdata/vision/ssd/astronaut.png")),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("cuda") && stderr.contains("tract"),
        "{stderr}"
    );
}

/// A folder holding copies of some ccf_test crops.
fn crops(dir: &Path, names: &[&str]) {
    std::fs::create_dir_all(dir).unwrap();
    for n in names {
        std::fs::copy(
            repo(&format!("testdata/vision/ccf/{n}.jpg")),
            dir.join(format!("{n}.jpg")),
        )
        .unwrap();
    }
}

#[test]
fn reid_tells_the_leader_from_unseen_people() {
    reid_accuracy_with("reid", &[]);
}

#[test]
fn reid_with_a_smaller_embedder_input_keeps_the_accuracy() {
    reid_accuracy_with("reid-small", &["--embedder-size", "96x192"]);
}

/// Bootstraps `footsteps reid` on p01–p04 with the gallery negatives and checks its
/// answers on p05–p14 (the leader) and n08–n14 (never in the gallery).
fn reid_accuracy_with(name: &str, extra: &[&str]) {
    let dir = scratch(name);
    let positives = dir.join("positives");
    crops(&positives, &["p01", "p02", "p03", "p04"]);
    let queries = dir.join("queries");
    let leader: Vec<String> = (5..=14).map(|i| format!("p{i:02}")).collect();
    let others: Vec<String> = (8..=14)
        .flat_map(|i| [format!("n{i:02}-01"), format!("n{i:02}-02")])
        .collect();
    let names: Vec<&str> = leader.iter().chain(&others).map(String::as_str).collect();
    crops(&queries, &names);
    let gallery = repo("testdata/vision/gallery");
    let mut args = vec![
        "reid",
        "--json",
        "--positives",
        s(&positives),
        "--negatives",
        s(&gallery),
        s(&queries),
    ];
    args.extend_from_slice(extra);
    let out = json(&args);
    let answers = out.as_array().unwrap();
    assert_eq!(answers.len(), 24);
    let mut correct = 0;
    for a in answers {
        for key in ["query", "leader", "confidence", "leader_probability"] {
            assert!(a.get(key).is_some(), "no {key:?} in {a}");
        }
        let file = a["query"].as_str().unwrap();
        let is_leader = Path::new(file)
            .file_name()
            .unwrap()
            .to_string_lossy()
            .starts_with('p');
        let confidence = a["confidence"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&confidence), "{a}");
        if a["leader"].as_bool().unwrap() == is_leader {
            correct += 1;
        }
    }
    let accuracy = f64::from(correct) / answers.len() as f64;
    assert!(accuracy >= 0.95, "accuracy {accuracy} ({correct}/24)");
}

#[test]
fn reid_refuses_empty_folders_and_bad_queries() {
    let dir = scratch("reid-bad");
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::write(empty.join("notes.txt"), "no images here").unwrap();
    let gallery = repo("testdata/vision/gallery");
    let query = repo("testdata/vision/ccf/p05.jpg");
    let stderr = failure(&[
        "reid",
        "--positives",
        s(&empty),
        "--negatives",
        s(&gallery),
        s(&query),
    ]);
    assert!(
        stderr.contains("holds no images") && stderr.contains("empty"),
        "{stderr}"
    );

    let positives = dir.join("positives");
    crops(&positives, &["p01", "p02"]);
    let stderr = failure(&[
        "reid",
        "--positives",
        s(&positives),
        "--negatives",
        s(&empty),
        s(&query),
    ]);
    assert!(stderr.contains("holds no images"), "{stderr}");

    for size in ["12x", "100x224", "224"] {
        let stderr = failure(&[
            "reid",
            "--embedder-size",
            size,
            "--positives",
            s(&positives),
            "--negatives",
            s(&gallery),
            s(&query),
        ]);
        assert!(
            stderr.contains("input") || stderr.contains("WxH"),
            "{size}: {stderr}"
        );
    }

    let broken = dir.join("broken.jpg");
    let jpeg = std::fs::read(&query).unwrap();
    std::fs::write(&broken, &jpeg[..jpeg.len() / 2]).unwrap();
    let stderr = failure(&[
        "reid",
        "--positives",
        s(&positives),
        "--negatives",
        s(&gallery),
        s(&broken),
    ]);
    assert!(stderr.contains("broken.jpg"), "{stderr}");
}

/// The leader's box of one frame of `footsteps identify --json`, checking the keys.
fn leader_box(i: usize, f: &Value) -> Option<BoxPx> {
    for key in ["frame", "file", "time_s", "phase", "leader"] {
        assert!(f.get(key).is_some(), "frame {i}: no {key:?} in {f}");
    }
    assert_eq!(f["frame"], i);
    let leader = &f["leader"];
    if leader.is_null() {
        return None;
    }
    assert!(leader["confidence"].is_number(), "{f}");
    assert!(leader["source"].is_string(), "{f}");
    Some(BoxPx::new(
        leader["x"].as_f64().unwrap(),
        leader["y"].as_f64().unwrap(),
        leader["w"].as_f64().unwrap(),
        leader["h"].as_f64().unwrap(),
    ))
}

#[test]
fn identify_follows_the_tennis_player() {
    let seq = repo("testdata/vision/tennis");
    let out = json(&[
        "identify",
        "--json",
        "--bootstrap-s",
        "0.2",
        "--detect-every",
        "3",
        s(&seq),
    ]);
    let frames = out.as_array().unwrap();
    assert_eq!(frames.len(), 12);
    let leaders: Vec<Option<BoxPx>> = frames
        .iter()
        .enumerate()
        .map(|(i, f)| leader_box(i, f))
        .collect();
    // Frame 0: the bootstrap's largest box is TensorFlow's detection of the player.
    let reference = reference_boxes("00000.jpg")[0].0;
    let first = leaders[0].expect("a leader on frame 0");
    assert!(
        first.iou(&reference) >= 0.9,
        "frame 0: {first:?} vs {reference:?}"
    );
    // The detector misses the running player on a couple of bootstrap frames (motion
    // blur); the leader is known on all the others, and every frame after the bootstrap.
    let known = leaders.iter().filter(|l| l.is_some()).count();
    assert!(known >= 10, "leader on {known} of 12 frames");
    // Wherever the detector sees someone (threshold 0.3), the leader is that person:
    // the player runs 130 px to the left in these 12 frames, so this checks that the box
    // follows them rather than staying put.
    let mut args = vec![
        "detect".to_string(),
        "--json".into(),
        "--threshold".into(),
        "0.3".into(),
    ];
    for i in 0..12 {
        args.push(s(&seq.join(format!("{i:05}.jpg"))).to_string());
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let detections = json(&args);
    let mut compared = 0;
    for (i, (leader, image)) in leaders
        .iter()
        .zip(detections.as_array().unwrap())
        .enumerate()
    {
        let (Some(leader), Some((best, _))) = (leader, detected_boxes(image).first().copied())
        else {
            continue;
        };
        let iou = leader.iou(&best);
        assert!(
            iou >= 0.6,
            "frame {i}: leader {leader:?} vs detection {best:?} (IoU {iou})"
        );
        compared += 1;
    }
    assert!(compared >= 8, "only {compared} frames compared");
    let last = leaders[11].unwrap();
    assert!(
        last.x < first.x - 80.0,
        "the box did not follow the player: {last:?}"
    );
    let phase = |f: &Value| f["phase"].as_str().unwrap().to_string();
    assert_eq!(phase(&frames[0]), "bootstrap");
    assert_eq!(phase(&frames[11]), "following");
}

#[test]
fn identify_refuses_an_empty_folder_and_bad_arguments() {
    let dir = scratch("identify-bad");
    let stderr = failure(&["identify", s(&dir)]);
    assert!(stderr.contains("holds no images"), "{stderr}");
    let stderr = failure(&["identify", "--fps", "0", s(&repo("testdata/vision/tennis"))]);
    assert!(stderr.contains("--fps"), "{stderr}");
    let stderr = failure(&[
        "identify",
        "--tracker",
        "camshift",
        s(&repo("testdata/vision/tennis")),
    ]);
    assert!(stderr.contains("camshift"), "{stderr}");
}

#[test]
fn track_follows_the_synthetic_person_and_reports_the_occlusion() {
    let out = json(&[
        "track",
        "--json",
        "--tracker",
        "kcf",
        s(&repo("testdata/track/synth")),
    ]);
    for key in [
        "tracker",
        "frames",
        "init",
        "fps",
        "update_median_ms",
        "frames_lost",
        "mean_iou",
        "per_frame",
    ] {
        assert!(out.get(key).is_some(), "no {key:?}");
    }
    assert_eq!(out["tracker"], "kcf");
    assert_eq!(out["frames"], 80);
    let mean = out["mean_iou"].as_f64().unwrap();
    assert!(mean >= 0.7, "mean IoU {mean}");
    assert!(out["fps"].as_f64().unwrap() > 0.0);
    let per_frame = out["per_frame"].as_array().unwrap();
    assert_eq!(per_frame.len(), 80);
    // The pillar covers the person on sequence frames 79–111 (rows 29–61 here): the loss
    // is reported there and nowhere in the clear first 25 frames.
    let lost: Vec<usize> = per_frame
        .iter()
        .filter(|f| f["lost"].as_bool().unwrap())
        .map(|f| f["frame"].as_u64().unwrap() as usize)
        .collect();
    assert!(!lost.is_empty(), "the occlusion was not reported");
    assert!(
        lost.iter().all(|&f| f >= 25),
        "lost on clear frames: {lost:?}"
    );
    let last = per_frame.last().unwrap();
    assert!(
        last["iou"].as_f64().unwrap() >= 0.5,
        "not re-acquired: {last}"
    );
}

#[test]
fn track_refuses_zero_size_and_out_of_frame_boxes_and_empty_folders() {
    let seq = repo("testdata/track/synth");
    for init in ["10,10,0,20", "10,10,20,-5", "5000,5000,40,40", "nan,1,2,3"] {
        let stderr = failure(&["track", "--tracker", "csrt", "--init", init, s(&seq)]);
        assert!(
            stderr.to_lowercase().contains("box") || stderr.contains("not a number"),
            "--init {init}: {stderr}"
        );
    }
    let stderr = failure(&["track", "--init", "1,2,3", s(&seq)]);
    assert!(stderr.contains("4 numbers"), "{stderr}");
    let dir = scratch("track-empty");
    let stderr = failure(&["track", "--init", "1,2,30,40", s(&dir)]);
    assert!(stderr.contains("holds no images"), "{stderr}");
    let stderr = failure(&["track", "--tracker", "meanshift", s(&seq)]);
    assert!(stderr.contains("meanshift"), "{stderr}");
}

#[test]
fn every_shipped_tracking_sequence_runs_without_an_init_flag() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../testdata/track");
    let mut sequences = 0;
    for entry in std::fs::read_dir(&root).unwrap() {
        let dir = entry.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        sequences += 1;
        let out = Command::new(env!("CARGO_BIN_EXE_footsteps"))
            .args(["track", "--tracker", "mosse", "--json"])
            .arg(&dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}: {}",
            dir.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert!(
        sequences >= 2,
        "{sequences} sequences in {}",
        root.display()
    );
}
