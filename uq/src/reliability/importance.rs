//! Importance sampling of P(g(u) <= 0) with the sampling density centred at the design
//! points: q(u) = (1/K) sum_k phi(u - u*_k), sample i drawn from centre i mod K. The
//! estimate is the mean of w I over the samples, w = phi(u) / q(u), I = 1 where g <= 0;
//! samples are drawn in batches (evaluated in parallel) until the estimate's coefficient
//! of variation sd(w I) / (sqrt(N) mean) falls to the target, or the sample budget is
//! spent. The interval is the normal one at `z` standard errors (lower end at least 0).

use super::{LimitState, ReliabilityError, dot};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Options of importance sampling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImportanceOptions {
    /// Stop when the estimate's coefficient of variation is at most this.
    pub target_cov: f64,
    /// Samples per batch (the stopping rule is checked after each).
    pub batch: usize,
    /// Largest number of samples.
    pub max_samples: usize,
    /// The seed of the samples.
    pub seed: u64,
    /// The interval's half-width in standard errors (1.96: 95 %).
    pub z: f64,
}

impl Default for ImportanceOptions {
    fn default() -> Self {
        Self {
            target_cov: 0.05,
            batch: 100,
            max_samples: 20_000,
            seed: 1,
            z: 1.96,
        }
    }
}

/// An importance-sampling estimate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImportanceSampling {
    /// The estimated probability.
    pub value: f64,
    /// The interval's lower end.
    pub lower: f64,
    /// The interval's upper end.
    pub upper: f64,
    /// The estimate's coefficient of variation.
    pub cov: f64,
    /// Samples drawn (evaluations of g).
    pub samples: usize,
    /// Samples in the failure domain.
    pub failures: usize,
    /// Whether the target coefficient of variation was reached.
    pub converged: bool,
}

/// P(g <= 0) by importance sampling centred at `centres` (the design points).
pub fn importance_sampling(
    g: &dyn LimitState,
    centres: &[Vec<f64>],
    opts: &ImportanceOptions,
) -> Result<ImportanceSampling, ReliabilityError> {
    let n = g.dim();
    if centres.is_empty() || centres.iter().any(|c| c.len() != n) {
        return Err(ReliabilityError::InvalidArgument(format!(
            "importance sampling needs at least one centre of {n} components"
        )));
    }
    if opts.batch == 0
        || opts.max_samples == 0
        || opts.target_cov.is_nan()
        || opts.target_cov <= 0.0
    {
        return Err(ReliabilityError::InvalidArgument(
            "importance sampling needs a positive batch, sample budget and target".into(),
        ));
    }
    let k = centres.len();
    let log_k = (k as f64).ln();
    let (mut sum, mut sum_sq, mut drawn, mut failures) = (0.0, 0.0, 0usize, 0usize);
    let mut result = None;
    while drawn < opts.max_samples {
        let count = opts.batch.min(opts.max_samples - drawn);
        let normals = crate::sampling::monte_carlo_range(n, drawn, count, opts.seed);
        let batch: Vec<Result<(f64, bool), ReliabilityError>> = normals
            .into_par_iter()
            .enumerate()
            .map(|(j, z)| {
                let centre = &centres[(drawn + j) % k];
                let u: Vec<f64> = centre.iter().zip(&z).map(|(c, z)| c + z).collect();
                let failed = g.value(&u).map_err(|source| ReliabilityError::Model {
                    u: u.clone(),
                    source,
                })? <= 0.0;
                // log phi(u) - log q(u), the normal constants cancelling.
                let log_q = log_sum_exp(centres.iter().map(|c| {
                    let d: Vec<f64> = u.iter().zip(c).map(|(a, b)| a - b).collect();
                    -0.5 * dot(&d, &d)
                })) - log_k;
                Ok(((-0.5 * dot(&u, &u) - log_q).exp(), failed))
            })
            .collect();
        for outcome in batch {
            let (w, failed) = outcome?;
            if failed {
                sum += w;
                sum_sq += w * w;
                failures += 1;
            }
        }
        drawn += count;
        let mean = sum / drawn as f64;
        let variance = (sum_sq / drawn as f64 - mean * mean).max(0.0) / drawn as f64;
        let se = variance.sqrt();
        let cov = if mean > 0.0 { se / mean } else { f64::INFINITY };
        let converged = failures > 0 && cov <= opts.target_cov;
        result = Some(ImportanceSampling {
            value: mean,
            lower: (mean - opts.z * se).max(0.0),
            upper: mean + opts.z * se,
            cov,
            samples: drawn,
            failures,
            converged,
        });
        if converged {
            break;
        }
    }
    Ok(result.expect("at least one batch"))
}

fn log_sum_exp(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    max + v.iter().map(|x| (x - max).exp()).sum::<f64>().ln()
}
