//! Weighted moments of a family of series (trajectories at quadrature nodes or samples).

/// Weighted mean and variance of trajectories (weights summing to 1; `unbiased` uses the
/// M / (M - 1) correction of equal-weight samples).
pub fn weighted_moments(
    runs: &[Vec<f64>],
    weights: &[f64],
    unbiased: bool,
) -> (Vec<f64>, Vec<f64>) {
    let n = runs.first().map_or(0, |r| r.len());
    let m = runs.len() as f64;
    let mut mean = vec![0.0; n];
    let mut var = vec![0.0; n];
    for (r, w) in runs.iter().zip(weights) {
        for i in 0..n {
            mean[i] += w * r[i];
        }
    }
    for (r, w) in runs.iter().zip(weights) {
        for i in 0..n {
            var[i] += w * (r[i] - mean[i]).powi(2);
        }
    }
    if unbiased && m > 1.0 {
        var.iter_mut().for_each(|v| *v *= m / (m - 1.0));
    }
    (mean, var)
}
