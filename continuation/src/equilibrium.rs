//! Equilibria f(x, p) = 0 by Newton's method, and their linear stability from the
//! eigenvalues of the Jacobian.

use crate::eigen::eigenvalues;
use crate::error::Result;
use crate::newton::{NewtonOptions, newton};
use crate::system::VectorField;
use nalgebra::{Complex, DVector};
use serde::{Deserialize, Serialize};

/// An equilibrium with its spectrum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Equilibrium {
    /// Parameter value.
    pub p: f64,
    /// The state x with f(x, p) = 0.
    pub x: Vec<f64>,
    /// Eigenvalues of df/dx at (x, p).
    pub eigenvalues: Vec<Complex<f64>>,
    /// Number of eigenvalues with positive real part.
    pub unstable_dimension: usize,
    /// Newton iterations and final residual.
    pub newton_iterations: usize,
    /// Max-norm of f at the solution.
    pub residual: f64,
}

impl Equilibrium {
    /// Whether every eigenvalue has negative real part.
    pub fn is_stable(&self) -> bool {
        self.eigenvalues.iter().all(|l| l.re < 0.0)
    }
}

/// Solves f(x, p) = 0 from `x_guess` and computes the spectrum there.
pub fn solve_equilibrium<F: VectorField>(
    field: &F,
    x_guess: &[f64],
    p: f64,
    opts: &NewtonOptions,
) -> Result<Equilibrium> {
    let n = field.dim();
    let mut x = DVector::from_column_slice(x_guess);
    let mut fbuf = vec![0.0; n];
    let report = newton(
        |x, r, jac| {
            field.eval(x.as_slice(), p, &mut fbuf);
            r.copy_from_slice(&fbuf);
            field.jacobian(x.as_slice(), p, jac);
            Ok(())
        },
        &mut x,
        opts,
    )?;
    let jac = field.jacobian_mat(x.as_slice(), p);
    let eigenvalues = eigenvalues(&jac)?;
    let unstable_dimension = eigenvalues.iter().filter(|l| l.re > 0.0).count();
    Ok(Equilibrium {
        p,
        x: x.as_slice().to_vec(),
        eigenvalues,
        unstable_dimension,
        newton_iterations: report.iterations,
        residual: report.residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_problems::Brusselator;

    /// The Brusselator's equilibrium is (a, b/a); it is stable iff b < 1 + a^2.
    #[test]
    fn brusselator_equilibrium_and_stability() {
        let sys = Brusselator { a: 2.0 };
        let eq = solve_equilibrium(&sys, &[1.0, 1.0], 4.0, &NewtonOptions::default()).unwrap();
        assert!((eq.x[0] - 2.0).abs() < 1e-12 && (eq.x[1] - 2.0).abs() < 1e-12);
        assert!(eq.is_stable());
        let eq = solve_equilibrium(&sys, &eq.x, 6.0, &NewtonOptions::default()).unwrap();
        assert!(!eq.is_stable());
        assert_eq!(eq.unstable_dimension, 2);
    }
}
