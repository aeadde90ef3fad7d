//! `bifur gpc`: the time-dependent problem of the paper's Fig. 3.

use super::ParamArgs;
use super::choices::PresetArg;
use super::input::{InputError, check_output_path, parse_vector, positive};
use super::output::write_output;
use crate::plot::fig3::fig3_svg;
use crate::studies::transient::{TransientOptions, transient};
use anyhow::Result;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `bifur gpc`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(
    long_about = "The stochastic solution q(t, Z) of the bogie at constant speed with Gaussian k6, \
    k4, D2 (docs/model.md), as in the paper's Fig. 3: Galerkin generalized polynomial chaos of total \
    degree --order (4 x C(order + d, d) coupled equations: 140 for order 4 in 3-D), collocation on \
    --scm-points^d tensor Gauss-Hermite nodes, and Monte Carlo with 100, 500 and 1000 \
    realizations. Results on the grid 0, dt, 2 dt, ... The defaults (v = 50 m/s, q1(0) = 1 mm) \
    show a decaying hunting transient; inside the bistable range (between v_NL and v_L for part \
    of the distribution) realizations go to different attractors and the spectral methods lose \
    their accuracy (README)."
)]
pub struct Args {
    /// Total degree of the gPC basis (1-8).
    #[arg(long, default_value_t = 4)]
    order: usize,
    /// Speed [m/s].
    #[arg(long, default_value_t = 50.0)]
    v: f64,
    /// End time [s].
    #[arg(long = "t-end", default_value_t = 4.0)]
    t_end: f64,
    /// Initial state q1 [m], q2 [rad], q1' [m/s], q2' [rad/s] (deterministic).
    #[arg(long, default_value = "0.001,0,0,0", allow_hyphen_values = true)]
    x0: String,
    /// Output interval [s].
    #[arg(long = "dt-out", visible_alias = "dt", default_value_t = 0.01)]
    dt_out: f64,
    /// Uncertain parameters (from k6, k4, D2).
    #[arg(long, default_value = "k6,k4,D2")]
    uncertain: String,
    /// How the per-side k4 and D2 enter (docs/model.md, correction 3).
    #[arg(long, value_enum, default_value = "independent-sides")]
    preset: PresetArg,
    /// Collocation nodes per dimension.
    #[arg(long = "scm-points", default_value_t = 6)]
    scm_points: usize,
    /// Gauss-Hermite points per dimension for the Galerkin projection of the creep and
    /// flange forces (default 2 order + 1).
    #[arg(long = "quad-points")]
    quad_points: Option<usize>,
    /// Monte Carlo seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write Fig. 3 to this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    out: Option<PathBuf>,
    /// Write the numbers as JSON.
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
    #[command(flatten)]
    params: ParamArgs,
}

/// Runs `bifur gpc`.
pub fn run(args: Args) -> Result<()> {
    let base = args.params.resolve()?;
    let inputs = super::uq::resolve_inputs(&args.uncertain, args.preset.into(), None, None, &base)?;
    if !(1..=8).contains(&args.order) {
        return Err(InputError(format!(
            "--order {} is invalid: it must be between 1 and 8",
            args.order
        ))
        .into());
    }
    if !(1..=12).contains(&args.scm_points)
        || args.quad_points.is_some_and(|q| !(1..=20).contains(&q))
    {
        return Err(InputError("--scm-points must be 1..12 and --quad-points 1..20".into()).into());
    }
    let opts = TransientOptions {
        v: positive("--v", args.v)?,
        t_end: positive("--t-end", args.t_end)?,
        dt: positive("--dt-out", args.dt_out)?,
        x0: parse_vector::<4>("--x0", &args.x0)?,
        order: args.order,
        scm_points: args.scm_points,
        quad_points: args.quad_points,
        mc_samples: vec![100, 500, 1000],
        seed: args.seed,
    };
    if opts.dt > opts.t_end || opts.t_end / opts.dt > 1e6 {
        return Err(InputError(format!(
            "--dt-out {} does not fit --t-end {}",
            opts.dt, opts.t_end
        ))
        .into());
    }
    for (flag, path, ext) in [("--out", &args.out, "svg"), ("--json", &args.json, "json")] {
        if let Some(p) = path {
            check_output_path(flag, p, ext)?;
        }
    }
    let r = transient(&inputs, &base, &opts)?;
    println!(
        "gPC order {} ({} equations): {:.2} s; collocation on {} nodes: {:.2} s; Monte Carlo 100 / 500 / 1000: {:.2} / {:.2} / {:.2} s",
        opts.order,
        r.equations,
        r.gpc.wall_time_s,
        r.scm.solves,
        r.scm.wall_time_s,
        r.mc[0].wall_time_s,
        r.mc[1].wall_time_s,
        r.mc[2].wall_time_s
    );
    let peak_var = r.scm.var_q1.iter().fold(0.0f64, |a, &b| a.max(b));
    let dm = r
        .gpc
        .mean_q1
        .iter()
        .zip(&r.scm.mean_q1)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let dv = r
        .gpc
        .var_q1
        .iter()
        .zip(&r.scm.var_q1)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "gPC against collocation: max |mean difference| = {:.2e} of the peak std, max |variance difference| = {:.2e} of the peak variance",
        dm / peak_var.sqrt(),
        dv / peak_var
    );
    if let Some(path) = &args.json {
        let series = |m: &crate::studies::transient::MomentSeries| json!({"mean_q1": m.mean_q1, "var_q1": m.var_q1, "wall_time_s": m.wall_time_s, "solves": m.solves});
        let out = json!({
            "equations": r.equations,
            "t": r.t,
            "gpc": series(&r.gpc),
            "scm": series(&r.scm),
            "mc_100": series(&r.mc[0]),
            "mc_500": series(&r.mc[1]),
            "mc_1000": series(&r.mc[2]),
            "options": r.options,
            "uncertain": r.params,
            "params": base,
        });
        write_output(path, serde_json::to_string(&out)?.as_bytes())?;
    }
    if let Some(path) = &args.out {
        write_output(path, fig3_svg(&r)?.as_bytes())?;
    }
    Ok(())
}
