//! The command-line interface: argument types and dispatch. One file per subcommand;
//! each parses, calls the library, prints.

mod critical;
mod input;
mod simulate;

pub use input::{InputError, ParamArgs};

use clap::{Parser, Subcommand};

/// bifur: critical speeds of the Cooperrider bogie by numerical continuation.
#[derive(Debug, Parser)]
#[command(name = "bifur", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Linear critical speed v_L: the Hopf point of the trivial solution.
    Critical(critical::Args),
    /// Time series of q1 and q2 at constant speed (SVG plot and/or CSV).
    Simulate(simulate::Args),
}

/// Parses the command line and runs the subcommand.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Critical(args) => critical::run(args),
        Command::Simulate(args) => simulate::run(args),
    }
}
