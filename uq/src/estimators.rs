//! Sample estimators (the paper's eq. 5): mean, unbiased variance and their standard
//! errors.

use serde::{Deserialize, Serialize};

/// Sample statistics of M values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampleStats {
    /// Number of values.
    pub count: usize,
    /// Sample mean.
    pub mean: f64,
    /// Unbiased sample variance (divisor M - 1).
    pub variance: f64,
    /// Standard error of the mean, sqrt(variance / M).
    pub std_error_mean: f64,
    /// Standard error of the variance, sqrt((m4 - variance^2 (M - 3)/(M - 1)) / M), with
    /// m4 the fourth central sample moment.
    pub std_error_variance: f64,
}

/// The statistics of `values` (at least two).
pub fn sample_stats(values: &[f64]) -> SampleStats {
    let m = values.len() as f64;
    let mean = values.iter().sum::<f64>() / m;
    let ss: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
    let variance = ss / (m - 1.0);
    let m4 = values.iter().map(|v| (v - mean).powi(4)).sum::<f64>() / m;
    let var_of_var = (m4 - variance * variance * (m - 3.0) / (m - 1.0)) / m;
    SampleStats {
        count: values.len(),
        mean,
        variance,
        std_error_mean: (variance / m).sqrt(),
        std_error_variance: var_of_var.max(0.0).sqrt(),
    }
}

/// The variance of a randomized quasi-Monte Carlo replicate: the divisor M, not M - 1.
/// Each scrambled point is uniform, so E[(1/M) sum (x - mean)^2] = sigma^2 - Var(mean);
/// for independent points Var(mean) = sigma^2/M, which the divisor M - 1 corrects, but a
/// scrambled net's mean varies far less (o(1/M)), so that correction would bias the
/// estimate up by 1/(M - 1) (0.4 % at 256 points; measured in the sampling tests).
pub fn net_variance(values: &[f64]) -> f64 {
    let m = values.len() as f64;
    let mean = values.iter().sum::<f64>() / m;
    values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / m
}

/// The Wilson score interval of a proportion: `k` successes in `n` trials, `z` standard
/// normal quantiles wide (1.96: 95 %). Unlike the normal approximation it stays inside
/// [0, 1] and is not empty at k = 0 or k = n, where the risks of interest sit.
pub fn wilson_interval(k: usize, n: usize, z: f64) -> (f64, f64) {
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The order-statistic interval of the p-quantile of `sorted` values (ascending): the
/// values at ranks n p -+ z sqrt(n p (1 - p)) (clamped), a distribution-free interval of
/// about the normal coverage of z.
pub fn quantile_interval(sorted: &[f64], p: f64, z: f64) -> (f64, f64, f64) {
    let n = sorted.len();
    let at = |r: f64| sorted[(r.floor().max(0.0) as usize).min(n - 1)];
    let centre = n as f64 * p;
    let half = z * (n as f64 * p * (1.0 - p)).sqrt();
    (at(centre - half), at(centre), at(centre + half))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::monte_carlo;

    /// Published Wilson intervals (z = 1.96): 0 of 10 gives [0, 0.2775], 5 of 10
    /// [0.2366, 0.7634], 1 of 1000 [0.000177, 0.00565].
    #[test]
    fn wilson_intervals_match_published_values() {
        let close = |a: (f64, f64), b: (f64, f64), tol: f64| {
            (a.0 - b.0).abs() < tol && (a.1 - b.1).abs() < tol
        };
        assert!(close(wilson_interval(0, 10, 1.96), (0.0, 0.2775), 1e-4));
        assert!(close(wilson_interval(5, 10, 1.96), (0.2366, 0.7634), 1e-4));
        assert!(close(
            wilson_interval(1, 1000, 1.96),
            (0.000177, 0.00565),
            1e-5
        ));
        let v: Vec<f64> = (0..1000).map(|i| i as f64).collect();
        let (lo, q, hi) = quantile_interval(&v, 0.5, 1.96);
        assert_eq!(q, 500.0);
        assert!(lo < q && hi > q && (hi - lo - 62.0).abs() < 2.0);
    }

    #[test]
    fn closed_form_small_sample() {
        let s = sample_stats(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.mean, 2.5);
        assert!((s.variance - 5.0 / 3.0).abs() < 1e-15);
        assert!((s.std_error_mean - (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
    }

    /// For normal data the standard errors approach sigma / sqrt(M) and
    /// sigma^2 sqrt(2 / (M - 1)); the observed spread of 200 replicate means and variances
    /// matches them within 15 % (the sampling error of a spread from 200 replicates is
    /// about 5 %).
    #[test]
    fn standard_errors_match_closed_forms() {
        let (m, reps, sigma) = (100, 200, 3.0);
        let mut means = Vec::new();
        let mut vars = Vec::new();
        let mut se = Vec::new();
        for r in 0..reps {
            let x: Vec<f64> = monte_carlo(1, m, 1000 + r)
                .into_iter()
                .map(|z| 5.0 + sigma * z[0])
                .collect();
            let s = sample_stats(&x);
            means.push(s.mean);
            vars.push(s.variance);
            se.push((s.std_error_mean, s.std_error_variance));
        }
        let spread = |v: &[f64]| sample_stats(v).variance.sqrt();
        let se_mean_closed = sigma / (m as f64).sqrt();
        let se_var_closed = sigma * sigma * (2.0 / (m as f64 - 1.0)).sqrt();
        assert!((spread(&means) / se_mean_closed - 1.0).abs() < 0.15);
        assert!((spread(&vars) / se_var_closed - 1.0).abs() < 0.15);
        let avg_se_mean = se.iter().map(|s| s.0).sum::<f64>() / reps as f64;
        let avg_se_var = se.iter().map(|s| s.1).sum::<f64>() / reps as f64;
        assert!((avg_se_mean / se_mean_closed - 1.0).abs() < 0.05);
        assert!((avg_se_var / se_var_closed - 1.0).abs() < 0.15);
    }
}
