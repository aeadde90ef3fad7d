//! Hermite polynomial chaos by discrete projection (the stochastic collocation method,
//! the paper's eq. 12): f(Z) ~ sum_alpha c_alpha Psi_alpha(Z) with
//! Psi_alpha = prod_i He_{alpha_i}(Z_i), gamma_alpha = prod_i alpha_i!, and
//! c_alpha = sum_q w_q f(z_q) Psi_alpha(z_q) / gamma_alpha over a cubature rule.
//! Moments and Sobol sensitivity indices follow from the coefficients.

use crate::cubature::Cubature;
use crate::hermite::{hermite_norm, hermite_values};
use serde::{Deserialize, Serialize};

/// A polynomial chaos expansion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Chaos {
    /// Multi-indices alpha (alpha = 0 first).
    pub indices: Vec<Vec<usize>>,
    /// Coefficients c_alpha.
    pub coefficients: Vec<f64>,
}

/// The basis values Psi_alpha(z) for every alpha in `indices`.
pub fn basis_values(indices: &[Vec<usize>], z: &[f64]) -> Vec<f64> {
    let max_degree = indices.iter().flatten().copied().max().unwrap_or(0);
    let h = hermite_table(z, max_degree);
    indices.iter().map(|a| psi(a, &h)).collect()
}

/// gamma_alpha = E[Psi_alpha^2] = prod alpha_i!.
pub fn basis_norm(alpha: &[usize]) -> f64 {
    gamma(alpha)
}

fn psi(alpha: &[usize], h: &[Vec<f64>]) -> f64 {
    alpha.iter().enumerate().map(|(i, &a)| h[i][a]).product()
}

fn gamma(alpha: &[usize]) -> f64 {
    alpha.iter().map(|&a| hermite_norm(a)).product()
}

fn hermite_table(z: &[f64], max_degree: usize) -> Vec<Vec<f64>> {
    z.iter().map(|&x| hermite_values(max_degree, x)).collect()
}

impl Chaos {
    /// Projects the node values `values` (one per cubature node) onto the basis `indices`.
    pub fn project(rule: &Cubature, values: &[f64], indices: Vec<Vec<usize>>) -> Self {
        assert_eq!(rule.nodes.len(), values.len(), "one value per node");
        let max_degree = indices.iter().flatten().copied().max().unwrap_or(0);
        let mut coefficients = vec![0.0; indices.len()];
        for ((z, w), f) in rule.nodes.iter().zip(&rule.weights).zip(values) {
            let h = hermite_table(z, max_degree);
            for (c, alpha) in coefficients.iter_mut().zip(&indices) {
                *c += w * f * psi(alpha, &h);
            }
        }
        for (c, alpha) in coefficients.iter_mut().zip(&indices) {
            *c /= gamma(alpha);
        }
        Self {
            indices,
            coefficients,
        }
    }

    /// E[f] = c_0.
    pub fn mean(&self) -> f64 {
        self.indices
            .iter()
            .zip(&self.coefficients)
            .filter(|(a, _)| a.iter().all(|&k| k == 0))
            .map(|(_, c)| c)
            .sum()
    }

    fn partial_variance(&self, keep: impl Fn(&[usize]) -> bool) -> f64 {
        self.indices
            .iter()
            .zip(&self.coefficients)
            .filter(|(a, _)| a.iter().any(|&k| k > 0) && keep(a))
            .map(|(a, c)| c * c * gamma(a))
            .sum()
    }

    /// Var[f] = sum over alpha != 0 of c_alpha^2 gamma_alpha.
    pub fn variance(&self) -> f64 {
        self.partial_variance(|_| true)
    }

    /// A share of the variance; 0 for a constant (no variance to share, not NaN), where
    /// a standard deviation below 1e-13 of the mean counts as round-off.
    fn share(&self, part: f64) -> f64 {
        let v = self.variance();
        if v > (1e-13 * self.mean()).powi(2) && v > 0.0 {
            part / v
        } else {
            0.0
        }
    }

    /// First-order Sobol index of input i: the share of the variance from terms in Z_i
    /// alone (0 for a constant).
    pub fn sobol_first(&self, i: usize) -> f64 {
        self.share(
            self.partial_variance(|a| {
                a[i] > 0 && a.iter().enumerate().all(|(j, &k)| j == i || k == 0)
            }),
        )
    }

    /// Total Sobol index of input i: the share of the variance from all terms involving
    /// Z_i (0 for a constant).
    pub fn sobol_total(&self, i: usize) -> f64 {
        self.share(self.partial_variance(|a| a[i] > 0))
    }

    /// The surrogate's value at z.
    pub fn eval(&self, z: &[f64]) -> f64 {
        let max_degree = self.indices.iter().flatten().copied().max().unwrap_or(0);
        let h = hermite_table(z, max_degree);
        self.indices
            .iter()
            .zip(&self.coefficients)
            .map(|(a, c)| c * psi(a, &h))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cubature::{sparse_grid, tensor_rule};
    use crate::multi_index::{tensor, total_degree};

    /// f = 1 + 2 Z1 + 3 Z1 Z2 + He_2(Z2): mean 1, variance 4 + 9 + 2 = 15, first-order
    /// indices 4/15 and 2/15, total indices 13/15 and 11/15.
    fn f(z: &[f64]) -> f64 {
        1.0 + 2.0 * z[0] + 3.0 * z[0] * z[1] + (z[1] * z[1] - 1.0)
    }

    fn check(c: &Chaos) {
        assert!((c.mean() - 1.0).abs() < 1e-12);
        assert!((c.variance() - 15.0).abs() < 1e-11);
        assert!((c.sobol_first(0) - 4.0 / 15.0).abs() < 1e-12);
        assert!((c.sobol_first(1) - 2.0 / 15.0).abs() < 1e-12);
        assert!((c.sobol_total(0) - 13.0 / 15.0).abs() < 1e-12);
        assert!((c.sobol_total(1) - 11.0 / 15.0).abs() < 1e-12);
        for z in [[0.3, -1.2], [2.0, 0.5]] {
            assert!((c.eval(&z) - f(&z)).abs() < 1e-11);
        }
    }

    #[test]
    fn projection_recovers_a_polynomial_exactly() {
        let rule = tensor_rule(2, 3);
        let values: Vec<f64> = rule.nodes.iter().map(|z| f(z)).collect();
        check(&Chaos::project(&rule, &values, tensor(2, 2)));
        let sparse = sparse_grid(2, 2);
        let values: Vec<f64> = sparse.nodes.iter().map(|z| f(z)).collect();
        check(&Chaos::project(&sparse, &values, total_degree(2, 2)));
    }

    #[test]
    fn a_constant_has_zero_indices_not_nan() {
        let rule = tensor_rule(2, 3);
        let c = Chaos::project(&rule, &vec![4.0; rule.nodes.len()], tensor(2, 2));
        assert_eq!((c.sobol_first(0), c.sobol_total(1)), (0.0, 0.0));
        assert!((c.mean() - 4.0).abs() < 1e-14);
    }

    /// exp(Z) has the chaos coefficients e^(1/2) / n! and variance e (e - 1): the
    /// projection converges spectrally with the order.
    #[test]
    fn projection_of_exponential_converges() {
        let exact_var = std::f64::consts::E * (std::f64::consts::E - 1.0);
        let mut last = f64::INFINITY;
        for n in [4, 8, 12] {
            let rule = tensor_rule(1, n + 1);
            let values: Vec<f64> = rule.nodes.iter().map(|z| z[0].exp()).collect();
            let c = Chaos::project(&rule, &values, tensor(1, n));
            // Gauss-Hermite error n! / (2n)! f^(2n)(xi) with n + 1 points: 5e-5 at n = 4
            assert!((c.mean() - 0.5f64.exp()).abs() < 1e-4);
            let err = (c.variance() - exact_var).abs();
            assert!(err < last / 50.0, "order {n}: {err}");
            last = err;
        }
        assert!(last < 1e-6);
    }
}
