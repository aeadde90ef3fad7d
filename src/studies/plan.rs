//! The plan of a study: its settings (everything that changes a number: method, sizes,
//! seed, the branch and window options of each critical speed, the retry policy),
//! validated here, and the points with their weights. One digest identifies it.

use super::error::{OptionsError, Result};
use super::inputs::RandomInputs;
use super::quantity::RetryPolicy;
use crate::critical::{BranchOptions, CriticalOptions};
use crate::model::BogieParams;
use serde::{Deserialize, Serialize};
pub use uq::engine::Method;
use uq::engine::{Design, nodes};

/// Settings of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyOptions {
    /// The method.
    pub method: Method,
    /// Order (SCM) or level (sparse).
    pub order: usize,
    /// Number of samples (MC, QMC; per replicate for scrambled QMC).
    pub samples: usize,
    /// Seed of MC and of the QMC shifts.
    pub seed: u64,
    /// Owen-scrambled QMC replicates, each of `samples` points (a power of two); 0: the
    /// plain Sobol sequence after the origin, any count (the paper's way).
    pub scrambles: usize,
    /// Exclude failed points instead of stopping.
    pub allow_failures: bool,
    /// How each critical speed is computed.
    pub branch: BranchOptions,
    /// Where the critical speeds are looked for (the speed window).
    #[serde(default)]
    pub critical: CriticalOptions,
    /// How a failed point is retried.
    #[serde(default)]
    pub retry: RetryPolicy,
    /// Start each point's v_NL from its neighbour's folds (see
    /// `crate::critical::warm`); false traces every branch from its Hopf point.
    #[serde(default = "yes")]
    pub warm_start: bool,
    /// The adaptive grid's tolerance and node budget (method adaptive).
    #[serde(default)]
    pub adaptive: uq::adaptive::AdaptiveOptions,
}

fn yes() -> bool {
    true
}

impl Default for StudyOptions {
    fn default() -> Self {
        Self {
            method: Method::Scm,
            order: 4,
            samples: 500,
            seed: 1,
            scrambles: Self::QMC_SCRAMBLES,
            allow_failures: false,
            branch: BranchOptions::fold_search(),
            critical: CriticalOptions::default(),
            retry: RetryPolicy::default(),
            warm_start: true,
            adaptive: uq::adaptive::AdaptiveOptions::default(),
        }
    }
}

impl StudyOptions {
    /// The default number of scrambled QMC replicates.
    pub const QMC_SCRAMBLES: usize = 8;

    /// The default number of samples: 500 for Monte Carlo (the paper's), 256 per
    /// replicate for QMC (a power of two; the paper's 250 unscrambled points sit 4-5 %
    /// low in the variance, see `uq::sampling`).
    pub fn default_samples(method: Method) -> usize {
        match method {
            Method::Qmc => 256,
            _ => 500,
        }
    }

    /// The largest tensor rule a study evaluates.
    pub const MAX_TENSOR_NODES: usize = 20_000;

    /// Checks the sizes for `dim` uncertain inputs: order (level) 1-12, at most
    /// [`StudyOptions::MAX_TENSOR_NODES`] tensor nodes, 2 to 1e7 samples.
    pub fn validate(&self, dim: usize) -> std::result::Result<(), OptionsError> {
        if self.method == Method::Adaptive {
            let t = self.adaptive.tolerance;
            if !(t.is_finite() && t > 0.0) {
                return Err(OptionsError::Tolerance(t));
            }
            if self.adaptive.max_nodes == 0 {
                return Err(OptionsError::MaxNodes);
            }
        } else if self.method.is_spectral() {
            if self.method == Method::Sparse && !(1..=4).contains(&self.order) {
                return Err(OptionsError::Level(self.order));
            }
            if self.order == 0 || self.order > 12 {
                return Err(OptionsError::Order(self.order));
            }
            let nodes = (self.order + 1).saturating_pow(dim as u32);
            if self.method == Method::Scm && nodes > Self::MAX_TENSOR_NODES {
                return Err(OptionsError::TooManyNodes {
                    order: self.order,
                    dim,
                    nodes,
                });
            }
        } else if !(2..=10_000_000).contains(&self.samples) {
            return Err(OptionsError::Samples(self.samples));
        } else if self.method == Method::Qmc
            && self.scrambles > 0
            && !self.samples.is_power_of_two()
        {
            return Err(OptionsError::NotPowerOfTwo(self.samples));
        }
        Ok(())
    }
}

/// The points of a study and everything needed to combine their values: the unit of
/// work that checkpointing, sharding and merging pass around.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyPlan {
    /// The settings.
    pub options: StudyOptions,
    /// The uncertain inputs.
    pub inputs: RandomInputs,
    /// The parameters around which they vary.
    pub base: BogieParams,
    /// The points (standard normal coordinates), in evaluation order.
    pub points: Vec<Vec<f64>>,
    /// Their weights (cubature weights, or 1/M).
    pub weights: Vec<f64>,
    /// Index ranges [start, end) of the randomized-QMC replicates (one range otherwise).
    pub groups: Vec<(usize, usize)>,
}

/// The points of a study.
pub fn plan_study(
    inputs: &RandomInputs,
    base: &BogieParams,
    opts: &StudyOptions,
) -> Result<StudyPlan> {
    opts.validate(inputs.dim())?;
    let design = Design {
        method: opts.method,
        order: opts.order,
        samples: opts.samples,
        seed: opts.seed,
        scrambles: opts.scrambles,
    };
    let uq::engine::Nodes {
        points,
        weights,
        groups,
    } = nodes(inputs.dim(), &design)?;
    Ok(StudyPlan {
        options: opts.clone(),
        inputs: inputs.clone(),
        base: base.clone(),
        points,
        weights,
        groups,
    })
}

/// The plan's identity (the `uq` engine's digest of its JSON), shared by checkpoints and
/// shard parts.
pub fn plan_digest(plan: &StudyPlan) -> Result<String> {
    Ok(uq::engine::digest(plan)?)
}
