//! Newton's method for small dense systems r(x) = 0 with an analytic Jacobian, solved
//! by LU with partial pivoting (nalgebra, allocation-light for the sizes used here).

use crate::error::{Error, NewtonError, Result};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Tolerances and limits of a Newton solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NewtonOptions {
    /// Converged when the max-norm of the residual is at most this.
    pub residual_tol: f64,
    /// Or when the max-norm of the update is at most `step_tol * (1 + |x|)`.
    pub step_tol: f64,
    /// Largest number of iterations.
    pub max_iter: usize,
    /// Largest max-norm of one update (a guard against wild iterates); f64::MAX = none
    /// (finite, so that options survive a JSON round trip).
    pub max_step: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            residual_tol: 1e-10,
            step_tol: 1e-13,
            max_iter: 25,
            max_step: f64::MAX,
        }
    }
}

/// How a Newton solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NewtonReport {
    /// Iterations taken (updates applied).
    pub iterations: usize,
    /// Max-norm of the final residual.
    pub residual: f64,
}

/// Solves r(x) = 0 from the initial guess in `x` (overwritten with the solution).
/// `system(x, r, jac)` writes r(x) and dr/dx.
pub fn newton<S>(mut system: S, x: &mut DVector<f64>, opts: &NewtonOptions) -> Result<NewtonReport>
where
    S: FnMut(&DVector<f64>, &mut DVector<f64>, &mut DMatrix<f64>) -> Result<()>,
{
    let n = x.len();
    let mut r = DVector::zeros(n);
    let mut jac = DMatrix::zeros(n, n);
    let mut residual = f64::INFINITY;
    for iteration in 0..=opts.max_iter {
        system(x, &mut r, &mut jac)?;
        residual = r.amax();
        if !residual.is_finite() {
            return Err(Error::Newton(NewtonError::Diverged {
                iterations: iteration,
                max_iterations: opts.max_iter,
                reason: "the residual is not finite",
                residual,
                tolerance: opts.residual_tol,
            }));
        }
        if residual <= opts.residual_tol {
            return Ok(NewtonReport {
                iterations: iteration,
                residual,
            });
        }
        if iteration == opts.max_iter {
            break;
        }
        let lu = jac.clone().lu();
        let Some(dx) = lu.solve(&r) else {
            return Err(Error::Newton(NewtonError::Singular {
                iteration,
                residual,
            }));
        };
        let step = dx.amax();
        if !step.is_finite() {
            return Err(Error::Newton(NewtonError::Singular {
                iteration,
                residual,
            }));
        }
        let scale = if step > opts.max_step {
            opts.max_step / step
        } else {
            1.0
        };
        x.axpy(-scale, &dx, 1.0);
        if scale == 1.0 && step <= opts.step_tol * (1.0 + x.amax()) {
            system(x, &mut r, &mut jac)?;
            return Ok(NewtonReport {
                iterations: iteration + 1,
                residual: r.amax(),
            });
        }
    }
    Err(Error::Newton(NewtonError::Diverged {
        iterations: opts.max_iter,
        max_iterations: opts.max_iter,
        reason: "the iterations ran out",
        residual,
        tolerance: opts.residual_tol,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x^2 = 2, y = x^3: Newton converges quadratically to (sqrt 2, 2 sqrt 2).
    #[test]
    fn converges_on_a_nonlinear_system() {
        let mut x = DVector::from_vec(vec![1.0, 1.0]);
        let rep = newton(
            |x, r, j| {
                r[0] = x[0] * x[0] - 2.0;
                r[1] = x[1] - x[0].powi(3);
                j.copy_from_slice(&[2.0 * x[0], -3.0 * x[0] * x[0], 0.0, 1.0]);
                Ok(())
            },
            &mut x,
            &NewtonOptions {
                residual_tol: 1e-15,
                ..Default::default()
            },
        )
        .unwrap();
        assert!((x[0] - 2f64.sqrt()).abs() < 1e-14);
        assert!((x[1] - 2.0 * 2f64.sqrt()).abs() < 1e-13);
        assert!(rep.iterations <= 7, "{rep:?}");
    }

    #[test]
    fn reports_singular_and_divergent_cases() {
        let mut x = DVector::from_vec(vec![0.0]);
        let singular = newton(
            |x, r, j| {
                r[0] = x[0] * x[0] + 1.0;
                j[(0, 0)] = 2.0 * x[0];
                Ok(())
            },
            &mut x,
            &NewtonOptions::default(),
        );
        assert!(matches!(
            singular,
            Err(Error::Newton(NewtonError::Singular { .. }))
        ));
        let mut x = DVector::from_vec(vec![0.5]);
        let diverged = newton(
            |x, r, j| {
                r[0] = x[0] * x[0] + 1.0;
                j[(0, 0)] = 2.0 * x[0];
                Ok(())
            },
            &mut x,
            &NewtonOptions::default(),
        );
        assert!(
            matches!(diverged, Err(Error::Newton(NewtonError::Diverged { .. }))),
            "{diverged:?}"
        );
        // The message gives the limit that was set, not only the iterations taken.
        let text = diverged.unwrap_err().to_string();
        let max = NewtonOptions::default().max_iter;
        assert!(
            text.contains(&format!("of at most {max} iterations")),
            "{text}"
        );
    }
}
