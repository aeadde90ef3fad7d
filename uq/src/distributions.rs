//! Probability distributions of uncertain inputs, each reached from one standard normal
//! variable by the isoprobabilistic transform x = F^{-1}(Phi(z)).
//!
//! Why one transform and not a polynomial family per distribution (the Askey scheme:
//! Legendre for uniform, Jacobi for beta, ...): every rule, chaos and sampler in this
//! crate works in standard normal coordinates, so a transform lets every input of any
//! family use the same nested rule (Genz-Keister), the same Hermite chaos, Sobol points
//! and Galerkin products, and correlations become a linear map in z (a Gaussian copula).
//! For normal and lognormal inputs the transform is affine or exponential, the Askey
//! choice itself; for bounded inputs x(z) is analytic, so the chaos still converges
//! faster than any power of the order, if slower than Legendre or Jacobi chaos would.
//!
//! Tails: the transform is evaluated through the lower tail (z <= 0) or the upper one
//! (z > 0), so nodes at |z| = 9 (the outermost Genz-Keister node) keep their digits.

use serde::{Deserialize, Serialize};
use statrs::distribution::{Beta, ContinuousCDF, Normal};
use statrs::function::beta::beta_reg;
use thiserror::Error;

/// A distribution of one uncertain input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "distribution", rename_all = "kebab-case")]
pub enum Distribution {
    /// Normal with the given mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        std: f64,
    },
    /// A normal (mean, std before truncation) restricted to [lower, upper].
    TruncatedNormal {
        /// Mean of the normal before truncation.
        mean: f64,
        /// Standard deviation of the normal before truncation.
        std: f64,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// Lognormal with the given mean and standard deviation of the variable itself (not
    /// of its logarithm): log x ~ N(mu, s^2) with s^2 = ln(1 + (std/mean)^2),
    /// mu = ln(mean) - s^2/2.
    LogNormal {
        /// Mean of x.
        mean: f64,
        /// Standard deviation of x.
        std: f64,
    },
    /// Uniform on [lower, upper].
    Uniform {
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// Beta(alpha, beta) scaled to [lower, upper].
    Beta {
        /// First shape parameter.
        alpha: f64,
        /// Second shape parameter.
        beta: f64,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
}

/// A distribution that does not exist.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DistributionError {
    /// A parameter that must be finite is not.
    #[error("{name} = {value} is not finite")]
    NotFinite {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter that must be positive is not.
    #[error("{name} = {value} must be positive")]
    NotPositive {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The bounds are empty.
    #[error("lower = {lower} must lie below upper = {upper}")]
    EmptyBounds {
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A truncation that keeps (almost) nothing of the normal.
    #[error(
        "the bounds [{lower}, {upper}] keep a probability of {mass:e} of the normal; at least 1e-6 is needed"
    )]
    NegligibleMass {
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
        /// The normal's probability of [lower, upper].
        mass: f64,
    },
}

fn phi_cdf(z: f64) -> f64 {
    Normal::standard().cdf(z)
}

fn phi_inv(u: f64) -> f64 {
    Normal::standard().inverse_cdf(u)
}

impl Distribution {
    /// The family's name as written in input files.
    pub fn family(&self) -> &'static str {
        match self {
            Distribution::Normal { .. } => "normal",
            Distribution::TruncatedNormal { .. } => "truncated-normal",
            Distribution::LogNormal { .. } => "lognormal",
            Distribution::Uniform { .. } => "uniform",
            Distribution::Beta { .. } => "beta",
        }
    }

    /// Checks the parameters: finite (a truncation may be one-sided, with an infinite
    /// bound), positive where they must be, lower < upper, and a truncation keeping at least 1e-6 of the normal's probability.
    pub fn validate(&self) -> Result<(), DistributionError> {
        let finite = |name, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(DistributionError::NotFinite { name, value })
            }
        };
        let positive = |name, value: f64| {
            finite(name, value)?;
            if value > 0.0 {
                Ok(())
            } else {
                Err(DistributionError::NotPositive { name, value })
            }
        };
        // a truncation may be one-sided (an infinite bound), never NaN
        let ordered = |lower: f64, upper: f64| {
            if lower < upper {
                Ok(())
            } else {
                Err(DistributionError::EmptyBounds { lower, upper })
            }
        };
        let bounds = |lower: f64, upper: f64| {
            finite("lower", lower)?;
            finite("upper", upper)?;
            ordered(lower, upper)
        };
        match *self {
            Distribution::Normal { mean, std } => {
                finite("mean", mean)?;
                positive("std", std)
            }
            Distribution::TruncatedNormal {
                mean,
                std,
                lower,
                upper,
            } => {
                finite("mean", mean)?;
                positive("std", std)?;
                if lower.is_nan() || upper.is_nan() {
                    return Err(DistributionError::NotFinite {
                        name: "bound",
                        value: f64::NAN,
                    });
                }
                ordered(lower, upper)?;
                let mass = phi_cdf((upper - mean) / std) - phi_cdf((lower - mean) / std);
                if mass < 1e-6 {
                    return Err(DistributionError::NegligibleMass { lower, upper, mass });
                }
                Ok(())
            }
            Distribution::LogNormal { mean, std } => {
                positive("mean", mean)?;
                positive("std", std)
            }
            Distribution::Uniform { lower, upper } => bounds(lower, upper),
            Distribution::Beta {
                alpha,
                beta,
                lower,
                upper,
            } => {
                positive("alpha", alpha)?;
                positive("beta", beta)?;
                bounds(lower, upper)
            }
        }
    }

    /// The quantile x = F^{-1}(u) for u in (0, 1): x has this distribution when u is
    /// uniform (affine for the uniform family, through Phi^{-1} for the others).
    pub fn from_uniform(&self, u: f64) -> f64 {
        match *self {
            Distribution::Uniform { lower, upper } => lower + (upper - lower) * u,
            _ => self.from_standard_normal(phi_inv(u)),
        }
    }

    /// The value x = F^{-1}(Phi(z)) for a standard normal z: x has this distribution
    /// when z is standard normal. Monotone increasing in z.
    pub fn from_standard_normal(&self, z: f64) -> f64 {
        match *self {
            Distribution::Normal { mean, std } => mean + std * z,
            Distribution::LogNormal { mean, std } => {
                let (mu, s) = lognormal_log_params(mean, std);
                (mu + s * z).exp()
            }
            Distribution::Uniform { lower, upper } => {
                // Phi(z) and 1 - Phi(z) = Phi(-z), whichever keeps its digits
                if z <= 0.0 {
                    lower + (upper - lower) * phi_cdf(z)
                } else {
                    upper - (upper - lower) * phi_cdf(-z)
                }
            }
            Distribution::TruncatedNormal {
                mean,
                std,
                lower,
                upper,
            } => {
                let (a, b) = ((lower - mean) / std, (upper - mean) / std);
                // the same quantile through the lower or the upper tail
                let t = if z <= 0.0 {
                    let (pa, pb) = (phi_cdf(a), phi_cdf(b));
                    phi_inv(pa + phi_cdf(z) * (pb - pa))
                } else {
                    let (qa, qb) = (phi_cdf(-a), phi_cdf(-b));
                    -phi_inv(qb + phi_cdf(-z) * (qa - qb))
                };
                (mean + std * t).clamp(lower, upper)
            }
            Distribution::Beta {
                alpha,
                beta,
                lower,
                upper,
            } => {
                // I^{-1}_{1-q}(a, b) = 1 - I^{-1}_q(b, a) for the upper tail
                let y = if z <= 0.0 {
                    Beta::new(alpha, beta)
                        .expect("validated shapes")
                        .inverse_cdf(phi_cdf(z))
                } else {
                    1.0 - Beta::new(beta, alpha)
                        .expect("validated shapes")
                        .inverse_cdf(phi_cdf(-z))
                };
                lower + (upper - lower) * y
            }
        }
    }

    /// The cumulative distribution function P(X <= x).
    pub fn cdf(&self, x: f64) -> f64 {
        match *self {
            Distribution::Normal { mean, std } => phi_cdf((x - mean) / std),
            Distribution::LogNormal { mean, std } => {
                if x <= 0.0 {
                    return 0.0;
                }
                let (mu, s) = lognormal_log_params(mean, std);
                phi_cdf((x.ln() - mu) / s)
            }
            Distribution::Uniform { lower, upper } => {
                ((x - lower) / (upper - lower)).clamp(0.0, 1.0)
            }
            Distribution::TruncatedNormal {
                mean,
                std,
                lower,
                upper,
            } => {
                if x <= lower {
                    return 0.0;
                }
                if x >= upper {
                    return 1.0;
                }
                let f = |y: f64| phi_cdf((y - mean) / std);
                (f(x) - f(lower)) / (f(upper) - f(lower))
            }
            Distribution::Beta {
                alpha,
                beta,
                lower,
                upper,
            } => {
                let y = ((x - lower) / (upper - lower)).clamp(0.0, 1.0);
                beta_reg(alpha, beta, y)
            }
        }
    }

    /// The closed-form mean.
    pub fn mean(&self) -> f64 {
        match *self {
            Distribution::Normal { mean, .. } | Distribution::LogNormal { mean, .. } => mean,
            Distribution::Uniform { lower, upper } => 0.5 * (lower + upper),
            Distribution::TruncatedNormal {
                mean,
                std,
                lower,
                upper,
            } => {
                let (a, b, z) = truncation(mean, std, lower, upper);
                mean + std * (pdf(a) - pdf(b)) / z
            }
            Distribution::Beta {
                alpha,
                beta,
                lower,
                upper,
            } => lower + (upper - lower) * alpha / (alpha + beta),
        }
    }

    /// The closed-form variance.
    pub fn variance(&self) -> f64 {
        match *self {
            Distribution::Normal { std, .. } | Distribution::LogNormal { std, .. } => std * std,
            Distribution::Uniform { lower, upper } => (upper - lower).powi(2) / 12.0,
            Distribution::TruncatedNormal {
                mean,
                std,
                lower,
                upper,
            } => {
                let (a, b, z) = truncation(mean, std, lower, upper);
                // a phi(a) with a = -inf is 0
                let t = |x: f64| if x.is_finite() { x * pdf(x) } else { 0.0 };
                let r = (pdf(a) - pdf(b)) / z;
                std * std * (1.0 + (t(a) - t(b)) / z - r * r)
            }
            Distribution::Beta {
                alpha,
                beta,
                lower,
                upper,
            } => {
                let s = alpha + beta;
                (upper - lower).powi(2) * alpha * beta / (s * s * (s + 1.0))
            }
        }
    }

    /// The smallest and largest values the distribution takes (infinite when unbounded).
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Distribution::Normal { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Distribution::LogNormal { .. } => (0.0, f64::INFINITY),
            Distribution::Uniform { lower, upper }
            | Distribution::TruncatedNormal { lower, upper, .. }
            | Distribution::Beta { lower, upper, .. } => (lower, upper),
        }
    }
}

fn pdf(x: f64) -> f64 {
    if x.is_finite() {
        (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
    } else {
        0.0
    }
}

fn truncation(mean: f64, std: f64, lower: f64, upper: f64) -> (f64, f64, f64) {
    let (a, b) = ((lower - mean) / std, (upper - mean) / std);
    (a, b, phi_cdf(b) - phi_cdf(a))
}

/// (mu, s) of log x for a lognormal x of the given mean and standard deviation.
fn lognormal_log_params(mean: f64, std: f64) -> (f64, f64) {
    let s2 = (1.0 + (std / mean).powi(2)).ln();
    (mean.ln() - 0.5 * s2, s2.sqrt())
}

/// The lower Cholesky factor L of a symmetric correlation matrix R (R = L L^T), or the
/// index of the first pivot that is not positive (R not positive definite).
pub fn cholesky(r: &[Vec<f64>]) -> Result<Vec<Vec<f64>>, usize> {
    let n = r.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = r[i][i] - s;
                if d.is_nan() || d <= 1e-12 {
                    return Err(i);
                }
                l[i][i] = d.sqrt();
            } else {
                l[i][j] = (r[i][j] - s) / l[j][j];
            }
        }
    }
    Ok(l)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hermite::gauss_hermite;

    fn all() -> Vec<Distribution> {
        vec![
            Distribution::Normal {
                mean: 3.0,
                std: 0.5,
            },
            Distribution::TruncatedNormal {
                mean: 1.0,
                std: 2.0,
                lower: 0.0,
                upper: 4.0,
            },
            Distribution::TruncatedNormal {
                mean: 0.0,
                std: 1.0,
                lower: -1.0,
                upper: f64::INFINITY,
            },
            Distribution::LogNormal {
                mean: 2.0,
                std: 0.6,
            },
            Distribution::Uniform {
                lower: -1.0,
                upper: 5.0,
            },
            Distribution::Beta {
                alpha: 2.0,
                beta: 5.0,
                lower: 1.0,
                upper: 3.0,
            },
        ]
    }

    /// The transform's moments (a 60-point Gauss-Hermite rule in z) against the closed
    /// forms. The tolerance 1e-5 relative: bounded inputs have kinks only at infinity in
    /// z, but a truncation makes x(z) nearly flat in the tails, which a Gauss rule
    /// resolves to about that accuracy at 60 points (the smooth ones agree to 1e-12).
    #[test]
    fn transformed_moments_match_closed_forms() {
        let r = gauss_hermite(60);
        for d in all() {
            d.validate().unwrap();
            let m: f64 = r
                .nodes
                .iter()
                .zip(&r.weights)
                .map(|(z, w)| w * d.from_standard_normal(*z))
                .sum();
            let v: f64 = r
                .nodes
                .iter()
                .zip(&r.weights)
                .map(|(z, w)| w * (d.from_standard_normal(*z) - m).powi(2))
                .sum();
            assert!(
                (m - d.mean()).abs() < 1e-5 * d.mean().abs().max(1.0),
                "{d:?}: mean {m}"
            );
            assert!((v / d.variance() - 1.0).abs() < 1e-4, "{d:?}: variance {v}");
        }
    }

    /// F(x(z)) = Phi(z): the transform inverts the CDF, in both tails, and stays inside
    /// the support.
    #[test]
    fn transform_inverts_the_cdf() {
        for d in all() {
            let (lo, hi) = d.support();
            let mut last = f64::NEG_INFINITY;
            for k in -16..=16 {
                let z = k as f64 * 0.5;
                let x = d.from_standard_normal(z);
                assert!(x >= lo && x <= hi && x >= last, "{d:?} at z = {z}");
                last = x;
                let (p, q) = (d.cdf(x), phi_cdf(z));
                let tail = q.min(1.0 - q);
                assert!(
                    (p - q).abs() < 1e-7 * tail.max(1e-3),
                    "{d:?} at z = {z}: {p} vs {q}"
                );
            }
        }
    }

    /// The price of the transform for bounded inputs: the Hermite chaos of a uniform
    /// x = Phi(z) keeps 3/pi = 95.5 % of its variance in the linear term (Cov(Phi(Z), Z) =
    /// E[phi(Z)] = 1/(2 sqrt(pi)), Var = 1/12), 99.47 % by degree 3, 99.92 % by degree 5,
    /// 99.986 % by degree 7 (mpmath quadrature of the coefficients); a Legendre chaos would
    /// hold it all in one term. Bounded inputs therefore want high degrees: the nested
    /// grids' projections reach degree 25 per direction.
    #[test]
    fn hermite_chaos_of_a_uniform_converges_slowly() {
        let d = Distribution::Uniform {
            lower: 0.0,
            upper: 1.0,
        };
        let rule = crate::cubature::tensor_rule(1, 40);
        let values: Vec<f64> = rule
            .nodes
            .iter()
            .map(|z| d.from_standard_normal(z[0]))
            .collect();
        let captured = |n: usize| {
            crate::chaos::Chaos::project(&rule, &values, crate::multi_index::tensor(1, n))
                .variance()
                / d.variance()
        };
        assert!(
            (captured(1) - 3.0 / std::f64::consts::PI).abs() < 1e-9,
            "{}",
            captured(1)
        );
        assert!((captured(3) - 0.99471839).abs() < 1e-7, "{}", captured(3));
        assert!((captured(5) - 0.99919463).abs() < 1e-7, "{}", captured(5));
        assert!((captured(7) - 0.99986073).abs() < 1e-7, "{}", captured(7));
    }

    #[test]
    fn invalid_distributions_are_refused() {
        let bad = [
            Distribution::Normal {
                mean: 1.0,
                std: -1.0,
            },
            Distribution::Uniform {
                lower: 2.0,
                upper: 2.0,
            },
            Distribution::Beta {
                alpha: 0.0,
                beta: 1.0,
                lower: 0.0,
                upper: 1.0,
            },
            Distribution::LogNormal {
                mean: -1.0,
                std: 1.0,
            },
            Distribution::TruncatedNormal {
                mean: 0.0,
                std: 1.0,
                lower: 8.0,
                upper: 9.0,
            },
            Distribution::Normal {
                mean: f64::NAN,
                std: 1.0,
            },
        ];
        for d in bad {
            assert!(d.validate().is_err(), "{d:?}");
        }
    }

    #[test]
    fn cholesky_of_a_correlation() {
        let r = vec![vec![1.0, 0.5], vec![0.5, 1.0]];
        let l = cholesky(&r).unwrap();
        assert!((l[1][0] - 0.5).abs() < 1e-15 && (l[1][1] - 0.75f64.sqrt()).abs() < 1e-15);
        assert_eq!(cholesky(&[vec![1.0, 1.2], vec![1.2, 1.0]]), Err(1));
    }
}
