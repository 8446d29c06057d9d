//! The `footsteps` command line: simulation, path tools, vision tools, the full pipeline.

use clap::{Parser, Subcommand};

mod cli;

/// footsteps: a robot that follows a person's footsteps, not the person.
#[derive(Debug, Parser)]
#[command(name = "footsteps", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The paper's hallway experiment with the whole pipeline in the loop: report + figures.
    Demo(cli::demo::DemoArgs),
    /// Every shipped scenario over N seeds: a Markdown and JSON table of the scores.
    Eval(cli::eval::EvalArgs),
    /// Run a simulated scenario with a chosen driver and write its log and figures.
    Sim(cli::sim::SimArgs),
    /// Path reconstruction tools (G1 clothoid, G2 spline, LOESS), JSON on stdout.
    #[command(subcommand)]
    Path(cli::path::PathCommand),
    /// Teach and repeat: drive a stored path in the simulator without a leader.
    Repeat(cli::repeat::RepeatArgs),
    /// Run an image tracker (MOSSE, KCF, CSRT) over a folder of frames.
    Track(cli::track::TrackArgs),
    /// Detect people in images with the SSD detector (boxes in pixels).
    Detect(cli::detect::DetectArgs),
    /// Decide whether query crops show the leader learnt from a folder of crops (KNN).
    Reid(cli::reid::ReidArgs),
    /// Find and follow the leader over a folder of frames (bootstrap, gate, KNN, tracker).
    Identify(cli::identify::IdentifyArgs),
    /// Replay a ROS 1 bag or ROS 2 MCAP through the Follower and score it.
    Replay(cli::replay::ReplayArgs),
    /// Run the follower as a ROS 2 node (RustDDS): sensors in, /cmd_vel out
    /// (`footsteps node --help` lists its flags and ROS arguments).
    #[command(disable_help_flag = true)]
    Node(cli::node::NodeArgs),
}

fn main() -> anyhow::Result<()> {
    // Rust ignores SIGPIPE, so every println! to a closed pipe would panic; the default
    // action ends the process the way `head` expects of a filter.
    sigpipe::reset();
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    match Cli::parse().command {
        Command::Demo(args) => cli::demo::run(args),
        Command::Eval(args) => cli::eval::run(args),
        Command::Sim(args) => cli::sim::run(args),
        Command::Path(command) => cli::path::run(command),
        Command::Repeat(args) => cli::repeat::run(args),
        Command::Track(args) => cli::track::run(args),
        Command::Detect(args) => cli::detect::run(args),
        Command::Reid(args) => cli::reid::run(args),
        Command::Identify(args) => cli::identify::run(args),
        Command::Replay(args) => cli::replay::run(args),
        Command::Node(args) => cli::node::run(args),
    }
}
