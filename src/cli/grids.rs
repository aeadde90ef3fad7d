//! `bifur grids`: the table of node counts against accuracy for the tensor, isotropic
//! sparse and adaptive grids in 3, 6 and 9 dimensions.

use super::ParamArgs;
use super::output::write_output;
use crate::studies::grids::{
    GridTableOptions, grids_markdown, speeds_comparison, test_function_comparison,
};
use crate::studies::inputs::{Preset, RandomInputs};
use anyhow::Result;
use std::path::PathBuf;

/// Arguments of `bifur grids`.
#[derive(Debug, clap::Args)]
#[command(
    long_about = "Node counts against accuracy of the variance for the tensor Gauss-Hermite rule \
    (SCM), the isotropic nested Genz-Keister sparse grid and the dimension-adaptive sparse grid, in \
    3, 6 and 9 dimensions, on the critical speeds (3-D: the paper's k6, k4, D2; 6-D: k6, k4, D2, m, \
    I, lambda and 9-D: m, I, k4, k6, D2, muN, Gpiab, lambda, a, lognormal with 5 % standard \
    deviation; reference: the adaptive grid at the smallest tolerance) and on the closed-form test \
    function exp(sum z_i / (2 i)) (reference: its exact variance). Writes grids.md and grids.json \
    to --out-dir and prints the Markdown."
)]
pub struct Args {
    /// Directory for grids.md and grids.json.
    #[arg(long = "out-dir", default_value = ".", value_name = "DIR")]
    out_dir: PathBuf,
    #[command(flatten)]
    params: ParamArgs,
}

/// Runs `bifur grids`.
pub fn run(args: Args) -> Result<()> {
    let base = args.params.resolve()?;
    super::input::create_out_dir("--out-dir", &args.out_dir)?;
    let opts = GridTableOptions::default();
    let mut tables = Vec::new();
    for d in [3, 6, 9] {
        tables.push(test_function_comparison(d, &opts));
    }
    let three = RandomInputs::preset(&["k6", "k4", "D2"], Preset::IndependentSides)
        .map_err(anyhow::Error::msg)?;
    let six = RandomInputs::relative(&["k6", "k4", "D2", "m", "I", "lambda"], &base, 0.05)
        .map_err(anyhow::Error::msg)?;
    let nine = RandomInputs::relative(&crate::studies::inputs::SENSITIVITY_NAMES, &base, 0.05)
        .map_err(anyhow::Error::msg)?;
    for inputs in [three, six, nine] {
        eprintln!("grids: critical speeds in {} dimensions", inputs.dim());
        tables.push(speeds_comparison(&inputs, &base, &opts)?);
    }
    let md = grids_markdown(&tables);
    print!("{md}");
    write_output(&args.out_dir.join("grids.md"), md.as_bytes())?;
    write_output(
        &args.out_dir.join("grids.json"),
        serde_json::to_string_pretty(&tables)?.as_bytes(),
    )?;
    Ok(())
}
