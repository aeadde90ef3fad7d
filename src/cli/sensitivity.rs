//! `bifur sensitivity`: Sobol indices of v_L and v_NL under many uncertain parameters.

use super::ParamArgs;
use super::input::{FigureArgs, InputError};
use super::output::write_figure;
use crate::plot::sensitivity::sensitivity_svg;
use crate::studies::inputs::{RandomInputs, SENSITIVITY_NAMES};
use crate::studies::sensitivity::{SensitivityOptions, SensitivityResult, sensitivity};
use anyhow::Result;
use std::fmt::Write as _;
use std::path::PathBuf;
use uq::adaptive::AdaptiveOptions;

/// Arguments of `bifur sensitivity`.
#[derive(Debug, clap::Args)]
#[command(
    long_about = "First-order and total Sobol indices of v_L and v_NL under m, I, k4, k6, D2, muN, \
    Gpiab, lambda and a uncertain (lognormal with --relative-std 5 % of each default value; or the \
    independent inputs of --inputs FILE.toml), from the chaos of the dimension-adaptive nested \
    (Genz-Keister) sparse grid, checked against pick-freeze estimators on direct Monte Carlo runs \
    of the model (Saltelli's first-order, Jansen's total, bootstrap standard errors). Also \
    computes the isotropic sparse grids of levels 1 to --isotropic-level and reports how many \
    nodes each grid needs for a variance accurate to --accuracy. Prints a table; --json and --out \
    write the numbers and the bar chart."
)]
pub struct Args {
    /// TOML file of independent distributions (see `bifur uq --help`) instead of the nine
    /// lognormal defaults.
    #[arg(long, value_name = "FILE.toml")]
    inputs: Option<PathBuf>,
    /// Standard deviation of each default input as a fraction of its value.
    #[arg(
        long = "relative-std",
        default_value_t = 0.05,
        allow_negative_numbers = true
    )]
    relative_std: f64,
    /// Tolerance of the adaptive grid (its error estimate, a conservative bound).
    #[arg(long, default_value_t = SensitivityOptions::default().adaptive.tolerance, allow_negative_numbers = true)]
    tolerance: f64,
    /// Node budget of the adaptive grid.
    #[arg(long = "max-nodes", default_value_t = SensitivityOptions::default().adaptive.max_nodes)]
    max_nodes: usize,
    /// Highest isotropic sparse-grid level computed for comparison (0-4; 0: none).
    #[arg(long = "isotropic-level", default_value_t = SensitivityOptions::default().isotropic_max_level)]
    isotropic_level: usize,
    /// Base samples N of the pick-freeze check (N (d + 2) model runs; 0: no check).
    #[arg(long = "check-samples", default_value_t = SensitivityOptions::default().check_samples)]
    check_samples: usize,
    /// Relative accuracy of the variances whose node counts are compared.
    #[arg(long, default_value_t = SensitivityOptions::default().accuracy, allow_negative_numbers = true)]
    accuracy: f64,
    /// Seed of the check's samples.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    figure: FigureArgs,
    #[command(flatten)]
    params: ParamArgs,
}

fn positive(flag: &str, v: f64) -> Result<(), InputError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(InputError(format!(
            "{flag} {v} is invalid: it must be finite and positive"
        )))
    }
}

/// The printed summary.
pub fn summary(r: &SensitivityResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<8} {:>10} {:>10} {:>10} {:>10}   pick-freeze check (first, total) for v_NL",
        "param", "v_L S1", "v_L ST", "v_NL S1", "v_NL ST"
    );
    let mut names: Vec<&String> = r.v_nonlinear.total.keys().collect();
    names.sort_by(|a, b| r.v_nonlinear.total[*b].total_cmp(&r.v_nonlinear.total[*a]));
    for n in names {
        let check = r.sampled.as_ref().map_or(String::new(), |c| {
            let (f, t) = (c[1].first[n], c[1].total[n]);
            format!(
                "{:.4} ± {:.4}, {:.4} ± {:.4}",
                f.value, f.std_error, t.value, t.std_error
            )
        });
        let _ = writeln!(
            s,
            "{n:<8} {:>10.5} {:>10.5} {:>10.5} {:>10.5}   {check}",
            r.v_linear.first[n],
            r.v_linear.total[n],
            r.v_nonlinear.first[n],
            r.v_nonlinear.total[n]
        );
    }
    let _ = writeln!(
        s,
        "{:<8} {:>10.5} {:>10.5} {:>10.5} {:>10.5}",
        "sum",
        r.v_linear.first_sum,
        r.v_linear.total_sum,
        r.v_nonlinear.first_sum,
        r.v_nonlinear.total_sum
    );
    let _ = writeln!(
        s,
        "v_L: mean {:.6} m/s, std {:.6} m/s; v_NL: mean {:.6} m/s, std {:.6} m/s",
        r.v_linear.mean,
        r.v_linear.variance.sqrt(),
        r.v_nonlinear.mean,
        r.v_nonlinear.variance.sqrt()
    );
    let c = &r.node_counts;
    let show = |n: Option<usize>| n.map_or("not reached".to_string(), |n| n.to_string());
    let _ = writeln!(
        s,
        "nodes for variances within {:e} of the reference: adaptive {} (it stopped at {} nodes, estimate {:.1e}{}), isotropic {}{}",
        c.accuracy,
        show(c.adaptive_nodes),
        c.adaptive_nodes_at_tolerance,
        r.adaptive_error_estimate,
        if r.adaptive_converged {
            ""
        } else {
            ", NOT converged: budget spent"
        },
        if r.isotropic.is_empty() {
            "not computed".to_string()
        } else {
            show(c.isotropic_nodes)
        },
        c.isotropic_level
            .map_or(String::new(), |l| format!(" (level {l})"))
    );
    if let Some(check) = &r.sampled {
        let _ = writeln!(
            s,
            "pick-freeze check: chaos indices within {:.1} (v_L) and {:.1} (v_NL) standard errors",
            check[0].max_deviation_in_std_errors, check[1].max_deviation_in_std_errors
        );
    }
    let _ = writeln!(
        s,
        "{} model evaluations, {:.1} s",
        r.evaluations, r.wall_time_s
    );
    s
}

/// Runs `bifur sensitivity`.
pub fn run(args: Args) -> Result<()> {
    let base = args.params.resolve()?;
    positive("--relative-std", args.relative_std)?;
    positive("--tolerance", args.tolerance)?;
    positive("--accuracy", args.accuracy)?;
    if args.isotropic_level > 4 {
        return Err(InputError(format!(
            "--isotropic-level {} is invalid: it must be between 0 and 4",
            args.isotropic_level
        ))
        .into());
    }
    if args.max_nodes < 1 {
        return Err(InputError("--max-nodes 0 is invalid: it must be at least 1".into()).into());
    }
    if args.check_samples == 1 || args.check_samples > 1_000_000 {
        return Err(InputError(format!(
            "--check-samples {} is invalid: it must be 0 (no check) or between 2 and 1e6",
            args.check_samples
        ))
        .into());
    }
    args.figure.check()?;
    let inputs = match &args.inputs {
        Some(path) => super::uq::resolve_inputs(
            "",
            crate::studies::inputs::Preset::IndependentSides,
            Some(path),
            None,
            &base,
        )?,
        None => RandomInputs::relative(&SENSITIVITY_NAMES, &base, args.relative_std)
            .map_err(|e| InputError(e.to_string()))?,
    };
    if !inputs.correlations.is_empty() {
        return Err(InputError(format!(
            "--inputs '{}': Sobol indices need independent inputs; remove the [correlation] table",
            args.inputs
                .as_ref()
                .map_or(String::new(), |p| p.display().to_string())
        ))
        .into());
    }
    let opts = SensitivityOptions {
        adaptive: AdaptiveOptions {
            tolerance: args.tolerance,
            max_nodes: args.max_nodes,
        },
        isotropic_max_level: args.isotropic_level,
        check_samples: args.check_samples,
        accuracy: args.accuracy,
        seed: args.seed,
        ..SensitivityOptions::default()
    };
    let r = sensitivity(&inputs, &base, &opts)?;
    print!("{}", summary(&r));
    write_figure(&args.figure, &r, sensitivity_svg)?;
    Ok(())
}
