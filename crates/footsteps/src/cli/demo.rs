//! `footsteps demo`: the paper's hallway experiment with the whole pipeline in the loop.
//! `--record FILE.mcap` also writes the run (sensors, the pipeline's outputs, the ground
//! truth) as a ROS 2 MCAP recording.

use super::figures;
use anyhow::Context;
use footsteps::record::{RunRecorder, check_output, sim_frames};
use footsteps::report::error_stats::metres_or_dash;
use footsteps::run::{
    PipelineRun, RunEventKind, RunOptions, Traces, build_identifier_on, run_pipeline,
    run_pipeline_observed,
};
use footsteps_core::Point2;
use footsteps_io::mcap_log::RecorderConfig;
use footsteps_io::plot::{Axes, Figure, Series, SeriesStyle};
use footsteps_sim::{CameraOutput, Scenario, SimMap};
use footsteps_vision::identify::LeaderIdentifier;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Arguments of `footsteps demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Scenario file (default: the shipped hallway).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Seed (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Where the figures go.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Tell people apart by geometry only, without the CNN (faster, no model files).
    #[arg(long)]
    pub no_cnn: bool,
    /// What the simulated camera hands the pipeline: `boxes` (an ideal detector's) or
    /// `images` (rendered frames for the real detector, image tracker and re-id network;
    /// needs the CNN). Default: the scenario's `sensors.camera.output`.
    #[arg(long, value_name = "boxes|images")]
    pub camera: Option<CameraOutput>,
    /// Robot config file (TOML; default: the built-in defaults of `config/robot.toml`).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Print the report as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also record the run as MCAP (ROS 2 schemas, opens in Foxglove).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// With `--record`: also write raw colour and depth images of RGB-D frames (large).
    #[arg(long, requires = "record")]
    pub record_images: bool,
    /// With `--record`: overwrite an existing file (never the scenario or its map).
    #[arg(long, requires = "record")]
    pub force: bool,
}

/// The pipeline parameters of a `--config` file, or the defaults.
pub fn load_params(config: Option<&Path>) -> anyhow::Result<footsteps::follower::FollowerParams> {
    match config {
        None => Ok(footsteps::follower::FollowerParams::default()),
        Some(path) => {
            let file = path.display().to_string();
            Ok(footsteps::follower::RobotConfig::load(path)?.to_params(&file)?)
        }
    }
}

/// Whether a run uses the CNN recogniser: not with `--no-cnn`, nor with the config's
/// `[recognition] mode = "geometric"`.
pub fn uses_cnn(no_cnn: bool, params: &footsteps::follower::FollowerParams) -> bool {
    !no_cnn && params.recognition == footsteps::follower::Recognition::Cnn
}

/// The CNN recogniser a run with `camera` output needs: none for geometric recognition on
/// boxes; the detector and the image tracker added for rendered frames.
pub fn recogniser_for(
    camera: CameraOutput,
    no_cnn: bool,
    params: &footsteps::follower::FollowerParams,
    quiet: bool,
) -> anyhow::Result<Option<LeaderIdentifier>> {
    let cnn = uses_cnn(no_cnn, params);
    match camera {
        CameraOutput::Boxes if !cnn => Ok(None),
        CameraOutput::Boxes => Ok(Some(load_identifier(quiet, params)?)),
        CameraOutput::Images if !cnn => anyhow::bail!(
            "--camera images runs the person detector on rendered frames, so it needs the CNN \
             recogniser: drop --no-cnn (or set [recognition] mode = \"cnn\")"
        ),
        CameraOutput::Images => {
            let identifier = load_identifier(quiet, params)?;
            let detector = super::engine::detector(
                params.inference_engine,
                footsteps_vision::detect::DetectorParams::default(),
            )?;
            Ok(Some(
                identifier
                    .with_detector(detector)
                    .with_tracker(params.image_tracker.create()),
            ))
        }
    }
}

/// `scenario` with its camera output replaced by `camera` when given.
pub fn with_camera(mut scenario: Scenario, camera: Option<CameraOutput>) -> Scenario {
    if let Some(camera) = camera {
        scenario.sensors.camera.output = camera;
    }
    scenario
}

/// The name of the recognition a run uses, as reports print it.
pub fn recognition_name(cnn: bool) -> &'static str {
    if cnn { "cnn" } else { "geometric" }
}

/// The repository root: the shipped scenarios and test data live there.
pub fn repo_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let from_build = manifest
        .parent()
        .and_then(Path::parent)
        .map(Path::to_path_buf);
    match from_build {
        Some(root) if root.join("scenarios").is_dir() => root,
        _ => PathBuf::from("."),
    }
}

/// Loads the CNN recogniser with the identification, KNN, embedder and gallery settings
/// of `params`, fetching the model files first if they are missing.
pub fn load_identifier(
    quiet: bool,
    params: &footsteps::follower::FollowerParams,
) -> anyhow::Result<LeaderIdentifier> {
    let root = repo_root();
    let missing =
        footsteps_vision::models::model_path(footsteps_vision::models::EMBEDDER_FILE).is_err();
    if missing {
        if !quiet && !footsteps_vision::models::fetch_forbidden() {
            eprintln!(
                "footsteps: the model files are missing; fetching them with {}",
                footsteps_vision::models::FETCH_COMMAND
            );
        }
        footsteps_vision::models::ensure_models().context("fetching the model files")?;
    }
    let gallery = params
        .gallery_dir
        .clone()
        .unwrap_or_else(|| root.join("testdata/vision/gallery"));
    let (identifier, fallback) = build_identifier_on(
        params.inference_engine,
        &gallery,
        params.identifier.clone(),
        params.knn.clone(),
        params.embedder_input_px,
    )
    .context("building the CNN recogniser")?;
    if let Some(reason) = fallback {
        eprintln!(
            "footsteps: warning: the embedder runs on tract instead of ONNX Runtime: {reason}"
        );
    }
    Ok(identifier)
}

/// Runs `footsteps demo`.
pub fn run(args: DemoArgs) -> anyhow::Result<()> {
    let root = repo_root();
    let scenario_path = args
        .scenario
        .clone()
        .unwrap_or_else(|| root.join("scenarios/hallway.toml"));
    let scenario = Scenario::load(&scenario_path)
        .with_context(|| format!("loading {}", scenario_path.display()))?;
    let scenario = with_camera(scenario, args.camera);
    let params = load_params(args.config.as_deref())?;
    let cnn = uses_cnn(args.no_cnn, &params);
    let identifier = recogniser_for(
        scenario.sensors.camera.output,
        args.no_cnn,
        &params,
        args.json,
    )?;
    let options = RunOptions {
        seed: args.seed.unwrap_or(scenario.seed),
        params,
        ..RunOptions::default()
    };
    if let Some(path) = &args.record {
        let inputs: Vec<&Path> = args.scenario.iter().map(PathBuf::as_path).collect();
        check_output(path, args.force, &inputs).context("--record")?;
    }
    let mut recorder = match &args.record {
        Some(path) => {
            // The recording's frames carry the simulated robot's sensor mountings.
            let sim = footsteps_sim::Simulator::new(&scenario, options.seed)?;
            let config = RecorderConfig {
                frames: sim_frames(sim.mounts()),
                record_images: args.record_images,
                ..RecorderConfig::default()
            };
            Some(
                RunRecorder::create(path, config)
                    .with_context(|| format!("creating the recording {}", path.display()))?,
            )
        }
        None => None,
    };
    let recorder_on_interrupt = recorder
        .as_ref()
        .map(|r| super::interrupt::on_interrupt(r.interrupt_finisher()));
    let bar = progress_bar(!args.json);
    let progress = |f: f64| {
        if let Some(bar) = &bar {
            bar.set_position((f * 1000.0) as u64);
        }
    };
    let run = match &mut recorder {
        Some(r) => run_pipeline_observed(&scenario, &options, identifier, progress, r)?,
        None => run_pipeline(&scenario, &options, identifier, progress)?,
    };
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    drop(recorder_on_interrupt);
    let recording = args.record.clone().filter(|_| recorder.is_some());
    if let (Some(r), Some(path)) = (recorder, &args.record) {
        let summary = r
            .finish()
            .with_context(|| format!("writing the recording {}", path.display()))?;
        if let Some(w) = super::recording::images_warning(args.record_images, &summary, path) {
            eprintln!("{w}");
        }
        if !args.json {
            println!("recording     {}", path.display());
        }
    }
    let written = write_figures(&args.out, &scenario, Some(&scenario.map), &run)?;
    if args.json {
        let report = DemoJson {
            report: &run.report,
            recognition: recognition_name(cnn),
            recording,
            figures: written,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&run, cnn);
        for f in written {
            println!("figure        {}", f.display());
        }
    }
    Ok(())
}

/// `demo --json`: the run report with what ran and what was written.
#[derive(serde::Serialize)]
struct DemoJson<'a> {
    #[serde(flatten)]
    report: &'a footsteps::run::RunReport,
    /// `cnn` or `geometric`: the recognition that ran.
    recognition: &'static str,
    /// The MCAP written with `--record`, or null.
    recording: Option<PathBuf>,
    /// The figures written.
    figures: Vec<PathBuf>,
}

/// A progress bar on stderr when it is a terminal and output is for people.
pub fn progress_bar(enabled: bool) -> Option<indicatif::ProgressBar> {
    (enabled && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new(1000);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} simulating [{bar:40}] {percent}% ({elapsed})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    })
}

fn print_report(run: &PipelineRun, cnn: bool) {
    let r = &run.report;
    println!(
        "scenario      {} (seed {}), recognition: {}",
        r.scenario,
        r.seed,
        if cnn { "CNN + KNN" } else { "geometric" }
    );
    if r.error_samples == 0 {
        println!("following     not scored: the robot never moved, so it followed nothing");
    } else {
        println!(
            "following     error vs the leader's footsteps: RMS {}, p95 {}, max {} ({} samples)",
            metres_or_dash(r.error_rms_m),
            metres_or_dash(r.error_p95_m),
            metres_or_dash(r.error_max_m),
            r.error_samples
        );
    }
    println!(
        "leader        estimate RMS {:.3} m vs truth, {} identity switches",
        r.identity.leader_error_rms_m, r.identity_switches
    );
    let fusion: Vec<String> = r
        .fusion_seconds
        .iter()
        .filter(|(_, s)| **s > 0.0)
        .map(|(k, s)| format!("{k} {s:.1} s"))
        .collect();
    println!("fusion        {}", fusion.join(", "));
    println!(
        "safety        {} obstacle stops, {} alarms, {} faults, min clearance {:.2} m",
        r.stops, r.alarms, r.faults, r.min_clearance_m
    );
    println!(
        "collisions    {} with the robot moving, {} walked into it standing{}",
        r.collisions_robot_moving,
        r.collisions_robot_stationary,
        r.collision_details
            .iter()
            .map(|c| format!(
                "; {} at {:.1} s, closing at {:.2} m/s",
                c.target, c.t_s, c.closing_speed_m_s
            ))
            .collect::<String>()
    );
    let metres = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.2} m"));
    println!(
        "leader felt   waited {:.1} s for the alarm, lag mean {} / max {}, completion {}, on someone else {:.1} s of {:.1} s tracked",
        r.leader_wait_s,
        metres(r.lag_mean_m),
        metres(r.lag_max_m),
        r.completion
            .map_or("–".to_string(), |c| format!("{:.0} %", 100.0 * c)),
        r.wrong_target_s,
        r.tracking_s
    );
    if let Some(v) = &r.vision {
        let share = |x: Option<f64>| x.map_or("–".to_string(), |x| format!("{:.0} %", 100.0 * x));
        let ms = |t: Option<footsteps::run::TimingStats>| {
            t.map_or("–".to_string(), |t| {
                format!("{:.1} / {:.1} ms", t.mean_ms, t.p99_ms)
            })
        };
        println!(
            "camera        {} rendered frames: {} detection ({}), {} tracker ({}); detector recall {}, precision {}; tracker lost {} of {} starts; leader box on someone else {} / nobody {} of {} frames",
            v.frames,
            v.detection_frames,
            ms(v.detection_frame_ms),
            v.tracker_frames,
            ms(v.tracker_frame_ms),
            share(v.detector_recall),
            share(v.detector_precision),
            v.tracker_losses,
            v.tracker_starts,
            v.leader_box_on_other,
            v.leader_box_on_nobody,
            v.leader_box_frames
        );
        let bands: Vec<String> = v
            .recall_by_depth
            .iter()
            .map(|b| {
                let recall = (b.judged > 0).then(|| b.found as f64 / b.judged as f64);
                format!(
                    "{:.0}–{:.0} m {} of {}",
                    b.from_m,
                    b.to_m,
                    share(recall),
                    b.judged
                )
            })
            .collect();
        println!("              recall by depth: {}", bands.join(", "));
    }
    println!("path          {:.1} m reconstructed", r.path_length_m);
    println!(
        "time          {:.1} s simulated in {:.2} s wall ({:.1}x real time)",
        r.simulated_s,
        r.wall_s,
        r.simulated_s / r.wall_s.max(1e-9)
    );
    for e in &r.expected {
        println!(
            "expected      {} [{:.0}-{:.0} s]: {} ({})",
            e.kind,
            e.from_s,
            e.to_s,
            if e.met { "met" } else { "NOT met" },
            e.observed
        );
    }
}

/// Writes the paper-style figures: top view (map, leader measurements, path, robot) and
/// the following error over time, as SVG and PNG.
pub fn write_figures(
    out: &Path,
    scenario: &Scenario,
    map: Option<&SimMap>,
    run: &PipelineRun,
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let seed = run.report.seed;
    let top = top_view(scenario, map, &run.traces, seed);
    let error = error_figure(scenario, seed, &run.traces, run.report.simulated_s);
    let mut written = Vec::new();
    for (stem, fig) in [("top_view", &top), ("following_error", &error)] {
        let size = fig.size_for_width(1400);
        let svg = out.join(format!("{stem}.svg"));
        let png = out.join(format!("{stem}.png"));
        fig.save_svg(&svg, size)
            .with_context(|| format!("writing {}", svg.display()))?;
        fig.save_png(&png, size)
            .with_context(|| format!("writing {}", png.display()))?;
        written.extend([svg, png]);
    }
    Ok(written)
}

fn top_view(scenario: &Scenario, map: Option<&SimMap>, traces: &Traces, seed: u64) -> Figure {
    let mut fig = Figure {
        title: format!("{} (seed {seed}): top view", scenario.name),
        walls: map
            .map(|m| m.segments().iter().map(|s| [s.a, s.b]).collect())
            .unwrap_or_default(),
        walls_label: "walls".into(),
        ..Default::default()
    };
    fig.areas.extend(figures::obstacle_area(scenario));
    fig.series
        .extend(figures::people_series(scenario, &traces.pedestrians));
    fig.series.push(Series {
        label: figures::leader_label(scenario),
        color: figures::LEADER,
        style: SeriesStyle::Line,
        size: 2,
        points: traces.leader.clone(),
    });
    fig.series.push(Series {
        label: "leader measured".into(),
        color: figures::MEASURED,
        style: SeriesStyle::Stars,
        size: 3,
        points: traces.leader_measured.iter().step_by(2).copied().collect(),
    });
    fig.series.push(Series {
        label: "clothoid path".into(),
        color: figures::PATH,
        style: SeriesStyle::Line,
        size: 2,
        points: traces.path.clone(),
    });
    fig.series.push(Series {
        label: "robot".into(),
        color: figures::ROBOT,
        style: SeriesStyle::Line,
        size: 2,
        points: traces.robot.clone(),
    });
    fig
}

/// Colour of an event's marks on the time axis.
fn event_colour(kind: RunEventKind) -> figures::Rgb {
    match kind {
        RunEventKind::Stop => (255, 127, 14),
        RunEventKind::Alarm => (214, 39, 40),
        RunEventKind::Fault => (140, 86, 75),
        RunEventKind::LeaderLost => (148, 103, 189),
        RunEventKind::LeaderReacquired => (44, 160, 44),
    }
}

/// The following error over the whole run, in metres from zero to a little above its
/// maximum, with the run's events marked where they happened.
fn error_figure(scenario: &Scenario, seed: u64, traces: &Traces, simulated_s: f64) -> Figure {
    let max_error_m = traces
        .error_over_time
        .iter()
        .map(|&(_, e)| e)
        .filter(|e| e.is_finite())
        .fold(0.0, f64::max);
    let top_m = if max_error_m > 0.0 {
        1.1 * max_error_m
    } else {
        0.1
    };
    let end_s = traces
        .error_over_time
        .iter()
        .map(|&(t, _)| t)
        .chain(traces.events.iter().map(|e| e.t_s))
        .filter(|t| t.is_finite())
        .fold(simulated_s, f64::max)
        .max(1.0);
    let mut series = vec![Series {
        label: "following error".into(),
        color: figures::ROBOT,
        style: SeriesStyle::Line,
        size: 2,
        points: traces
            .error_over_time
            .iter()
            .map(|&(t, e)| Point2::new(t, e))
            .collect(),
    }];
    for kind in RunEventKind::ALL {
        let times: Vec<Point2> = traces
            .events
            .iter()
            .filter(|e| e.kind == kind)
            .map(|e| Point2::new(e.t_s, 0.0))
            .collect();
        if !times.is_empty() {
            series.push(Series {
                label: format!("{} ({})", kind.name(), times.len()),
                color: event_colour(kind),
                style: SeriesStyle::VerticalLines,
                size: 2,
                points: times,
            });
        }
    }
    Figure {
        title: format!(
            "{} (seed {seed}): following error (robot to the leader's footsteps) over time",
            scenario.name
        ),
        axes: Axes {
            x_label: "time (s)".into(),
            y_label: "following error (m)".into(),
            x_range: Some((0.0, end_s)),
            y_range: Some((0.0, top_m)),
            aspect: Some(0.3),
        },
        series,
        ..Default::default()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use footsteps::run::RunEvent;
    use footsteps_sim::PersonId;

    fn scenario(file: &str) -> Scenario {
        Scenario::load(&repo_root().join("scenarios").join(file)).unwrap()
    }

    fn svg_of(fig: &Figure, name: &str) -> String {
        let dir = std::env::temp_dir().join(format!("footsteps-demo-fig-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("{name}.svg"));
        fig.save_svg(&path, fig.size_for_width(1400)).unwrap();
        // FOOTSTEPS_PLOT_DUMP=DIR keeps a PNG to look at.
        if let Ok(dump) = std::env::var("FOOTSTEPS_PLOT_DUMP") {
            fig.save_png(
                &Path::new(&dump).join(format!("{name}.png")),
                fig.size_for_width(1400),
            )
            .unwrap();
        }
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        svg
    }

    fn line(from: Point2, to: Point2) -> Vec<Point2> {
        (0..=20)
            .map(|i| from + (to - from) * (i as f64 / 20.0))
            .collect()
    }

    fn traces() -> Traces {
        let at = |kind, t_s| RunEvent { t_s, kind };
        Traces {
            robot: line(Point2::new(0.0, 0.0), Point2::new(24.0, 0.0)),
            leader: line(Point2::new(1.0, 0.0), Point2::new(27.0, 0.0)),
            pedestrians: [
                (
                    PersonId(1),
                    line(Point2::new(20.0, -5.5), Point2::new(20.0, 5.5)),
                ),
                (
                    PersonId(2),
                    line(Point2::new(14.0, 1.5), Point2::new(14.0, 1.5)),
                ),
            ]
            .into_iter()
            .collect(),
            leader_measured: line(Point2::new(1.0, 0.1), Point2::new(26.0, 0.1)),
            leader_filtered: Vec::new(),
            path: line(Point2::new(1.0, 0.0), Point2::new(25.0, 0.0)),
            error_over_time: (60..300)
                .map(|i| (i as f64 * 0.1, 0.05 + 0.3 * (i as f64 * 0.05).sin().abs()))
                .collect(),
            events: vec![
                at(RunEventKind::Stop, 8.0),
                at(RunEventKind::Alarm, 12.5),
                at(RunEventKind::LeaderLost, 14.0),
                at(RunEventKind::LeaderReacquired, 17.0),
                at(RunEventKind::Stop, 21.0),
            ],
        }
    }

    #[test]
    fn the_error_figure_is_in_seconds_and_metres_from_zero_with_the_events_marked() {
        let traces = traces();
        let fig = error_figure(&scenario("b_crossing.toml"), 12, &traces, 35.0);
        assert_eq!(fig.axes.x_label, "time (s)");
        assert_eq!(fig.axes.y_label, "following error (m)");
        assert_eq!(fig.axes.x_range, Some((0.0, 35.0)));
        let max_m = traces
            .error_over_time
            .iter()
            .map(|e| e.1)
            .fold(0.0, f64::max);
        let (y0, y1) = fig.axes.y_range.unwrap();
        assert_eq!(y0, 0.0);
        assert!(
            y1 > max_m && y1 <= 1.2 * max_m,
            "{y1} for a maximum of {max_m}"
        );
        assert!(
            fig.series
                .iter()
                .all(|s| s.points.iter().all(|p| p.y >= 0.0))
        );
        assert!(!fig.title.contains("dm"), "{}", fig.title);
        let legend: Vec<String> = fig.legend().into_iter().map(|e| e.label).collect();
        assert_eq!(
            legend,
            [
                "following error",
                "stop (2)",
                "alarm (1)",
                "leader lost (1)",
                "leader re-acquired (1)"
            ]
        );
        assert_eq!(
            figures::shared_colours(&fig),
            Vec::<(String, String)>::new()
        );
        let svg = svg_of(&fig, "following_error");
        for text in [
            "time (s)",
            "following error (m)",
            "stop (2)",
            "leader lost (1)",
        ] {
            assert!(svg.contains(text), "{text} missing");
        }
        for kind in RunEventKind::ALL
            .into_iter()
            .filter(|k| *k != RunEventKind::Fault)
        {
            let (r, g, b) = event_colour(kind);
            let stroke = format!("stroke=\"#{r:02X}{g:02X}{b:02X}\"");
            // The legend sample and one line per event.
            let n = traces.events.iter().filter(|e| e.kind == kind).count();
            assert_eq!(svg.matches(&stroke).count(), n + 1, "{kind:?}");
        }
    }

    #[test]
    fn the_top_view_names_the_scenarios_people_and_gives_every_entry_its_own_colour() {
        let mut s = scenario("b_crossing.toml");
        s.obstacles = scenario("d_obstacle.toml").obstacles;
        let fig = top_view(&s, Some(&s.map), &traces(), 12);
        let legend: Vec<String> = fig.legend().into_iter().map(|e| e.label).collect();
        assert_eq!(
            legend,
            [
                "walls",
                "obstacle door",
                "crosser",
                "bystander",
                "leader (truth)",
                "leader measured",
                "clothoid path",
                "robot"
            ]
        );
        assert_eq!(
            figures::shared_colours(&fig),
            Vec::<(String, String)>::new()
        );
        let svg = svg_of(&fig, "top_view");
        for text in ["crosser", "bystander", "obstacle door"] {
            assert!(svg.contains(text), "{text} missing");
        }
        assert!(!svg.contains("person 1"));
    }
}
