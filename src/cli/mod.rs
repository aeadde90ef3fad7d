//! The command-line interface: argument types and dispatch. One file per subcommand;
//! each parses, calls the library, prints.

mod choices;
mod critical;
mod curve;
mod diagram;
mod gpc;
mod grids;
mod input;
mod output;
mod params;
mod ramp;
mod reliability;
mod risk;
mod sensitivity;
mod serve;
mod simulate;
mod table1;
mod uq;
mod uq_figures;

pub use input::{InputError, ParamArgs};

use clap::{Parser, Subcommand};

/// bifur: critical speeds of the Cooperrider bogie by numerical continuation.
#[derive(Debug, Parser)]
#[command(name = "bifur", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

impl Cli {
    /// The command line parsed. `bifur critical ...` is first parsed by a parser of that
    /// subcommand alone: clap builds the arguments of every subcommand before it
    /// parses, 0.3 ms of a 10 ms `bifur critical` (measured in fresh processes), the
    /// command that scripts and benchmarks call many times. Only a parse that succeeds is
    /// taken from it; help, version and every error come from the full parser, so what
    /// the user sees is the same.
    pub fn from_env() -> Result<Self, clap::Error> {
        use clap::{Args as _, FromArgMatches as _};
        let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
        if argv.get(1).is_some_and(|a| a == "critical") {
            let only = critical::Args::augment_args(clap::Command::new("critical"));
            if let Ok(args) = only
                .try_get_matches_from(&argv[1..])
                .and_then(|m| critical::Args::from_arg_matches(&m))
            {
                return Ok(Cli {
                    command: Command::Critical(args),
                });
            }
        }
        Cli::try_parse()
    }
}

// The one-line descriptions are `about` attributes, not doc comments: a variant's doc
// comment would also set the subcommand's long_about (to none), hiding the full text
// each subcommand's arguments give for --help.
#[derive(Debug, Subcommand)]
enum Command {
    #[command(about = "Critical speeds: v_L (Hopf point) and v_NL (fold of the periodic branch)")]
    Critical(critical::Args),
    #[command(
        about = "v_L and v_NL as curves in a second parameter, with the stability chart (SVG, JSON)"
    )]
    Curve(curve::Args),
    #[command(
        about = "The bifurcation diagram (the paper's Fig. 2): max |q1| against v, as SVG and JSON"
    )]
    Diagram(diagram::Args),
    #[command(
        about = "The paper's ramping method: decrease v on the hunting orbit until it dies out"
    )]
    Ramp(ramp::Args),
    #[command(about = "Time series of q1 and q2 at constant speed (SVG plot and/or CSV)")]
    Simulate(simulate::Args),
    #[command(about = "Uncertainty quantification of v_L and v_NL (SCM, sparse grid, MC, QMC)")]
    Uq(Box<uq::Args>),
    #[command(about = "The paper's Table 1: MC, QMC and SCM for all subsets of {k6, k4, D2}")]
    Table1(table1::Args),
    #[command(about = "The paper's Figs. 4-6: SCM convergence against MC, and histograms")]
    UqFigures(uq_figures::Args),
    #[command(
        about = "Node counts against accuracy of the tensor, sparse and adaptive grids in 3, 6 and 9 dimensions (Markdown, JSON)"
    )]
    Grids(grids::Args),
    #[command(
        about = "Hunting risk against speed: P(v_NL <= v) and P(v_L <= v) from a chaos surrogate, checked against direct Monte Carlo (SVG, JSON)"
    )]
    Risk(risk::Args),
    #[command(
        about = "Hunting risk at given speeds by FORM, SORM and importance sampling, with the design points (table, JSON, SVG)"
    )]
    Reliability(reliability::Args),
    #[command(
        about = "Sobol indices of v_L and v_NL under nine (or any) uncertain parameters, by an adaptive sparse grid checked against sampling (table, JSON, bar chart)"
    )]
    Sensitivity(sensitivity::Args),
    #[command(about = "Serve v_L and v_NL (and their gradients) as an UM-Bridge model over HTTP")]
    Serve(serve::Args),
    #[command(about = "The paper's Fig. 3: q1(t, Z) by Galerkin gPC, collocation and Monte Carlo")]
    Gpc(gpc::Args),
    #[command(
        about = "The model's parameters (unit, default, meaning, coupling) or, with --stochastic, the distributions of the uncertain ones"
    )]
    Params(params::Args),
}

/// Parses the command line and runs the subcommand.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Critical(args) => critical::run(args),
        Command::Curve(args) => curve::run(args),
        Command::Diagram(args) => diagram::run(args),
        Command::Ramp(args) => ramp::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Uq(args) => uq::run(*args),
        Command::Table1(args) => table1::run(args),
        Command::UqFigures(args) => uq_figures::run(args),
        Command::Gpc(args) => gpc::run(args),
        Command::Sensitivity(args) => sensitivity::run(args),
        Command::Risk(args) => risk::run(args),
        Command::Reliability(args) => reliability::run(args),
        Command::Grids(args) => grids::run(args),
        Command::Params(args) => params::run(args),
        Command::Serve(args) => serve::run(args),
    }
}
