//! `bifur reliability`: hunting risk at given speeds by FORM, SORM and importance sampling.

use super::ParamArgs;
use super::input::{FigureArgs, InputError, RandomInputArgs};
use super::output::write_figure;
use crate::plot::reliability::reliability_svg;
use crate::studies::reliability::{Quantity, ReliabilityOptions, ReliabilityResult, reliability};
use crate::studies::risk::{RiskOptions, risk};
use crate::studies::study::{Method, StudyOptions};
use anyhow::Result;

/// `--quantity`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum QuantityArg {
    /// v_NL <= V: a hunting orbit exists at the speed.
    VNonlinear,
    /// v_L <= V: straight running is unstable at the speed.
    VLinear,
}

/// Arguments of `bifur reliability`.
#[derive(Debug, clap::Args)]
#[command(
    long_about = "Hunting risk at given speeds by structural-reliability methods: the limit state \
    g(u) = v_NL(theta(u)) - V (or v_L) in the standard normal space of the random inputs, with \
    its gradient from the critical speeds' sensitivities. At each speed FORM finds the design \
    point (the most likely failing parameter set) and beta, SORM corrects Phi(-beta) by the \
    curvatures there, and importance sampling centred at the design point estimates P to --cov \
    with a 95 % interval. The inputs are the paper's stochastic model (k6, k4, D2) unless \
    --uncertain or --inputs say otherwise."
)]
pub struct Args {
    /// Speeds, comma-separated [m/s].
    #[arg(long, value_name = "V1,V2,...", conflicts_with = "speeds")]
    speed: Option<String>,
    /// Speeds as FROM:TO:STEP [m/s].
    #[arg(long, value_name = "FROM:TO:STEP")]
    speeds: Option<String>,
    /// The critical speed of the limit state.
    #[arg(long, value_enum, default_value = "v-nonlinear")]
    quantity: QuantityArg,
    /// Importance sampling's target coefficient of variation.
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    cov: f64,
    /// Importance sampling's largest number of samples per speed.
    #[arg(long = "max-samples", default_value_t = 4000)]
    max_samples: usize,
    #[command(flatten)]
    random: RandomInputArgs,
    /// The risk whose speed to report (0 < R < 1), e.g. 1e-6: interpolated between the
    /// two speeds whose probabilities bracket it.
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    risk: Option<f64>,
    /// Also run `bifur risk`'s chaos surrogate (SCM of order 4, or the sparse grid of level
    /// 3 beyond four inputs; 1e6 samples) over the speeds with --mc-samples direct Monte
    /// Carlo checks, and draw both beside the reliability methods.
    #[arg(long)]
    compare: bool,
    /// Direct Monte Carlo runs of the comparison's checks (with --compare).
    #[arg(long = "mc-samples", default_value_t = 1000)]
    mc_samples: usize,
    /// Seed of the importance samples.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    figure: FigureArgs,
    #[command(flatten)]
    params: ParamArgs,
}

/// The speeds of --speed or --speeds.
fn speed_list(args: &Args) -> Result<Vec<f64>, InputError> {
    match (&args.speed, &args.speeds) {
        (Some(list), None) => super::input::positive_speeds("--speed", list),
        (None, Some(spec)) => super::risk::speeds(spec),
        _ => Err(InputError(
            "give the speeds with --speed V1,V2,... or --speeds FROM:TO:STEP".into(),
        )),
    }
}

/// The printed table.
fn summary(r: &ReliabilityResult) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:>8} {:>8} {:>11} {:>11} {:>11} {:>25} {:>7}  design point",
        "v [m/s]", "beta", "P_FORM", "P_SORM", "P_IS", "95 % interval (cov)", "samples"
    );
    for x in &r.speeds {
        let design: Vec<String> = x
            .design_point
            .iter()
            .map(|(n, v)| format!("{n}={v:.5e} ({:.0} %)", 100.0 * x.importance[n]))
            .collect();
        let _ = writeln!(
            s,
            "{:>8.2} {:>8.4} {:>11.4e} {:>11} {:>11.4e} [{:.3e}, {:.3e}] ({:.3}) {:>7}  {}",
            x.speed,
            x.beta,
            x.p_form,
            x.p_sorm.map_or("-".to_string(), |p| format!("{p:.4e}")),
            x.p_is.value,
            x.p_is.lower,
            x.p_is.upper,
            x.p_is.cov,
            x.p_is.samples,
            design.join(" ")
        );
    }
    if let Some(k) = &r.risk {
        let show = |v: Option<f64>| v.map_or("not bracketed".to_string(), |v| format!("{v:.3}"));
        let _ = writeln!(
            s,
            "risk {:e}: reached at v = {} m/s (95 %: {} to {}; FORM {})",
            k.risk,
            show(k.speed),
            show(k.lower),
            show(k.upper),
            show(k.speed_form)
        );
    }
    let _ = writeln!(s, "{:.1} s", r.wall_time_s);
    s
}

/// Runs `bifur reliability`.
pub fn run(args: Args) -> Result<()> {
    let base = args.params.resolve()?;
    let speeds = speed_list(&args)?;
    if !(args.cov > 0.0 && args.cov < 1.0) {
        return Err(InputError(format!(
            "--cov {} is invalid: it must lie strictly between 0 and 1",
            args.cov
        ))
        .into());
    }
    if !(100..=1_000_000).contains(&args.max_samples) {
        return Err(InputError(format!(
            "--max-samples {} is invalid: it must be between 100 and 1e6",
            args.max_samples
        ))
        .into());
    }
    super::input::risk_level(args.risk)?;
    args.figure.check()?;
    let inputs = args.random.resolve(&base)?;
    let mut opts = ReliabilityOptions {
        speeds,
        quantity: match args.quantity {
            QuantityArg::VNonlinear => Quantity::VNonlinear,
            QuantityArg::VLinear => Quantity::VLinear,
        },
        risk: args.risk,
        ..ReliabilityOptions::default()
    };
    opts.importance.target_cov = args.cov;
    opts.importance.max_samples = args.max_samples;
    opts.importance.seed = args.seed;
    let mut r = reliability(&inputs, &base, &opts)?;
    if args.compare {
        let (v0, v1) = (opts.speeds[0], opts.speeds[opts.speeds.len() - 1]);
        let n = 200;
        let risk_opts = RiskOptions {
            speeds: (0..=n)
                .map(|k| v0 + (v1 - v0) * k as f64 / n as f64)
                .collect(),
            // SCM of order 4 up to four inputs (625 nodes); beyond, the nested sparse
            // grid of level 3 (9 inputs: 1,177 nodes), as `bifur risk` offers.
            method: if inputs.dim() <= 4 {
                Method::Scm
            } else {
                Method::Sparse
            },
            order: if inputs.dim() <= 4 { 4 } else { 3 },
            surrogate_samples: 1_000_000,
            mc_samples: args.mc_samples,
            // The checks where the runs resolve P (at least 10 failures expected).
            check_speeds: r
                .speeds
                .iter()
                .filter(|s| s.p_form * args.mc_samples as f64 >= 10.0)
                .map(|s| s.speed)
                .collect(),
            risk: None,
            seed: args.seed,
            study: StudyOptions::default(),
        };
        r.surrogate = Some(risk(&inputs, &base, &risk_opts)?);
    }
    print!("{}", summary(&r));
    write_figure(&args.figure, &r, reliability_svg)?;
    Ok(())
}
