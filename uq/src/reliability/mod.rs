//! Structural-reliability methods on a limit state g(u) in the standard normal space of
//! the inputs' isoprobabilistic transform, failure where g(u) <= 0:
//!
//! - [`form`]: the design point (the failure domain's closest point to the origin) by
//!   the improved Hasofer-Lind-Rackwitz-Fiessler iteration, the reliability index beta,
//!   the first-order probability Phi(-beta) and the importance factors; from several
//!   starts, every design point found;
//! - [`sorm`]: second-order corrections from the limit state's principal curvatures at
//!   the design point (Breitung; Hohenbichler-Rackwitz);
//! - [`importance`]: importance sampling centred at the design points (a mixture for
//!   several), to a target coefficient of variation, with a 95 % interval.
//!
//! The model is a [`LimitState`]: its value and its gradient in u. Nothing here knows
//! what g computes.

pub mod form;
pub mod importance;
pub mod sorm;

pub use form::{DesignPoint, FormOptions, design_points, form};
pub use importance::{ImportanceOptions, ImportanceSampling, importance_sampling};
pub use sorm::{Sorm, sorm};

use thiserror::Error;

/// A model's failure, as its message.
pub type ModelError = Box<dyn std::error::Error + Send + Sync>;

/// A limit state g in the standard normal space: failure where g(u) <= 0. `Sync`, so
/// that samples are evaluated in parallel; a model that keeps warm starts keeps them
/// behind a lock.
pub trait LimitState: Sync {
    /// The dimension of u.
    fn dim(&self) -> usize;

    /// g(u).
    fn value(&self, u: &[f64]) -> Result<f64, ModelError>;

    /// g(u) and its gradient dg/du.
    fn value_gradient(&self, u: &[f64]) -> Result<(f64, Vec<f64>), ModelError>;
}

/// Failures of the reliability methods.
#[derive(Debug, Error)]
pub enum ReliabilityError {
    /// The model failed at u.
    #[error("the limit state failed at u = {u:?}: {source}")]
    Model {
        /// Where.
        u: Vec<f64>,
        /// Why.
        source: ModelError,
    },
    /// The FORM iteration did not converge.
    #[error(
        "FORM did not converge in {iterations} iterations (the last step {step:.3e}, g = {g:.3e}; tolerances {step_tol:e} and {g_tol:e})"
    )]
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// Length of the last step in u.
        step: f64,
        /// g at the last iterate.
        g: f64,
        /// The step tolerance.
        step_tol: f64,
        /// The tolerance on |g| (relative to |g(origin)|).
        g_tol: f64,
    },
    /// The gradient vanished or is not finite.
    #[error("the limit state's gradient is {norm:e} at u = {u:?}: no search direction")]
    BadGradient {
        /// Where.
        u: Vec<f64>,
        /// Its norm.
        norm: f64,
    },
    /// An argument out of range.
    #[error("{0}")]
    InvalidArgument(String),
}

pub(crate) fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

pub(crate) fn standard_normal_cdf(x: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    Normal::standard().cdf(x)
}

/// Evaluations with the point attached to a failure.
pub(crate) fn value_gradient(
    g: &dyn LimitState,
    u: &[f64],
) -> Result<(f64, Vec<f64>), ReliabilityError> {
    g.value_gradient(u)
        .map_err(|source| ReliabilityError::Model {
            u: u.to_vec(),
            source,
        })
}
