//! The paper's Table 1: mean and variance of v_NL (and here also v_L) by MC, QMC and SCM
//! for all seven subsets of {k6, k4, D2}.

use super::error::Result;
use super::inputs::{Preset, RandomInputs};
use super::study::{Method, StudyOptions, StudyResult, run_study};
use crate::model::BogieParams;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// The seven non-empty subsets in the paper's order.
pub const SUBSETS: [&[&str]; 7] = [
    &["k6"],
    &["k4"],
    &["D2"],
    &["k6", "k4"],
    &["k6", "D2"],
    &["k4", "D2"],
    &["k6", "k4", "D2"],
];

/// SCM converged for a table row: the order and the change from the previous order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScmConvergence {
    /// The order reported.
    pub order: usize,
    /// |Var_N - Var_{N-1}| / Var_N of v_NL at the reported order.
    pub relative_variance_change: f64,
    /// |mean_N - mean_{N-1}| of v_NL [m/s].
    pub mean_change: f64,
    /// Whether the change fell below the target before the largest order tried.
    pub converged: bool,
    /// Model evaluations over all orders tried.
    pub evaluations_all_orders: usize,
}

/// One row of Table 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1Row {
    /// The uncertain parameters.
    pub params: Vec<String>,
    /// Monte Carlo.
    pub mc: StudyResult,
    /// Quasi-Monte Carlo.
    pub qmc: StudyResult,
    /// Stochastic collocation at the converged order.
    pub scm: StudyResult,
    /// How SCM converged.
    pub scm_convergence: ScmConvergence,
}

/// Settings of the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1Options {
    /// MC samples for 1-D and 2-D rows (the paper: 500).
    pub mc_samples: usize,
    /// MC samples for the 3-D row (the paper: 1000).
    pub mc_samples_3d: usize,
    /// QMC samples per replicate (the paper: 250 unscrambled; here 256 by default).
    pub qmc_samples: usize,
    /// Owen-scrambled QMC replicates (0: the plain sequence, the paper's way).
    pub qmc_scrambles: usize,
    /// Start each point's v_NL from its neighbour's folds (`StudyOptions::warm_start`).
    pub warm_start: bool,
    /// Target relative change of the variance of v_NL between SCM orders.
    pub scm_tolerance: f64,
    /// Largest SCM order per dimension count (index d - 1).
    pub scm_max_order: [usize; 3],
    /// Seed of the MC samples.
    pub seed: u64,
    /// Exclude failed points instead of stopping.
    pub allow_failures: bool,
}

impl Default for Table1Options {
    fn default() -> Self {
        Self {
            mc_samples: 500,
            mc_samples_3d: 1000,
            qmc_samples: 256,
            qmc_scrambles: StudyOptions::QMC_SCRAMBLES,
            scm_tolerance: 1e-4,
            scm_max_order: [6, 5, 4],
            seed: 1,
            allow_failures: false,
            warm_start: true,
        }
    }
}

/// SCM with increasing order until the variance of v_NL changes by less than `tol`
/// (relative) from one order to the next.
pub fn converged_scm(
    inputs: &RandomInputs,
    base: &BogieParams,
    tol: f64,
    max_order: usize,
    allow_failures: bool,
    warm_start: bool,
) -> Result<(StudyResult, ScmConvergence)> {
    let run = |order| {
        run_study(
            inputs,
            base,
            &StudyOptions {
                method: Method::Scm,
                order,
                allow_failures,
                warm_start,
                ..StudyOptions::default()
            },
        )
    };
    let mut prev = run(1)?;
    let mut evaluations = prev.evaluations;
    for order in 2..=max_order {
        let cur = run(order)?;
        evaluations += cur.evaluations;
        let dv =
            (cur.v_nonlinear.variance - prev.v_nonlinear.variance).abs() / cur.v_nonlinear.variance;
        let dm = (cur.v_nonlinear.mean - prev.v_nonlinear.mean).abs();
        if dv < tol || order == max_order {
            let conv = ScmConvergence {
                order,
                relative_variance_change: dv,
                mean_change: dm,
                converged: dv < tol,
                evaluations_all_orders: evaluations,
            };
            return Ok((cur, conv));
        }
        prev = cur;
    }
    unreachable!("max_order >= 2 returns inside the loop")
}

/// Computes the table.
pub fn table1(
    base: &BogieParams,
    opts: &Table1Options,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<Table1Row>> {
    let mut rows = Vec::new();
    for names in SUBSETS {
        progress(&names.join(", "));
        let inputs = RandomInputs::preset(names, Preset::IndependentSides)?;
        let d = names.len();
        let mc_n = if d == 3 {
            opts.mc_samples_3d
        } else {
            opts.mc_samples
        };
        let common = StudyOptions {
            allow_failures: opts.allow_failures,
            seed: opts.seed,
            warm_start: opts.warm_start,
            ..StudyOptions::default()
        };
        let mc = run_study(
            &inputs,
            base,
            &StudyOptions {
                method: Method::Mc,
                samples: mc_n,
                ..common.clone()
            },
        )?;
        let qmc = run_study(
            &inputs,
            base,
            &StudyOptions {
                method: Method::Qmc,
                samples: opts.qmc_samples,
                scrambles: opts.qmc_scrambles,
                ..common
            },
        )?;
        let max_order = opts.scm_max_order[d - 1].max(2);
        let (scm, conv) = converged_scm(
            &inputs,
            base,
            opts.scm_tolerance,
            max_order,
            opts.allow_failures,
            opts.warm_start,
        )?;
        rows.push(Table1Row {
            params: names.iter().map(|s| s.to_string()).collect(),
            mc,
            qmc,
            scm,
            scm_convergence: conv,
        });
    }
    Ok(rows)
}

/// The table as Markdown, for v_NL (`nonlinear`) or v_L.
pub fn markdown(rows: &[Table1Row], nonlinear: bool) -> String {
    let pick = |r: &StudyResult| {
        if nonlinear {
            r.v_nonlinear.clone()
        } else {
            r.v_linear.clone()
        }
    };
    let mut s = String::new();
    let what = if nonlinear { "v_NL" } else { "v_L" };
    let _ = writeln!(
        s,
        "| uncertain | MC mean | MC var | QMC mean | QMC var | SCM mean | SCM var | SCM order | evaluations MC / QMC / SCM | time MC / QMC / SCM [s] |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    // the standard error of a scrambled-QMC variance, when there is one
    let with_se = |q: &crate::studies::study::Moments| match q.std_error_variance {
        Some(se) => format!("{:.7} ± {:.1e}", q.variance, se),
        None => format!("{:.7}", q.variance),
    };
    for r in rows {
        let (m, q, c) = (pick(&r.mc), pick(&r.qmc), pick(&r.scm));
        let _ = writeln!(
            s,
            "| {} | {:.6} | {:.7} | {:.6} | {} | {:.6} | {:.7} | {} ({:.1e}) | {} / {} / {} | {:.1} / {:.1} / {:.1} |",
            r.params.join(", "),
            m.mean,
            m.variance,
            q.mean,
            with_se(&q),
            c.mean,
            c.variance,
            r.scm_convergence.order,
            r.scm_convergence.relative_variance_change,
            r.mc.evaluations,
            r.qmc.evaluations,
            r.scm.evaluations,
            r.mc.wall_time_s,
            r.qmc.wall_time_s,
            r.scm.wall_time_s
        );
    }
    let qmc = rows.first().map_or(String::new(), |r| match r.qmc.nodes.len() {
        n if r.qmc.v_nonlinear.std_error_variance.is_some() => format!(
            " QMC: {} Owen-scrambled replicates of {} Sobol points, ± one standard error from their spread.",
            n / r.qmc.samples.unwrap_or(n).max(1),
            r.qmc.samples.unwrap_or(n)
        ),
        n => format!(" QMC: the first {n} points of the plain Sobol sequence (the paper's)."),
    });
    let _ = writeln!(s, "\nMean [m/s] and variance [(m/s)^2] of {what}.{qmc}");
    s
}
