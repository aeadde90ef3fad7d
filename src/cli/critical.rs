//! `bifur critical`: the linear critical speed v_L and the Hopf frequency and period.

use super::ParamArgs;
use crate::critical::{CriticalOptions, linear_critical_speed};
use anyhow::Result;
use serde_json::json;

/// Arguments of `bifur critical`.
#[derive(Debug, clap::Args)]
#[command(
    long_about = "Linear critical speed v_L of the Cooperrider bogie: the speed where the \
    trivial solution loses stability in a Hopf bifurcation (a complex pair of eigenvalues of \
    the Jacobian crosses the imaginary axis). Located by Brent's method on the real part of \
    the critical pair to about 1e-12 relative, with the Hopf angular frequency and period."
)]
pub struct Args {
    #[command(flatten)]
    params: ParamArgs,
    /// Print one JSON object on stdout (keys v_linear [m/s], hopf_omega [rad/s],
    /// hopf_period [s], params).
    #[arg(long)]
    json: bool,
}

/// Runs `bifur critical`.
pub fn run(args: Args) -> Result<()> {
    let params = args.params.resolve()?;
    let lin = linear_critical_speed(&params, &CriticalOptions::default())?;
    if args.json {
        let out = json!({
            "v_linear": lin.v_linear,
            "hopf_omega": lin.hopf_omega,
            "hopf_period": lin.hopf_period,
            "params": params,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("linear critical speed v_L = {:.10} m/s", lin.v_linear);
        println!(
            "Hopf frequency omega      = {:.10} rad/s ({:.6} Hz)",
            lin.hopf_omega,
            lin.hopf_omega / std::f64::consts::TAU
        );
        println!("Hopf period 2 pi/omega    = {:.10} s", lin.hopf_period);
    }
    Ok(())
}
