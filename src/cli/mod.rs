//! The command line: `slosh-ecs SCENE.ron [--out FILE.mcap] [--duration S] [--threads N]
//! [--set PATH=VALUE]...`.

mod run;

pub use run::{RunArgs, run};

use clap::{Parser, Subcommand};

/// Command-line interface.
#[derive(Parser, Debug)]
#[command(
    name = "slosh-ecs",
    version,
    about = "WCSPH sloshing in moving tanks: runs a RON scene and logs it to MCAP",
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
pub struct Cli {
    /// A subcommand; without one, runs the scene.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Run a scene.
    #[command(flatten)]
    pub run: RunArgs,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {}

/// Entry point of the binary; returns the process exit code (0 success, 1 run failed part
/// way, 2 bad input).
pub fn main() -> i32 {
    let cli = Cli::parse();
    match cli.command {
        None => run(&cli.run),
    }
}
