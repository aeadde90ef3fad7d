//! `bifur risk`: hunting risk against speed.

use super::ParamArgs;
use super::choices::MethodArg;
use super::input::{FigureArgs, InputError, RandomInputArgs};
use super::output::write_figure;
use crate::plot::risk::risk_svg;
use crate::studies::risk::{RiskOptions, RiskResult, risk};
use crate::studies::study::{Method, StudyOptions};
use anyhow::Result;
use std::fmt::Write as _;

/// Arguments of `bifur risk`.
#[derive(Debug, clap::Args)]
#[command(
    long_about = "Hunting risk against speed: P(v_NL <= v), the probability that a hunting orbit \
    exists at v (a large disturbance can start hunting), and P(v_L <= v), the probability that \
    straight running itself is unstable, from a chaos surrogate of the critical speeds (SCM of \
    --order, default 4, or the nested sparse grid) sampled --samples times (default 1e6), with a \
    95 % band (the sampling's Wilson interval widened by the change from the surrogate one order \
    lower), checked against --mc-samples direct Monte Carlo runs of the model at a few speeds. \
    --risk R also reports the speed at which P(v_NL <= v) = R (and the same for v_L): what a speed \
    limit is set from. The inputs are the paper's stochastic model (k6, k4, D2) unless --uncertain \
    or --inputs say otherwise."
)]
pub struct Args {
    /// Speeds as FROM:TO:STEP [m/s].
    #[arg(long, default_value = "50:75:0.25", value_name = "FROM:TO:STEP")]
    speeds: String,
    /// The risk whose speed to report (0 < R < 1), e.g. 1e-3.
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    risk: Option<f64>,
    /// The surrogate: scm, sparse, or multi-element (for wide inputs: `bifur uq --method
    /// multi-element`'s elements, P(v_NL <= v) with its error estimate, no Monte Carlo
    /// check or figure).
    #[arg(long, value_enum, default_value = "scm")]
    method: MethodArg,
    /// Order (scm, 2-8) or level (sparse, 2-4) of the surrogate.
    #[arg(long, default_value_t = 4)]
    order: usize,
    /// Samples of the surrogate (1e3 to 1e7).
    #[arg(long, default_value_t = 1_000_000)]
    samples: usize,
    /// Direct Monte Carlo runs of the model for the check (0: no check).
    #[arg(long = "mc-samples", default_value_t = 1000)]
    mc_samples: usize,
    /// Speeds of the check, comma-separated [m/s] (default: where the surrogate's
    /// P(v_NL <= v) is nearest 5, 25, 50, 75 and 95 %).
    #[arg(long = "check-speeds", value_name = "V1,V2,...")]
    check_speeds: Option<String>,
    #[command(flatten)]
    random: RandomInputArgs,
    /// Seed of the samples.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Trace every point's branch from its Hopf point (no warm starts).
    #[arg(long)]
    cold: bool,
    #[command(flatten)]
    figure: FigureArgs,
    #[command(flatten)]
    params: ParamArgs,
}

/// Parses FROM:TO:STEP into the speeds (at most 10,000).
pub(super) fn speeds(spec: &str) -> Result<Vec<f64>, InputError> {
    let bad = |why: &str| InputError(format!("--speeds '{spec}' is invalid: {why}"));
    let parts: Vec<f64> = spec
        .split(':')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad("expected FROM:TO:STEP, three numbers"))?;
    let [from, to, step] = parts[..] else {
        return Err(bad("expected FROM:TO:STEP, three numbers"));
    };
    if !(from.is_finite() && to.is_finite() && from > 0.0 && to > from) {
        return Err(bad("FROM and TO must be positive with FROM < TO"));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(bad("STEP must be positive"));
    }
    let n = ((to - from) / step + 1e-9).floor() as usize + 1;
    if n > 10_000 {
        return Err(bad("more than 10,000 speeds"));
    }
    Ok((0..n).map(|k| from + k as f64 * step).collect())
}

/// The printed summary.
pub fn summary(r: &RiskResult) -> String {
    let mut s = String::new();
    let [m, sd] = r.surrogate.v_nonlinear_mean_std;
    let [ml, sdl] = r.surrogate.v_linear_mean_std;
    let _ = writeln!(
        s,
        "surrogate: v_NL {m:.4} ± {sd:.4} m/s, v_L {ml:.4} ± {sdl:.4} m/s (mean ± std; {} evaluations)",
        r.surrogate.evaluations
    );
    if let Some(k) = &r.risk {
        let _ = writeln!(
            s,
            "risk {:e}: P(v_NL <= v) reached at v = {:.3} m/s (95 %: {:.3} to {:.3}); P(v_L <= v) at v = {:.3} m/s ({:.3} to {:.3})",
            k.risk,
            k.v_nonlinear,
            k.v_nonlinear_band.lower,
            k.v_nonlinear_band.upper,
            k.v_linear,
            k.v_linear_band.lower,
            k.v_linear_band.upper
        );
    }
    if !r.monte_carlo.is_empty() {
        let _ = writeln!(
            s,
            "{:>8}  {:>10} {:>21}  {:>10} {:>21}",
            "v [m/s]", "P(v_NL<=v)", "direct MC (95 %)", "P(v_L<=v)", "direct MC (95 %)"
        );
        for c in &r.monte_carlo {
            let _ = writeln!(
                s,
                "{:>8.2}  {:>10.4} {:>7.4} [{:.4}, {:.4}]  {:>10.4} {:>7.4} [{:.4}, {:.4}]{}",
                c.speed,
                c.surrogate_p_nonlinear,
                c.p_nonlinear,
                c.p_nonlinear_band.lower,
                c.p_nonlinear_band.upper,
                c.surrogate_p_linear,
                c.p_linear,
                c.p_linear_band.lower,
                c.p_linear_band.upper,
                if c.agrees { "" } else { "  DISAGREES" }
            );
        }
        let _ = writeln!(
            s,
            "{}",
            if r.all_checks_agree {
                "every check: the surrogate lies inside the direct Monte Carlo interval"
            } else {
                "WARNING: the surrogate lies outside the direct Monte Carlo interval at some speed (each 95 % interval misses by chance 1 time in 20, and the checks share their samples: rerun with more --mc-samples or another --seed; a miss that persists is the surrogate's, try a higher --order)"
            }
        );
    }
    let _ = writeln!(s, "{:.1} s", r.wall_time_s);
    s
}

/// Runs `bifur risk`.
pub fn run(args: Args) -> Result<()> {
    let base = args.params.resolve()?;
    let speeds = speeds(&args.speeds)?;
    if args.method == MethodArg::MultiElement {
        return multi_element_risk(&args, &base, speeds);
    }
    let method: Method = args.method.engine()?;
    match method {
        Method::Scm if !(2..=8).contains(&args.order) => {
            return Err(InputError(format!(
                "--order {} is invalid for the scm surrogate: it must be between 2 and 8",
                args.order
            ))
            .into());
        }
        Method::Sparse if !(2..=4).contains(&args.order) => {
            return Err(InputError(format!(
                "--order {} is invalid for the sparse surrogate: its level must be between 2 and 4",
                args.order
            ))
            .into());
        }
        Method::Mc | Method::Qmc | Method::Adaptive => {
            return Err(InputError(format!(
                "--method {} is invalid: the risk curves come from a chaos surrogate of a given order (scm or sparse), whose order below estimates its error",
                method.title()
            ))
            .into());
        }
        _ => {}
    }
    if !(1000..=10_000_000).contains(&args.samples) {
        return Err(InputError(format!(
            "--samples {} is invalid: it must be between 1e3 and 1e7",
            args.samples
        ))
        .into());
    }
    if args.mc_samples == 1 || args.mc_samples > 1_000_000 {
        return Err(InputError(format!(
            "--mc-samples {} is invalid: it must be 0 (no check) or between 2 and 1e6",
            args.mc_samples
        ))
        .into());
    }
    super::input::risk_level(args.risk)?;
    let check_speeds = match &args.check_speeds {
        None => Vec::new(),
        Some(list) => super::input::positive_speeds("--check-speeds", list)?,
    };
    args.figure.check()?;
    let inputs = args.random.resolve(&base)?;
    super::uq::note_bounded(&inputs, method);
    let opts = RiskOptions {
        speeds,
        method,
        order: args.order,
        surrogate_samples: args.samples,
        mc_samples: args.mc_samples,
        check_speeds,
        risk: args.risk,
        seed: args.seed,
        study: StudyOptions {
            warm_start: !args.cold,
            ..StudyOptions::default()
        },
    };
    let r = risk(&inputs, &base, &opts)?;
    print!("{}", summary(&r));
    write_figure(&args.figure, &r, risk_svg)?;
    Ok(())
}

/// `bifur risk --method multi-element`: P(v_NL <= v) at the speeds from the elements of
/// a multi-element study (`--json` writes the study with its `risk`).
fn multi_element_risk(
    args: &Args,
    base: &crate::model::BogieParams,
    speeds: Vec<f64>,
) -> Result<()> {
    use crate::studies::multi_element::{
        MultiElementOptions, check_multi_element, run_multi_element,
    };
    if args.figure.out.is_some() {
        return Err(InputError(
            "--out: the multi-element risk has no figure here (bifur uq --method multi-element --out draws the study)".into(),
        )
        .into());
    }
    args.figure.check()?;
    let inputs = args.random.resolve(base)?;
    let opts = MultiElementOptions {
        risk_speeds: speeds,
        ..MultiElementOptions::default()
    };
    check_multi_element(&inputs, &opts).map_err(InputError)?;
    let r = run_multi_element(&inputs, base, &opts)?;
    let mut out = format!(
        "P(v_NL <= v) by multi-element collocation over {} ({} analyses, {:.1} s)\n{:>10} {:>14} {:>10}\n",
        inputs.names().join(", "),
        r.evaluations,
        r.wall_time_s,
        "v [m/s]",
        "P(v_NL <= v)",
        "+-"
    );
    for p in &r.risk {
        let _ = writeln!(
            out,
            "{:>10.3} {:>14.6e} {:>10.1e}",
            p.speed, p.probability, p.error
        );
    }
    print!("{out}");
    if let Some(path) = &args.figure.json {
        super::output::write_output(path, serde_json::to_string_pretty(&r)?.as_bytes())?;
    }
    Ok(())
}
