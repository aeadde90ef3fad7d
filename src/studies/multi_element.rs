//! The multi-element study of v_NL (`bifur uq --method multi-element`): for wide
//! uncertainties, where v_NL has kinks and jumps at the parameters where its character
//! changes (`quantity::Character`: a fold handing over to the Hopf point, another fold
//! becoming the lowest, the Hopf point changing kind, no Hopf point at all).
//!
//! One input, the *split* input (by default the first bounded one, else the first), is
//! resolved along lines in its probability coordinate u = F(x) by `uq::multi_element`:
//! the boundaries located by bisection on the character, each piece between them
//! integrated by Gauss-Legendre rules of its own conditional (uniform in u) measure. The
//! other inputs are the nodes of a tensor Gauss-Hermite rule in their standard normal
//! coordinates, one line per node, with the order raised until the moments settle. Points
//! without a Hopf point in the window have no v_NL: the moments are conditional on its
//! existence, whose probability is reported, and they count as not hunting in the risk.

use super::error::{Result, StudyError};
use super::inputs::RandomInputs;
use super::plan::StudyOptions;
use super::quantity::cold_analysis;
use crate::critical::CriticalError;
use crate::model::BogieParams;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use uq::hermite::gauss_hermite;
use uq::multi_element::{Line, LineError, LineOptions, Sample, resolve_line};

/// The label prefix of a region where the analysis fails.
pub const FAILED: &str = "failed:";

/// Settings of a multi-element study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MultiElementOptions {
    /// The input resolved along lines (None: the first bounded input, else the first).
    pub split: Option<String>,
    /// How each line is resolved.
    pub line: LineOptions,
    /// Orders of the outer tensor Gauss-Hermite rule tried, increasing (with more than
    /// one input).
    pub outer_orders: Vec<usize>,
    /// Relative change of the mean and variance between outer orders that ends the study.
    pub tolerance: f64,
    /// Speeds at which P(v_NL <= v) is reported [m/s].
    pub risk_speeds: Vec<f64>,
    /// The options of each critical-speed analysis (the UQ studies').
    pub study: StudyOptions,
}

impl Default for MultiElementOptions {
    fn default() -> Self {
        Self {
            split: None,
            line: LineOptions::default(),
            outer_orders: vec![1, 2, 3, 5, 7, 9],
            tolerance: 1e-5,
            risk_speeds: Vec::new(),
            study: StudyOptions::default(),
        }
    }
}

impl MultiElementOptions {
    /// The options of a study to `tolerance` (the relative change of the moments that
    /// ends it) with at most `max_nodes` analyses on one line: each piece's rule to a
    /// tenth of the tolerance, each boundary to a hundredth of it in probability (a jump
    /// of J then moves the mean by at most J tolerance / 100). The message names a bad
    /// tolerance.
    pub fn with_tolerance(tolerance: f64, max_nodes: usize) -> std::result::Result<Self, String> {
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(format!(
                "--tolerance {tolerance} must be finite and positive"
            ));
        }
        let mut o = Self {
            tolerance,
            ..Self::default()
        };
        o.line.tolerance = tolerance / 10.0;
        o.line.location_tolerance = tolerance / 100.0;
        o.line.max_evaluations = max_nodes;
        Ok(o)
    }
}

/// A located boundary in the parameter's own units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocatedBoundary {
    /// The outer node's standard normal coordinates (the other inputs).
    pub outer_z: Vec<f64>,
    /// The character below and above.
    pub below: String,
    /// See `below`.
    pub above: String,
    /// The split input's value there.
    pub location: f64,
    /// The half-width of the final bracket, in the parameter's units.
    pub uncertainty: f64,
}

/// One element: a piece of one line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Element {
    /// The outer node (standard normal coordinates of the other inputs).
    pub outer_z: Vec<f64>,
    /// The split input's interval.
    pub bounds: [f64; 2],
    /// Its probability given the outer node.
    pub probability: f64,
    /// The character.
    pub label: String,
    /// The split input's values at the element's nodes.
    pub nodes: Vec<f64>,
    /// v_NL there [m/s] (null where undefined).
    pub values: Vec<Option<f64>>,
    /// The conditional mean and variance of v_NL on the element.
    pub mean: Option<f64>,
    /// See `mean`.
    pub variance: Option<f64>,
    /// Whether its rule converged.
    pub converged: bool,
}

/// The moments of v_NL, with their error estimates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    /// Mean [m/s] (conditional on a Hopf point in the window).
    pub mean: f64,
    /// Variance [(m/s)^2].
    pub variance: f64,
    /// Standard deviation [m/s].
    pub std: f64,
    /// Error estimates of the mean and the variance.
    pub error_mean: f64,
    /// See `error_mean`.
    pub error_variance: f64,
    /// P(a Hopf point in the window and an analysis that succeeds there).
    pub defined_probability: f64,
    /// P(the analysis fails): the regions labelled `failed:KIND`, excluded from the
    /// moments; the error estimates include their largest possible effect.
    pub failed_probability: f64,
}

/// P(v_NL <= v) at one speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RiskPoint {
    /// The speed [m/s].
    pub speed: f64,
    /// P(v_NL <= v) (no Hopf point counts as no hunting).
    pub probability: f64,
    /// The change from the previous outer order, plus the lines' interpolation error.
    pub error: f64,
}

/// The result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MultiElementResult {
    /// "multi-element".
    pub method: String,
    /// The inputs.
    pub inputs: RandomInputs,
    /// The split input.
    pub split: String,
    /// The outer order used (1 with one input).
    pub outer_order: usize,
    /// Critical-speed analyses run.
    pub evaluations: usize,
    /// Wall time [s].
    pub wall_time_s: f64,
    /// v_NL's moments.
    pub v_nonlinear: Moments,
    /// Total Sobol index of the split input and the closed index of the others (with more
    /// than one input): 1 - E[Var(v_NL | others)] / Var and Var(E[v_NL | others]) / Var.
    pub sobol_split_total: f64,
    /// See `sobol_split_total`.
    pub sobol_others_closed: f64,
    /// Quantiles of v_NL at 1, 5, 50, 95 and 99 %.
    pub quantiles: Vec<(f64, f64)>,
    /// P(v_NL <= v) at the requested speeds.
    pub risk: Vec<RiskPoint>,
    /// Every boundary located, on every line.
    pub boundaries: Vec<LocatedBoundary>,
    /// Every element, on every line.
    pub elements: Vec<Element>,
    /// The options.
    pub options: MultiElementOptions,
    /// The parameters around which the inputs vary.
    pub params: BogieParams,
}

/// The index of the split input, after checking that the study can run: independent
/// inputs, a split input that is one of them. The message names the bad value.
pub fn check_multi_element(
    inputs: &RandomInputs,
    opts: &MultiElementOptions,
) -> std::result::Result<usize, String> {
    if !inputs.correlations.is_empty() {
        return Err("--method multi-element needs independent inputs (no correlations)".into());
    }
    match opts.split.as_deref() {
        Some(name) => inputs
            .inputs
            .iter()
            .position(|g| g.name == name)
            .ok_or_else(|| {
                format!(
                    "--split {name} is not an uncertain input (they are {})",
                    inputs.names().join(", ")
                )
            }),
        None => {
            let bounded = inputs.bounded();
            Ok(inputs
                .inputs
                .iter()
                .position(|g| bounded.contains(&g.name))
                .unwrap_or(0))
        }
    }
}

/// v_NL's sample at (the other inputs' standard normal coordinates, the split input's u).
type PointFn<'a> = dyn Fn(&[f64], f64) -> std::result::Result<Sample, CriticalError> + Sync + 'a;

/// One outer node's line, resolved.
struct OuterLine {
    z: Vec<f64>,
    weight: f64,
    line: Line,
}

/// Runs the multi-element study.
pub fn run_multi_element(
    inputs: &RandomInputs,
    base: &BogieParams,
    opts: &MultiElementOptions,
) -> Result<MultiElementResult> {
    let start = Instant::now();
    let s = check_multi_element(inputs, opts).map_err(StudyError::MultiElement)?;
    let d = inputs.dim();
    let count = AtomicUsize::new(0);
    let f = |z_outer: &[f64], u: f64| -> std::result::Result<Sample, CriticalError> {
        count.fetch_add(1, Ordering::Relaxed);
        let mut p = base.clone();
        let mut outer = z_outer.iter();
        for (i, g) in inputs.inputs.iter().enumerate() {
            let x = if i == s {
                g.distribution.from_uniform(u)
            } else {
                g.distribution
                    .from_standard_normal(*outer.next().unwrap_or(&0.0))
            };
            p.set(&g.name, x)
                .map_err(|e| CriticalError::Uncertified(format!("{} = {x}: {e}", g.name)))?;
        }
        p.validate()
            .map_err(|e| CriticalError::Uncertified(e.to_string()))?;
        let o = &opts.study;
        match cold_analysis(&p, &o.critical, &o.branch, &o.retry) {
            Ok((v, _, c)) => Ok(Sample {
                value: Some(v.v_nonlinear),
                label: c.label(),
            }),
            Err(CriticalError::NoHopf { .. }) => Ok(Sample {
                value: None,
                label: "no_hopf".into(),
            }),
            // A point where even `bifur critical`'s options cannot trace the branch (at
            // a generalized Hopf point the branch leaves the Hopf point along it) is a
            // region of its own, located like any other; its probability is reported
            // and bounds the error it can cause.
            Err(e) => Ok(Sample {
                value: None,
                label: format!("{FAILED}{}", e.kind()),
            }),
        }
    };
    let orders: Vec<usize> = if d == 1 {
        vec![1]
    } else {
        opts.outer_orders.clone()
    };
    let mut history: Vec<Summary> = Vec::new();
    for &order in &orders {
        let lines = resolve_outer(d - 1, order, &|z, u| f(z, u), &opts.line)?;
        let summary = summarize(&lines, &opts.risk_speeds);
        eprintln!(
            "multi-element: outer order {order}: {} lines, {} evaluations so far, mean v_NL {:.8} m/s, variance {:.8}",
            lines.len(),
            count.load(Ordering::Relaxed),
            summary.mean,
            summary.variance
        );
        history.push(summary.clone());
        let outer = outer_error(&history);
        let settled = outer.is_some_and(|[m, v]| {
            m <= opts.tolerance * summary.mean.abs() && v <= opts.tolerance * summary.variance
        });
        let done = d == 1 || settled || order == *orders.last().unwrap_or(&order);
        if done {
            let previous = history.len().checked_sub(2).map(|k| history[k].clone());
            return Ok(assemble(
                inputs,
                base,
                opts,
                s,
                order,
                lines,
                summary,
                (previous, outer.unwrap_or([0.0; 2])),
                count.load(Ordering::Relaxed),
                start.elapsed().as_secs_f64(),
            ));
        }
    }
    Err(StudyError::MultiElement(
        "multi-element: no outer order to run (outer_orders is empty)".into(),
    ))
}

/// The error estimate of the last outer order's mean and variance: the change from the
/// order before, or, where the last two changes shrink (the outer integrand is smooth,
/// so the rule converges geometrically), the last change times its ratio to the one
/// before (Aitken's estimate of the remaining error); None with one order.
fn outer_error(history: &[Summary]) -> Option<[f64; 2]> {
    let n = history.len();
    if n < 2 {
        return None;
    }
    let change = |k: usize| {
        [
            (history[k].mean - history[k - 1].mean).abs(),
            (history[k].variance - history[k - 1].variance).abs(),
        ]
    };
    let last = change(n - 1);
    if n < 3 {
        return Some(last);
    }
    let before = change(n - 2);
    Some([0, 1].map(|i| {
        if last[i] < before[i] {
            last[i] * last[i] / before[i]
        } else {
            last[i]
        }
    }))
}

/// The lines at the nodes of the tensor Gauss-Hermite rule of `order` in `dim`
/// dimensions (one line, weight 1, without other inputs).
fn resolve_outer(
    dim: usize,
    order: usize,
    f: &PointFn<'_>,
    line: &LineOptions,
) -> Result<Vec<OuterLine>> {
    let rule = gauss_hermite(order);
    let mut nodes: Vec<(Vec<f64>, f64)> = vec![(Vec::new(), 1.0)];
    for _ in 0..dim {
        nodes = nodes
            .into_iter()
            .flat_map(|(z, w)| {
                rule.nodes.iter().zip(&rule.weights).map(move |(x, v)| {
                    let mut z = z.clone();
                    z.push(*x);
                    (z, w * v)
                })
            })
            .collect();
    }
    nodes
        .into_par_iter()
        .map(|(z, weight)| {
            let g = |u: f64| f(&z, u);
            let line = resolve_line(&g, line).map_err(|e| match e {
                LineError::Function(c) => StudyError::Critical(c),
                LineError::Budget(n) => StudyError::MultiElement(format!(
                    "multi-element: a line took more than {n} analyses (at the outer node {z:?})"
                )),
            })?;
            Ok(OuterLine { z, weight, line })
        })
        .collect()
}

/// The moments and risk of a set of lines.
#[derive(Debug, Clone)]
struct Summary {
    mean: f64,
    variance: f64,
    error_mean: f64,
    error_variance: f64,
    defined: f64,
    within: f64,
    risk: Vec<(f64, f64, f64)>,
}

fn summarize(lines: &[OuterLine], speeds: &[f64]) -> Summary {
    let mut m = [0.0; 3];
    let mut e = [0.0; 2];
    let mut within_num = 0.0;
    for l in lines {
        let ([a, b], [ea, eb]) = l.line.moments();
        let p = l.line.defined_probability();
        m[0] += l.weight * a;
        m[1] += l.weight * b;
        m[2] += l.weight * p;
        e[0] += l.weight * ea;
        // the variance's error from the line's second moment about its center c and its
        // mean's: d E[(v - c)^2] + 2 |E[v] - c| d E[v]
        let off = if p > 0.0 {
            (a / p - l.line.center).abs()
        } else {
            0.0
        };
        e[1] += l.weight * (eb + 2.0 * off * ea);
        if p > 0.0 {
            // Var(v | outer) p = E[v^2 1] - E[v 1]^2 / p
            within_num += l.weight * (b - a * a / p);
        }
    }
    let defined = m[2];
    let mean = m[0] / defined;
    let variance = m[1] / defined - mean * mean;
    let risk = if speeds.is_empty() {
        Vec::new()
    } else {
        let sampled = Sampled::new(lines);
        speeds
            .iter()
            .map(|&v| {
                let (p, err) = sampled.risk(v);
                (v, p, err)
            })
            .collect()
    };
    Summary {
        mean,
        variance,
        error_mean: e[0] / defined,
        error_variance: e[1] / defined,
        defined,
        within: within_num / defined,
        risk,
    }
}

/// Every defined piece of every line sampled once on a fine grid: what the risk and the
/// quantiles read (an interpolant evaluated per speed and per bisection step was the
/// bulk of a 3-D study's time).
struct Sampled {
    /// Per piece: the probability of one cell, the piece's error tolerance on v, and
    /// the interpolant at the cells' midpoints.
    pieces: Vec<(f64, f64, Vec<f64>)>,
}

impl Sampled {
    const GRID: usize = 4000;

    fn new(lines: &[OuterLine]) -> Self {
        let pieces = lines
            .iter()
            .flat_map(|l| {
                l.line
                    .pieces
                    .iter()
                    .filter(|p| p.mean.is_some())
                    .map(move |p| {
                        let cell = l.weight * (p.upper - p.lower) / Self::GRID as f64;
                        (cell, p.error[0].max(1e-12) * 10.0, p.grid(Self::GRID))
                    })
            })
            .collect();
        Self { pieces }
    }

    /// P(v_NL <= v), and the probability of the cells where the interpolant's indicator
    /// could flip within its error or crosses v (the grid resolves a crossing to a cell).
    fn risk(&self, v: f64) -> (f64, f64) {
        let mut p = 0.0;
        let mut unsure = 0.0;
        for (cell, tol, values) in &self.pieces {
            let mut below_before: Option<bool> = None;
            for &x in values {
                if x <= v {
                    p += cell;
                }
                let crossed = below_before.is_some_and(|b| b != (x <= v));
                if (x - v).abs() <= *tol || crossed {
                    unsure += cell;
                }
                below_before = Some(x <= v);
            }
        }
        (p, unsure)
    }

    /// The quantiles of v_NL at 1, 5, 50, 95 and 99 % of the defined probability: the
    /// cells sorted by value, read off their cumulative probability.
    fn quantiles(&self, defined: f64) -> Vec<(f64, f64)> {
        let mut cells: Vec<(f64, f64)> = self
            .pieces
            .iter()
            .flat_map(|(cell, _, values)| values.iter().map(move |&v| (v, *cell)))
            .collect();
        cells.sort_by(|a, b| a.0.total_cmp(&b.0));
        [0.01, 0.05, 0.5, 0.95, 0.99]
            .iter()
            .map(|&q| {
                let target = q * defined;
                let mut sum = 0.0;
                let v = cells
                    .iter()
                    .find(|(_, c)| {
                        sum += c;
                        sum >= target
                    })
                    .or(cells.last())
                    .map_or(f64::NAN, |c| c.0);
                (q, v)
            })
            .collect()
    }
}

#[allow(clippy::too_many_arguments)]
fn assemble(
    inputs: &RandomInputs,
    base: &BogieParams,
    opts: &MultiElementOptions,
    s: usize,
    order: usize,
    lines: Vec<OuterLine>,
    summary: Summary,
    (previous, [dm, dv]): (Option<Summary>, [f64; 2]),
    evaluations: usize,
    wall_time_s: f64,
) -> MultiElementResult {
    let dist = inputs.inputs[s].distribution;
    let at = |u: f64| dist.from_uniform(u);
    let scale = |u: f64, h: f64| (at((u + h).min(1.0 - 1e-16)) - at((u - h).max(1e-16))) / 2.0;

    // The failed regions' mass, relative to the defined one, could move the mean by at
    // most that times the range of v_NL, the variance by that times its square.
    let failed: f64 = lines
        .iter()
        .map(|l| {
            l.weight
                * l.line
                    .pieces
                    .iter()
                    .filter(|p| p.label.starts_with(FAILED))
                    .map(|p| p.upper - p.lower)
                    .sum::<f64>()
        })
        .sum();
    let (lo, hi) = value_range(&lines);
    let q = failed / summary.defined;
    let v_nonlinear = Moments {
        mean: summary.mean,
        variance: summary.variance,
        std: summary.variance.sqrt(),
        error_mean: summary.error_mean + dm + q * (hi - lo),
        error_variance: summary.error_variance + dv + q * (hi - lo).powi(2),
        defined_probability: summary.defined,
        failed_probability: failed,
    };
    let risk = summary
        .risk
        .iter()
        .enumerate()
        .map(|(k, &(speed, probability, err))| RiskPoint {
            speed,
            probability,
            error: err
                + previous
                    .as_ref()
                    .map_or(0.0, |p| (p.risk[k].1 - probability).abs()),
        })
        .collect();
    let quantiles = Sampled::new(&lines).quantiles(summary.defined);
    let (boundaries, elements) = located(&lines, &at, &scale);
    let total = summary.variance;
    let sobol_split_total = if inputs.dim() == 1 {
        1.0
    } else {
        summary.within / total
    };
    MultiElementResult {
        method: "multi-element".into(),
        inputs: inputs.clone(),
        split: inputs.inputs[s].name.clone(),
        outer_order: order,
        evaluations,
        wall_time_s,
        v_nonlinear,
        sobol_split_total,
        sobol_others_closed: 1.0 - sobol_split_total,
        quantiles,
        risk,
        boundaries,
        elements,
        options: opts.clone(),
        params: base.clone(),
    }
}

/// The smallest and largest v_NL at any node.
fn value_range(lines: &[OuterLine]) -> (f64, f64) {
    lines
        .iter()
        .flat_map(|l| l.line.pieces.iter().flat_map(|p| p.values.iter().flatten()))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        })
}

/// Every line's boundaries and elements in the split input's units (`at` maps u to the
/// value, `scale` a half-width in u at u to one in the value).
fn located(
    lines: &[OuterLine],
    at: &dyn Fn(f64) -> f64,
    scale: &dyn Fn(f64, f64) -> f64,
) -> (Vec<LocatedBoundary>, Vec<Element>) {
    let mut boundaries = Vec::new();
    let mut elements = Vec::new();
    for l in lines {
        for b in &l.line.boundaries {
            boundaries.push(LocatedBoundary {
                outer_z: l.z.clone(),
                below: b.below.clone(),
                above: b.above.clone(),
                location: at(b.location),
                uncertainty: scale(b.location, b.uncertainty).abs(),
            });
        }
        for p in &l.line.pieces {
            elements.push(Element {
                outer_z: l.z.clone(),
                bounds: [at(p.lower.max(0.0)), at(p.upper.min(1.0))],
                probability: p.upper - p.lower,
                label: p.label.clone(),
                nodes: p.nodes.iter().map(|&u| at(u)).collect(),
                values: p.values.clone(),
                mean: p.mean,
                variance: p.mean.zip(p.mean_square).map(|(m, q)| q - m * m),
                converged: p.converged,
            });
        }
    }
    (boundaries, elements)
}

/// The numbers behind the figure of a one-input study: v_NL against the input, element
/// by element, with the boundaries and nodes, and the density of v_NL against a Monte
/// Carlo histogram.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MultiElementFigure {
    /// The input.
    pub split: String,
    /// Per element: its label, its interpolant on a fine grid [(x, v_NL)] and its nodes.
    pub elements: Vec<FigureElement>,
    /// The boundaries.
    pub boundaries: Vec<LocatedBoundary>,
    /// Histogram bin edges [m/s].
    pub edges: Vec<f64>,
    /// The density of v_NL from the elements [1/(m/s)] per bin.
    pub density: Vec<f64>,
    /// The Monte Carlo values' density per bin, when given.
    pub mc_density: Option<Vec<f64>>,
    /// The number of Monte Carlo values.
    pub mc_samples: usize,
    /// The multi-element mean and variance, and the Monte Carlo ones with their standard
    /// errors.
    pub mean: f64,
    /// See `mean`.
    pub variance: f64,
    /// See `mean`.
    pub mc_mean: Option<[f64; 2]>,
    /// See `mean`.
    pub mc_variance: Option<[f64; 2]>,
    /// Analyses of the multi-element study.
    pub evaluations: usize,
}

/// One element of the figure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FigureElement {
    /// Its character.
    pub label: String,
    /// Its interpolant [(x, v_NL)] on 200 points.
    pub curve: Vec<[f64; 2]>,
    /// Its nodes [(x, v_NL)].
    pub nodes: Vec<[f64; 2]>,
}

/// The figure's numbers for a one-input result, with the values of a Monte Carlo study
/// of the same input for the histogram.
pub fn figure(r: &MultiElementResult, mc: Option<&[f64]>) -> Result<MultiElementFigure> {
    if r.inputs.dim() != 1 {
        return Err(StudyError::MultiElement(
            "the multi-element figure draws one uncertain input".into(),
        ));
    }
    let dist = r.inputs.inputs[0].distribution;
    let mut elements = Vec::new();
    let mut weighted: Vec<(f64, f64)> = Vec::new();
    let mut u0 = 0.0;
    for e in r.elements.iter().filter(|e| e.mean.is_some()) {
        let values: Vec<f64> = e.values.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
        let at = |x: f64| uq::legendre::interpolate(&e.nodes, &values, x);
        const FINE: usize = 2000;
        for k in 0..FINE {
            let u = u0 + e.probability * (k as f64 + 0.5) / FINE as f64;
            weighted.push((at(dist.from_uniform(u)), e.probability / FINE as f64));
        }
        let curve = (0..200)
            .map(|k| {
                let x = e.bounds[0] + (e.bounds[1] - e.bounds[0]) * k as f64 / 199.0;
                [x, at(x)]
            })
            .collect();
        let nodes = e.nodes.iter().zip(&values).map(|(x, v)| [*x, *v]).collect();
        elements.push(FigureElement {
            label: e.label.clone(),
            curve,
            nodes,
        });
        u0 += e.probability;
    }
    let (lo, hi) = weighted
        .iter()
        .map(|w| w.0)
        .chain(mc.unwrap_or(&[]).iter().copied())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let bins = 60;
    let width = (hi - lo) / bins as f64;
    let edges: Vec<f64> = (0..=bins).map(|k| lo + width * k as f64).collect();
    let bin = |v: f64| (((v - lo) / width) as usize).min(bins - 1);
    let mut density = vec![0.0; bins];
    for (v, w) in &weighted {
        density[bin(*v)] += w / width;
    }
    let mc_density = mc.map(|values| {
        let mut d = vec![0.0; bins];
        for &v in values {
            d[bin(v)] += 1.0 / (values.len() as f64 * width);
        }
        d
    });
    let moments = mc.map(|v| {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
        let m4 = v.iter().map(|x| (x - m).powi(4)).sum::<f64>() / n;
        (
            [m, (var / n).sqrt()],
            [var, ((m4 - var * var) / n).max(0.0).sqrt()],
        )
    });
    Ok(MultiElementFigure {
        split: r.split.clone(),
        elements,
        boundaries: r.boundaries.clone(),
        edges,
        density,
        mc_density,
        mc_samples: mc.map_or(0, <[f64]>::len),
        mean: r.v_nonlinear.mean,
        variance: r.v_nonlinear.variance,
        mc_mean: moments.map(|m| m.0),
        mc_variance: moments.map(|m| m.1),
        evaluations: r.evaluations,
    })
}
