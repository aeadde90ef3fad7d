//! SORM: second-order corrections of the FORM probability from the principal curvatures
//! of the limit state at the design point. With the gradient a and Hessian H of g at u*,
//! and an orthonormal frame whose last axis is alpha = -a / |a|, the limit state near u*
//! is the paraboloid v_n = beta + sum kappa_i v_i^2 / 2, the kappa_i the eigenvalues of
//! H / |a| restricted to the tangent plane (positive where the failure domain curves away
//! from the origin). Then (for beta > 0 and 1 + beta kappa_i > 0)
//!
//! ```text
//! Breitung:               P = Phi(-beta) prod (1 + beta kappa_i)^(-1/2)
//! Hohenbichler-Rackwitz:  P = Phi(-beta) prod (1 + psi kappa_i)^(-1/2),  psi = phi(beta) / Phi(-beta)
//! ```
//!
//! Breitung's is the asymptotic form (exact as beta grows with beta kappa fixed);
//! Hohenbichler-Rackwitz's replaces beta by the mean of the standard normal beyond beta,
//! which is closer at moderate beta. The Hessian comes from central differences of the
//! gradient (2 n gradient evaluations at steps `h` in u).

use super::form::DesignPoint;
use super::{LimitState, ReliabilityError, norm, value_gradient};
use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// Second-order results at a design point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sorm {
    /// The principal curvatures kappa_i at the design point (n - 1 of them).
    pub curvatures: Vec<f64>,
    /// Breitung's probability.
    pub p_breitung: f64,
    /// Hohenbichler and Rackwitz's probability.
    pub p_hohenbichler: f64,
    /// Gradient evaluations for the Hessian.
    pub evaluations: usize,
}

/// The SORM probabilities at the design point `dp` of `g`, the Hessian from central
/// differences of the gradient at steps `h`.
pub fn sorm(g: &dyn LimitState, dp: &DesignPoint, h: f64) -> Result<Sorm, ReliabilityError> {
    let n = dp.u.len();
    if !(h > 0.0 && h.is_finite()) {
        return Err(ReliabilityError::InvalidArgument(format!(
            "the Hessian's difference step {h} must be positive"
        )));
    }
    if dp.beta <= 0.0 {
        return Err(ReliabilityError::InvalidArgument(format!(
            "SORM needs the origin on the safe side (beta {} <= 0)",
            dp.beta
        )));
    }
    let mut hessian = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut plus = dp.u.clone();
        let mut minus = dp.u.clone();
        plus[j] += h;
        minus[j] -= h;
        let (_, gp) = value_gradient(g, &plus)?;
        let (_, gm) = value_gradient(g, &minus)?;
        for i in 0..n {
            hessian[(i, j)] = (gp[i] - gm[i]) / (2.0 * h);
        }
    }
    let hessian = (&hessian + hessian.transpose()) * 0.5;
    let frame = frame_with_last(&dp.alpha);
    let tangent = frame.rows(0, n - 1).into_owned();
    let reduced = &tangent * hessian * tangent.transpose() / norm(&dp.gradient);
    let curvatures: Vec<f64> = if n > 1 {
        SymmetricEigen::new(reduced)
            .eigenvalues
            .iter()
            .copied()
            .collect()
    } else {
        Vec::new()
    };
    let beta = dp.beta;
    let psi = standard_normal_pdf(beta) / super::standard_normal_cdf(-beta);
    let product = |factor: f64| -> Result<f64, ReliabilityError> {
        curvatures.iter().try_fold(1.0, |acc, k| {
            let f = 1.0 + factor * k;
            if f > 0.0 {
                Ok(acc / f.sqrt())
            } else {
                Err(ReliabilityError::InvalidArgument(format!(
                    "a curvature {k:.4} with 1 + {factor:.4} kappa <= 0: the failure domain curves around the origin too tightly for SORM"
                )))
            }
        })
    };
    Ok(Sorm {
        p_breitung: dp.p_form * product(beta)?,
        p_hohenbichler: dp.p_form * product(psi)?,
        curvatures,
        evaluations: 2 * n,
    })
}

fn standard_normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// An orthogonal matrix (rows the frame's axes) whose last row is the unit vector `a`:
/// the Householder reflection that maps e_n to a.
fn frame_with_last(a: &[f64]) -> DMatrix<f64> {
    let n = a.len();
    let mut w: Vec<f64> = a.to_vec();
    // w = a - e_n or a + e_n (the larger, against cancellation), H = I - 2 w w^T / w^T w
    // maps e_n to a or -a; the last row is then negated if needed.
    let sign = if a[n - 1] > 0.0 { -1.0 } else { 1.0 };
    w[n - 1] += sign;
    let ww: f64 = w.iter().map(|x| x * x).sum();
    let mut h = DMatrix::identity(n, n);
    if ww > 0.0 {
        for i in 0..n {
            for j in 0..n {
                h[(i, j)] -= 2.0 * w[i] * w[j] / ww;
            }
        }
    }
    // H is symmetric: its last row is H e_n = -sign a.
    for j in 0..n {
        h[(n - 1, j)] *= -sign;
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frame_is_orthogonal_with_the_direction_last() {
        for a in [
            vec![0.6, 0.0, 0.8],
            vec![0.0, 0.6, -0.8],
            vec![1.0, 0.0, 0.0],
        ] {
            let h = frame_with_last(&a);
            assert!((&h * h.transpose() - DMatrix::identity(3, 3)).abs().max() < 1e-15);
            assert!((0..3).all(|j| (h[(2, j)] - a[j]).abs() < 1e-15), "{h}");
        }
    }
}
