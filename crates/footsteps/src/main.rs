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
    /// Run a simulated scenario with a chosen driver and write its log and figures.
    Sim(cli::sim::SimArgs),
    /// Path reconstruction tools (G1 clothoid, G2 spline, LOESS), JSON on stdout.
    #[command(subcommand)]
    Path(cli::path::PathCommand),
}

fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()))
        .with_writer(std::io::stderr)
        .init();
    match Cli::parse().command {
        Command::Sim(args) => cli::sim::run(args),
        Command::Path(command) => cli::path::run(command),
    }
}
