//! The data of the paper's Figs. 4-6 (left: SCM mean and variance of v_NL against the
//! order, with the Monte Carlo estimate and its confidence band; right: histograms of
//! direct Monte Carlo values against samples of the chaos surrogate).

use super::error::{Result, StudyError};
use super::inputs::{Preset, RandomInputs};
use super::study::{Method, StudyOptions, run_study};
use crate::model::BogieParams;
use serde::{Deserialize, Serialize};
use uq::sampling::monte_carlo;

/// SCM at one order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConvergencePoint {
    /// Order N ((N + 1)^d nodes).
    pub order: usize,
    /// Nodes evaluated.
    pub evaluations: usize,
    /// Mean of v_NL [m/s].
    pub mean: f64,
    /// Variance of v_NL [(m/s)^2].
    pub variance: f64,
}

/// The Monte Carlo reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McReference {
    /// Samples.
    pub samples: usize,
    /// Mean [m/s].
    pub mean: f64,
    /// Variance [(m/s)^2].
    pub variance: f64,
    /// Standard error of the mean.
    pub std_error_mean: f64,
    /// Standard error of the variance.
    pub std_error_variance: f64,
}

/// A histogram of two samples on common bins (densities integrate to 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Histograms {
    /// Bin edges [m/s].
    pub edges: Vec<f64>,
    /// Density of the direct MC values [1/(m/s)].
    pub mc_density: Vec<f64>,
    /// Density of the surrogate samples [1/(m/s)].
    pub surrogate_density: Vec<f64>,
    /// Number of surrogate samples.
    pub surrogate_samples: usize,
}

/// One of Figs. 4-6.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UqFigure {
    /// The uncertain parameters.
    pub params: Vec<String>,
    /// SCM by order.
    pub scm: Vec<ConvergencePoint>,
    /// Monte Carlo reference.
    pub mc: McReference,
    /// The histograms.
    pub histograms: Histograms,
    /// The parameters around which the inputs vary.
    #[serde(default)]
    pub base: BogieParams,
}

fn density(values: &[f64], edges: &[f64]) -> Vec<f64> {
    let nb = edges.len() - 1;
    let (lo, hi) = (edges[0], edges[nb]);
    let width = (hi - lo) / nb as f64;
    let mut counts = vec![0.0; nb];
    for &v in values {
        if v >= lo && v <= hi {
            let b = (((v - lo) / width) as usize).min(nb - 1);
            counts[b] += 1.0;
        }
    }
    let n = values.len() as f64;
    counts.iter().map(|c| c / (n * width)).collect()
}

/// Computes the figure's data for the uncertain parameters `names`.
pub fn uq_figure(
    base: &BogieParams,
    names: &[&str],
    max_order: usize,
    mc_samples: usize,
    surrogate_samples: usize,
    seed: u64,
) -> Result<UqFigure> {
    let inputs = RandomInputs::preset(names, Preset::IndependentSides)?;
    let mut scm = Vec::new();
    let mut last = None;
    for order in 1..=max_order {
        let r = run_study(
            &inputs,
            base,
            &StudyOptions {
                method: Method::Scm,
                order,
                ..StudyOptions::default()
            },
        )?;
        scm.push(ConvergencePoint {
            order,
            evaluations: r.evaluations,
            mean: r.v_nonlinear.mean,
            variance: r.v_nonlinear.variance,
        });
        last = r.chaos;
    }
    let mc = run_study(
        &inputs,
        base,
        &StudyOptions {
            method: Method::Mc,
            samples: mc_samples,
            seed,
            ..StudyOptions::default()
        },
    )?;
    let mc_values: Vec<f64> = mc.nodes.iter().filter_map(|n| n.v_nonlinear).collect();
    let chaos = last.map(|[_, nl]| nl).ok_or(StudyError::NoOrder)?;
    let surrogate: Vec<f64> = monte_carlo(inputs.dim(), surrogate_samples, seed.wrapping_add(7919))
        .iter()
        .map(|z| chaos.eval(z))
        .collect();
    let mut sorted = surrogate.clone();
    sorted.sort_by(f64::total_cmp);
    let q = |p: f64| sorted[((sorted.len() - 1) as f64 * p) as usize];
    let (lo, hi) = (
        q(0.0005).min(mc_values.iter().copied().fold(f64::INFINITY, f64::min)),
        q(0.9995).max(mc_values.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
    );
    let nb = 40;
    let edges: Vec<f64> = (0..=nb)
        .map(|i| lo + (hi - lo) * i as f64 / nb as f64)
        .collect();
    Ok(UqFigure {
        base: base.clone(),
        params: inputs.names(),
        scm,
        mc: McReference {
            samples: mc.evaluations,
            mean: mc.v_nonlinear.mean,
            variance: mc.v_nonlinear.variance,
            std_error_mean: mc.v_nonlinear.std_error_mean.unwrap_or(f64::NAN),
            std_error_variance: mc.v_nonlinear.std_error_variance.unwrap_or(f64::NAN),
        },
        histograms: Histograms {
            mc_density: density(&mc_values, &edges),
            surrogate_density: density(&surrogate, &edges),
            edges,
            surrogate_samples,
        },
    })
}
