//! Spectral estimates of the critical speeds on the three kinds of grid: the tensor
//! Gauss-Hermite rule (SCM), the isotropic nested sparse grid and the dimension-adaptive
//! one, all evaluating through one cache of computed points, so that grids sharing
//! nodes (the nested ones) pay for each node once; and the table of node counts against
//! accuracy that compares them (`bifur grids`).

use super::evaluate::evaluate_points;
use super::inputs::RandomInputs;
use super::plan::StudyOptions;
use crate::model::BogieParams;
use anyhow::Result;
use serde::{Deserialize, Serialize};
use uq::adaptive::{AdaptiveOptions, AdaptiveResult, adaptive};
use uq::chaos::Chaos;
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
    table: NodeTable,
    /// Points computed (not read from the cache).
    pub evaluations: usize,
}

impl<'a> SpeedCache<'a> {
    /// An empty cache.
    pub fn new(inputs: &'a RandomInputs, base: &'a BogieParams, options: &'a StudyOptions) -> Self {
        Self {
            inputs,
            base,
            options,
            table: NodeTable::new(),
            evaluations: 0,
        }
    }

    /// [v_L, v_NL] at each point, computing the ones not yet known in one parallel batch
    /// (with a progress bar labelled `label`, or silently).
    pub fn speeds(&mut self, points: &[Vec<f64>], label: Option<&str>) -> Result<Vec<Vec<f64>>> {
        let mut missing: Vec<Vec<f64>> = Vec::new();
        let mut seen = NodeTable::new();
        for z in points {
            if !self.table.contains(z) && !seen.contains(z) {
                seen.insert(z, Vec::new());
                missing.push(z.clone());
            }
        }
        if !missing.is_empty() {
            let v = evaluate_points(self.inputs, self.base, self.options, &missing, label)?;
            self.evaluations += missing.len();
            for (z, s) in missing.iter().zip(v) {
                self.table.insert(z, vec![s.v_linear, s.v_nonlinear]);
            }
        }
        Ok(points
            .iter()
            .map(|z| vec![self.table.get(z, 0), self.table.get(z, 1)])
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
    let table = &cache.table;
    let chaos = [0, 1].map(|k| pseudo_spectral(Family::GenzKeister, &set, &|z| table.get(z, k)));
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
    let mut eval = |batch: &[Vec<f64>]| -> Result<Vec<Vec<f64>>, String> {
        let r = cache.speeds(batch, None).map_err(|e| format!("{e:#}"));
        done += batch.len();
        if last.elapsed().as_secs_f64() > 5.0 {
            eprintln!("adaptive grid: {done} nodes so far");
            last = std::time::Instant::now();
        }
        r
    };
    let r = adaptive(Family::GenzKeister, d, 2, opts, &mut eval).map_err(anyhow::Error::msg)?;
    let e = estimate(
        "adaptive",
        format!("{:.0e}", opts.tolerance),
        r.nodes.len(),
        &r.chaos,
    );
    Ok((e, r))
}
