//! `bifur ramp`: the paper's ramping method, as a baseline and a cross-check.

use super::ParamArgs;
use super::input::{InputError, check_output_path, positive};
use super::output::write_output;
use crate::ramp::{RampOptions, ramp};
use anyhow::Result;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `bifur ramp`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(
    long_about = "The paper's ramping method: settle on the stable hunting orbit at --v-start, then \
    decrease the speed at --rate m/s^2 and report the speed at which the amplitude of q1 (its \
    extrema) falls below --threshold. The result depends on the rate and the threshold and lags \
    the fold of the periodic branch (the true nonlinear critical speed, `bifur critical`): it \
    lands below the fold and approaches it from below as the rate decreases."
)]
pub struct Args {
    #[command(flatten)]
    params: ParamArgs,
    /// Speed at which the hunting orbit is settled [m/s].
    #[arg(long = "v-start", default_value_t = 70.0)]
    v_start: f64,
    /// Deceleration [m/s^2].
    #[arg(long, default_value_t = 0.01)]
    rate: f64,
    /// Amplitude of q1 below which the oscillation counts as dead [m].
    #[arg(long, default_value_t = 1e-3)]
    threshold: f64,
    /// Write the extrema of q1 (t [s], v [m/s], |q1| [m]) to this CSV file.
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Print the result as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `bifur ramp`.
pub fn run(args: Args) -> Result<()> {
    let params = args.params.resolve()?;
    let opts = RampOptions {
        v_start: positive("--v-start", args.v_start)?,
        rate: positive("--rate", args.rate)?,
        threshold: positive("--threshold", args.threshold)?,
        ..RampOptions::default()
    };
    if opts.v_start <= opts.v_floor {
        return Err(InputError(format!(
            "--v-start {} must exceed {} m/s",
            opts.v_start, opts.v_floor
        ))
        .into());
    }
    if let Some(c) = &args.csv {
        check_output_path("--csv", c, "csv")?;
    }
    let r = ramp(&params, &opts)?;
    if let Some(path) = &args.csv {
        let mut s = String::from("t_s,v_m_per_s,amplitude_q1_m\n");
        for p in &r.peaks {
            let _ = writeln!(s, "{},{},{}", p.t, p.v, p.amplitude);
        }
        write_output(path, s.as_bytes())?;
    }
    if args.json {
        let out = serde_json::json!({
            "v_drop": r.v_drop,
            "t_drop": r.t_drop,
            "rate": opts.rate,
            "threshold": opts.threshold,
            "v_start": opts.v_start,
            "params": params,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "ramping from {} m/s at {} m/s^2: |q1| fell below {} mm at v = {:.6} m/s (t = {:.3} s)",
            opts.v_start,
            opts.rate,
            opts.threshold * 1e3,
            r.v_drop,
            r.t_drop
        );
        println!("(this lags the fold of the periodic branch; see `bifur critical` for v_NL)");
    }
    Ok(())
}
