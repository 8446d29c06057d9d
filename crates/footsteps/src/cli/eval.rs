//! `footsteps eval`: every shipped scenario over N seeds (or `--random N` generated
//! worlds), as a Markdown and a JSON table.

use super::demo::{load_params, repo_root};
use super::parallel;
use super::progress::BatchProgress;
use anyhow::Context;
use footsteps::run::{RunOptions, RunReport, run_pipeline};
use footsteps_sim::Scenario;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `footsteps eval`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// Scenario files (default: every `scenarios/*.toml`).
    pub scenarios: Vec<PathBuf>,
    /// Seeds per scenario (1, 2, … N; at least 1).
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..))]
    pub seeds: u64,
    /// Tell people apart by geometry only, without the CNN (much faster).
    #[arg(long)]
    pub no_cnn: bool,
    /// What the simulated camera hands the pipeline: `boxes` or `images` (rendered
    /// frames for the real detector; needs the CNN). Default: each scenario's own.
    #[arg(long, value_name = "boxes|images")]
    pub camera: Option<footsteps_sim::CameraOutput>,
    /// Write the Markdown table here.
    #[arg(long, default_value = "out/eval/EVALUATION.md")]
    pub markdown: PathBuf,
    /// Write the JSON report here.
    #[arg(long, default_value = "out/eval/evaluation.json")]
    pub json_out: PathBuf,
    /// Robot config file (TOML; default: the built-in defaults).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Print the report as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Instead of the shipped scenarios, run N random worlds (one run each; at least 1).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub random: Option<u64>,
    /// With `--random`: the first world's seed; the worlds are S, S+1, … S+N−1.
    #[arg(long, default_value_t = 1, requires = "random")]
    pub seed: u64,
    /// With `--random`: where each failing world is written as a scenario (and map) TOML.
    #[arg(long, default_value = "out/eval/random", requires = "random")]
    pub worlds_dir: PathBuf,
    /// With `--random`: write every world, not only the failing ones.
    #[arg(long, requires = "random")]
    pub write_all_worlds: bool,
    /// Runs in parallel (default: one per core). Results do not depend on it.
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// One scenario's results over all seeds.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioSummary {
    /// Scenario name.
    pub scenario: String,
    /// Runs.
    pub runs: usize,
    /// Largest per-run RMS following error (m) of the runs in which the robot moved;
    /// `None` when it moved in none.
    pub error_rms_m: Option<f64>,
    /// Largest per-run 95th percentile (m), as `error_rms_m`.
    pub error_p95_m: Option<f64>,
    /// Largest per-run maximum (m), as `error_rms_m`.
    pub error_max_m: Option<f64>,
    /// Runs in which the robot never moved: they followed nothing and have no error.
    pub runs_not_moved: usize,
    /// Identity switches, all runs.
    pub identity_switches: usize,
    /// Collisions, all runs.
    pub collisions: usize,
    /// Smallest clearance over all runs (m).
    pub min_clearance_m: f64,
    /// Alarms, all runs.
    pub alarms: usize,
    /// Obstacle stops, all runs.
    pub stops: usize,
    /// Faults, all runs.
    pub faults: usize,
    /// Runs in which the leader was fused again after every LIDAR-only stretch.
    pub leader_recovered_runs: usize,
    /// Scripted expectations met / checked.
    pub expectations_met: usize,
    /// Scripted expectations checked.
    pub expectations: usize,
    /// Collisions with the robot moving (its fault), all runs.
    pub collisions_robot_moving: usize,
    /// Collisions with the robot standing (walked into), all runs.
    pub collisions_robot_stationary: usize,
    /// Longest time a leader stood for the alarm in one run (s).
    pub leader_wait_s: f64,
    /// Largest per-run mean lag behind the leader (m).
    pub lag_mean_m: f64,
    /// Largest lag behind the leader in any run (m).
    pub lag_max_m: f64,
    /// Smallest completion of any run (1 when no run had a walk to complete).
    pub completion_min: f64,
    /// Time the estimate was on someone else, all runs (s).
    pub wrong_target_s: f64,
    /// Time the leader was tracked, all runs (s).
    pub tracking_s: f64,
    /// The camera pipeline on rendered frames (`--camera images`), summed; `None`
    /// otherwise.
    pub vision: Option<super::eval_vision::VisionSummary>,
}

/// The whole evaluation.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// The command line that made it.
    pub command: String,
    /// Recognition used.
    pub recognition: String,
    /// Per scenario.
    pub scenarios: Vec<ScenarioSummary>,
    /// Every run.
    pub runs: Vec<RunReport>,
}

/// One pipeline run of `scenario` with `seed`, without traces.
pub fn run_one(
    scenario: &Scenario,
    seed: u64,
    params: &footsteps::follower::FollowerParams,
    no_cnn: bool,
) -> anyhow::Result<RunReport> {
    let identifier =
        super::demo::recogniser_for(scenario.sensors.camera.output, no_cnn, params, true)?;
    let options = RunOptions {
        seed,
        params: params.clone(),
        keep_traces: false,
        ..RunOptions::default()
    };
    let run = run_pipeline(scenario, &options, identifier, |_| {})
        .with_context(|| format!("{} seed {seed}", scenario.name))?;
    Ok(run.report)
}

/// Runs `footsteps eval`.
pub fn run(args: EvalArgs) -> anyhow::Result<()> {
    if args.random.is_some() {
        return super::eval_random::run(args);
    }
    let files = if args.scenarios.is_empty() {
        shipped_scenarios()?
    } else {
        args.scenarios.clone()
    };
    let params = load_params(args.config.as_deref())?;
    let mut scenarios = Vec::new();
    for file in &files {
        let scenario =
            Scenario::load(file).with_context(|| format!("loading {}", file.display()))?;
        scenarios.push(super::demo::with_camera(scenario, args.camera));
    }
    let tasks: Vec<(usize, u64)> = (0..scenarios.len())
        .flat_map(|i| (1..=args.seeds).map(move |seed| (i, seed)))
        .collect();
    let mut progress = BatchProgress::new(
        format!(
            "eval {} scenario{} × {} seed{}",
            scenarios.len(),
            if scenarios.len() == 1 { "" } else { "s" },
            args.seeds,
            if args.seeds == 1 { "" } else { "s" }
        ),
        tasks.len() as u64,
    );
    let results = parallel::run_all(
        &tasks,
        parallel::workers(args.jobs),
        |&(i, seed)| run_one(&scenarios[i], seed, &params, args.no_cnn),
        |task, result| {
            let (i, seed) = tasks[task];
            let outcome = match result {
                Ok(r) => run_outcome(r),
                Err(e) => format!("error: {e:#}"),
            };
            progress.finished(&format!("{} seed {seed}", scenarios[i].name), &outcome);
        },
    );
    let mut runs = Vec::with_capacity(results.len());
    for result in results {
        runs.push(result?);
    }
    let summaries = scenarios
        .iter()
        .map(|sc| {
            let of: Vec<RunReport> = runs
                .iter()
                .filter(|r| r.scenario == sc.name)
                .cloned()
                .collect();
            summarise(&sc.name, &of)
        })
        .collect();
    let command = format!(
        "footsteps eval --seeds {}{}{}{}{}",
        args.seeds,
        if args.no_cnn { " --no-cnn" } else { "" },
        camera_flag(args.camera),
        args.config
            .as_ref()
            .map(|c| format!(" --config {}", c.display()))
            .unwrap_or_default(),
        args.scenarios
            .iter()
            .map(|s| format!(" {}", s.display()))
            .collect::<String>()
    );
    let evaluation = Evaluation {
        command,
        recognition: super::demo::recognition_name(super::demo::uses_cnn(args.no_cnn, &params))
            .into(),
        scenarios: summaries,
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

/// The `--camera` flag as the command line gave it.
pub fn camera_flag(camera: Option<footsteps_sim::CameraOutput>) -> &'static str {
    match camera {
        None => "",
        Some(footsteps_sim::CameraOutput::Boxes) => " --camera boxes",
        Some(footsteps_sim::CameraOutput::Images) => " --camera images",
    }
}

/// A finished run in a few words for the progress lines: its worst problems, or "ok".
fn run_outcome(r: &RunReport) -> String {
    let mut problems = Vec::new();
    if r.error_samples == 0 {
        problems.push("never moved".to_string());
    }
    if r.collisions > 0 {
        problems.push(format!("{} collisions", r.collisions));
    }
    if r.identity_switches > 0 {
        problems.push(format!("{} identity switches", r.identity_switches));
    }
    let missed = r.expected.iter().filter(|e| !e.met).count();
    if missed > 0 {
        problems.push(format!("{missed} expectations not met"));
    }
    if problems.is_empty() {
        format!(
            "ok, max error {}",
            footsteps::report::error_stats::metres_or_dash(r.error_max_m)
        )
    } else {
        problems.join(", ")
    }
}

/// Every `scenarios/*.toml` of the repository, sorted.
pub fn shipped_scenarios() -> anyhow::Result<Vec<PathBuf>> {
    let dir = repo_root().join("scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    anyhow::ensure!(!files.is_empty(), "no scenario files in {}", dir.display());
    Ok(files)
}

/// One scenario's summary over its runs.
pub fn summarise(name: &str, runs: &[RunReport]) -> ScenarioSummary {
    let max = |f: fn(&RunReport) -> f64| runs.iter().map(f).fold(0.0, f64::max);
    // A NaN statistic wins, so a broken run cannot hide behind a good one.
    let worst = |f: fn(&RunReport) -> Option<f64>| {
        runs.iter()
            .filter_map(f)
            .reduce(|a, b| if a.is_nan() || a >= b { a } else { b })
    };
    ScenarioSummary {
        scenario: name.to_string(),
        runs: runs.len(),
        error_rms_m: worst(|r| r.error_rms_m),
        error_p95_m: worst(|r| r.error_p95_m),
        error_max_m: worst(|r| r.error_max_m),
        runs_not_moved: runs.iter().filter(|r| r.error_samples == 0).count(),
        identity_switches: runs.iter().map(|r| r.identity_switches).sum(),
        collisions: runs.iter().map(|r| r.collisions).sum(),
        min_clearance_m: runs
            .iter()
            .map(|r| r.min_clearance_m)
            .fold(f64::INFINITY, f64::min),
        alarms: runs.iter().map(|r| r.alarms).sum(),
        stops: runs.iter().map(|r| r.stops).sum(),
        faults: runs.iter().map(|r| r.faults).sum(),
        leader_recovered_runs: runs.iter().filter(|r| r.leader_recovered).count(),
        expectations_met: runs
            .iter()
            .map(|r| r.expected.iter().filter(|e| e.met).count())
            .sum(),
        expectations: runs.iter().map(|r| r.expected.len()).sum(),
        collisions_robot_moving: runs.iter().map(|r| r.collisions_robot_moving).sum(),
        collisions_robot_stationary: runs.iter().map(|r| r.collisions_robot_stationary).sum(),
        leader_wait_s: max(|r| r.leader_wait_s),
        lag_mean_m: max(|r| r.lag_mean_m.unwrap_or(0.0)),
        lag_max_m: max(|r| r.lag_max_m.unwrap_or(0.0)),
        completion_min: runs.iter().filter_map(|r| r.completion).fold(1.0, f64::min),
        wrong_target_s: runs.iter().map(|r| r.wrong_target_s).sum(),
        tracking_s: runs.iter().map(|r| r.tracking_s).sum(),
        vision: super::eval_vision::summarise_vision(runs.iter().filter_map(|r| r.vision.as_ref())),
    }
}

fn to_markdown(e: &Evaluation) -> String {
    let mut s = String::new();
    summary_table(&mut s, &e.scenarios);
    let runs: usize = e.scenarios.iter().map(|r| r.runs).sum();
    let collisions: usize = e.scenarios.iter().map(|r| r.collisions).sum();
    let moving: usize = e.scenarios.iter().map(|r| r.collisions_robot_moving).sum();
    let switches: usize = e.scenarios.iter().map(|r| r.identity_switches).sum();
    let _ = writeln!(
        s,
        "\nTotals: {runs} runs, {collisions} collisions ({moving} with the robot moving), {switches} identity switches. Error, wait and lag columns are the worst run per scenario; completion the least. Made with `{}` (recognition: {}).",
        e.command, e.recognition
    );
    super::eval_vision::vision_section(&mut s, &e.scenarios);
    s
}

/// The per-scenario table (shared with the random-world report, one row per template).
pub fn summary_table(s: &mut String, rows: &[ScenarioSummary]) {
    let _ = writeln!(
        s,
        "| scenario | runs | RMS (m) | p95 (m) | max (m) | id switches | wrong target (s) | collisions moving / standing | min clearance (m) | stops | alarms | faults | leader wait (s) | lag mean / max (m) | completion | recovered | expectations met |"
    );
    let _ = writeln!(
        s,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {}{} | {} | {} | {} | {} | {:.1} | {} / {} | {:.2} | {} | {} | {} | {:.1} | {:.2} / {:.2} | {:.2} | {}/{} | {}/{} |",
            r.scenario,
            r.runs,
            if r.runs_not_moved > 0 {
                format!(" ({} never moved)", r.runs_not_moved)
            } else {
                String::new()
            },
            number_or_dash(r.error_rms_m),
            number_or_dash(r.error_p95_m),
            number_or_dash(r.error_max_m),
            r.identity_switches,
            r.wrong_target_s,
            r.collisions_robot_moving,
            r.collisions_robot_stationary,
            r.min_clearance_m,
            r.stops,
            r.alarms,
            r.faults,
            r.leader_wait_s,
            r.lag_mean_m,
            r.lag_max_m,
            r.completion_min,
            r.leader_recovered_runs,
            r.runs,
            r.expectations_met,
            r.expectations
        );
    }
}

/// A table cell in metres to three decimals, `–` where nothing was measured.
fn number_or_dash(value: Option<f64>) -> String {
    value.map_or_else(|| "–".to_string(), |v| format!("{v:.3}"))
}
