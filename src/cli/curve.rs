//! `bifur curve`: v_L and v_NL as curves in a second parameter, with the stability chart.

use super::ParamArgs;
use super::input::{FigureArgs, InputError, WindowArgs};
use super::output::write_figure;
use crate::curve::{CriticalCurve, CurveOptions, critical_curve};
use crate::model::BogieParams;
use crate::plot::curve::curve_svg;
use anyhow::Result;

/// Arguments of `bifur curve`.
#[derive(Debug, clap::Args)]
#[command(
    long_about = "The critical speeds as curves in one model parameter q: v_L(q), the \
    Hopf point of the trivial solution located at every q, and v_NL(q), the fold of cycles \
    continued in (v, q) by Newton on the minimally augmented fold system from the branch \
    traced at the grid value nearest the nominal q (every point certified: two multipliers at \
    +1, the same turn, the same lowest fold; otherwise traced again from the Hopf point). \
    Codimension-two points met on the way (the Hopf point turning from sub- to supercritical, \
    where the fold curve meets the Hopf curve) are reported with their kind and value. The \
    chart shows both curves and the bistable band between them."
)]
pub struct Args {
    /// The parameter q (a docs/model.md name, e.g. k6; see `bifur params`).
    #[arg(long)]
    param: String,
    /// Lower end of the range of q.
    #[arg(long, allow_hyphen_values = true)]
    from: f64,
    /// Upper end of the range of q.
    #[arg(long, allow_hyphen_values = true)]
    to: f64,
    /// Grid points over [from, to] (2-2001).
    #[arg(long, default_value_t = 41)]
    points: usize,
    /// Values of q where both speeds are reported exactly (comma-separated, inside
    /// [from, to]).
    #[arg(long, value_name = "q1,q2,...", allow_hyphen_values = true)]
    at: Option<String>,
    #[command(flatten)]
    figure: FigureArgs,
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    window: WindowArgs,
}

/// Runs `bifur curve`.
pub fn run(args: Args) -> Result<()> {
    let base = args.params.resolve()?;
    let at = check_args(&args, &base)?;
    args.figure.check()?;
    let opts = CurveOptions {
        points: args.points,
        critical: args.window.options()?,
        ..CurveOptions::default()
    };
    let start = std::time::Instant::now();
    let mut last = start;
    let curve = critical_curve(
        &base,
        &args.param,
        args.from,
        args.to,
        &at,
        &opts,
        &mut |done, n| {
            if last.elapsed().as_secs_f64() >= 1.0 || done == n {
                eprintln!(
                    "curve {}: {done}/{n} points, {:.1} s",
                    args.param,
                    start.elapsed().as_secs_f64()
                );
                last = std::time::Instant::now();
            }
        },
    )?;
    print_curve(&curve, &args.param);
    write_figure(&args.figure, &curve, curve_svg)?;
    eprintln!(
        "{} points in {:.1} s",
        curve.hopf.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The parameter, its range and the grid checked against `base`; returns the `--at`
/// values.
fn check_args(args: &Args, base: &BogieParams) -> Result<Vec<f64>, InputError> {
    if base.get(&args.param).is_none() || BogieParams::is_derived(&args.param) {
        return Err(InputError(format!(
            "--param {}: not a model parameter that can be set (see `bifur params`)",
            args.param
        )));
    }
    if !(args.from.is_finite() && args.to.is_finite() && args.from < args.to) {
        return Err(InputError(format!(
            "--from {} --to {}: needs finite FROM < TO",
            args.from, args.to
        )));
    }
    if !(2..=2001).contains(&args.points) {
        return Err(InputError(format!(
            "--points {} must be between 2 and 2001",
            args.points
        )));
    }
    let at: Vec<f64> = match &args.at {
        None => Vec::new(),
        Some(s) => s
            .split(',')
            .map(|t| {
                let v: f64 = t
                    .trim()
                    .parse()
                    .map_err(|_| InputError(format!("--at '{t}' is not a number")))?;
                if !(v >= args.from && v <= args.to) {
                    return Err(InputError(format!(
                        "--at {v} lies outside [--from {}, --to {}]",
                        args.from, args.to
                    )));
                }
                Ok(v)
            })
            .collect::<Result<_, InputError>>()?,
    };
    for q in [args.from, args.to] {
        let mut p = base.clone();
        p.set(&args.param, q)
            .and_then(|_| p.validate())
            .map_err(|e| InputError(format!("--param {} = {q}: {e}", args.param)))?;
    }
    Ok(at)
}

/// The curves as a table on stdout, the gaps on stderr.
fn print_curve(curve: &CriticalCurve, param: &str) {
    println!("{param} [{}]   v_L [m/s]   v_NL [m/s]", curve.unit);
    for h in &curve.hopf {
        let f = curve.fold.iter().find(|f| f.value == h.value);
        println!(
            "{:<14.6e} {:.6}   {}",
            h.value,
            h.v_linear,
            f.map_or("-".to_string(), |f| format!(
                "{:.6} ({})",
                f.v_nonlinear, f.path
            ))
        );
    }
    for a in &curve.at {
        println!(
            "at {param} = {}: v_L = {}, v_NL = {}",
            a.value,
            a.v_linear.map_or("none".into(), |v| format!("{v:.10} m/s")),
            a.v_nonlinear
                .map_or("none".into(), |v| format!("{v:.10} m/s"))
        );
    }
    for c in &curve.codim2 {
        println!(
            "{} at {param} = {:.6e} (+- {:.1e})",
            c.kind, c.value, c.uncertainty
        );
    }
    for g in &curve.gaps {
        eprintln!("no v_NL fold at {param} = {}: {}", g.value, g.reason);
    }
}
