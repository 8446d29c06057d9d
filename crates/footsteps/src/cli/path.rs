//! `footsteps path …`: clothoid and LOESS tools with JSON on stdout.

/// Subcommands of `footsteps path`.
#[derive(Debug, clap::Subcommand)]
pub enum PathCommand {
    /// G1 Hermite clothoid between two poses.
    G1 {
        /// x0 y0 th0 x1 y1 th1.
        #[arg(num_args = 6, allow_negative_numbers = true)]
        values: Vec<f64>,
    },
}

/// Runs `footsteps path …`.
pub fn run(command: PathCommand) -> anyhow::Result<()> {
    anyhow::bail!("`footsteps path {command:?}`: not wired in yet")
}
