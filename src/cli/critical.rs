//! `bifur critical`: the linear critical speed v_L (Hopf point) and the nonlinear
//! critical speed v_NL (fold of the periodic branch).

use super::ParamArgs;
use crate::critical::{
    BranchOptions, CriticalOptions, linear_critical_speed, nonlinear_critical_speed,
};
use anyhow::Result;
use serde_json::json;

/// Arguments of `bifur critical`.
#[derive(Debug, clap::Args)]
#[command(long_about = "Critical speeds of the Cooperrider bogie.\n\n\
    v_L, the linear critical speed: the speed where the trivial solution loses stability in a \
    Hopf bifurcation (a complex pair of eigenvalues of the Jacobian crosses the imaginary axis), \
    located by Brent's method to about 1e-12 relative, with the Hopf frequency and period.\n\n\
    v_NL, the nonlinear critical speed: the fold (limit point) of the branch of periodic hunting \
    orbits that leaves the Hopf point, found by pseudo-arclength continuation of the orbits \
    (half-period shooting with the variational equations) and located by Brent's method on the \
    speed component of the branch tangent. For a supercritical Hopf point there is no fold below \
    v_L and v_NL = v_L is reported with the reason.")]
pub struct Args {
    #[command(flatten)]
    params: ParamArgs,
    /// Number of shooting segments per half period.
    #[arg(long, default_value_t = 1)]
    segments: usize,
    /// Print one JSON object on stdout (keys v_linear [m/s], hopf_omega [rad/s],
    /// hopf_period [s], v_nonlinear [m/s], fold_period [s], fold_amplitude_q1 [m],
    /// hopf_kind, lyapunov_coefficient, params, ...).
    #[arg(long)]
    json: bool,
}

/// Runs `bifur critical`.
pub fn run(args: Args) -> Result<()> {
    let params = args.params.resolve()?;
    let segments = super::input::segments(args.segments)?;
    let lin = linear_critical_speed(&params, &CriticalOptions::default())?;
    let mut opts = BranchOptions::default();
    opts.shooting.segments = segments;
    let nl = nonlinear_critical_speed(&params, &lin, &opts, 1.0)?;
    if args.json {
        let out = json!({
            "v_linear": lin.v_linear,
            "hopf_omega": lin.hopf_omega,
            "hopf_period": lin.hopf_period,
            "v_nonlinear": nl.v_nonlinear,
            "fold_period": nl.fold_period,
            "fold_amplitude_q1": nl.fold_amplitude_q1,
            "fold_multipliers": nl.fold_multipliers,
            "hopf_kind": nl.hopf_kind,
            "lyapunov_coefficient": nl.lyapunov_coefficient,
            "lyapunov_order": nl.amplitude_order,
            "max_trivial_multiplier_distance": nl.max_trivial_multiplier_distance,
            "orbits_computed": nl.orbits_computed,
            "method": nl.method,
            "params": params,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        let tau = std::f64::consts::TAU;
        println!(
            "linear critical speed    v_L  = {:.10} m/s (Hopf point of the trivial solution)",
            lin.v_linear
        );
        println!(
            "  Hopf frequency omega        = {:.10} rad/s ({:.6} Hz), period {:.10} s",
            lin.hopf_omega,
            lin.hopf_omega / tau,
            lin.hopf_period
        );
        println!(
            "  Hopf kind                   = {:?} (amplitude-equation coefficient {:.6e}, order {:.3})",
            nl.hopf_kind, nl.lyapunov_coefficient, nl.amplitude_order
        );
        println!("nonlinear critical speed v_NL = {:.10} m/s", nl.v_nonlinear);
        println!(
            "  orbit at the fold: period {:.10} s, max |q1| {:.6} mm",
            nl.fold_period,
            nl.fold_amplitude_q1 * 1e3
        );
        println!(
            "  {} ({} orbits; trivial multiplier within {:.1e} of 1)",
            nl.method, nl.orbits_computed, nl.max_trivial_multiplier_distance
        );
    }
    Ok(())
}
