//! `footsteps sim`: run a scenario in the simulator with a chosen driver, write the run log
//! (every sensor message and the ground truth) and a figure, and print a summary.

use anyhow::{Context, bail};
use footsteps::drivers::{GroundTruthDriver, GroundTruthDriverParams};
use footsteps::report::error_stats::{ErrorStats, distance_to_polyline};
use footsteps_core::{LaserScan, Message, Point2, Pose2, Twist};
use footsteps_io::plot::{Figure, Series, SeriesStyle};
use footsteps_io::runlog::{RunLogHeader, RunLogWriter};
use footsteps_sim::{ObstacleShape, PersonId, Scenario, SimEvent, Simulator};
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
}

/// What a run produced, for the summary and for tests.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// The run log's path.
    pub log: PathBuf,
    /// The SVG figure's path.
    pub svg: PathBuf,
    /// The PNG figure's path.
    pub png: PathBuf,
    /// Simulated seconds.
    pub simulated_s: f64,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// Messages per kind.
    pub messages: BTreeMap<&'static str, usize>,
    /// Collision events.
    pub collisions: usize,
    /// Distance from the robot to the leader's true path after the bootstrap.
    pub following_error: ErrorStats,
    /// Straight-line distance robot–leader at the end (m).
    pub final_gap_m: f64,
    /// What the scenario is built to provoke.
    pub expected: Vec<footsteps_sim::ExpectedEvent>,
}

/// Runs `footsteps sim`.
pub fn run(args: SimArgs) -> anyhow::Result<()> {
    let summary = simulate(&args)?;
    let e = &summary.following_error;
    println!("scenario      {}", args.scenario.display());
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
    println!(
        "follow error  rms {:.3} m, p95 {:.3} m, max {:.3} m ({} samples)",
        e.rms_m, e.p95_m, e.max_m, e.samples
    );
    println!("final gap     {:.2} m", summary.final_gap_m);
    for e in &summary.expected {
        println!(
            "expected      {:?} from {:.1} s to {:.1} s: {}",
            e.kind, e.from_s, e.to_s, e.note
        );
    }
    println!("run log       {}", summary.log.display());
    println!(
        "figures       {} {}",
        summary.svg.display(),
        summary.png.display()
    );
    Ok(())
}

/// Runs the scenario and writes its outputs.
pub fn simulate(args: &SimArgs) -> anyhow::Result<RunSummary> {
    let started = std::time::Instant::now();
    let mut scenario = Scenario::load(&args.scenario)?;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            bail!("--duration {d}: must be a positive number of seconds");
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
        "driver": format!("{:?}", args.driver),
        "mounts": sim.mounts(),
        "intrinsics": sim.intrinsics(),
        "walls": sim.map().segments(),
        "expected": scenario.expected,
    });
    let mut log = RunLogWriter::new(
        BufWriter::new(file),
        &RunLogHeader::new(&scenario.name, seed, meta),
    )?;

    let steps = (scenario.duration_s / sim.dt()).round() as u64;
    let progress = (std::io::stderr().is_terminal() && steps > 2000).then(|| {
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
    let mut messages: BTreeMap<&'static str, usize> = BTreeMap::new();
    let mut collisions = 0;
    let mut snapshot: Option<(LaserScan, Pose2)> = None;
    let snapshot_time = 0.5 * scenario.duration_s;
    let mut pedestrian_paths: BTreeMap<PersonId, Vec<Point2>> = BTreeMap::new();
    let mut robot_positions = Vec::new();
    for step in 0..steps {
        let command = match args.driver {
            Driver::GroundTruth => driver.command(&truth),
            Driver::Stand => Twist::ZERO,
        };
        let out = sim.step(command);
        for m in &out.messages {
            log.write_message(m)?;
            let kind = match m {
                Message::Scan(scan) => {
                    driver.observe_scan(scan);
                    if snapshot.is_none() && scan.stamp.as_secs_f64() >= snapshot_time {
                        snapshot = Some((
                            scan.clone(),
                            out.truth.robot * sim.mounts().robot_from_lidar,
                        ));
                    }
                    "scans"
                }
                Message::Odometry(_) => "odometry",
                Message::People(_) => "camera frames",
                Message::Camera(_) => "rgb-d frames",
            };
            *messages.entry(kind).or_default() += 1;
        }
        for labels in &out.camera_truth {
            log.write_record(labels.stamp, "camera_truth", labels)?;
        }
        for event in &out.events {
            if matches!(event, SimEvent::Collision { .. }) {
                collisions += 1;
            }
            log.write_record(out.stamp, "event", event)?;
        }
        if !args.no_truth {
            log.write_record(out.stamp, "truth", &out.truth)?;
        }
        if step % 10 == 0 {
            for p in &out.truth.pedestrians {
                pedestrian_paths
                    .entry(p.id)
                    .or_default()
                    .push(p.pose.position());
            }
        }
        truth = out.truth;
        robot_positions.push((truth.stamp.as_secs_f64(), truth.robot.position()));
        if let Some(bar) = &progress {
            bar.set_position(step + 1);
        }
    }
    if let Some(bar) = progress {
        bar.finish_and_clear();
    }
    log.finish()?;

    // Following error: distance from the robot to the leader's path once the leader walks.
    // The robot first has to drive to where the leader stood for the bootstrap.
    let footsteps: Vec<Point2> = std::iter::once(scenario.robot.start.position())
        .chain(sim.leader_trajectory().iter().map(|t| t.pose.position()))
        .collect();
    let bootstrap_end = scenario.leader.start_time_s + 1.0;
    let mut hint = 0;
    let errors: Vec<f64> = robot_positions
        .iter()
        .filter(|(t, _)| *t > bootstrap_end)
        .map(|(_, p)| distance_to_polyline(*p, &footsteps, &mut hint))
        .collect();

    let figure = figure(
        &sim,
        &scenario,
        &footsteps,
        &pedestrian_paths,
        snapshot.as_ref(),
        seed,
    );
    let svg = out_dir.join("run.svg");
    let png = out_dir.join("run.png");
    let size = figure.size_for_width(1400);
    figure.save_svg(&svg, size)?;
    figure.save_png(&png, size)?;
    Ok(RunSummary {
        log: log_path,
        svg,
        png,
        simulated_s: sim.time().as_secs_f64(),
        wall_s: started.elapsed().as_secs_f64(),
        messages,
        collisions,
        following_error: ErrorStats::from_errors(&errors),
        final_gap_m: truth
            .robot
            .position()
            .distance(truth.leader.pose.position()),
        expected: scenario.expected.clone(),
    })
}

/// The paper-style top view: walls, leader (red) and robot (blue) paths, footsteps,
/// pedestrians, obstacles and a LIDAR snapshot with the robot's footprint at that moment.
fn figure(
    sim: &Simulator,
    scenario: &Scenario,
    footsteps: &[Point2],
    pedestrians: &BTreeMap<PersonId, Vec<Point2>>,
    snapshot: Option<&(LaserScan, Pose2)>,
    seed: u64,
) -> Figure {
    let mut fig = Figure {
        title: format!(
            "{} (seed {seed}): leader path (red), robot (blue)",
            scenario.name
        ),
        walls: sim.map().segments().iter().map(|s| [s.a, s.b]).collect(),
        ..Default::default()
    };
    for o in &scenario.obstacles {
        match &o.shape {
            ObstacleShape::Polygon(points) => fig.polygons.push(points.clone()),
            ObstacleShape::Circle(c) => fig.polygons.push(
                (0..24)
                    .map(|k| {
                        c.centre
                            + Point2::from_angle(k as f64 * std::f64::consts::TAU / 24.0)
                                * c.radius_m
                    })
                    .collect(),
            ),
        }
    }
    if let Some((scan, world_from_lidar)) = snapshot {
        let world_from_robot = *world_from_lidar * sim.mounts().robot_from_lidar.inverse();
        fig.polygons
            .push(scenario.robot.params.footprint.outline(world_from_robot));
        fig.series.push(Series {
            label: format!("LIDAR at {:.1} s", scan.stamp.as_secs_f64()),
            color: (255, 140, 0),
            style: SeriesStyle::Dots,
            size: 2,
            points: scan
                .valid_points()
                .map(|(_, p)| *world_from_lidar * p)
                .collect(),
        });
    }
    let palette = [
        (30, 160, 60),
        (230, 140, 20),
        (150, 60, 190),
        (20, 170, 170),
        (120, 120, 30),
    ];
    for (i, (id, path)) in pedestrians.iter().enumerate() {
        let name = scenario
            .pedestrians
            .get(id.0 as usize - 1)
            .map(|p| p.name.as_str())
            .unwrap_or("pedestrian");
        fig.series.push(Series {
            label: name.to_string(),
            color: palette[i % palette.len()],
            style: SeriesStyle::Line,
            size: 2,
            points: path.clone(),
        });
        // Where the pedestrian ended up, so that people who stand still show too.
        fig.series.push(Series {
            label: String::new(),
            color: palette[i % palette.len()],
            style: SeriesStyle::Circles,
            size: 6,
            points: path.last().copied().into_iter().collect(),
        });
    }
    fig.series.push(Series {
        label: "leader (truth)".into(),
        color: (220, 30, 30),
        style: SeriesStyle::Line,
        size: 2,
        points: footsteps[1..].to_vec(),
    });
    fig.series.push(Series {
        label: "footsteps".into(),
        color: (220, 30, 30),
        style: SeriesStyle::Dots,
        size: 2,
        points: sim.leader_footsteps().iter().map(|f| f.position).collect(),
    });
    fig.series.push(Series {
        label: "robot".into(),
        color: (30, 70, 220),
        style: SeriesStyle::Line,
        size: 2,
        points: sim
            .robot_trajectory()
            .iter()
            .map(|t| t.pose.position())
            .collect(),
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
        assert!(a.following_error.max_m < 0.2, "{:?}", a.following_error);
        std::fs::remove_dir_all(&base).unwrap();
    }
}
