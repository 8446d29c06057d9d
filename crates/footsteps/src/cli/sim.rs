//! `footsteps sim`: run a scenario in the simulator with a chosen driver, write the run log
//! (every sensor message and the ground truth) and a figure, and print a summary
//! (`--json`: one object, keys in docs/CLI.md). `--driver pipeline` puts the whole
//! `Follower` in the loop (as `demo` does); `--record FILE.mcap` also writes the run as a
//! ROS 2 MCAP recording.

use super::figures;
use anyhow::{Context, bail};
use footsteps::drivers::{GroundTruthDriver, GroundTruthDriverParams};
use footsteps::follower::{Follower, FollowerOutput};
use footsteps::record::{RunRecorder, check_output, sim_frames};
use footsteps::report::error_stats::{
    ErrorStats, ROBOT_MOVED_M, distance_to_polyline, metres_or_dash,
};
use footsteps::run::{PipelineObserver, PipelineRun, RunOptions, RunReport, run_pipeline_observed};
use footsteps_core::{LaserScan, Message, Point2, Pose2, Twist};
use footsteps_io::mcap_log::RecorderConfig;
use footsteps_io::plot::{Area, Figure, Series, SeriesStyle};
use footsteps_io::runlog::{RunLogHeader, RunLogWriter};
use footsteps_sim::{PersonId, Scenario, SimEvent, Simulator, StepOutput};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{BufWriter, IsTerminal};
use std::path::{Path, PathBuf};

/// Who drives the simulated robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Driver {
    /// Follow the leader's true footsteps (cheats with the ground truth).
    GroundTruth,
    /// Never move (to look at sensors and scenarios).
    Stand,
    /// The full pipeline (the `Follower`) drives the robot from its sensors, as in `demo`.
    Pipeline,
}

impl Driver {
    /// Snake-case name, as in reports.
    pub fn name(self) -> &'static str {
        match self {
            Driver::GroundTruth => "ground_truth",
            Driver::Stand => "stand",
            Driver::Pipeline => "pipeline",
        }
    }
}

/// Arguments of `footsteps sim`.
#[derive(Debug, clap::Args)]
pub struct SimArgs {
    /// Scenario TOML file.
    pub scenario: PathBuf,
    /// Who drives the robot.
    #[arg(long, value_enum, default_value_t = Driver::GroundTruth)]
    pub driver: Driver,
    /// Seed of the run (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output folder (default: `out/<scenario name>/`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Simulated duration in seconds (default: the scenario's).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Do not write the per-step ground truth into the run log (keeps messages, camera
    /// labels and events), for smaller logs.
    #[arg(long)]
    pub no_truth: bool,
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
    /// With `--driver pipeline`: tell people apart by geometry only, without the CNN.
    #[arg(long)]
    pub no_cnn: bool,
    /// With `--driver pipeline`: the robot config file (TOML; default: built-in defaults).
    #[arg(long)]
    pub config: Option<PathBuf>,
}

/// What a run produced, for the summary and for tests.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Seed of the run.
    pub seed: u64,
    /// Who drove (`ground_truth`, `stand`, `pipeline`).
    pub driver: &'static str,
    /// The run log's path.
    pub log: PathBuf,
    /// The SVG figure's path.
    pub svg: PathBuf,
    /// The PNG figure's path.
    pub png: PathBuf,
    /// The MCAP recording, with `--record`.
    pub recording: Option<PathBuf>,
    /// Simulated seconds.
    pub simulated_s: f64,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// Messages per kind.
    pub messages: BTreeMap<&'static str, usize>,
    /// Collision events.
    pub collisions: usize,
    /// Distance from the robot to the leader's true path after the bootstrap.
    #[serde(skip)]
    pub following_error: ErrorStats,
    /// Straight-line distance robot–leader at the end (m).
    pub final_gap_m: f64,
    /// What the scenario is built to provoke.
    #[serde(skip)]
    pub expected: Vec<footsteps_sim::ExpectedEvent>,
    /// The pipeline's run report (as `demo --json`), with `--driver pipeline`.
    pub pipeline: Option<RunReport>,
}

/// The JSON report: the summary with the error statistics under demo's key names.
#[derive(Debug, Serialize)]
struct JsonReport<'a> {
    #[serde(flatten)]
    summary: &'a RunSummary,
    error_rms_m: Option<f64>,
    error_p95_m: Option<f64>,
    error_max_m: Option<f64>,
    error_samples: usize,
}

/// Runs `footsteps sim`.
pub fn run(args: SimArgs) -> anyhow::Result<()> {
    let summary = simulate(&args)?;
    let e = &summary.following_error;
    if args.json {
        let report = JsonReport {
            summary: &summary,
            error_rms_m: e.rms_m,
            error_p95_m: e.p95_m,
            error_max_m: e.max_m,
            error_samples: e.samples,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "scenario      {} (seed {}, driver {})",
        args.scenario.display(),
        summary.seed,
        summary.driver
    );
    println!(
        "simulated     {:.1} s in {:.2} s wall ({:.0}x real time)",
        summary.simulated_s,
        summary.wall_s,
        summary.simulated_s / summary.wall_s.max(1e-9)
    );
    let counts: Vec<String> = summary
        .messages
        .iter()
        .map(|(k, v)| format!("{v} {k}"))
        .collect();
    println!("messages      {}", counts.join(", "));
    println!("collisions    {}", summary.collisions);
    if e.samples == 0 {
        println!("follow error  not scored: the robot never moved, so it followed nothing");
    } else {
        println!(
            "follow error  rms {}, p95 {}, max {} ({} samples)",
            metres_or_dash(e.rms_m),
            metres_or_dash(e.p95_m),
            metres_or_dash(e.max_m),
            e.samples
        );
    }
    println!("final gap     {:.2} m", summary.final_gap_m);
    if let Some(r) = &summary.pipeline {
        println!(
            "pipeline      {} identity switches, {} stops, {} alarms, {} faults",
            r.identity_switches, r.stops, r.alarms, r.faults
        );
    }
    for e in &summary.expected {
        println!(
            "expected      {} from {:.1} s to {:.1} s: {}",
            e.kind.name(),
            e.from_s,
            e.to_s,
            e.note
        );
    }
    println!("run log       {}", summary.log.display());
    println!(
        "figures       {} {}",
        summary.svg.display(),
        summary.png.display()
    );
    if let Some(r) = &summary.recording {
        println!("recording     {}", r.display());
    }
    Ok(())
}

/// Everything the run log, the figure and the summary need from the simulator's steps;
/// the same for every driver.
struct StepSink {
    /// The run log; taken when it is finished.
    log: Option<RunLogWriter<BufWriter<std::fs::File>>>,
    recorder: Option<RunRecorder>,
    no_truth: bool,
    error: Option<anyhow::Error>,
    messages: BTreeMap<&'static str, usize>,
    collisions: usize,
    snapshot: Option<(LaserScan, Pose2)>,
    snapshot_time: f64,
    robot_from_lidar: Pose2,
    pedestrian_paths: BTreeMap<PersonId, Vec<Point2>>,
    robot_positions: Vec<(f64, Point2)>,
    leader_positions: Vec<Point2>,
    steps: u64,
    last_gap_m: f64,
}

impl StepSink {
    fn step(&mut self, out: &StepOutput) {
        if self.error.is_none()
            && let Err(e) = self.write(out)
        {
            self.error = Some(e);
        }
        if let Some(r) = &mut self.recorder {
            r.step(out);
        }
        for m in &out.messages {
            let kind = match m {
                Message::Scan(scan) => {
                    if self.snapshot.is_none() && scan.stamp.as_secs_f64() >= self.snapshot_time {
                        self.snapshot =
                            Some((scan.clone(), out.truth.robot * self.robot_from_lidar));
                    }
                    "scans"
                }
                Message::Odometry(_) => "odometry",
                Message::People(_) => "camera frames",
                Message::Camera(_) => "rgb-d frames",
            };
            *self.messages.entry(kind).or_default() += 1;
        }
        self.collisions += out
            .events
            .iter()
            .filter(|e| matches!(e, SimEvent::Collision { .. }))
            .count();
        if self.steps.is_multiple_of(10) {
            for p in &out.truth.pedestrians {
                self.pedestrian_paths
                    .entry(p.id)
                    .or_default()
                    .push(p.pose.position());
            }
        }
        self.steps += 1;
        let robot = out.truth.robot.position();
        let leader = out.truth.leader.pose.position();
        self.robot_positions
            .push((out.truth.stamp.as_secs_f64(), robot));
        self.leader_positions.push(leader);
        self.last_gap_m = robot.distance(leader);
    }

    fn write(&mut self, out: &StepOutput) -> anyhow::Result<()> {
        let Some(log) = self.log.as_mut() else {
            bail!("the run log is already finished");
        };
        for m in &out.messages {
            log.write_message(m)?;
        }
        for labels in &out.camera_truth {
            log.write_record(labels.stamp, "camera_truth", labels)?;
        }
        for event in &out.events {
            log.write_record(out.stamp, "event", event)?;
        }
        if !self.no_truth {
            log.write_record(out.stamp, "truth", &out.truth)?;
        }
        Ok(())
    }
}

/// The pipeline driver's observer: the run log and figure data from the steps, the
/// follower's answers into the recording.
struct PipelineSink<'a>(&'a mut StepSink);

impl PipelineObserver for PipelineSink<'_> {
    fn follower(&mut self, message: &Message, follower: &Follower, output: &FollowerOutput) {
        if let Some(r) = &mut self.0.recorder {
            r.follower(message, follower, output);
        }
    }

    fn step(&mut self, step: &StepOutput) {
        self.0.step(step);
    }
}

/// Runs the scenario and writes its outputs.
pub fn simulate(args: &SimArgs) -> anyhow::Result<RunSummary> {
    let started = std::time::Instant::now();
    let mut scenario = Scenario::load(&args.scenario)?;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0 && d <= footsteps_sim::MAX_DURATION_S) {
            bail!(
                "--duration {d}: must be a positive number of seconds, at most a day ({} s)",
                footsteps_sim::MAX_DURATION_S
            );
        }
        scenario.duration_s = d;
    }
    let seed = args.seed.unwrap_or(scenario.seed);
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&scenario.name));
    std::fs::create_dir_all(&out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let mut sim = Simulator::new(&scenario, seed)?;

    let log_path = out_dir.join("run.jsonl");
    let file = std::fs::File::create(&log_path)
        .with_context(|| format!("creating {}", log_path.display()))?;
    let meta = serde_json::json!({
        "scenario": scenario.name,
        "description": scenario.description,
        "physics_dt_s": sim.dt(),
        "duration_s": scenario.duration_s,
        "driver": args.driver.name(),
        "mounts": sim.mounts(),
        "intrinsics": sim.intrinsics(),
        "walls": sim.map().segments(),
        "expected": scenario.expected,
    });
    let log = RunLogWriter::new(
        BufWriter::new(file),
        &RunLogHeader::new(&scenario.name, seed, meta),
    )?;
    if let Some(path) = &args.record {
        check_output(
            path,
            args.force,
            &[args.scenario.as_path(), log_path.as_path()],
        )
        .context("--record")?;
    }
    let recorder = match &args.record {
        Some(path) => Some(
            RunRecorder::create(
                path,
                RecorderConfig {
                    frames: sim_frames(sim.mounts()),
                    record_images: args.record_images,
                    ..RecorderConfig::default()
                },
            )
            .with_context(|| format!("creating the recording {}", path.display()))?,
        ),
        None => None,
    };
    let recorder_on_interrupt = recorder
        .as_ref()
        .map(|r| super::interrupt::on_interrupt(r.interrupt_finisher()));
    let mut sink = StepSink {
        log: Some(log),
        recorder,
        no_truth: args.no_truth,
        error: None,
        messages: BTreeMap::new(),
        collisions: 0,
        snapshot: None,
        snapshot_time: 0.5 * scenario.duration_s,
        robot_from_lidar: sim.mounts().robot_from_lidar,
        pedestrian_paths: BTreeMap::new(),
        robot_positions: Vec::new(),
        leader_positions: Vec::new(),
        steps: 0,
        last_gap_m: f64::NAN,
    };

    let steps = (scenario.duration_s / sim.dt()).round() as u64;
    let mut pipeline = None;
    if args.driver == Driver::Pipeline {
        let params = super::demo::load_params(args.config.as_deref())?;
        let identifier = if args.no_cnn {
            None
        } else {
            Some(super::demo::load_identifier(args.json, &params)?)
        };
        let options = RunOptions {
            seed,
            params,
            ..RunOptions::default()
        };
        let bar = super::demo::progress_bar(!args.json);
        let run = run_pipeline_observed(
            &scenario,
            &options,
            identifier,
            |f| {
                if let Some(bar) = &bar {
                    bar.set_position((f * 1000.0) as u64);
                }
            },
            &mut PipelineSink(&mut sink),
        )?;
        if let Some(bar) = bar {
            bar.finish_and_clear();
        }
        // The clock of the figure's simulator must match the run's.
        while !sim.is_finished() {
            sim.step(Twist::ZERO);
        }
        pipeline = Some(run);
    } else {
        let progress = (std::io::stderr().is_terminal() && steps > 2000 && !args.json).then(|| {
            let bar = indicatif::ProgressBar::new(steps);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps ({eta})")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar
        });
        let mut driver = GroundTruthDriver::new(GroundTruthDriverParams {
            robot_from_lidar: sim.mounts().robot_from_lidar,
            ..Default::default()
        });
        let mut truth = sim.truth();
        for step in 0..steps {
            let command = match args.driver {
                Driver::GroundTruth => driver.command(&truth),
                Driver::Stand | Driver::Pipeline => Twist::ZERO,
            };
            if let Some(r) = &mut sink.recorder {
                r.command(truth.stamp, command);
            }
            let out = sim.step(command);
            for m in &out.messages {
                if let Message::Scan(scan) = m {
                    driver.observe_scan(scan);
                }
            }
            sink.step(&out);
            truth = out.truth;
            if let Some(bar) = &progress {
                bar.set_position(step + 1);
            }
        }
        if let Some(bar) = progress {
            bar.finish_and_clear();
        }
    }
    if let Some(e) = sink.error.take() {
        return Err(e.context(format!("writing {}", log_path.display())));
    }
    if let Some(log) = sink.log.take() {
        log.finish()?;
    }
    drop(recorder_on_interrupt);
    let recording = match (sink.recorder.take(), &args.record) {
        (Some(r), Some(path)) => {
            let summary = r
                .finish()
                .with_context(|| format!("writing the recording {}", path.display()))?;
            if let Some(w) = super::recording::images_warning(args.record_images, &summary, path) {
                eprintln!("{w}");
            }
            Some(path.clone())
        }
        _ => None,
    };

    let following_error = match &pipeline {
        Some(run) => ErrorStats {
            samples: run.report.error_samples,
            rms_m: run.report.error_rms_m,
            p95_m: run.report.error_p95_m,
            max_m: run.report.error_max_m,
        },
        None => {
            // Following error: distance from the robot to the leader's path once the
            // leader walks and the robot has moved (a robot that stands follows nothing,
            // however close it stays to where the leader started). The robot first has
            // to drive to where the leader stood for the bootstrap.
            let start = scenario.robot.start.position();
            let footsteps: Vec<Point2> = std::iter::once(start)
                .chain(sink.leader_positions.iter().copied())
                .collect();
            let bootstrap_end = scenario.leader.start_time_s + 1.0;
            let first_moved = sink
                .robot_positions
                .iter()
                .position(|(_, p)| p.distance(start) > ROBOT_MOVED_M)
                .unwrap_or(sink.robot_positions.len());
            let mut hint = 0;
            let errors: Vec<f64> = sink.robot_positions[first_moved..]
                .iter()
                .filter(|(t, _)| *t > bootstrap_end)
                .map(|(_, p)| distance_to_polyline(*p, &footsteps, &mut hint))
                .collect();
            ErrorStats::from_errors(&errors)
        }
    };

    let figure = figure(&sim, &scenario, &sink, pipeline.as_ref(), seed);
    let svg = out_dir.join("run.svg");
    let png = out_dir.join("run.png");
    let size = figure.size_for_width(1400);
    figure.save_svg(&svg, size)?;
    figure.save_png(&png, size)?;
    Ok(RunSummary {
        scenario: scenario.name.clone(),
        seed,
        driver: args.driver.name(),
        log: log_path,
        svg,
        png,
        recording,
        simulated_s: sim.time().as_secs_f64(),
        wall_s: started.elapsed().as_secs_f64(),
        messages: sink.messages,
        collisions: sink.collisions,
        following_error,
        final_gap_m: sink.last_gap_m,
        expected: scenario.expected.clone(),
        pipeline: pipeline.map(|run| run.report),
    })
}

/// The paper-style top view: walls, obstacles, a LIDAR snapshot with the robot's
/// footprint at that moment, the pedestrians, the leader's path and footsteps, the robot's
/// path; with the pipeline driver also the reconstructed clothoid path.
fn figure(
    sim: &Simulator,
    scenario: &Scenario,
    sink: &StepSink,
    pipeline: Option<&PipelineRun>,
    seed: u64,
) -> Figure {
    let mut fig = Figure {
        title: format!("{} (seed {seed}): top view", scenario.name),
        walls: sim.map().segments().iter().map(|s| [s.a, s.b]).collect(),
        walls_label: "walls".into(),
        ..Default::default()
    };
    fig.areas.extend(figures::obstacle_area(scenario));
    if let Some((scan, world_from_lidar)) = &sink.snapshot {
        let world_from_robot = *world_from_lidar * sim.mounts().robot_from_lidar.inverse();
        let t_s = scan.stamp.as_secs_f64();
        fig.areas.push(Area {
            label: format!("robot at {t_s:.1} s"),
            color: figures::FOOTPRINT,
            polygons: vec![scenario.robot.params.footprint.outline(world_from_robot)],
        });
        fig.series.push(Series {
            label: format!("LIDAR at {t_s:.1} s"),
            color: figures::LIDAR,
            style: SeriesStyle::Dots,
            size: 2,
            points: scan
                .valid_points()
                .map(|(_, p)| *world_from_lidar * p)
                .collect(),
        });
    }
    fig.series
        .extend(figures::people_series(scenario, &sink.pedestrian_paths));
    fig.series.push(Series {
        label: figures::leader_label(scenario),
        color: figures::LEADER,
        style: SeriesStyle::Line,
        size: 2,
        points: sink.leader_positions.clone(),
    });
    fig.series.push(Series {
        label: "footsteps".into(),
        color: figures::FOOTSTEPS,
        style: SeriesStyle::Dots,
        size: 2,
        points: sim.leader_footsteps().iter().map(|f| f.position).collect(),
    });
    if let Some(run) = pipeline {
        fig.series.push(Series {
            label: "clothoid path".into(),
            color: figures::PATH,
            style: SeriesStyle::Line,
            size: 2,
            points: run.traces.path.clone(),
        });
    }
    fig.series.push(Series {
        label: "robot".into(),
        color: figures::ROBOT,
        style: SeriesStyle::Line,
        size: 2,
        points: sink.robot_positions.iter().map(|(_, p)| *p).collect(),
    });
    fig
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn args(out: &Path, seed: u64) -> SimArgs {
        SimArgs {
            scenario: PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../scenarios/hallway.toml"),
            driver: Driver::GroundTruth,
            seed: Some(seed),
            out: Some(out.to_path_buf()),
            duration: Some(12.0),
            no_truth: false,
            json: false,
            record: None,
            record_images: false,
            force: false,
            no_cnn: true,
            config: None,
        }
    }

    #[test]
    fn the_top_view_names_the_scenarios_people_and_gives_every_entry_its_own_colour() {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        let mut scenario = Scenario::load(&path.join("b_crossing.toml")).unwrap();
        scenario.obstacles = Scenario::load(&path.join("d_obstacle.toml"))
            .unwrap()
            .obstacles;
        // The crosser appears at 16.5 s.
        scenario.duration_s = 18.0;
        let mut sim = Simulator::new(&scenario, 3).unwrap();
        let mut sink = StepSink {
            log: None,
            recorder: None,
            no_truth: true,
            error: None,
            messages: BTreeMap::new(),
            collisions: 0,
            snapshot: None,
            snapshot_time: 1.0,
            robot_from_lidar: sim.mounts().robot_from_lidar,
            pedestrian_paths: BTreeMap::new(),
            robot_positions: Vec::new(),
            leader_positions: Vec::new(),
            steps: 0,
            last_gap_m: f64::NAN,
        };
        while !sim.is_finished() {
            let out = sim.step(Twist::ZERO);
            sink.step(&out);
        }
        let fig = figure(&sim, &scenario, &sink, None, 3);
        let legend: Vec<String> = fig.legend().into_iter().map(|e| e.label).collect();
        assert_eq!(
            legend,
            [
                "walls",
                "obstacle door",
                "robot at 1.0 s",
                "LIDAR at 1.0 s",
                "crosser",
                "bystander",
                "leader (truth)",
                "footsteps",
                "robot"
            ]
        );
        assert_eq!(
            figures::shared_colours(&fig),
            Vec::<(String, String)>::new()
        );
        let dir = std::env::temp_dir().join(format!("footsteps-sim-fig-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let size = fig.size_for_width(1400);
        fig.save_svg(&dir.join("run.svg"), size).unwrap();
        // FOOTSTEPS_PLOT_DUMP=DIR keeps a PNG to look at.
        if let Ok(dump) = std::env::var("FOOTSTEPS_PLOT_DUMP") {
            fig.save_png(&Path::new(&dump).join("sim_top_view.png"), size)
                .unwrap();
        }
        let svg = std::fs::read_to_string(dir.join("run.svg")).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        for text in ["crosser", "bystander", "obstacle door"] {
            assert!(svg.contains(text), "{text} missing");
        }
    }

    #[test]
    fn the_same_seed_writes_the_same_bytes_and_the_driver_follows_closely() {
        let base = std::env::temp_dir().join(format!("footsteps-sim-cli-{}", std::process::id()));
        let a = simulate(&args(&base.join("a"), 5)).unwrap();
        let b = simulate(&args(&base.join("b"), 5)).unwrap();
        let c = simulate(&args(&base.join("c"), 6)).unwrap();
        let bytes = |p: &Path| std::fs::read(p).unwrap();
        assert_eq!(bytes(&a.log), bytes(&b.log), "same seed, same log");
        assert_ne!(bytes(&a.log), bytes(&c.log), "another seed, another log");
        assert!(a.png.exists() && a.svg.exists());
        assert_eq!(a.messages["scans"], 240);
        assert_eq!(a.collisions, 0);
        assert!(
            a.following_error.max_m.is_some_and(|m| m < 0.2),
            "{:?}",
            a.following_error
        );
        std::fs::remove_dir_all(&base).unwrap();
    }
}
