//! `bifur params`: every model parameter with its unit, default, meaning and coupling;
//! `--stochastic` the distributions of the uncertain ones.

use super::choices::PresetArg;
use crate::api::params::parameter_table;
use crate::model::BogieParams;
use crate::studies::inputs::{PRESET_NAMES, RandomInputs};
use anyhow::Result;
use serde_json::json;

/// Arguments of `bifur params`.
#[derive(Debug, clap::Args)]
#[command(
    long_about = "The parameters of the Cooperrider bogie model (docs/model.md): name as used by \
    --set and parameter files, SI unit, default (the paper's printed value), meaning, and which \
    are derived from others. --stochastic lists the Gaussian distributions of the uncertain \
    parameters k6, k4, D2 as they enter the equations (docs/model.md, 'The stochastic model')."
)]
pub struct Args {
    /// The distributions of the uncertain parameters instead.
    #[arg(long)]
    stochastic: bool,
    /// How the per-side k4 and D2 enter the equations (with --stochastic).
    #[arg(long, value_enum, default_value = "independent-sides")]
    preset: PresetArg,
    /// One JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `bifur params`.
pub fn run(args: Args) -> Result<()> {
    if args.stochastic {
        let inputs =
            RandomInputs::preset(&PRESET_NAMES, args.preset.into()).map_err(anyhow::Error::msg)?;
        if args.json {
            println!("{}", serde_json::to_string_pretty(&inputs)?);
        } else {
            println!(
                "{:<7} {:<8} {:>14} {:>14} {:>12} {:>7}  unit",
                "name", "family", "mean", "variance", "std", "std %"
            );
            for g in &inputs.inputs {
                let d = &g.distribution;
                let (mean, var) = (d.mean(), d.variance());
                println!(
                    "{:<7} {:<8} {:>14.6e} {:>14.6e} {:>12.4e} {:>6.2}%  {}",
                    g.name,
                    d.family(),
                    mean,
                    var,
                    var.sqrt(),
                    100.0 * var.sqrt() / mean,
                    BogieParams::unit(&g.name).unwrap_or("")
                );
            }
        }
        return Ok(());
    }
    let rows = parameter_table();
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({ "parameters": rows }))?
        );
    } else {
        println!("{:<7} {:>16} {:<8} meaning", "name", "default", "unit");
        for r in rows {
            println!(
                "{:<7} {:>16} {:<8} {}",
                r.name, r.default, r.unit, r.meaning
            );
        }
    }
    Ok(())
}
