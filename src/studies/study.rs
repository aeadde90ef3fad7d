//! A UQ study of the critical speeds: evaluate v_L and v_NL at a plan's points and
//! estimate their moments (and, for the spectral methods, Sobol indices and a surrogate).

use super::error::Result;
pub use super::error::{OptionsError, StudyError};
use super::evaluate::{NodeFailure, evaluate_subset};
use super::grids::{SpeedCache, adaptive_estimate};
use super::inputs::RandomInputs;
pub use super::plan::{Method, StudyOptions, StudyPlan, plan_study};
use super::quantity::{CriticalSpeeds, SpeedPath};
use crate::model::BogieParams;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;
use uq::chaos::Chaos;
use uq::cubature::Cubature;
use uq::cubature::{Family, isotropic_set, node_key, smolyak};
use uq::estimators::{net_variance, sample_stats};
use uq::multi_index::tensor;
use uq::pseudo_spectral::{NodeTable, pseudo_spectral};

/// Estimated moments of one output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    /// Mean [m/s].
    pub mean: f64,
    /// Variance [(m/s)^2].
    pub variance: f64,
    /// Standard deviation [m/s].
    pub std: f64,
    /// Standard error of the mean (MC, QMC).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std_error_mean: Option<f64>,
    /// Standard error of the variance (MC, QMC).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std_error_variance: Option<f64>,
    /// First-order Sobol indices by parameter name (SCM, sparse).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sobol_first: Option<BTreeMap<String, f64>>,
    /// Total Sobol indices by parameter name (SCM, sparse).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sobol_total: Option<BTreeMap<String, f64>>,
}

/// One evaluated point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeRecord {
    /// Standard normal coordinates.
    pub z: Vec<f64>,
    /// Parameter values.
    pub params: BTreeMap<String, f64>,
    /// Quadrature weight (1/M for sampling).
    pub weight: f64,
    /// v_L [m/s] (None if the point failed).
    pub v_linear: Option<f64>,
    /// v_NL [m/s] (None if the point failed).
    pub v_nonlinear: Option<f64>,
    /// How v_NL was computed: "cold" (the branch traced from the Hopf point), "warm"
    /// (the neighbour's folds solved for here) or "fallback" (a warm start refused,
    /// then traced). None if the point failed.
    #[serde(default)]
    pub path: Option<SpeedPath>,
}

/// The outcome of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyResult {
    /// "scm", "sparse", "mc" or "qmc".
    pub method: Method,
    /// The uncertain parameters.
    pub params: Vec<String>,
    /// Their distributions.
    pub inputs: RandomInputs,
    /// Order or level (SCM, sparse).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub order: Option<usize>,
    /// Samples (MC, QMC).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub samples: Option<usize>,
    /// Model evaluations (critical-speed computations).
    pub evaluations: usize,
    /// Wall time [s].
    pub wall_time_s: f64,
    /// Moments of v_L.
    pub v_linear: Moments,
    /// Moments of v_NL.
    pub v_nonlinear: Moments,
    /// Every point with its value.
    pub nodes: Vec<NodeRecord>,
    /// Points excluded after failing (only with `allow_failures`).
    pub failures: Vec<NodeFailure>,
    /// The chaos expansions of v_L and v_NL (SCM, sparse, adaptive).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub chaos: Option<[Chaos; 2]>,
    /// How the adaptive grid ended (adaptive).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adaptive: Option<AdaptiveInfo>,
}

/// How an adaptive grid ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveInfo {
    /// Its tolerance.
    pub tolerance: f64,
    /// Its final error estimate (conservative; see `uq::adaptive`).
    pub error_estimate: f64,
    /// Whether it met the tolerance (false: the node budget ran out).
    pub converged: bool,
    /// The indices of levels it ended with.
    pub set_size: usize,
}

/// Moments and, for independent inputs, Sobol indices by name (`names` None: correlated
/// inputs, whose variance does not split by parameter; the chaos's indices would be
/// those of the Cholesky-ordered germs).
fn spectral_moments(c: &Chaos, names: Option<&[String]>) -> Moments {
    let variance = c.variance();
    let by_name = |f: &dyn Fn(usize) -> f64| {
        names.map(|names| {
            names
                .iter()
                .enumerate()
                .map(|(i, n)| (n.clone(), f(i)))
                .collect()
        })
    };
    Moments {
        mean: c.mean(),
        variance,
        std: variance.sqrt(),
        std_error_mean: None,
        std_error_variance: None,
        sobol_first: by_name(&|i| c.sobol_first(i)),
        sobol_total: by_name(&|i| c.sobol_total(i)),
    }
}

fn sample_moments(values: &[f64]) -> Moments {
    let s = sample_stats(values);
    Moments {
        mean: s.mean,
        variance: s.variance,
        std: s.variance.sqrt(),
        std_error_mean: Some(s.std_error_mean),
        std_error_variance: Some(s.std_error_variance),
        sobol_first: None,
        sobol_total: None,
    }
}

/// Combines scrambled-QMC replicates: the mean of the replicate estimates (each
/// replicate's variance with the divisor M of a net, `uq::estimators::net_variance`),
/// with the standard errors from their spread (none from a single replicate).
fn replicate_moments(reps: &[Vec<f64>]) -> Moments {
    let means: Vec<f64> = reps.iter().map(|r| sample_stats(r).mean).collect();
    let vars: Vec<f64> = reps.iter().map(|r| net_variance(r)).collect();
    let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let se = |v: &[f64]| (v.len() >= 2).then(|| sample_stats(v).std_error_mean);
    let variance = avg(&vars);
    Moments {
        mean: avg(&means),
        variance,
        std: variance.sqrt(),
        std_error_mean: se(&means),
        std_error_variance: se(&vars),
        sobol_first: None,
        sobol_total: None,
    }
}

fn records(
    inputs: &RandomInputs,
    z: &[Vec<f64>],
    w: &[f64],
    v: &[Option<CriticalSpeeds>],
) -> Vec<NodeRecord> {
    z.iter()
        .zip(w)
        .zip(v)
        .map(|((z, &weight), v)| NodeRecord {
            z: z.clone(),
            params: inputs.named_values_at(z),
            weight,
            v_linear: v.map(|v| v.v_linear),
            v_nonlinear: v.map(|v| v.v_nonlinear),
            path: v.map(|v| v.path),
        })
        .collect()
}

/// The rule with the failed nodes removed and the weights renormalized (a biased but
/// explicit fallback, used only with `allow_failures`).
fn surviving(rule: &Cubature, v: &[Option<CriticalSpeeds>]) -> (Cubature, Vec<CriticalSpeeds>) {
    let mut c = Cubature {
        nodes: Vec::new(),
        weights: Vec::new(),
    };
    let mut vals = Vec::new();
    for ((z, w), v) in rule.nodes.iter().zip(&rule.weights).zip(v) {
        if let Some(v) = v {
            c.nodes.push(z.clone());
            c.weights.push(*w);
            vals.push(*v);
        }
    }
    let total: f64 = c.weights.iter().sum();
    c.weights.iter_mut().for_each(|w| *w /= total);
    (c, vals)
}

/// Combines the values at the plan's points (None where a point failed) into the result.
pub fn assemble(
    plan: &StudyPlan,
    values: &[Option<CriticalSpeeds>],
    failures: Vec<NodeFailure>,
    wall_time_s: f64,
) -> Result<StudyResult> {
    let opts = &plan.options;
    let inputs = &plan.inputs;
    let names = inputs.names();
    if values.len() != plan.points.len() {
        return Err(StudyError::ValueCount {
            values: values.len(),
            points: plan.points.len(),
        });
    }
    let nodes = records(inputs, &plan.points, &plan.weights, values);
    let indexed = inputs.correlations.is_empty().then_some(names.as_slice());
    let (v_l, v_nl, chaos, order, samples) = match opts.method {
        Method::Adaptive => {
            return Err(StudyError::AdaptiveHasNoPlan);
        }
        Method::Scm | Method::Sparse => {
            let [cl, cn] = if opts.method == Method::Scm {
                tensor_chaos(plan, values)?
            } else {
                sparse_chaos(plan, values)?
            };
            let (ml, mn) = (
                spectral_moments(&cl, indexed),
                spectral_moments(&cn, indexed),
            );
            (ml, mn, Some([cl, cn]), Some(opts.order), None)
        }
        Method::Mc | Method::Qmc => {
            let (ml, mn) = sampled_moments(plan, values)?;
            (ml, mn, None, None, Some(opts.samples))
        }
    };
    Ok(StudyResult {
        method: opts.method,
        params: names,
        inputs: inputs.clone(),
        order,
        samples,
        evaluations: plan.points.len(),
        wall_time_s,
        v_linear: v_l,
        v_nonlinear: v_nl,
        nodes,
        failures,
        chaos,
        adaptive: None,
    })
}

/// The chaos of v_L and v_NL projected on the tensor rule's surviving nodes (the
/// weights renormalized over them).
fn tensor_chaos(plan: &StudyPlan, values: &[Option<CriticalSpeeds>]) -> Result<[Chaos; 2]> {
    let rule = Cubature {
        nodes: plan.points.clone(),
        weights: plan.weights.clone(),
    };
    let (rule_ok, vals) = surviving(&rule, values);
    if vals.is_empty() {
        return Err(StudyError::AllNodesFailed);
    }
    let project = |f: fn(&CriticalSpeeds) -> f64| {
        Chaos::project(
            &rule_ok,
            &vals.iter().map(f).collect::<Vec<_>>(),
            tensor(plan.inputs.dim(), plan.options.order),
        )
    };
    Ok([project(|v| v.v_linear), project(|v| v.v_nonlinear)])
}

/// The chaos of v_L and v_NL by the sparse pseudo-spectral projection, which needs the
/// value at every node.
fn sparse_chaos(plan: &StudyPlan, values: &[Option<CriticalSpeeds>]) -> Result<[Chaos; 2]> {
    let failed = values.iter().filter(|v| v.is_none()).count();
    if failed > 0 {
        return Err(StudyError::SparseNodesFailed {
            failed,
            nodes: values.len(),
        });
    }
    let mut table = NodeTable::new();
    for (z, v) in plan.points.iter().zip(values.iter().flatten()) {
        table.insert(z, vec![v.v_linear, v.v_nonlinear]);
    }
    let set = isotropic_set(Family::GenzKeister, plan.inputs.dim(), plan.options.order);
    let project = |k| pseudo_spectral(Family::GenzKeister, &set, &|z| table.get(z, k));
    Ok([project(0), project(1)])
}

/// The sample moments of v_L and v_NL: of all samples (MC), of the scrambled replicates
/// (QMC), or of the plain Sobol sequence without standard errors (it is deterministic:
/// those of independent samples do not apply to it, and it has none of its own).
fn sampled_moments(
    plan: &StudyPlan,
    values: &[Option<CriticalSpeeds>],
) -> Result<(Moments, Moments)> {
    let opts = &plan.options;
    let pick = |f: fn(&CriticalSpeeds) -> f64| -> Vec<Vec<f64>> {
        plan.groups
            .iter()
            .map(|&(a, b)| values[a..b].iter().flatten().map(f).collect())
            .collect()
    };
    let (gl, gn) = (pick(|v| v.v_linear), pick(|v| v.v_nonlinear));
    if gn.iter().any(|g| g.len() < 2) {
        return Err(StudyError::TooFewSamples);
    }
    Ok(if opts.method == Method::Mc {
        (sample_moments(&gl.concat()), sample_moments(&gn.concat()))
    } else if opts.scrambles >= 1 {
        (replicate_moments(&gl), replicate_moments(&gn))
    } else {
        let plain = |g: &[Vec<f64>]| Moments {
            std_error_mean: None,
            std_error_variance: None,
            ..sample_moments(&g.concat())
        };
        (plain(&gl), plain(&gn))
    })
}

/// A study on the dimension-adaptive nested sparse grid: its nodes are chosen from the
/// values as the grid grows (`uq::adaptive`), so there is no plan, checkpoint or shard.
/// The weights in the nodes' records are the final grid's Smolyak weights.
pub fn run_adaptive(
    inputs: &RandomInputs,
    base: &BogieParams,
    opts: &StudyOptions,
) -> Result<StudyResult> {
    opts.validate(inputs.dim())?;
    let start = Instant::now();
    let mut cache = SpeedCache::new(inputs, base, opts);
    let (_, r) = adaptive_estimate(&mut cache, &opts.adaptive)?;
    let rule = smolyak(Family::GenzKeister, &r.set);
    let weight: std::collections::HashMap<Vec<i64>, f64> = rule
        .nodes
        .iter()
        .zip(&rule.weights)
        .map(|(z, w)| (node_key(z), *w))
        .collect();
    let weights: Vec<f64> = r
        .nodes
        .iter()
        .map(|z| weight.get(&node_key(z)).copied().unwrap_or(0.0))
        .collect();
    let values: Vec<Option<CriticalSpeeds>> =
        r.nodes.iter().map(|z| Some(cache.record(z))).collect();
    let names = inputs.names();
    let indexed = inputs.correlations.is_empty().then_some(names.as_slice());
    let [cl, cn] = [r.chaos[0].clone(), r.chaos[1].clone()];
    Ok(StudyResult {
        method: Method::Adaptive,
        params: names.clone(),
        inputs: inputs.clone(),
        order: None,
        samples: None,
        evaluations: cache.evaluations,
        wall_time_s: start.elapsed().as_secs_f64(),
        v_linear: spectral_moments(&cl, indexed),
        v_nonlinear: spectral_moments(&cn, indexed),
        nodes: records(inputs, &r.nodes, &weights, &values),
        failures: Vec::new(),
        chaos: Some([cl, cn]),
        adaptive: Some(AdaptiveInfo {
            tolerance: opts.adaptive.tolerance,
            error_estimate: r.error_estimate,
            converged: r.converged,
            set_size: r.set.len(),
        }),
    })
}

/// Evaluates a plan (resuming from `checkpoint` if given) and assembles the result.
pub fn run_plan(plan: &StudyPlan, checkpoint: Option<&std::path::Path>) -> Result<StudyResult> {
    let start = Instant::now();
    let label = format!(
        "{} {}",
        plan.options.method.title(),
        plan.inputs.names().join(",")
    );
    let all: Vec<usize> = (0..plan.points.len()).collect();
    let (values, failures) = evaluate_subset(plan, &all, &label, checkpoint)?;
    let mut full = vec![None; plan.points.len()];
    for (i, v) in values {
        full[i] = v;
    }
    assemble(plan, &full, failures, start.elapsed().as_secs_f64())
}

/// Runs a study of the critical speeds under `inputs` around the parameters `base`.
pub fn run_study(
    inputs: &RandomInputs,
    base: &BogieParams,
    opts: &StudyOptions,
) -> Result<StudyResult> {
    if opts.method == Method::Adaptive {
        return run_adaptive(inputs, base, opts);
    }
    run_plan(&plan_study(inputs, base, opts)?, None)
}
