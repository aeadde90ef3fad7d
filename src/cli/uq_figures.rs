//! `bifur uq-figures`: the paper's Figs. 4-6 as SVG with their JSON.

use super::ParamArgs;
use super::input::InputError;
use super::output::write_output;
use crate::plot::uq::uq_figure_svg;
use crate::studies::figures::uq_figure;
use anyhow::Result;
use std::path::PathBuf;

/// Arguments of `bifur uq-figures`.
#[derive(Debug, clap::Args)]
#[command(
    long_about = "The paper's Figs. 4-6 for k6 alone, k4 alone and all three of k6, k4, D2: the SCM \
    mean and variance of v_NL against the order 1..max-order with the Monte Carlo estimate and its \
    95 % band, and histograms of the direct Monte Carlo values against 1e5 samples of the SCM \
    surrogate. Writes uq_k6.svg, uq_k4.svg, uq_k6_k4_D2.svg and their .json to --out-dir."
)]
pub struct Args {
    /// Directory for the figures.
    #[arg(long = "out-dir", default_value = ".", value_name = "DIR")]
    out_dir: PathBuf,
    /// Highest SCM order (1-8).
    #[arg(long = "max-order", default_value_t = 6)]
    max_order: usize,
    /// Monte Carlo samples (at least 2; 1000 for the 3-D figure).
    #[arg(long = "mc-samples", default_value_t = 500)]
    mc_samples: usize,
    /// Seed of the Monte Carlo samples.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    params: ParamArgs,
}

/// Runs `bifur uq-figures`.
pub fn run(args: Args) -> Result<()> {
    let base = args.params.resolve()?;
    super::uq::check_not_overridden(&crate::studies::inputs::PRESET_NAMES, &base)?;
    if !(1..=8).contains(&args.max_order) {
        return Err(InputError(format!(
            "--max-order {} is invalid: it must be between 1 and 8",
            args.max_order
        ))
        .into());
    }
    if args.mc_samples < 2 {
        return Err(InputError(format!(
            "--mc-samples {} is invalid: it must be at least 2",
            args.mc_samples
        ))
        .into());
    }
    super::input::create_out_dir("--out-dir", &args.out_dir)?;
    for names in [&["k6"][..], &["k4"], &["k6", "k4", "D2"]] {
        let mc = if names.len() == 3 {
            2 * args.mc_samples
        } else {
            args.mc_samples
        };
        eprintln!("figure for {} ...", names.join(", "));
        let f = uq_figure(&base, names, args.max_order, mc, 100_000, args.seed)?;
        let stem = format!("uq_{}", names.join("_"));
        write_output(
            &args.out_dir.join(format!("{stem}.svg")),
            uq_figure_svg(&f)?.as_bytes(),
        )?;
        write_output(
            &args.out_dir.join(format!("{stem}.json")),
            serde_json::to_string_pretty(&f)?.as_bytes(),
        )?;
    }
    Ok(())
}
