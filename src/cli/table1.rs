//! `bifur table1`: the paper's Table 1 for v_NL and v_L.

use super::ParamArgs;
use super::input::{EvaluationArgs, InputError};
use super::output::write_output;
use crate::studies::table1::{Table1Options, markdown, table1};
use anyhow::Result;
use std::path::PathBuf;

/// Arguments of `bifur table1`.
#[derive(Debug, clap::Args)]
#[command(
    long_about = "The paper's Table 1: mean and variance of v_NL (and of v_L) for each of the seven \
    subsets of {k6, k4, D2}, by Monte Carlo (500 samples, 1000 for the 3-D case), quasi-Monte Carlo \
    (8 Owen-scrambled replicates of 256 Sobol points, with standard errors; --paper-qmc: the \
    paper's first 250 points of the plain sequence) and stochastic collocation at the order where the variance of v_NL changes by \
    less than 1e-4 (relative) from the previous order. Writes table1.md and table1.json to --out-dir \
    and prints the Markdown."
)]
pub struct Args {
    /// Directory for table1.md and table1.json.
    #[arg(long = "out-dir", default_value = ".", value_name = "DIR")]
    out_dir: PathBuf,
    /// Monte Carlo samples (1-D and 2-D rows; 2 to 1e7).
    #[arg(long = "mc-samples", default_value_t = 500)]
    mc_samples: usize,
    /// Monte Carlo samples (3-D row; 2 to 1e7).
    #[arg(long = "mc-samples-3d", default_value_t = 1000)]
    mc_samples_3d: usize,
    /// QMC samples per replicate (a power of two, 2 to 1e7; default 256, or 250 with
    /// --paper-qmc).
    #[arg(long = "qmc-samples")]
    qmc_samples: Option<usize>,
    /// QMC as the paper did it: the first --qmc-samples (250) points of the plain Sobol
    /// sequence, one set, no standard error.
    #[arg(long = "paper-qmc")]
    paper_qmc: bool,
    /// Seed of the Monte Carlo samples.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    evaluation: EvaluationArgs,
    #[command(flatten)]
    params: ParamArgs,
}

/// Runs `bifur table1`.
pub fn run(args: Args) -> Result<()> {
    let base = args.params.resolve()?;
    super::uq::check_not_overridden(&crate::studies::inputs::PRESET_NAMES, &base)?;
    let qmc_samples = args
        .qmc_samples
        .unwrap_or(if args.paper_qmc { 250 } else { 256 });
    if !args.paper_qmc && !qmc_samples.is_power_of_two() {
        return Err(InputError(format!(
            "--qmc-samples {qmc_samples} is invalid: scrambled QMC needs a power of two, e.g. {} (or --paper-qmc for the plain sequence)",
            qmc_samples.next_power_of_two()
        ))
        .into());
    }
    for (flag, n) in [
        ("--mc-samples", args.mc_samples),
        ("--mc-samples-3d", args.mc_samples_3d),
        ("--qmc-samples", qmc_samples),
    ] {
        if !(2..=10_000_000).contains(&n) {
            return Err(InputError(format!(
                "{flag} {n} is invalid: it must be between 2 and 1e7"
            ))
            .into());
        }
    }
    super::input::create_out_dir("--out-dir", &args.out_dir)?;
    let opts = Table1Options {
        mc_samples: args.mc_samples,
        mc_samples_3d: args.mc_samples_3d,
        qmc_samples,
        qmc_scrambles: if args.paper_qmc {
            0
        } else {
            Table1Options::default().qmc_scrambles
        },
        seed: args.seed,
        allow_failures: args.evaluation.allow_failures,
        warm_start: !args.evaluation.cold,
        ..Table1Options::default()
    };
    let start = std::time::Instant::now();
    let rows = table1(&base, &opts, &mut |row| {
        eprintln!(
            "table 1: {row} ({:.0} s so far)",
            start.elapsed().as_secs_f64()
        )
    })?;
    let md = format!(
        "## v_NL\n\n{}\n## v_L\n\n{}\nTotal time {:.0} s.\n",
        markdown(&rows, true),
        markdown(&rows, false),
        start.elapsed().as_secs_f64()
    );
    print!("{md}");
    write_output(&args.out_dir.join("table1.md"), md.as_bytes())?;
    write_output(
        &args.out_dir.join("table1.json"),
        serde_json::to_string(&rows)?.as_bytes(),
    )?;
    Ok(())
}
