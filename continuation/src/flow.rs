//! The flow map phi_t(x0, p) and its derivatives: the state-transition matrix
//! dx(t)/dx(0) and the parameter sensitivity dx(t)/dp, from the variational equations
//!
//! ```text
//! Phi' = J(x(t), p) Phi,  Phi(0) = I,      s' = J(x(t), p) s + df/dp,  s(0) = 0,
//! ```
//!
//! integrated together with the state on one step sequence. Shooting and the monodromy
//! matrix are built on this.

use crate::error::Result;
use crate::ode::{Dop853, Ode, Stats, StepEnds};
use crate::system::{Piece, VectorField};
use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, DVector, DVectorView, DVectorViewMut};
use serde::{Deserialize, Serialize};

/// A vector field at a fixed parameter, seen as an [`Ode`].
#[derive(Debug, Clone)]
pub struct FieldOde<F> {
    /// The vector field.
    pub field: F,
    /// The parameter value.
    pub p: f64,
    /// The piece the integrator holds the field to (None: the state's own).
    piece: Option<Piece>,
}

impl<F> FieldOde<F> {
    /// The field at parameter `p` as an [`Ode`].
    pub fn new(field: F, p: f64) -> Self {
        Self {
            field,
            p,
            piece: None,
        }
    }
}

impl<F: VectorField> Ode for FieldOde<F> {
    fn dim(&self) -> usize {
        self.field.dim()
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        match self.piece {
            Some(piece) => self.field.eval_on(piece, y, self.p, dy),
            None => self.field.eval(y, self.p, dy),
        }
    }
    fn switching_count(&self) -> usize {
        self.field.switching_count()
    }
    fn switching(&self, y: &[f64], s: &mut [f64]) {
        self.field.switching(y, self.p, s)
    }
    fn set_piece(&mut self, piece: Option<Piece>) {
        self.piece = piece;
    }
}

/// The state augmented by its variational matrix and parameter sensitivity:
/// y = [x (n) | Phi column-major (n^2) | dx/dp (n)].
#[derive(Debug, Clone)]
pub struct VariationalOde<F> {
    field: F,
    p: f64,
    jac: DMatrix<f64>,
    fp: Vec<f64>,
    piece: Option<Piece>,
}

impl<F: VectorField> VariationalOde<F> {
    /// The augmented system of `field` at parameter `p`.
    pub fn new(field: F, p: f64) -> Self {
        let n = field.dim();
        Self {
            field,
            p,
            jac: DMatrix::zeros(n, n),
            fp: vec![0.0; n],
            piece: None,
        }
    }

    /// The initial value [x0 | I | 0].
    pub fn initial_value(&self, x0: &[f64]) -> Vec<f64> {
        let n = self.field.dim();
        let mut y = vec![0.0; n * (n + 2)];
        y[..n].copy_from_slice(x0);
        for i in 0..n {
            y[n + i * n + i] = 1.0;
        }
        y
    }
}

impl<F: VectorField> Ode for VariationalOde<F> {
    fn dim(&self) -> usize {
        let n = self.field.dim();
        n * (n + 2)
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.field.dim();
        let n2 = n * n;
        let x = &y[..n];
        let (dx, rest) = dy.split_at_mut(n);
        let (dphi, ds) = rest.split_at_mut(n2);
        match self.piece {
            Some(piece) => self.field.eval_with_derivatives_on(
                piece,
                x,
                self.p,
                dx,
                &mut self.jac,
                &mut self.fp,
            ),
            None => self
                .field
                .eval_with_derivatives(x, self.p, dx, &mut self.jac, &mut self.fp),
        }
        let products = Products {
            jac: self.jac.as_slice(),
            fp: &self.fp,
            phi: &y[n..n + n2],
            s: &y[n + n2..],
            dphi,
            ds,
        };
        match n {
            1 => products.small::<1>(),
            2 => products.small::<2>(),
            3 => products.small::<3>(),
            4 => products.small::<4>(),
            5 => products.small::<5>(),
            6 => products.small::<6>(),
            7 => products.small::<7>(),
            8 => products.small::<8>(),
            _ => products.general(n),
        }
    }
    fn switching_count(&self) -> usize {
        self.field.switching_count()
    }
    fn switching(&self, y: &[f64], s: &mut [f64]) {
        self.field.switching(&y[..self.field.dim()], self.p, s)
    }
    fn set_piece(&mut self, piece: Option<Piece>) {
        self.piece = piece;
    }
}

/// The variational products Phi' = J Phi and s' = J s + df/dp at one evaluation, J and
/// Phi column-major.
struct Products<'a> {
    jac: &'a [f64],
    fp: &'a [f64],
    phi: &'a [f64],
    s: &'a [f64],
    dphi: &'a mut [f64],
    ds: &'a mut [f64],
}

impl Products<'_> {
    /// For a system of dimension N <= 8 (constant-length loops, run-time dispatched).
    fn small<const N: usize>(self) {
        crate::ode::kernels::variational_products::<N>(
            self.jac, self.fp, self.phi, self.s, self.dphi, self.ds,
        );
    }

    /// By nalgebra's products, for systems larger than 8.
    fn general(self, n: usize) {
        let jac = DMatrixView::from_slice(self.jac, n, n);
        let phi = DMatrixView::from_slice(self.phi, n, n);
        DMatrixViewMut::from_slice(self.dphi, n, n).gemm(1.0, &jac, &phi, 0.0);
        let s = DVectorView::from_slice(self.s, n);
        let mut ds = DVectorViewMut::from_slice(self.ds, n);
        ds.copy_from_slice(self.fp);
        ds.gemv(1.0, &jac, &s, 1.0);
    }
}

/// The flow map at time t with its derivatives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlowDerivatives {
    /// x(t) = phi_t(x0, p).
    pub x: DVector<f64>,
    /// The state-transition matrix dx(t)/dx(0).
    pub phi: DMatrix<f64>,
    /// The parameter sensitivity dx(t)/dp.
    pub dxdp: DVector<f64>,
    /// Integration work.
    pub stats: Stats,
}

/// The state at the ends of the accepted steps of one integration from t = 0, with its
/// velocity there: what a cubic Hermite interpolant between step ends needs (see
/// [`crate::periodic::extents`]). Recorded alongside an integration at no extra
/// evaluation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StateTrace {
    /// State dimension n.
    pub dim: usize,
    /// Times of the step ends, from the start.
    pub times: Vec<f64>,
    /// The states there, n per time.
    pub states: Vec<f64>,
    /// Their velocities f(x), n per time.
    pub rates: Vec<f64>,
}

impl StateTrace {
    fn starting_at(n: usize) -> Self {
        Self {
            dim: n,
            ..Self::default()
        }
    }

    /// Appends a step's ends (its start only when the trace is empty); of y and y' the
    /// first `dim` components are the state.
    fn push(&mut self, step: &StepEnds<'_>) {
        let n = self.dim;
        if self.times.is_empty() {
            self.times.push(step.t0);
            self.states.extend_from_slice(&step.y0[..n]);
            self.rates.extend_from_slice(&step.f0[..n]);
        }
        self.times.push(step.t1);
        self.states.extend_from_slice(&step.y1[..n]);
        self.rates.extend_from_slice(&step.f1[..n]);
    }
}

/// x(t) from x(0) = x0 at parameter p.
pub fn flow<F: VectorField>(
    field: &F,
    x0: &[f64],
    p: f64,
    t: f64,
    integrator: &mut Dop853,
) -> Result<Vec<f64>> {
    let mut ode = FieldOde::new(field, p);
    integrator.integrate(&mut ode, 0.0, x0, t)
}

/// x(t) from x(0) = x0 at parameter p, with the state at every step end.
pub fn flow_traced<F: VectorField>(
    field: &F,
    x0: &[f64],
    p: f64,
    t: f64,
    integrator: &mut Dop853,
) -> Result<(Vec<f64>, StateTrace)> {
    let mut ode = FieldOde::new(field, p);
    let mut trace = StateTrace::starting_at(field.dim());
    let x = integrator.integrate_observed(&mut ode, 0.0, x0, t, &mut |s| trace.push(&s))?;
    Ok((x, trace))
}

/// x(t), dx(t)/dx(0) and dx(t)/dp from x(0) = x0 at parameter p. The integrator's
/// `error_components` decides whether the step sequence is chosen by the state alone
/// (n) or by all components (0, the default: the transition matrix is then as accurate
/// as the state).
pub fn flow_with_derivatives<F: VectorField>(
    field: &F,
    x0: &[f64],
    p: f64,
    t: f64,
    integrator: &mut Dop853,
) -> Result<FlowDerivatives> {
    let n = field.dim();
    let mut ode = VariationalOde::new(field, p);
    let y0 = ode.initial_value(x0);
    let y = integrator.integrate(&mut ode, 0.0, &y0, t)?;
    Ok(derivatives(n, &y, integrator))
}

/// [`flow_with_derivatives`] with the state at every step end.
pub fn flow_with_derivatives_traced<F: VectorField>(
    field: &F,
    x0: &[f64],
    p: f64,
    t: f64,
    integrator: &mut Dop853,
) -> Result<(FlowDerivatives, StateTrace)> {
    let n = field.dim();
    let mut ode = VariationalOde::new(field, p);
    let y0 = ode.initial_value(x0);
    let mut trace = StateTrace::starting_at(n);
    let y = integrator.integrate_observed(&mut ode, 0.0, &y0, t, &mut |s| trace.push(&s))?;
    Ok((derivatives(n, &y, integrator), trace))
}

/// The flow's derivatives from the augmented state y = [x | Phi | dx/dp].
fn derivatives(n: usize, y: &[f64], integrator: &Dop853) -> FlowDerivatives {
    FlowDerivatives {
        x: DVector::from_column_slice(&y[..n]),
        phi: DMatrix::from_column_slice(n, n, &y[n..n + n * n]),
        dxdp: DVector::from_column_slice(&y[n + n * n..]),
        stats: integrator.stats(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::IntegratorOptions;
    use crate::test_problems::{Brusselator, LinearSystem};

    fn tight() -> Dop853 {
        Dop853::new(IntegratorOptions::with_tolerances(1e-12, 1e-14))
    }

    /// For x' = (A + p B) x the transition matrix is exp(A t) (at p = 0); nalgebra's
    /// Pade-based matrix exponential is the independent reference.
    #[test]
    fn transition_matrix_of_linear_system_is_expm() {
        let a = DMatrix::from_row_slice(3, 3, &[-0.3, 1.2, 0.0, -1.1, -0.2, 0.4, 0.5, 0.0, -0.7]);
        let sys = LinearSystem::new(a.clone(), DMatrix::identity(3, 3));
        let t = 2.5;
        let fd = flow_with_derivatives(&sys, &[1.0, -0.5, 0.25], 0.0, t, &mut tight()).unwrap();
        let expm = (&a * t).exp();
        let err = (&fd.phi - &expm).abs().max();
        assert!(err < 1e-11, "Phi vs expm: {err:e}");
        let x_exact = &expm * DVector::from_column_slice(&[1.0, -0.5, 0.25]);
        assert!((&fd.x - x_exact).abs().max() < 1e-11);
    }

    /// The transition matrix and dx/dp of the (nonlinear) Brusselator agree with central
    /// differences of the flow itself. FD step 1e-5 with tolerance 1e-12: truncation
    /// error ~1e-10, integration noise ~1e-12/1e-5 = 1e-7 relative; we allow 2e-6.
    #[test]
    fn variational_matrix_matches_finite_differences() {
        let sys = Brusselator { a: 1.0 };
        let (x0, b, t) = ([1.3, 2.1], 2.4, 3.0);
        let fd = flow_with_derivatives(&sys, &x0, b, t, &mut tight()).unwrap();
        let h = 1e-5;
        for c in 0..2 {
            let (mut xp, mut xm) = (x0, x0);
            xp[c] += h;
            xm[c] -= h;
            let fp = flow(&sys, &xp, b, t, &mut tight()).unwrap();
            let fm = flow(&sys, &xm, b, t, &mut tight()).unwrap();
            for r in 0..2 {
                let num = (fp[r] - fm[r]) / (2.0 * h);
                let rel = (fd.phi[(r, c)] - num).abs() / num.abs().max(1.0);
                assert!(rel < 2e-6, "Phi[{r},{c}] = {} vs FD {num}", fd.phi[(r, c)]);
            }
        }
        let fp = flow(&sys, &x0, b + h, t, &mut tight()).unwrap();
        let fm = flow(&sys, &x0, b - h, t, &mut tight()).unwrap();
        for r in 0..2 {
            let num = (fp[r] - fm[r]) / (2.0 * h);
            let rel = (fd.dxdp[r] - num).abs() / num.abs().max(1.0);
            assert!(rel < 2e-6, "dx/dp[{r}] = {} vs FD {num}", fd.dxdp[r]);
        }
    }

    /// Liouville: det Phi(t) = exp(integral of trace J). For the linear system the trace
    /// is constant, so det Phi = exp(t tr A): a property check of the whole matrix.
    #[test]
    fn transition_determinant_obeys_liouville() {
        let a = DMatrix::from_row_slice(2, 2, &[-0.5, 3.0, -2.0, 0.1]);
        let sys = LinearSystem::new(a.clone(), DMatrix::zeros(2, 2));
        let fd = flow_with_derivatives(&sys, &[1.0, 1.0], 0.0, 4.0, &mut tight()).unwrap();
        let expected = (4.0 * a.trace()).exp();
        assert!((fd.phi.determinant() - expected).abs() < 1e-10 * expected);
    }
}
