//! Where the nodes of a study come from: tensor Gauss-Hermite collocation, a nested
//! (Genz-Keister) Smolyak sparse grid, seeded Monte Carlo, or Sobol quasi-Monte Carlo
//! (Owen-scrambled replicates or the plain sequence), all in standard normal
//! coordinates.

use crate::cubature::{Family, isotropic_set, smolyak, tensor_rule};
use crate::sampling::{monte_carlo, sobol_normal, sobol_scrambled_normal};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The UQ method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Stochastic collocation on the tensor Gauss-Hermite rule with order + 1 points per
    /// dimension, chaos of degree <= order in each variable.
    Scm,
    /// Smolyak sparse grid of level `order` (1 to 4) on the nested Genz-Keister rules,
    /// the chaos by the sparse pseudo-spectral projection.
    Sparse,
    /// Monte Carlo with `samples` seeded pseudo-random points.
    Mc,
    /// Quasi-Monte Carlo with `samples` Sobol points: `scrambles` Owen-scrambled
    /// replicates (from the origin; `samples` a power of two), or with `scrambles` = 0
    /// the plain sequence after the origin (any count, the paper's way).
    Qmc,
    /// The dimension-adaptive nested sparse grid (`crate::adaptive`): it chooses its
    /// nodes from the values as it goes, so it has no plan of nodes.
    Adaptive,
}

impl Method {
    /// The method as people write it: "SCM", "sparse grid", "MC", "QMC".
    pub fn title(self) -> &'static str {
        match self {
            Method::Scm => "SCM",
            Method::Sparse => "sparse grid",
            Method::Mc => "MC",
            Method::Qmc => "QMC",
            Method::Adaptive => "adaptive sparse grid",
        }
    }

    /// Whether the method projects onto a chaos (collocation, sparse grid) rather than
    /// sampling.
    pub fn is_spectral(self) -> bool {
        matches!(self, Method::Scm | Method::Sparse | Method::Adaptive)
    }
}

/// How the nodes are chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// The method.
    pub method: Method,
    /// Order (SCM) or level (sparse).
    pub order: usize,
    /// Samples (MC, QMC; per replicate for randomized QMC).
    pub samples: usize,
    /// Seed of MC and of the QMC shifts.
    pub seed: u64,
    /// Owen-scrambled QMC replicates (0: the plain Sobol sequence).
    pub scrambles: usize,
}

/// A design that cannot be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    /// Sampling needs at least two samples for a variance.
    #[error("sampling needs at least 2 samples, got {0}")]
    TooFewSamples(usize),
    /// No uncertain input.
    #[error("a study needs at least one uncertain input")]
    NoInputs,
    /// Scrambled QMC with a count that is not a power of two.
    #[error(
        "scrambled QMC needs a power of two of samples, got {0}: 2^m scrambled Sobol points are balanced, others are not (use {next}, or --scrambles 0 for the plain sequence)",
        next = .0.next_power_of_two()
    )]
    NotPowerOfTwo(usize),
    /// The adaptive grid has no plan.
    #[error(
        "the adaptive sparse grid chooses its nodes as it goes: it has no plan to write, shard or checkpoint"
    )]
    Adaptive,
}

/// The nodes of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct Nodes {
    /// Standard normal coordinates, in evaluation order.
    pub points: Vec<Vec<f64>>,
    /// Cubature weights, or 1/M for sampling.
    pub weights: Vec<f64>,
    /// Index ranges [start, end) of the randomized-QMC replicates (one range otherwise).
    pub groups: Vec<(usize, usize)>,
}

/// The nodes of `design` in `d` dimensions.
pub fn nodes(d: usize, design: &Design) -> Result<Nodes, PlanError> {
    if d == 0 {
        return Err(PlanError::NoInputs);
    }
    Ok(match design.method {
        Method::Adaptive => return Err(PlanError::Adaptive),
        Method::Scm | Method::Sparse => {
            let rule = if design.method == Method::Scm {
                tensor_rule(d, design.order + 1)
            } else {
                smolyak(
                    Family::GenzKeister,
                    &isotropic_set(Family::GenzKeister, d, design.order),
                )
            };
            let n = rule.nodes.len();
            Nodes {
                points: rule.nodes,
                weights: rule.weights,
                groups: vec![(0, n)],
            }
        }
        Method::Mc | Method::Qmc => {
            if design.samples < 2 {
                return Err(PlanError::TooFewSamples(design.samples));
            }
            if design.method == Method::Qmc
                && design.scrambles > 0
                && !design.samples.is_power_of_two()
            {
                return Err(PlanError::NotPowerOfTwo(design.samples));
            }
            let replicates = if design.method == Method::Qmc {
                design.scrambles.max(1)
            } else {
                1
            };
            let mut points = Vec::new();
            let mut groups = Vec::new();
            for r in 0..replicates {
                let z = match design.method {
                    Method::Mc => monte_carlo(d, design.samples, design.seed),
                    _ if design.scrambles > 0 => {
                        sobol_scrambled_normal(d, design.samples, design.seed, r as u64)
                    }
                    _ => sobol_normal(d, design.samples),
                };
                groups.push((points.len(), points.len() + z.len()));
                points.extend(z);
            }
            let weights = vec![1.0 / points.len() as f64; points.len()];
            Nodes {
                points,
                weights,
                groups,
            }
        }
    })
}
