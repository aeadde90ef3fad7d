//! `bifur simulate`: a time series of q1 and q2 at constant speed.

use super::ParamArgs;
use super::input::{InputError, check_output_path, parse_vector, positive};
use super::output::write_output;
use crate::plot::timeseries::timeseries_svg;
use crate::simulate::simulate;
use anyhow::Result;
use std::path::PathBuf;

/// Arguments of `bifur simulate`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(
    long_about = "Integrates the bogie at constant speed v from an initial state and writes q1 \
    and q2 against time as an SVG plot (--out) and/or the full state as CSV (--csv; columns \
    t_s, q1_m, q2_rad, q1dot_m_per_s, q2dot_rad_per_s). Without --out or --csv the CSV goes \
    to stdout. Near the critical speeds transients decay slowly (hundreds of seconds)."
)]
pub struct Args {
    /// Running speed v [m/s].
    #[arg(long)]
    v: f64,
    /// End time [s].
    #[arg(long = "t-end")]
    t_end: f64,
    /// Initial state q1 [m], q2 [rad], q1' [m/s], q2' [rad/s].
    #[arg(
        long,
        default_value = "0.005,0,0,0",
        value_name = "q1,q2,q1d,q2d",
        allow_hyphen_values = true
    )]
    x0: String,
    /// Output sampling interval [s].
    #[arg(long, visible_alias = "dt-out", default_value_t = 0.01)]
    dt: f64,
    /// Write the plot to this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    out: Option<PathBuf>,
    /// Write the samples to this CSV file.
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    #[command(flatten)]
    params: ParamArgs,
}

/// Runs `bifur simulate`.
pub fn run(args: Args) -> Result<()> {
    let params = args.params.resolve()?;
    let v = positive("--v", args.v)?;
    let t_end = positive("--t-end", args.t_end)?;
    let dt = positive("--dt", args.dt)?;
    if dt > t_end {
        return Err(InputError(format!("--dt {dt} is larger than --t-end {t_end}")).into());
    }
    if t_end / dt > 1e7 {
        return Err(InputError(format!(
            "--t-end {t_end} / --dt {dt} asks for more than 1e7 samples"
        ))
        .into());
    }
    let x0 = parse_vector::<4>("--x0", &args.x0)?;
    let reach = x0[0].abs() + params.h * params.a * x0[1].abs();
    if reach > 3.0 * params.delta {
        eprintln!(
            "warning: --x0 puts a wheelset {:.1} mm off centre, {:.0} flange clearances (delta = {} mm): far outside the model's range of validity (a stiff flange spring, no derailment), the result is not physical",
            reach * 1e3,
            reach / params.delta,
            params.delta * 1e3
        );
    }
    for (flag, path, ext) in [("--csv", &args.csv, "csv"), ("--out", &args.out, "svg")] {
        if let Some(p) = path {
            check_output_path(flag, p, ext)?;
        }
    }
    let ts = simulate(&params, v, x0, t_end, dt)?;
    if let Some(path) = &args.csv {
        write_output(path, ts.to_csv().as_bytes())?;
    }
    if let Some(path) = &args.out {
        write_output(path, timeseries_svg(&ts)?.as_bytes())?;
    }
    if args.csv.is_none() && args.out.is_none() {
        print!("{}", ts.to_csv());
    }
    Ok(())
}
