//! `footsteps sim`: run a scenario in the simulator.

/// Arguments of `footsteps sim`.
#[derive(Debug, clap::Args)]
pub struct SimArgs {
    /// Scenario TOML file.
    pub scenario: std::path::PathBuf,
}

/// Runs `footsteps sim`.
pub fn run(args: SimArgs) -> anyhow::Result<()> {
    anyhow::bail!("`footsteps sim {}`: the simulator is not wired in yet", args.scenario.display())
}
