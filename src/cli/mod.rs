//! The command-line interface: argument types and dispatch. One file per subcommand;
//! each parses, calls the library, prints.

mod critical;
mod diagram;
mod input;
mod ramp;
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
    /// Critical speeds: v_L (Hopf point) and v_NL (fold of the periodic branch).
    Critical(critical::Args),
    /// The bifurcation diagram (the paper's Fig. 2): max |q1| against v, as SVG and JSON.
    Diagram(diagram::Args),
    /// The paper's ramping method: decrease v on the hunting orbit until it dies out.
    Ramp(ramp::Args),
    /// Time series of q1 and q2 at constant speed (SVG plot and/or CSV).
    Simulate(simulate::Args),
}

/// Parses the command line and runs the subcommand.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Critical(args) => critical::run(args),
        Command::Diagram(args) => diagram::run(args),
        Command::Ramp(args) => ramp::run(args),
        Command::Simulate(args) => simulate::run(args),
    }
}
