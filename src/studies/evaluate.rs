//! The critical-speed quantity of the studies: v_L and v_NL at one input point with its
//! retry policy, and its evaluation at many points through the `uq` engine, with a
//! progress bar and failures recorded with their kind.

use super::shard::plan_digest;
use super::study::StudyPlan;
use crate::critical::{
    BranchOptions, CriticalError, CriticalOptions, CriticalResult,
    critical_speeds as analyze_speeds,
};
use crate::model::BogieParams;
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use uq::engine::{Checkpoint, Failure, evaluate};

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
    /// The kind of failure (`CriticalError::kind`: "no_hopf", "start", "branch", ...).
    #[serde(default)]
    pub kind: String,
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
/// (the whole branch, the lowest stable orbit). A failure that finer steps can cure
/// ([`CriticalError::retryable`]: a failed, inaccurate or over-budget branch, an
/// uncertified stability change) is retried once with steps four times smaller, a four
/// times larger budget and full error control; a missing Hopf point or a failed start is
/// reported at once.
pub fn critical_speeds(
    params: &BogieParams,
    opts: &BranchOptions,
) -> CriticalResult<CriticalSpeeds> {
    let copts = CriticalOptions::default();
    let checked = |o: &BranchOptions| {
        let (lin, nl) = analyze_speeds(params, &copts, o)?;
        if nl.trivial_multiplier_distance_to_v_nl > TRIVIAL_MULTIPLIER_TOL {
            return Err(CriticalError::Inaccurate {
                where_: "between the Hopf point and v_NL",
                distance: nl.trivial_multiplier_distance_to_v_nl,
                tolerance: TRIVIAL_MULTIPLIER_TOL,
            });
        }
        if nl.max_trivial_multiplier_distance > BRANCH_TRIVIAL_MULTIPLIER_TOL {
            return Err(CriticalError::Inaccurate {
                where_: "on the branch",
                distance: nl.max_trivial_multiplier_distance,
                tolerance: BRANCH_TRIVIAL_MULTIPLIER_TOL,
            });
        }
        Ok((lin, nl))
    };
    let (lin, nl) = match checked(opts) {
        Ok(r) => r,
        Err(first) if first.retryable() => {
            let mut fine = opts.clone();
            fine.continuation.ds /= 4.0;
            fine.continuation.ds_max /= 4.0;
            fine.continuation.ds_min /= 100.0;
            fine.continuation.max_steps *= 4;
            fine.shooting.integrator.error_components = 0;
            checked(&fine).map_err(|e| {
                CriticalError::Uncertified(format!("{first}; and again with steps / 4: {e}"))
            })?
        }
        Err(first) => return Err(first),
    };
    Ok(CriticalSpeeds {
        v_linear: lin.v_linear,
        v_nonlinear: nl.v_nonlinear,
    })
}

impl uq::engine::NodeError for CriticalError {
    fn kind(&self) -> String {
        CriticalError::kind(self).into()
    }
}

/// A bad input point (a parameter outside its domain at these coordinates).
#[derive(Debug)]
struct InputPoint(String);
impl std::fmt::Display for InputPoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The error of one node: a bad input point or a critical-speed failure.
#[derive(Debug)]
enum NodeErr {
    Input(InputPoint),
    Critical(CriticalError),
}
impl std::fmt::Display for NodeErr {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NodeErr::Input(e) => e.fmt(f),
            NodeErr::Critical(e) => e.fmt(f),
        }
    }
}
impl uq::engine::NodeError for NodeErr {
    fn kind(&self) -> String {
        match self {
            NodeErr::Input(_) => "input".into(),
            NodeErr::Critical(e) => e.kind().into(),
        }
    }
}

/// The progress bar of an evaluation (indicatif), as the engine's observer.
struct Bar(ProgressBar);
impl uq::engine::Observer for Bar {
    fn started(&self, _total: usize, reused: usize) {
        if reused > 0 {
            self.0.println(format!(
                "resuming: {reused} points read from the checkpoint"
            ));
        }
    }
    fn node_done(&self, _index: usize) {
        self.0.inc(1);
    }
    fn finished(&self) {
        self.0.finish_and_clear();
    }
}

/// Evaluates the critical speeds at the points of `plan` listed in `indices`, in
/// parallel, through the `uq` engine. Points already in the `checkpoint` directory (bound
/// to the plan's digest) are read, not recomputed; each newly finished point is recorded
/// there atomically. Returns (index, value) for each requested point (None where it
/// failed) and the failures; unless the plan allows failures, any failure is an error
/// naming the point.
pub fn evaluate_subset(
    plan: &StudyPlan,
    indices: &[usize],
    label: &str,
    checkpoint: Option<&Path>,
) -> Result<(Vec<IndexedValue>, Vec<NodeFailure>)> {
    let inputs = &plan.inputs;
    let store = checkpoint
        .map(|d| {
            Checkpoint::open(d, &plan_digest(plan)?, &serde_json::to_string(plan)?)
                .map_err(anyhow::Error::from)
        })
        .transpose()?;
    let bar = ProgressBar::new(indices.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:30}] {pos}/{len} points, {elapsed} elapsed, ETA {eta}",
        )
        .map_err(|e| anyhow::anyhow!("progress bar template: {e}"))?
        .progress_chars("=> "),
    );
    bar.set_message(label.to_string());
    let f = |z: &[f64]| -> std::result::Result<Vec<f64>, NodeErr> {
        let p = inputs
            .params_at(&plan.base, z)
            .map_err(|e| NodeErr::Input(InputPoint(e)))?;
        let v = critical_speeds(&p, &plan.options.branch).map_err(NodeErr::Critical)?;
        Ok(vec![v.v_linear, v.v_nonlinear])
    };
    let results = evaluate(&plan.points, indices, 2, f, store.as_ref(), &Bar(bar))?;
    let mut values = Vec::with_capacity(indices.len());
    let mut failures = Vec::new();
    for (index, r) in results {
        match r {
            Ok(v) => values.push((
                index,
                Some(CriticalSpeeds {
                    v_linear: v[0],
                    v_nonlinear: v[1],
                }),
            )),
            Err(Failure { kind, reason }) => {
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
                    kind,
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
