//! `footsteps repeat PATH_FILE --scenario SCENARIO`: teach and repeat in the simulator.
//! Drives a stored path (footsteps-path's JSON format) from its start without a leader,
//! under the same safety supervisor as following, and prints a JSON summary.
//!
//! The file is refused unless its checksum matches, its segments join, and it was
//! recorded in the world frame of the scenario's map.
//!
//! With `--teach`, the path is first taught by walking: the whole pipeline (LIDAR and map
//! localisation, fusion, filter, LOESS and clothoid spline, controller) follows the
//! scenario's leader, the path it reconstructed from its own leader estimates is saved to
//! PATH_FILE, and then it is repeated with the leader gone.

use anyhow::{Context, bail};
use footsteps::follower::{Follower, FollowerOutput};
use footsteps::run::{PipelineObserver, RunOptions, run_pipeline_observed};
use footsteps_control::{
    ControlInput, DriveMode, Event, FrenetPath, FrenetState, MotionState, StartTolerance,
    Supervisor, SupervisorParams, check_start,
};
use footsteps_core::{Frame, Message, Point2, Pose2, Timestamp, Twist};
use footsteps_path::{ClothoidPath, PathFile, PathMetadata};
use footsteps_sim::{Behaviour, MAX_DURATION_S, Scenario, SimEvent, Simulator, Waypoint};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Control runs every this many physics ticks (2 × 10 ms: 50 Hz).
const TICKS_PER_CONTROL: u64 = 2;
/// Without `--duration` a repeat may last the path's length at this speed (m/s) …
const DEFAULT_LIMIT_SPEED_M_S: f64 = 0.3;
/// … and this long (s) more.
const DEFAULT_LIMIT_SLACK_S: f64 = 20.0;

/// Arguments of `footsteps repeat`.
#[derive(Debug, clap::Args)]
pub struct RepeatArgs {
    /// The stored path (JSON, footsteps-path format); written first with `--teach`.
    pub path_file: PathBuf,
    /// Scenario TOML giving the map, the robot's start and the obstacles.
    #[arg(long)]
    pub scenario: PathBuf,
    /// First follow the scenario's leader and save its path to PATH_FILE.
    #[arg(long)]
    pub teach: bool,
    /// Place the simulated robot at the path's start (as an operator would) instead of
    /// the scenario's robot start.
    #[arg(long)]
    pub place_at_start: bool,
    /// Largest distance (m) from the robot to the path's start.
    #[arg(long, default_value_t = 0.5)]
    pub max_start_distance: f64,
    /// Largest heading difference (rad) from the path's start heading.
    #[arg(long, default_value_t = 0.5)]
    pub max_start_heading: f64,
    /// Simulated time limit of the repeat (s); default: the path's length at 0.3 m/s + 20 s.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Seed of the run (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
}

/// The JSON summary of a repeat.
#[derive(Debug, Serialize)]
pub struct RepeatSummary {
    /// The path file driven.
    pub path_file: String,
    /// Its length (m).
    pub path_length_m: f64,
    /// Whether the robot reached the end of the path.
    pub arrived: bool,
    /// Simulated seconds driven.
    pub time_s: f64,
    /// RMS distance of the robot from the path (m).
    pub deviation_rms_m: f64,
    /// Largest distance of the robot from the path (m).
    pub deviation_max_m: f64,
    /// Distance from the robot's final position to the path's end (m).
    pub final_distance_to_end_m: f64,
    /// Collisions the simulator reported.
    pub collisions: usize,
    /// The supervisor's events.
    pub events: Vec<Event>,
    /// The teaching run, with `--teach`.
    pub taught: Option<TeachSummary>,
}

/// How the teaching run (the pipeline following the leader) went.
#[derive(Debug, Clone, Serialize)]
pub struct TeachSummary {
    /// RMS distance from the robot to the leader's true footsteps while teaching (m);
    /// `None` when the robot never moved.
    pub error_rms_m: Option<f64>,
    /// 95th percentile of that distance (m).
    pub error_p95_m: Option<f64>,
    /// Maximum of that distance (m).
    pub error_max_m: Option<f64>,
    /// Switches of the leader estimate to a pedestrian.
    pub identity_switches: usize,
    /// Collisions while teaching.
    pub collisions: usize,
    /// Length of the taught path (m).
    pub path_length_m: f64,
}

/// Runs `footsteps repeat`.
pub fn run(args: RepeatArgs) -> anyhow::Result<()> {
    let summary = repeat(&args)?;
    println!("{}", serde_json::to_string_pretty(&summary)?);
    if !summary.arrived {
        bail!("the robot did not reach the end of the path (see the events above)");
    }
    Ok(())
}

/// `--duration`, within what a simulated run may last.
fn check_duration(d: f64) -> anyhow::Result<f64> {
    if d.is_finite() && d > 0.0 && d <= MAX_DURATION_S {
        Ok(d)
    } else {
        bail!("--duration {d}: must be positive and at most a day ({MAX_DURATION_S} s)")
    }
}

/// The time limit without `--duration`. A path too long to drive within a day is the
/// path file's fault, so the error names its longest segment (or its total, when no one
/// segment is too long) rather than the scenario's `duration_s` the limit would overrun.
fn default_duration(path_file: &Path, path: &ClothoidPath) -> anyhow::Result<f64> {
    let length = FrenetPath::length(path);
    let d = length / DEFAULT_LIMIT_SPEED_M_S + DEFAULT_LIMIT_SLACK_S;
    if d <= MAX_DURATION_S {
        return Ok(d);
    }
    let max_length = (MAX_DURATION_S - DEFAULT_LIMIT_SLACK_S) * DEFAULT_LIMIT_SPEED_M_S;
    let allowed = format!(
        "a repeat lasts at most a day ({MAX_DURATION_S} s): the time to drive at most {max_length:.0} m \
         at {DEFAULT_LIMIT_SPEED_M_S} m/s; give --duration S (at most {MAX_DURATION_S}) to drive part of it"
    );
    let longest = path
        .segments()
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.length.total_cmp(&b.1.length));
    match longest {
        Some((i, segment)) if segment.length > max_length => bail!(
            "{}: segments[{i}].length = {} m is too long: {allowed}",
            path_file.display(),
            segment.length
        ),
        _ => bail!(
            "{}: the path's {} segments add up to {length:.0} m, too long: {allowed}",
            path_file.display(),
            path.segments().len()
        ),
    }
}

/// Teaches (optionally) and repeats, returning the summary.
pub fn repeat(args: &RepeatArgs) -> anyhow::Result<RepeatSummary> {
    let mut scenario = Scenario::load(&args.scenario)?;
    let seed = args.seed.unwrap_or(scenario.seed);
    let mut taught = None;
    if args.teach {
        let (path, summary) = teach(&scenario, seed)?;
        taught = Some(summary);
        let metadata = PathMetadata {
            frame: Frame::World,
            recorded_at: Timestamp::ZERO,
            map_id: Some(scenario.map.name().to_string()),
        };
        PathFile { metadata, path }
            .save(&args.path_file)
            .with_context(|| format!("saving the taught path to {}", args.path_file.display()))?;
    }
    // Repeating uses neither the camera nor the appearance crops.
    scenario.sensors.camera.enabled = false;
    let file = PathFile::load(&args.path_file)?;
    // The simulator's world frame belongs to the scenario's map.
    file.check_context(&args.path_file, Frame::World, Some(scenario.map.name()))
        .with_context(|| {
            format!(
                "cannot repeat {} in the world of {}",
                args.path_file.display(),
                args.scenario.display()
            )
        })?;
    let path = file.path;
    if args.place_at_start {
        scenario.robot.start = FrenetPath::pose_at(&path, 0.0);
    }
    let tolerance = StartTolerance {
        max_distance_m: args.max_start_distance,
        max_heading_error_rad: args.max_start_heading,
    };
    check_start(&path, scenario.robot.start, &tolerance).with_context(|| {
        format!(
            "cannot repeat {} from the robot start of {} (use --place-at-start to put it there)",
            args.path_file.display(),
            args.scenario.display()
        )
    })?;
    let length = FrenetPath::length(&path);
    scenario.duration_s = match args.duration {
        Some(d) => check_duration(d)?,
        None => default_duration(&args.path_file, &path)?,
    };
    // No leader when repeating: it stays hidden, parked outside the world.
    scenario.leader.hidden_before_start = true;
    scenario.leader.start_time_s = scenario.duration_s + 1.0;
    scenario.leader.start = Pose2::new(-1e3, -1e3, 0.0);
    // Its route stays there too: a leg from the parking place into the room would cross
    // the walls, which the scenario check refuses.
    scenario.leader.behaviour = Behaviour::Route(vec![Waypoint {
        position: scenario.leader.start.position(),
        speed_m_s: 1.0,
        stop_s: 0.0,
    }]);

    let mut sim = Simulator::new(&scenario, seed)?;
    let robot_from_lidar = sim.mounts().robot_from_lidar;
    let mut sup = Supervisor::new(SupervisorParams::default(), DriveMode::Repeat)?;
    let mut command = Twist::ZERO;
    let mut scan: Option<Vec<Point2>> = None;
    let mut events = Vec::new();
    let mut collisions = 0;
    let mut errors = Vec::new();
    let mut hint = Some(0.0);
    let mut tick = 0u64;
    let mut pose = scenario.robot.start;
    while !sim.is_finished() && sup.state() != MotionState::Arrived {
        let out = sim.step(command);
        tick += 1;
        collisions += out
            .events
            .iter()
            .filter(|e| matches!(e, SimEvent::Collision { .. }))
            .count();
        for message in &out.messages {
            if let Message::Scan(s) = message {
                scan = Some(
                    s.valid_points()
                        .map(|(_, p)| robot_from_lidar * p)
                        .collect(),
                );
            }
        }
        if !tick.is_multiple_of(TICKS_PER_CONTROL) {
            continue;
        }
        pose = out.truth.robot;
        let new_scan = scan.take();
        let mut input = ControlInput::new(out.stamp, pose, Some(&path));
        input.scan_in_robot = new_scan.as_deref();
        let (twist, step_events) = sup.step(&input);
        command = twist;
        events.extend(step_events);
        if let Some(f) = FrenetState::of(&path, pose, hint) {
            hint = Some(f.s.clamp(0.0, length));
            let on_path = FrenetPath::pose_at(&path, f.s);
            errors.push(on_path.position().distance(pose.position()));
        }
    }
    let n = errors.len().max(1) as f64;
    Ok(RepeatSummary {
        path_file: args.path_file.display().to_string(),
        path_length_m: length,
        arrived: sup.state() == MotionState::Arrived,
        time_s: sim.time().as_secs_f64(),
        deviation_rms_m: (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
        deviation_max_m: errors.iter().copied().fold(0.0, f64::max),
        final_distance_to_end_m: FrenetPath::pose_at(&path, length)
            .position()
            .distance(pose.position()),
        collisions,
        events,
        taught,
    })
}

/// Keeps the follower's latest reconstructed path while the teaching run goes on.
#[derive(Default)]
struct PathKeeper {
    path: Option<ClothoidPath>,
}

impl PipelineObserver for PathKeeper {
    fn follower(&mut self, message: &Message, follower: &Follower, _output: &FollowerOutput) {
        // The path only changes when a scan updates the leader.
        if matches!(message, Message::Scan(_))
            && let Some(path) = follower.path()
        {
            self.path = Some(path.clone());
        }
    }
}

/// Teaches by walking: the whole pipeline follows the scenario's leader (geometric
/// recognition, map localisation) and the path it reconstructed from its own leader
/// estimates is returned, with the teaching run's report.
fn teach(scenario: &Scenario, seed: u64) -> anyhow::Result<(ClothoidPath, TeachSummary)> {
    let options = RunOptions {
        seed,
        keep_traces: false,
        ..RunOptions::default()
    };
    let mut keeper = PathKeeper::default();
    let run = run_pipeline_observed(scenario, &options, None, |_| {}, &mut keeper)
        .context("the teaching run failed")?;
    let path = keeper
        .path
        .context("the follower never reconstructed a path: the leader was not followed")?;
    let report = run.report;
    let summary = TeachSummary {
        error_rms_m: report.error_rms_m,
        error_p95_m: report.error_p95_m,
        error_max_m: report.error_max_m,
        identity_switches: report.identity_switches,
        collisions: report.collisions,
        path_length_m: FrenetPath::length(&path),
    };
    Ok((path, summary))
}
