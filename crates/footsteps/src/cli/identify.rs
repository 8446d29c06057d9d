//! `footsteps identify SEQ_DIR [--fps F] [--tracker csrt|kcf|mosse|none] [--json]`: runs
//! the leader identification state machine (bootstrap, then detection every m frames with
//! the drift gate and the KNN, the image tracker in between) over a folder of frames and
//! prints the leader's box per frame.
//!
//! The KNN's negatives come from the gallery `testdata/vision/gallery/` of the workspace
//! (or `--gallery DIR`).

use std::path::PathBuf;

use anyhow::{Context, bail};
use footsteps_core::Timestamp;
use footsteps_vision::detect::{DetectorParams, image_files_in, load_rgb};
use footsteps_vision::engine::InferenceEngine;
use footsteps_vision::identify::{BoxSource, IdentifierParams, LeaderIdentifier, Phase};
use footsteps_vision::reid::{Gallery, KnnParams, KnnRecogniser};
use footsteps_vision::track::TrackerKind;
use serde::Serialize;

/// Arguments of `footsteps identify`.
#[derive(Debug, clap::Args)]
pub struct IdentifyArgs {
    /// Folder of frames (taken in name order).
    pub seq_dir: PathBuf,
    /// Frame rate of the sequence (frames per second), which gives the frames' times.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Bootstrap length (s).
    #[arg(long, default_value_t = 0.5)]
    pub bootstrap_s: f64,
    /// A detection every this many frames (m).
    #[arg(long, default_value_t = 5)]
    pub detect_every: usize,
    /// Image tracker between detections: csrt, kcf, mosse or none.
    #[arg(long, default_value = "csrt")]
    pub tracker: String,
    /// Folder of crops of other people (default: the workspace's testdata/vision/gallery).
    #[arg(long)]
    pub gallery: Option<PathBuf>,
    /// Detector score threshold.
    #[arg(long, default_value_t = 0.5)]
    pub threshold: f32,
    /// Embedder input size `WxH` in pixels (multiples of 32; see `footsteps reid`).
    #[arg(long, default_value = "224x224")]
    pub embedder_size: String,
    /// Inference engine of both networks: onnxruntime (falls back to tract when its
    /// library is missing) or tract.
    #[arg(long, default_value_t = InferenceEngine::default())]
    pub engine: InferenceEngine,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The leader in one frame.
#[derive(Debug, Serialize)]
struct LeaderOut {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
    source: BoxSource,
    confidence: f64,
}

/// One frame of the output.
#[derive(Debug, Serialize)]
struct FrameOut {
    frame: usize,
    file: String,
    time_s: f64,
    phase: Phase,
    leader: Option<LeaderOut>,
}

/// Runs `footsteps identify`.
pub fn run(args: IdentifyArgs) -> anyhow::Result<()> {
    if !(args.fps.is_finite() && args.fps > 0.0) {
        bail!("--fps must be positive, got {}", args.fps);
    }
    let files = image_files_in(&args.seq_dir)?;
    footsteps_vision::models::ensure_models()?;
    let gallery_dir = match &args.gallery {
        Some(dir) => dir.clone(),
        None => footsteps_vision::models::workspace_root()
            .map(|root| root.join("testdata/vision/gallery"))
            .context(
                "no --gallery given and the workspace (with testdata/vision/gallery) was not found",
            )?,
    };
    if !(1..=footsteps::follower::MAX_DETECT_EVERY).contains(&args.detect_every) {
        anyhow::bail!(
            "--detect-every {} must be from 1 to {} frames (10 s at 30 fps)",
            args.detect_every,
            footsteps::follower::MAX_DETECT_EVERY
        );
    }
    let (width, height) = super::reid::parse_embedder_size(&args.embedder_size)?;
    let mut embedder = super::engine::embedder(args.engine, (width, height))?;
    let gallery = Gallery::from_dir(&gallery_dir, embedder.as_mut())?;
    let knn = KnnRecogniser::new(KnnParams::default(), gallery)?;
    let params = IdentifierParams {
        bootstrap_s: args.bootstrap_s,
        detect_every: args.detect_every,
        ..IdentifierParams::default()
    };
    let detector = super::engine::detector(
        args.engine,
        DetectorParams {
            score_threshold: args.threshold,
            ..DetectorParams::default()
        },
    )?;
    let mut identifier = LeaderIdentifier::new(params, knn, embedder)?.with_detector(detector);
    if args.tracker != "none" {
        let kind: TrackerKind = args.tracker.parse()?;
        identifier = identifier.with_tracker(kind.create());
    }
    let mut out = Vec::with_capacity(files.len());
    for (i, file) in files.iter().enumerate() {
        let frame = load_rgb(file)?;
        let time_s = i as f64 / args.fps;
        let est = identifier
            .step_frame(Timestamp::from_secs_f64(time_s), &frame, None)
            .with_context(|| format!("frame {i} ({})", file.display()))?;
        out.push(FrameOut {
            frame: i,
            file: file.display().to_string(),
            time_s,
            phase: est.phase,
            leader: est.leader.map(|l| LeaderOut {
                x: l.bbox.x,
                y: l.bbox.y,
                w: l.bbox.w,
                h: l.bbox.h,
                source: l.source,
                confidence: l.confidence,
            }),
        });
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        for f in &out {
            match &f.leader {
                Some(l) => println!(
                    "{:4} {} leader x {:.1} y {:.1} w {:.1} h {:.1} ({}, {:.2})",
                    f.frame,
                    f.phase.name(),
                    l.x,
                    l.y,
                    l.w,
                    l.h,
                    l.source.name(),
                    l.confidence
                ),
                None => println!("{:4} {} no leader", f.frame, f.phase.name()),
            }
        }
    }
    Ok(())
}
