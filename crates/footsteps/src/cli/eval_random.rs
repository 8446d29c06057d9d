//! `footsteps eval --random N`: N generated worlds (`footsteps_sim::random_world`), one
//! run each, each run sorted into the failure classes it shows. Every failing world is
//! written as a scenario file that `footsteps demo --scenario FILE` replays exactly.

use super::demo::{load_params, repo_root};
use super::eval::{EvalArgs, ScenarioSummary, run_one, summarise, summary_table};
use super::parallel;
use super::progress::BatchProgress;
use anyhow::Context;
use footsteps::report::error_stats::metres_or_dash;
use footsteps::run::RunReport;
use footsteps_sim::AppearanceBank;
use footsteps_sim::random_world::{self, PersonBehaviour};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// The bars a run must keep, as for the shipped scenarios: the 95th percentile and the
/// maximum of the following error (m).
const P95_BAR_M: f64 = 0.10;
const MAX_BAR_M: f64 = 0.20;
/// Fraction of the tracked time the estimate may sit on someone else.
const WRONG_TARGET_FRACTION: f64 = 0.005;
/// Least fraction of the walk the robot must cover.
const COMPLETION_BAR: f64 = 0.9;
/// Largest fraction of the time after the bootstrap the leader may stand for the alarm.
const LEADER_WAIT_FRACTION: f64 = 0.2;
/// The leader's bootstrap in generated worlds (s).
const BOOTSTRAP_S: f64 = 5.0;

/// What went wrong in a run; a run may show several.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureClass {
    /// The robot touched someone or something while moving.
    CollisionRobotMoving,
    /// The estimate switched from the leader to a pedestrian.
    IdentitySwitch,
    /// The estimate sat more than 1 m from the leader for over 0.5 % of the tracked time.
    WrongTarget,
    /// The following error broke a bar (p95 > 0.10 m or max > 0.20 m).
    FollowingError,
    /// The robot never moved: it did not take up the leader's path.
    RobotNeverMoved,
    /// The robot moved but covered less than 90 % of the walk.
    Incomplete,
    /// The leader stood for the alarm more than a fifth of the time after the bootstrap.
    LeaderKeptWaiting,
    /// The estimator's fault stopped the robot.
    Fault,
    /// Someone walked into the standing robot (counted, not the robot's failure).
    WalkedIntoStandingRobot,
}

impl FailureClass {
    /// The class's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            FailureClass::CollisionRobotMoving => "collision_robot_moving",
            FailureClass::IdentitySwitch => "identity_switch",
            FailureClass::WrongTarget => "wrong_target",
            FailureClass::FollowingError => "following_error",
            FailureClass::RobotNeverMoved => "robot_never_moved",
            FailureClass::Incomplete => "incomplete",
            FailureClass::LeaderKeptWaiting => "leader_kept_waiting",
            FailureClass::Fault => "fault",
            FailureClass::WalkedIntoStandingRobot => "walked_into_standing_robot",
        }
    }

    /// What the class means, for the report.
    pub fn description(self) -> &'static str {
        match self {
            FailureClass::CollisionRobotMoving => {
                "the robot touched a person, wall or obstacle while moving"
            }
            FailureClass::IdentitySwitch => "the leader estimate moved onto a pedestrian",
            FailureClass::WrongTarget => {
                "the estimate was > 1 m from the leader for > 0.5 % of the tracked time"
            }
            FailureClass::FollowingError => "following error p95 > 0.10 m or max > 0.20 m",
            FailureClass::RobotNeverMoved => "the robot never took up the leader's path",
            FailureClass::Incomplete => "the robot moved but covered < 90 % of the walk",
            FailureClass::LeaderKeptWaiting => {
                "the leader stood for the alarm > 20 % of the time after the bootstrap"
            }
            FailureClass::Fault => "the estimator's fault stopped the robot",
            FailureClass::WalkedIntoStandingRobot => {
                "someone walked into the standing robot (not a failure of the robot)"
            }
        }
    }

    /// Whether the class makes the run a failure of the robot.
    pub fn is_failure(self) -> bool {
        self != FailureClass::WalkedIntoStandingRobot
    }
}

/// The classes a run shows.
pub fn classify(r: &RunReport) -> Vec<FailureClass> {
    let mut out = Vec::new();
    if r.collisions_robot_moving > 0 {
        out.push(FailureClass::CollisionRobotMoving);
    }
    if r.identity_switches > 0 {
        out.push(FailureClass::IdentitySwitch);
    }
    if r.wrong_target_s > WRONG_TARGET_FRACTION * r.tracking_s.max(1e-9) {
        out.push(FailureClass::WrongTarget);
    }
    let over = |e: Option<f64>, bar_m: f64| e.is_some_and(|e| e.is_nan() || e > bar_m);
    if over(r.error_p95_m, P95_BAR_M) || over(r.error_max_m, MAX_BAR_M) {
        out.push(FailureClass::FollowingError);
    }
    if r.error_samples == 0 {
        out.push(FailureClass::RobotNeverMoved);
    } else if r.completion.is_some_and(|c| c < COMPLETION_BAR) {
        out.push(FailureClass::Incomplete);
    }
    if r.leader_wait_s > LEADER_WAIT_FRACTION * (r.simulated_s - BOOTSTRAP_S).max(0.0) {
        out.push(FailureClass::LeaderKeptWaiting);
    }
    if r.faults > 0 {
        out.push(FailureClass::Fault);
    }
    if r.collisions_robot_stationary > 0 {
        out.push(FailureClass::WalkedIntoStandingRobot);
    }
    out
}

/// One world and its run.
#[derive(Debug, Clone, Serialize)]
pub struct WorldRun {
    /// The world's seed (also the run's).
    pub seed: u64,
    /// The floor plan's template.
    pub template: String,
    /// What each pedestrian was drawn to do.
    pub behaviours: Vec<PersonBehaviour>,
    /// Pedestrians who do not look at the robot.
    pub not_avoiding_robot: usize,
    /// Whether someone wears the leader's appearance.
    pub lookalike: bool,
    /// The classes the run shows (failures and the counted contacts).
    pub classes: Vec<FailureClass>,
    /// Whether the run failed (a class other than `walked_into_standing_robot`).
    pub failed: bool,
    /// Where the world was written, when it was.
    pub scenario_file: Option<String>,
    /// The run's report.
    pub report: RunReport,
}

/// A random-world evaluation.
#[derive(Debug, Clone, Serialize)]
pub struct RandomEvaluation {
    /// The command line that made it.
    pub command: String,
    /// Recognition used.
    pub recognition: String,
    /// The first world's seed.
    pub first_seed: u64,
    /// Worlds run.
    pub worlds: usize,
    /// Worlds whose run failed.
    pub failing_worlds: usize,
    /// Per template, and all together (`all`).
    pub summaries: Vec<ScenarioSummary>,
    /// Runs showing each class.
    pub class_counts: BTreeMap<String, usize>,
    /// Every world.
    pub runs: Vec<WorldRun>,
}

/// Runs `footsteps eval --random N`.
pub fn run(args: EvalArgs) -> anyhow::Result<()> {
    let count = args.random.unwrap_or(0);
    anyhow::ensure!(count > 0, "--random needs at least one world");
    let params = load_params(args.config.as_deref())?;
    let crops = repo_root().join("testdata/reid");
    let (bank, crops_dir) = if crops.is_dir() {
        let dir = crops
            .canonicalize()
            .with_context(|| format!("resolving {}", crops.display()))?;
        let bank = AppearanceBank::load_dir(&dir)
            .with_context(|| format!("loading the crops in {}", dir.display()))?;
        (bank, Some(dir.display().to_string()))
    } else {
        (AppearanceBank::new(), None)
    };
    let seeds: Vec<u64> = (args.seed..args.seed + count).collect();
    let mut progress = BatchProgress::new(
        format!(
            "eval --random {count} (worlds {}–{})",
            args.seed,
            args.seed + count - 1
        ),
        count,
    );
    let results = parallel::run_all(
        &seeds,
        parallel::workers(args.jobs),
        |&seed| -> anyhow::Result<(random_world::GeneratedWorld, RunReport)> {
            let world = random_world::generate(seed, &bank, crops_dir.as_deref())
                .with_context(|| format!("generating random world {seed}"))?;
            let scenario = super::demo::with_camera(world.scenario.clone(), args.camera);
            let report = run_one(&scenario, seed, &params, args.no_cnn)?;
            Ok((world, report))
        },
        |i, result| {
            let outcome = match result {
                Ok((_, report)) => {
                    let classes: Vec<&str> = classify(report).iter().map(|c| c.name()).collect();
                    if classes.is_empty() {
                        "ok".to_string()
                    } else {
                        classes.join(", ")
                    }
                }
                Err(e) => format!("error: {e:#}"),
            };
            let what = match result {
                Ok((world, _)) => format!("world {} ({})", seeds[i], world.scenario.name),
                Err(_) => format!("world {}", seeds[i]),
            };
            progress.finished(&what, &outcome);
        },
    );
    let mut runs = Vec::with_capacity(results.len());
    for result in results {
        let (world, report) = result?;
        let classes = classify(&report);
        let failed = classes.iter().any(|c| c.is_failure());
        let scenario_file = if failed || args.write_all_worlds {
            Some(write_world(&args.worlds_dir, &world)?)
        } else {
            None
        };
        runs.push(WorldRun {
            seed: world.scenario.seed,
            template: world.template.name().to_string(),
            behaviours: world.behaviours.clone(),
            not_avoiding_robot: world.not_avoiding_robot,
            lookalike: world.lookalike,
            classes,
            failed,
            scenario_file,
            report,
        });
    }
    let mut summaries = Vec::new();
    for template in ["corridors", "rooms", "hall"] {
        let of: Vec<RunReport> = runs
            .iter()
            .filter(|r| r.template == template)
            .map(|r| r.report.clone())
            .collect();
        if !of.is_empty() {
            summaries.push(summarise(template, &of));
        }
    }
    let all: Vec<RunReport> = runs.iter().map(|r| r.report.clone()).collect();
    summaries.push(summarise("all", &all));
    let mut class_counts = BTreeMap::new();
    for r in &runs {
        for c in &r.classes {
            *class_counts.entry(c.name().to_string()).or_insert(0) += 1;
        }
    }
    let evaluation = RandomEvaluation {
        command: format!(
            "footsteps eval --random {count} --seed {}{}{}{}",
            args.seed,
            if args.no_cnn { " --no-cnn" } else { "" },
            super::eval::camera_flag(args.camera),
            args.config
                .as_ref()
                .map(|c| format!(" --config {}", c.display()))
                .unwrap_or_default()
        ),
        recognition: super::demo::recognition_name(super::demo::uses_cnn(args.no_cnn, &params))
            .into(),
        first_seed: args.seed,
        worlds: runs.len(),
        failing_worlds: runs.iter().filter(|r| r.failed).count(),
        summaries,
        class_counts,
        runs,
    };
    for path in [&args.markdown, &args.json_out] {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
    }
    let markdown = to_markdown(&evaluation);
    std::fs::write(&args.markdown, &markdown)
        .with_context(|| format!("writing {}", args.markdown.display()))?;
    std::fs::write(&args.json_out, serde_json::to_string_pretty(&evaluation)?)
        .with_context(|| format!("writing {}", args.json_out.display()))?;
    progress.wrote(&[&args.markdown, &args.json_out]);
    if args.json {
        println!("{}", serde_json::to_string(&evaluation)?);
    } else {
        print!("{markdown}");
    }
    Ok(())
}

/// Writes a world as `<dir>/<name>/scenario.toml` and `map.toml`; returns the scenario's
/// path.
fn write_world(dir: &Path, world: &random_world::GeneratedWorld) -> anyhow::Result<String> {
    let folder = dir.join(&world.scenario.name);
    std::fs::create_dir_all(&folder).with_context(|| format!("creating {}", folder.display()))?;
    let scenario = folder.join("scenario.toml");
    let header = format!(
        "# Generated by `footsteps eval --random` (world seed {}); replay it with\n# footsteps demo --scenario {}\n",
        world.scenario.seed,
        scenario.display()
    );
    std::fs::write(&scenario, header + &world.scenario_toml)
        .with_context(|| format!("writing {}", scenario.display()))?;
    let map = folder.join("map.toml");
    std::fs::write(&map, &world.map_toml).with_context(|| format!("writing {}", map.display()))?;
    Ok(scenario.display().to_string())
}

fn to_markdown(e: &RandomEvaluation) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} random worlds (seeds {}–{}), {} failing.\n",
        e.worlds,
        e.first_seed,
        e.first_seed + e.worlds as u64 - 1,
        e.failing_worlds
    );
    summary_table(&mut s, &e.summaries);
    super::eval_vision::vision_section(&mut s, &e.summaries);
    let _ = writeln!(
        s,
        "\n| class | worlds | share | meaning |\n| --- | --- | --- | --- |"
    );
    for (name, n) in &e.class_counts {
        let meaning = e
            .runs
            .iter()
            .flat_map(|r| r.classes.iter())
            .find(|c| c.name() == name)
            .map_or("", |c| c.description());
        let _ = writeln!(
            s,
            "| {name} | {n} | {:.1} % | {meaning} |",
            100.0 * *n as f64 / e.worlds.max(1) as f64
        );
    }
    let failing: Vec<&WorldRun> = e.runs.iter().filter(|r| r.failed).collect();
    if !failing.is_empty() {
        let _ = writeln!(
            s,
            "\n| world | template | people | classes | p95 / max (m) | scenario |\n| --- | --- | --- | --- | --- | --- |"
        );
        for r in failing {
            let people: Vec<&str> = r.behaviours.iter().map(|b| b.name()).collect();
            let classes: Vec<&str> = r.classes.iter().map(|c| c.name()).collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} / {} | {} |",
                r.seed,
                r.template,
                people.join(" "),
                classes.join(" "),
                metres_or_dash(r.report.error_p95_m),
                metres_or_dash(r.report.error_max_m),
                r.scenario_file.as_deref().unwrap_or("")
            );
        }
    }
    let _ = writeln!(
        s,
        "\nMade with `{}` (recognition: {}).",
        e.command, e.recognition
    );
    s
}
