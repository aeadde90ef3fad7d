//! The deterministic analysis at many input points, in parallel, with a progress bar and
//! explicit handling of points where it fails.

use super::checkpoint::Checkpoint;
use super::study::StudyPlan;
use crate::critical::{BranchOptions, CriticalOptions, critical_speeds as analyze_speeds};
use crate::model::BogieParams;
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The critical speeds at one input point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CriticalSpeeds {
    /// Linear critical speed [m/s].
    pub v_linear: f64,
    /// Nonlinear critical speed [m/s].
    pub v_nonlinear: f64,
}

/// A point's index with its critical speeds (None where the analysis failed).
pub type IndexedValue = (usize, Option<CriticalSpeeds>);

/// A point where the analysis failed even after a retry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeFailure {
    /// Index of the point.
    pub index: usize,
    /// The standard normal coordinates.
    pub z: Vec<f64>,
    /// The parameter values there.
    pub params: BTreeMap<String, f64>,
    /// Why it failed.
    pub reason: String,
}

/// The largest |mu_trivial - 1| accepted from the Hopf point to the orbit that defines
/// v_NL before a point counts as inaccurate.
pub const TRIVIAL_MULTIPLIER_TOL: f64 = 1e-6;

/// The largest |mu_trivial - 1| accepted on the rest of the branch (up to 1.5 v_L), where
/// the number does not come from and only stability verdicts matter: a verdict could
/// only flip for a multiplier within this distance of the unit circle, where the branch
/// is at a bifurcation anyway. Measured: up to 3e-6 in hard flange contact at 4 sigma.
pub const BRANCH_TRIVIAL_MULTIPLIER_TOL: f64 = 1e-4;

/// v_L and v_NL for one parameter set, by the one definition of `crate::critical`
/// (the whole branch, the lowest stable orbit). If the continuation fails, or its trivial
/// multiplier drifts more than [`TRIVIAL_MULTIPLIER_TOL`] from 1, it is retried once with
/// steps four times smaller and full error control before the failure is reported.
pub fn critical_speeds(params: &BogieParams, opts: &BranchOptions) -> Result<CriticalSpeeds> {
    let copts = CriticalOptions::default();
    let checked = |o: &BranchOptions| {
        let (lin, nl) = analyze_speeds(params, &copts, o)?;
        if nl.trivial_multiplier_distance_to_v_nl > TRIVIAL_MULTIPLIER_TOL {
            anyhow::bail!(
                "the trivial Floquet multiplier drifted {:.1e} from 1 between the Hopf point and v_NL (tolerance {TRIVIAL_MULTIPLIER_TOL:e})",
                nl.trivial_multiplier_distance_to_v_nl
            );
        }
        if nl.max_trivial_multiplier_distance > BRANCH_TRIVIAL_MULTIPLIER_TOL {
            anyhow::bail!(
                "the trivial Floquet multiplier drifted {:.1e} from 1 on the branch (tolerance {BRANCH_TRIVIAL_MULTIPLIER_TOL:e})",
                nl.max_trivial_multiplier_distance
            );
        }
        Ok((lin, nl))
    };
    let (lin, nl) = match checked(opts) {
        Ok(r) => r,
        Err(first) => {
            let mut fine = opts.clone();
            fine.continuation.ds /= 4.0;
            fine.continuation.ds_max /= 4.0;
            fine.continuation.ds_min /= 100.0;
            fine.continuation.max_steps *= 4;
            fine.shooting.integrator.error_components = 0;
            checked(&fine).map_err(|e| first.context(format!("and again with steps / 4: {e:#}")))?
        }
    };
    Ok(CriticalSpeeds {
        v_linear: lin.v_linear,
        v_nonlinear: nl.v_nonlinear,
    })
}

/// Evaluates the critical speeds at the points of `plan` listed in `indices`, in
/// parallel. Points already in the `checkpoint` directory are read, not recomputed;
/// each newly finished point is recorded there atomically. Returns (index, value) for
/// each requested point (None where it failed) and the failures; unless the plan allows
/// failures, any failure is an error naming the point.
pub fn evaluate_subset(
    plan: &StudyPlan,
    indices: &[usize],
    label: &str,
    checkpoint: Option<&Path>,
) -> Result<(Vec<IndexedValue>, Vec<NodeFailure>)> {
    let inputs = &plan.inputs;
    let store = checkpoint.map(|d| Checkpoint::open(d, plan)).transpose()?;
    let bar = ProgressBar::new(indices.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:30}] {pos}/{len} points, {elapsed} elapsed, ETA {eta}",
        )
        .map_err(|e| anyhow::anyhow!("progress bar template: {e}"))?
        .progress_chars("=> "),
    );
    bar.set_message(label.to_string());
    let results: Vec<(usize, std::result::Result<CriticalSpeeds, String>)> = indices
        .par_iter()
        .map(|&i| {
            let zi = &plan.points[i];
            if let Some(v) = store.as_ref().and_then(|s| s.load(i, zi)) {
                bar.inc(1);
                return (i, Ok(v));
            }
            let r = inputs
                .params_at(&plan.base, zi)
                .map_err(|e| anyhow::anyhow!(e))
                .and_then(|p| critical_speeds(&p, &plan.options.branch))
                .and_then(|v| {
                    if let Some(s) = &store {
                        s.store(i, zi, &v)?;
                    }
                    Ok(v)
                })
                .map_err(|e| format!("{e:#}"));
            bar.inc(1);
            (i, r)
        })
        .collect();
    bar.finish_and_clear();
    let mut values = Vec::with_capacity(indices.len());
    let mut failures = Vec::new();
    for (index, r) in results {
        match r {
            Ok(v) => values.push((index, Some(v))),
            Err(reason) => {
                let zi = &plan.points[index];
                let params = inputs
                    .inputs
                    .iter()
                    .zip(zi)
                    .map(|(g, &x)| (g.name.clone(), g.value(x)))
                    .collect();
                failures.push(NodeFailure {
                    index,
                    z: zi.clone(),
                    params,
                    reason,
                });
                values.push((index, None));
            }
        }
    }
    if let Some(f) = failures.first().filter(|_| !plan.options.allow_failures) {
        anyhow::bail!(
            "{} of {} points failed; the first, point {} at {:?}: {} (rerun with --allow-failures to exclude failed points)",
            failures.len(),
            indices.len(),
            f.index,
            f.params,
            f.reason
        );
    }
    Ok((values, failures))
}
