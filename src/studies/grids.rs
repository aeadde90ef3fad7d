//! Spectral estimates of the critical speeds on the three kinds of grid: the tensor
//! Gauss-Hermite rule (SCM), the isotropic nested sparse grid and the dimension-adaptive
//! one, all evaluating through one cache of computed points, so that grids sharing
//! nodes (the nested ones) pay for each node once; and the table of node counts against
//! accuracy that compares them (`bifur grids`).

use super::error::{Result, StudyError};
use super::evaluate::evaluate_points;
use super::inputs::RandomInputs;
use super::plan::StudyOptions;
use super::quantity::CriticalSpeeds;
use crate::model::BogieParams;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use uq::adaptive::{AdaptiveOptions, AdaptiveResult, adaptive};
use uq::chaos::Chaos;
use uq::cubature::node_key;
use uq::cubature::{Family, isotropic_set, smolyak, tensor_rule};
use uq::multi_index::tensor;
use uq::pseudo_spectral::{NodeTable, pseudo_spectral};

/// The critical speeds (v_L, v_NL) of a study's inputs, computed once per point.
pub struct SpeedCache<'a> {
    /// The uncertain inputs.
    pub inputs: &'a RandomInputs,
    /// The parameters around which they vary.
    pub base: &'a BogieParams,
    /// How each point is computed.
    pub options: &'a StudyOptions,
    /// The speeds by node (`uq::pseudo_spectral::node_key`).
    table: HashMap<Vec<i64>, CriticalSpeeds>,
    /// Points computed (not read from the cache).
    pub evaluations: usize,
}

impl SpeedCache<'_> {
    /// The speeds and how v_NL was computed at a point already evaluated.
    pub fn record(&self, z: &[f64]) -> CriticalSpeeds {
        self.table[&node_key(z)]
    }
}

impl<'a> SpeedCache<'a> {
    /// An empty cache.
    pub fn new(inputs: &'a RandomInputs, base: &'a BogieParams, options: &'a StudyOptions) -> Self {
        Self {
            inputs,
            base,
            options,
            table: HashMap::new(),
            evaluations: 0,
        }
    }

    /// [v_L, v_NL] at each point, computing the ones not yet known in one parallel batch
    /// (with a progress bar labelled `label`, or silently).
    pub fn speeds(&mut self, points: &[Vec<f64>], label: Option<&str>) -> Result<Vec<Vec<f64>>> {
        let mut missing: Vec<Vec<f64>> = Vec::new();
        let mut seen = NodeTable::new();
        for z in points {
            if !self.table.contains_key(&node_key(z)) && !seen.contains(z) {
                seen.insert(z, Vec::new());
                missing.push(z.clone());
            }
        }
        if !missing.is_empty() {
            let v = evaluate_points(self.inputs, self.base, self.options, &missing, label)?;
            self.evaluations += missing.len();
            for (z, s) in missing.iter().zip(v) {
                self.table.insert(node_key(z), s);
            }
        }
        Ok(points
            .iter()
            .map(|z| {
                let s = self.record(z);
                vec![s.v_linear, s.v_nonlinear]
            })
            .collect())
    }
}

/// One grid's estimate of the moments of v_L and v_NL.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridEstimate {
    /// "tensor", "sparse" or "adaptive".
    pub grid: String,
    /// Order (tensor), level (sparse) or tolerance (adaptive), as written.
    pub size: String,
    /// Nodes of the grid.
    pub nodes: usize,
    /// Means of [v_L, v_NL] [m/s].
    pub means: [f64; 2],
    /// Variances of [v_L, v_NL] [(m/s)^2].
    pub variances: [f64; 2],
}

fn estimate(grid: &str, size: String, nodes: usize, chaos: &[Chaos]) -> GridEstimate {
    GridEstimate {
        grid: grid.into(),
        size,
        nodes,
        means: [chaos[0].mean(), chaos[1].mean()],
        variances: [chaos[0].variance(), chaos[1].variance()],
    }
}

/// SCM on the tensor Gauss-Hermite rule of `order` + 1 points per dimension.
pub fn tensor_estimate(cache: &mut SpeedCache, order: usize) -> Result<(GridEstimate, [Chaos; 2])> {
    let d = cache.inputs.dim();
    let rule = tensor_rule(d, order + 1);
    let v = cache.speeds(&rule.nodes, Some(&format!("tensor order {order}")))?;
    let chaos = [0, 1].map(|k| {
        let vals: Vec<f64> = v.iter().map(|x| x[k]).collect();
        Chaos::project(&rule, &vals, tensor(d, order))
    });
    Ok((
        estimate("tensor", order.to_string(), rule.nodes.len(), &chaos),
        chaos,
    ))
}

/// The isotropic nested (Genz-Keister) sparse grid of `level`, by the pseudo-spectral
/// projection.
pub fn sparse_estimate(cache: &mut SpeedCache, level: usize) -> Result<(GridEstimate, [Chaos; 2])> {
    let d = cache.inputs.dim();
    let set = isotropic_set(Family::GenzKeister, d, level);
    let nodes = smolyak(Family::GenzKeister, &set).nodes;
    cache.speeds(&nodes, Some(&format!("sparse level {level}")))?;
    let speeds = |z: &[f64], k: usize| {
        let s = cache.record(z);
        if k == 0 { s.v_linear } else { s.v_nonlinear }
    };
    let chaos = [0, 1].map(|k| pseudo_spectral(Family::GenzKeister, &set, &|z| speeds(z, k)));
    Ok((
        estimate("sparse", level.to_string(), nodes.len(), &chaos),
        chaos,
    ))
}

/// The dimension-adaptive nested sparse grid (`uq::adaptive`) for v_L and v_NL.
pub fn adaptive_estimate(
    cache: &mut SpeedCache,
    opts: &AdaptiveOptions,
) -> Result<(GridEstimate, AdaptiveResult)> {
    let d = cache.inputs.dim();
    // one line every 5 s: the steps are many and short
    let mut last = std::time::Instant::now();
    let mut done = 0;
    let mut eval = |batch: &[Vec<f64>]| -> Result<Vec<Vec<f64>>> {
        let r = cache.speeds(batch, None);
        done += batch.len();
        if last.elapsed().as_secs_f64() > 5.0 {
            eprintln!("adaptive grid: {done} nodes so far");
            last = std::time::Instant::now();
        }
        r
    };
    let r = adaptive(Family::GenzKeister, d, 2, opts, &mut eval)
        .map_err(|e| StudyError::Adaptive(Box::new(e)))?;
    let e = estimate(
        "adaptive",
        format!("{:.0e}", opts.tolerance),
        r.nodes.len(),
        &r.chaos,
    );
    Ok((e, r))
}

/// One row of the node-count table: a grid, its nodes and its accuracy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridRow {
    /// The estimate.
    #[serde(flatten)]
    pub estimate: GridEstimate,
    /// |Var / Var_ref - 1| of each output.
    pub relative_variance_errors: Vec<f64>,
}

/// The comparison of the grids on one function in one dimension count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridComparison {
    /// What is integrated: "critical speeds" or the closed-form test function.
    pub function: String,
    /// The uncertain inputs' names (critical speeds) or the test function's formula.
    pub inputs: Vec<String>,
    /// Dimensions.
    pub dim: usize,
    /// The outputs' names.
    pub outputs: Vec<String>,
    /// The reference variances and where they come from.
    pub reference: Vec<f64>,
    /// "closed form" or the grid that gives the reference.
    pub reference_source: String,
    /// Every grid tried.
    pub rows: Vec<GridRow>,
    /// The fewest nodes with which each kind of grid reaches the accuracy (None: not
    /// within the grids tried), by kind.
    pub nodes_for_accuracy: std::collections::BTreeMap<String, Option<usize>>,
    /// That accuracy.
    pub accuracy: f64,
}

/// Settings of the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridTableOptions {
    /// The accuracy whose node counts are compared.
    pub accuracy: f64,
    /// The largest tensor rule tried.
    pub max_tensor_nodes: usize,
    /// The adaptive tolerances tried (the smallest gives the reference for the critical
    /// speeds).
    pub tolerances: Vec<f64>,
    /// The largest isotropic level tried.
    pub max_level: usize,
    /// How each point is computed.
    pub study: StudyOptions,
}

impl Default for GridTableOptions {
    fn default() -> Self {
        Self {
            accuracy: 1e-4,
            max_tensor_nodes: 5000,
            tolerances: vec![1e-1, 3e-2, 1e-2, 3e-3, 1e-3],
            max_level: 3,
            study: StudyOptions::default(),
        }
    }
}

/// The anisotropic test function exp(sum a_i z_i), a_i = 0.5 / i, with its closed-form
/// variance exp(2 |a|^2) - exp(|a|^2).
fn test_function(d: usize) -> (Vec<f64>, f64) {
    let a: Vec<f64> = (1..=d).map(|i| 0.5 / i as f64).collect();
    let s2: f64 = a.iter().map(|x| x * x).sum();
    (a, (2.0 * s2).exp() - s2.exp())
}

fn compare(
    mut estimates: Vec<GridEstimate>,
    reference: Vec<f64>,
    reference_source: String,
    accuracy: f64,
) -> (
    Vec<GridRow>,
    std::collections::BTreeMap<String, Option<usize>>,
) {
    estimates.sort_by_key(|e| (e.grid.clone(), e.nodes));
    let rows: Vec<GridRow> = estimates
        .into_iter()
        .map(|e| {
            let errs = e
                .variances
                .iter()
                .zip(&reference)
                .map(|(v, r)| (v / r - 1.0).abs())
                .collect();
            GridRow {
                estimate: e,
                relative_variance_errors: errs,
            }
        })
        .collect();
    let mut best = std::collections::BTreeMap::new();
    for kind in ["tensor", "sparse", "adaptive"] {
        let key = if kind == "adaptive" {
            "adaptive, at its tolerance"
        } else {
            kind
        };
        let reached = rows
            .iter()
            .filter(|r| r.estimate.grid == kind && r.estimate.size != reference_source)
            .filter(|r| r.relative_variance_errors.iter().all(|&e| e <= accuracy))
            .map(|r| r.estimate.nodes)
            .min();
        best.insert(key.to_string(), reached);
    }
    (rows, best)
}

/// Whether a variance is within `accuracy` (relative) of the reference `r`, with an
/// absolute floor of 1e-20 (a standard deviation of 1e-10 in the output's unit, round-off
/// for the critical speeds) so that an output that does not vary compares as equal.
pub fn variance_within(x: f64, r: f64, accuracy: f64) -> bool {
    (x - r).abs() <= accuracy * r.abs() + 1e-20
}

/// The nodes of the first step of an adaptive run from which every variance stays
/// within `accuracy` of the reference (an a-posteriori count, like the isotropic one).
pub fn first_step_within(
    history: &[uq::adaptive::AdaptiveStep],
    reference: &[f64],
    accuracy: f64,
) -> Option<usize> {
    let within = |v: &[f64]| {
        v.iter()
            .zip(reference)
            .all(|(x, r)| variance_within(*x, *r, accuracy))
    };
    let mut first = None;
    for step in history.iter().rev() {
        if within(&step.variances) {
            first = Some(step.nodes);
        } else {
            break;
        }
    }
    first
}

/// The largest tensor order tried.
const MAX_TENSOR_ORDER: usize = 8;

/// The grids on the closed-form test function in `d` dimensions.
pub fn test_function_comparison(d: usize, opts: &GridTableOptions) -> GridComparison {
    let (a, var) = test_function(d);
    let f = |z: &[f64]| z.iter().zip(&a).map(|(z, a)| z * a).sum::<f64>().exp();
    let mut estimates = Vec::new();
    let one = |grid: &str, size: String, nodes: usize, c: &Chaos| GridEstimate {
        grid: grid.into(),
        size,
        nodes,
        means: [c.mean(), c.mean()],
        variances: [c.variance(), c.variance()],
    };
    for order in 1..=MAX_TENSOR_ORDER {
        let n = (order + 1usize).pow(d as u32);
        if n > opts.max_tensor_nodes {
            break;
        }
        let rule = tensor_rule(d, order + 1);
        let vals: Vec<f64> = rule.nodes.iter().map(|z| f(z)).collect();
        estimates.push(one(
            "tensor",
            order.to_string(),
            n,
            &Chaos::project(&rule, &vals, tensor(d, order)),
        ));
    }
    // the closed form is cheap: every level
    for level in 1..=4 {
        let set = isotropic_set(Family::GenzKeister, d, level);
        let nodes = smolyak(Family::GenzKeister, &set).nodes.len();
        estimates.push(one(
            "sparse",
            level.to_string(),
            nodes,
            &pseudo_spectral(Family::GenzKeister, &set, &f),
        ));
    }
    let mut history = Vec::new();
    for &tol in &opts.tolerances {
        let mut eval = |zs: &[Vec<f64>]| Ok::<_, String>(zs.iter().map(|z| vec![f(z)]).collect());
        let r = adaptive(
            Family::GenzKeister,
            d,
            1,
            &AdaptiveOptions {
                tolerance: tol,
                max_nodes: 20_000,
            },
            &mut eval,
        )
        .expect("the test function never fails");
        estimates.push(one(
            "adaptive",
            format!("{tol:.0e}"),
            r.nodes.len(),
            &r.chaos[0],
        ));
        if r.history.len() > history.len() {
            history = r.history;
        }
    }
    let (rows, mut nodes_for_accuracy) = compare(
        estimates,
        vec![var, var],
        "closed form".into(),
        opts.accuracy,
    );
    nodes_for_accuracy.insert(
        "adaptive, first step within".into(),
        first_step_within(&history, &[var], opts.accuracy),
    );
    GridComparison {
        function: "test function".into(),
        inputs: vec![format!("exp(sum_i z_i / (2 i)), i = 1..{d}")],
        dim: d,
        outputs: vec!["f".into()],
        reference: vec![var],
        reference_source: "closed form".into(),
        rows: rows
            .into_iter()
            .map(|mut r| {
                r.relative_variance_errors.truncate(1);
                r
            })
            .collect(),
        nodes_for_accuracy,
        accuracy: opts.accuracy,
    }
}

/// The grids on the critical speeds of `inputs`; the reference is the adaptive grid at
/// the smallest tolerance.
pub fn speeds_comparison(
    inputs: &RandomInputs,
    base: &BogieParams,
    opts: &GridTableOptions,
) -> Result<GridComparison> {
    let d = inputs.dim();
    let mut cache = SpeedCache::new(inputs, base, &opts.study);
    let mut estimates = Vec::new();
    for order in 1..=MAX_TENSOR_ORDER {
        if (order + 1usize).pow(d as u32) > opts.max_tensor_nodes {
            break;
        }
        estimates.push(tensor_estimate(&mut cache, order)?.0);
    }
    for level in 1..=opts.max_level.min(4) {
        estimates.push(sparse_estimate(&mut cache, level)?.0);
    }
    let mut tolerances = opts.tolerances.clone();
    tolerances.sort_by(|a, b| b.total_cmp(a));
    let mut history = Vec::new();
    for &tol in &tolerances {
        eprintln!("grids: {d}-D adaptive grid to {tol:e}");
        let (e, r) = adaptive_estimate(
            &mut cache,
            &AdaptiveOptions {
                tolerance: tol,
                max_nodes: 20_000,
            },
        )?;
        estimates.push(e);
        history = r.history;
    }
    let finest = estimates
        .iter()
        .filter(|e| e.grid == "adaptive")
        .max_by_key(|e| e.nodes)
        .cloned()
        .expect("at least one tolerance");
    let source = finest.size.clone();
    let (rows, mut nodes_for_accuracy) = compare(
        estimates,
        finest.variances.to_vec(),
        source.clone(),
        opts.accuracy,
    );
    nodes_for_accuracy.insert(
        "adaptive, first step within".into(),
        first_step_within(&history, &finest.variances, opts.accuracy),
    );
    Ok(GridComparison {
        function: "critical speeds".into(),
        inputs: inputs.names(),
        dim: d,
        outputs: vec!["v_L".into(), "v_NL".into()],
        reference: finest.variances.to_vec(),
        reference_source: format!(
            "adaptive grid at the tolerance {source} ({} nodes)",
            finest.nodes
        ),
        rows,
        nodes_for_accuracy,
        accuracy: opts.accuracy,
    })
}

/// The table as Markdown: a summary of the node counts, then every grid tried.
pub fn grids_markdown(tables: &[GridComparison]) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let accuracy = tables.first().map_or(1e-4, |t| t.accuracy);
    let _ = writeln!(
        s,
        "# Grids: nodes against accuracy\n\nThe relative error of the variance of each output against a reference, for the tensor Gauss-Hermite rule (SCM, order N), the isotropic nested Genz-Keister sparse grid (level L) and the dimension-adaptive one (by the tolerance of its error estimate). Regenerate with `bifur grids --out-dir figures`.\n\n## Fewest nodes for a variance error of at most {accuracy:.0e}\n\n\"First step within\": the adaptive grid's step from which the error stays within the accuracy, an a-posteriori count like those of the tensor and isotropic grids (the first order or level within it); \"at its tolerance\": where it stopped by its own error estimate, which is conservative. \"-\": not within the grids tried.\n\n| function | dimensions | tensor | isotropic sparse | adaptive, first step within | adaptive, at its tolerance |\n|---|---|---|---|---|---|"
    );
    let show = |t: &GridComparison, k: &str| {
        t.nodes_for_accuracy
            .get(k)
            .copied()
            .flatten()
            .map_or("-".to_string(), |n| n.to_string())
    };
    for t in tables {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            t.function,
            t.dim,
            show(t, "tensor"),
            show(t, "sparse"),
            show(t, "adaptive, first step within"),
            show(t, "adaptive, at its tolerance")
        );
    }
    let _ = writeln!(s);
    for t in tables {
        let _ = writeln!(
            s,
            "## {}, {} dimensions\n\nInputs: {}. Reference: {}.\n",
            t.function,
            t.dim,
            t.inputs.join(", "),
            t.reference_source
        );
        let heads: Vec<String> = t.outputs.iter().map(|o| format!("error Var {o}")).collect();
        let _ = writeln!(s, "| grid | size | nodes | {} |", heads.join(" | "));
        let _ = writeln!(s, "|---|---|---|{}", "---|".repeat(t.outputs.len()));
        for r in &t.rows {
            let errs: Vec<String> = r
                .relative_variance_errors
                .iter()
                .map(|e| {
                    if *e == 0.0 {
                        "reference".into()
                    } else {
                        format!("{e:.1e}")
                    }
                })
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} |",
                r.estimate.grid,
                r.estimate.size,
                r.estimate.nodes,
                errs.join(" | ")
            );
        }
        let _ = writeln!(s);
    }
    s
}
