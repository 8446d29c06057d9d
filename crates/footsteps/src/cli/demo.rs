//! `footsteps demo`: the paper's hallway experiment with the whole pipeline in the loop.
//! `--record FILE.mcap` also writes the run (sensors, the pipeline's outputs, the ground
//! truth) as a ROS 2 MCAP recording.

use anyhow::Context;
use footsteps::record::{RunRecorder, check_output, sim_frames};
use footsteps::report::error_stats::metres_or_dash;
use footsteps::run::{
    PipelineRun, RunOptions, Traces, build_identifier_on, run_pipeline, run_pipeline_observed,
};
use footsteps_core::Point2;
use footsteps_io::mcap_log::RecorderConfig;
use footsteps_io::plot::{Figure, Series, SeriesStyle};
use footsteps_sim::{ObstacleShape, Scenario, SimMap};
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

/// Loads the CNN recogniser with the identification, KNN and embedder settings of
/// `params`, fetching the model files first if they are missing.
pub fn load_identifier(
    quiet: bool,
    params: &footsteps::follower::FollowerParams,
) -> anyhow::Result<LeaderIdentifier> {
    let root = repo_root();
    let missing =
        footsteps_vision::models::model_path(footsteps_vision::models::EMBEDDER_FILE).is_err();
    if missing {
        if !quiet {
            eprintln!(
                "footsteps: the model files are missing; fetching them with {}",
                footsteps_vision::models::FETCH_COMMAND
            );
        }
        footsteps_vision::models::ensure_models().context("fetching the model files")?;
    }
    let (identifier, fallback) = build_identifier_on(
        params.inference_engine,
        &root.join("testdata/vision/gallery"),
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
    let params = load_params(args.config.as_deref())?;
    let cnn = uses_cnn(args.no_cnn, &params);
    let identifier = if cnn {
        Some(load_identifier(args.json, &params)?)
    } else {
        None
    };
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
    if let (Some(r), Some(path)) = (recorder, &args.record) {
        r.finish()
            .with_context(|| format!("writing the recording {}", path.display()))?;
        if !args.json {
            println!("recording     {}", path.display());
        }
    }
    let figures = write_figures(&args.out, &scenario, Some(&scenario.map), &run)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&run.report)?);
    } else {
        print_report(&run, cnn);
        for f in figures {
            println!("figure        {}", f.display());
        }
    }
    Ok(())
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
    let top = top_view(scenario, map, &run.traces, run.report.seed);
    let error = error_figure(&run.traces);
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

/// Vertices of circles drawn as polygons in figures.
const CIRCLE_VERTICES: usize = 24;

/// The scenario's obstacles as polygons for figures (circles as 24-gons); shared by the
/// `demo` and `sim` figures.
pub fn obstacle_polygons(scenario: &Scenario) -> Vec<Vec<Point2>> {
    scenario
        .obstacles
        .iter()
        .map(|o| match &o.shape {
            ObstacleShape::Polygon(points) => points.clone(),
            ObstacleShape::Circle(c) => (0..CIRCLE_VERTICES)
                .map(|k| {
                    let angle = k as f64 * std::f64::consts::TAU / CIRCLE_VERTICES as f64;
                    c.centre + Point2::from_angle(angle) * c.radius_m
                })
                .collect(),
        })
        .collect()
}

fn top_view(scenario: &Scenario, map: Option<&SimMap>, traces: &Traces, seed: u64) -> Figure {
    let mut fig = Figure {
        title: format!(
            "{} (seed {seed}): leader (red), measured (stars), clothoid path (green), robot (blue)",
            scenario.name
        ),
        walls: map
            .map(|m| m.segments().iter().map(|s| [s.a, s.b]).collect())
            .unwrap_or_default(),
        ..Default::default()
    };
    fig.polygons.extend(obstacle_polygons(scenario));
    for (name, points) in &traces.pedestrians {
        fig.series.push(Series {
            label: name.clone(),
            color: (150, 150, 150),
            style: SeriesStyle::Line,
            size: 1,
            points: points.clone(),
        });
    }
    fig.series.push(Series {
        label: "leader (truth)".into(),
        color: (220, 40, 40),
        style: SeriesStyle::Line,
        size: 2,
        points: traces.leader.clone(),
    });
    fig.series.push(Series {
        label: "leader measured".into(),
        color: (240, 140, 0),
        style: SeriesStyle::Stars,
        size: 3,
        points: traces.leader_measured.iter().step_by(2).copied().collect(),
    });
    fig.series.push(Series {
        label: "clothoid path".into(),
        color: (20, 160, 60),
        style: SeriesStyle::Line,
        size: 2,
        points: traces.path.clone(),
    });
    fig.series.push(Series {
        label: "robot".into(),
        color: (30, 80, 220),
        style: SeriesStyle::Line,
        size: 2,
        points: traces.robot.clone(),
    });
    fig
}

fn error_figure(traces: &Traces) -> Figure {
    // Plotted in the figure's plane: x = time (s), y = error scaled to decimetres so the
    // curve is readable at equal aspect.
    let points: Vec<Point2> = traces
        .error_over_time
        .iter()
        .map(|&(t, e)| Point2::new(t, e * 100.0 / 10.0))
        .collect();
    let axis = vec![
        Point2::new(points.first().map_or(0.0, |p| p.x), 0.0),
        Point2::new(points.last().map_or(1.0, |p| p.x), 0.0),
    ];
    Figure {
        title: "following error over time (x: s, y: dm)".into(),
        walls: Vec::new(),
        polygons: Vec::new(),
        series: vec![
            Series {
                label: "zero".into(),
                color: (120, 120, 120),
                style: SeriesStyle::Line,
                size: 1,
                points: axis,
            },
            Series {
                label: "error".into(),
                color: (30, 80, 220),
                style: SeriesStyle::Line,
                size: 2,
                points,
            },
        ],
    }
}
