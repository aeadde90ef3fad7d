//! Equilibria f(x, p) = 0 by Newton's method, and their linear stability from the
//! eigenvalues of the Jacobian.

use crate::branch::{ContinuationProblem, Spectrum, SpectrumKind};
use crate::eigen::eigenvalues;
use crate::error::Result;
use crate::newton::{NewtonOptions, newton};
use crate::system::VectorField;
use nalgebra::{Complex, DMatrix, DVector};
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

/// The equilibria of a vector field as a continuation problem: R(x, p) = f(x, p), with
/// the eigenvalues of df/dx as the spectrum, so that continuation detects and locates
/// folds and Hopf points along the branch.
#[derive(Debug, Clone)]
pub struct EquilibriumProblem<F> {
    /// The vector field.
    pub field: F,
}

impl<F: VectorField> ContinuationProblem for EquilibriumProblem<F> {
    fn dim(&self) -> usize {
        self.field.dim()
    }

    fn residual_jacobian(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        r: &mut DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> Result<()> {
        let n = self.field.dim();
        let mut dfdx = DMatrix::zeros(n, n);
        let mut fp = vec![0.0; n];
        self.field
            .eval_with_derivatives(u.as_slice(), p, r.as_mut_slice(), &mut dfdx, &mut fp);
        jac.view_mut((0, 0), (n, n)).copy_from(&dfdx);
        for (i, v) in fp.iter().enumerate() {
            jac[(i, n)] = *v;
        }
        Ok(())
    }

    fn spectrum(&mut self, u: &DVector<f64>, p: f64) -> Result<Option<Spectrum>> {
        let j = self.field.jacobian_mat(u.as_slice(), p);
        Ok(Some(Spectrum {
            kind: SpectrumKind::Eigenvalues,
            values: eigenvalues(&j)?,
            trivial_defect: None,
            half_period: None,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_problems::Brusselator;

    /// Continuing the Brusselator's equilibrium in b finds its Hopf point b = 1 + a^2.
    #[test]
    fn continuation_of_equilibria_locates_the_hopf_point() {
        use crate::branch::{ContinuationParams, SpecialKind, continuation};
        let a = 1.5;
        let mut prob = EquilibriumProblem {
            field: Brusselator { a },
        };
        let u0 = DVector::from_vec(vec![a, 1.0 / a]);
        let params = ContinuationParams {
            ds: 0.1,
            ds_max: 0.3,
            p_max: 5.0,
            ..Default::default()
        };
        let b = continuation(&mut prob, &u0, 1.0, None, params, &mut |_| {}).unwrap();
        let hopf: Vec<_> = b
            .special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::Hopf)
            .collect();
        assert_eq!(hopf.len(), 1);
        assert!(
            (hopf[0].p - (1.0 + a * a)).abs() < 1e-10 * (1.0 + a * a),
            "{}",
            hopf[0].p
        );
        // The same Hopf point type as `locate_hopf` gives, with the same numbers.
        let opts = crate::HopfOptions::default();
        let from_branch =
            crate::HopfPoint::from_special_point(&prob.field, hopf[0], &opts).unwrap();
        let located = crate::locate_hopf(&prob.field, &[a, 1.0 / a], 1.0, 5.0, &opts).unwrap();
        assert!((from_branch.p - located.p).abs() < 1e-10 * located.p);
        assert!((from_branch.omega - a).abs() < 1e-9 && (located.omega - a).abs() < 1e-10);
        assert!(
            from_branch.destabilizing_with_increasing_p && located.destabilizing_with_increasing_p
        );
        for (q, r) in from_branch.eigenvector.iter().zip(&located.eigenvector) {
            assert!((q - r).norm() < 1e-8, "{q} vs {r}");
        }
    }

    /// x' = p - 1 - x^2 has equilibria x = +-sqrt(p - 1) meeting in a fold at p = 1.
    #[test]
    fn continuation_of_equilibria_locates_the_fold() {
        use crate::branch::{ContinuationParams, continuation};
        struct Saddle;
        impl VectorField for Saddle {
            fn dim(&self) -> usize {
                1
            }
            fn eval(&self, x: &[f64], p: f64, f: &mut [f64]) {
                f[0] = p - 1.0 - x[0] * x[0];
            }
            fn jacobian(&self, x: &[f64], _p: f64, j: &mut DMatrix<f64>) {
                j[(0, 0)] = -2.0 * x[0];
            }
            fn dfdp(&self, _x: &[f64], _p: f64, fp: &mut [f64]) {
                fp[0] = 1.0;
            }
        }
        let mut prob = EquilibriumProblem { field: Saddle };
        let u0 = DVector::from_vec(vec![1.0]);
        let params = ContinuationParams {
            ds: 0.1,
            p_min: 0.5,
            p_max: 3.0,
            ..Default::default()
        };
        let dir = DVector::from_vec(vec![-1.0, 0.0]);
        let b = continuation(&mut prob, &u0, 2.0, Some(&dir), params, &mut |_| {}).unwrap();
        let fold: Vec<_> = b.folds().collect();
        assert_eq!(fold.len(), 1);
        assert!((fold[0].p - 1.0).abs() < 1e-10, "{}", fold[0].p);
        // stable (x > 0, eigenvalue -2x) before the fold, unstable after
        assert_eq!(b.points[0].stable, Some(true));
        assert_eq!(b.points.last().unwrap().stable, Some(false));
    }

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
