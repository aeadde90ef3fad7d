//! Why a study could not give its result, as data: each variant with the values that
//! say what went wrong, and the error it came from.

use super::inputs::InputsError;
use crate::critical::CriticalError;
use std::collections::BTreeMap;
use uq::adaptive::AdaptiveError;
use uq::engine::{CheckpointError, PlanError, ShardError};

/// Settings a study cannot run with.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptionsError {
    /// Order (SCM) out of 1..=12.
    #[error("order {0} is invalid: it must be between 1 and 12")]
    Order(usize),
    /// Level (sparse) out of 1..=4.
    #[error(
        "order {0} is invalid for the sparse grid: its level must be between 1 and 4 (the nested Genz-Keister rules have 1, 3, 9, 19 and 35 nodes)"
    )]
    Level(usize),
    /// A tensor rule too large to evaluate.
    #[error("order {order} in {dim} dimensions means {nodes} nodes; use the sparse method")]
    TooManyNodes {
        /// The order.
        order: usize,
        /// The number of uncertain inputs.
        dim: usize,
        /// (order + 1)^dim.
        nodes: usize,
    },
    /// Samples out of 2..=1e7.
    #[error("samples {0} is invalid: it must be between 2 and 1e7")]
    Samples(usize),
    /// Scrambled QMC with a count that is not a power of two.
    #[error(
        "samples {0} is invalid for scrambled QMC: it must be a power of two, e.g. {next} (2^m scrambled Sobol points are balanced, others are not; --scrambles 0 takes the plain sequence with any count)",
        next = .0.next_power_of_two()
    )]
    NotPowerOfTwo(usize),
    /// An adaptive tolerance that is not positive.
    #[error("tolerance {0} is invalid: it must be finite and positive")]
    Tolerance(f64),
    /// An adaptive node budget of zero.
    #[error("max-nodes 0 is invalid: it must be at least 1")]
    MaxNodes,
    /// A risk study on a method without an order below to estimate its error.
    #[error(
        "the risk surrogate needs --method scm or sparse (an order whose order below estimates its error)"
    )]
    RiskMethod,
    /// A risk study of order (level) below 2.
    #[error(
        "the risk surrogate needs order (level) 2 or more: the order below estimates its error (got {0})"
    )]
    RiskOrder(usize),
    /// A risk study without speeds.
    #[error("no speeds")]
    NoSpeeds,
    /// Sobol indices asked of correlated inputs.
    #[error(
        "Sobol indices need independent inputs: the variance of correlated ones does not split by parameter (remove the [correlation] table)"
    )]
    CorrelatedSobol,
    /// A Galerkin system asked of an uncertain parameter other than k6, k4, D2.
    #[error("the Galerkin system supports uncertain k6, k4, D2, not '{name}'")]
    GalerkinParameter { name: String },
    /// A Galerkin system asked of inputs that are not independent normals.
    #[error(
        "the Galerkin system needs independent normal inputs (use SCM for other distributions)"
    )]
    NotIndependentNormals,
}

/// Why a study failed.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// Settings it cannot run with.
    #[error(transparent)]
    Options(#[from] OptionsError),
    /// Its random inputs.
    #[error(transparent)]
    Inputs(#[from] InputsError),
    /// One point's critical speeds (where a failure ends the study).
    #[error(transparent)]
    Critical(#[from] CriticalError),
    /// Its design.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// Its checkpoint directory.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// Shard parts that do not make up one plan.
    #[error(transparent)]
    Shard(#[from] ShardError),
    /// A reliability method's failure at a speed.
    #[error("{0}")]
    Reliability(String),
    /// A multi-element study could not be resolved.
    #[error("{0}")]
    MultiElement(String),
    /// The plan's JSON, for its digest.
    #[error("the plan as JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// Points whose analysis failed, without `--allow-failures`.
    #[error(
        "{failed} of {points} points failed; the first, point {index} at {params:?}: {reason} (rerun with --allow-failures to exclude failed points)"
    )]
    FailedPoints {
        /// How many failed.
        failed: usize,
        /// Of how many.
        points: usize,
        /// The first failed point's index.
        index: usize,
        /// Its parameter values.
        params: BTreeMap<String, f64>,
        /// Why it failed.
        reason: String,
    },
    /// Values that do not match the plan's points.
    #[error("{values} values for {points} points")]
    ValueCount { values: usize, points: usize },
    /// An adaptive study has no plan.
    #[error("an adaptive study has no plan to assemble (studies::study::run_adaptive)")]
    AdaptiveHasNoPlan,
    /// Every collocation node failed.
    #[error("every collocation node failed")]
    AllNodesFailed,
    /// Sparse-grid nodes failed; the projection needs every one.
    #[error(
        "{failed} of {nodes} sparse-grid nodes failed; the sparse projection needs every node (use --method scm with --allow-failures)"
    )]
    SparseNodesFailed { failed: usize, nodes: usize },
    /// Fewer than two samples of a replicate succeeded.
    #[error("fewer than 2 successful samples")]
    TooFewSamples,
    /// A convergence study with no order.
    #[error("no SCM order computed")]
    NoOrder,
    /// A shard part of another plan.
    #[error(
        "shard {shard}/{shards} belongs to a different plan (its plan differs from shard {first}/{first_of}'s)"
    )]
    OtherPlan {
        shard: usize,
        shards: usize,
        first: usize,
        first_of: usize,
    },
    /// The adaptive grid failed.
    #[error("the adaptive grid: {0}")]
    Adaptive(Box<AdaptiveError<StudyError>>),
    /// A realization of the stochastic transient failed.
    #[error("realization at z = {z:?}: {source}")]
    Realization {
        /// The point.
        z: Vec<f64>,
        /// The integrator's error.
        source: continuation::Error,
    },
    /// The Galerkin system's integration failed.
    #[error("integrating the Galerkin system: {source}")]
    Galerkin {
        /// The integrator's error.
        source: continuation::Error,
    },
    /// The progress bar's template.
    #[error("progress bar template: {0}")]
    Progress(String),
}

/// Results of the studies.
pub type Result<T> = std::result::Result<T, StudyError>;
