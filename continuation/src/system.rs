//! The dynamical-system interface: a smooth vector field x' = f(x, p) with one scalar
//! parameter p (the continuation parameter) and its analytic derivatives.

use nalgebra::DMatrix;

/// A vector field x' = f(x, p) of run-time dimension with analytic derivatives.
///
/// The dimension is a run-time value because the same code serves systems of a few states
/// and Galerkin systems of hundreds; the hot paths write into caller-owned buffers,
/// so nothing is allocated per evaluation. Methods take `&self`: a field is immutable
/// data, safe to share between threads.
pub trait VectorField {
    /// Number of state components n.
    fn dim(&self) -> usize;
    /// Writes f(x, p) into `f` (length n).
    fn eval(&self, x: &[f64], p: f64, f: &mut [f64]);
    /// Writes the Jacobian df/dx (n x n) at (x, p) into `jac`.
    fn jacobian(&self, x: &[f64], p: f64, jac: &mut DMatrix<f64>);
    /// Writes df/dp (length n) at (x, p) into `fp`.
    fn dfdp(&self, x: &[f64], p: f64, fp: &mut [f64]);

    /// Writes f, df/dx and df/dp at once. The default calls the three methods; a field
    /// whose derivatives share work with f should override it (the variational
    /// equations call this once per stage).
    fn eval_with_derivatives(
        &self,
        x: &[f64],
        p: f64,
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
        fp: &mut [f64],
    ) {
        self.eval(x, p, f);
        self.jacobian(x, p, jac);
        self.dfdp(x, p, fp);
    }

    /// The number of switching functions of a piecewise-smooth field: 0 (the default)
    /// for a smooth one. A piecewise-smooth field is smooth on each piece of state space
    /// that the signs of its switching functions s_i(x, p) mark out, continuous across
    /// their zero sets (the switching surfaces), and each piece's formula extends
    /// smoothly a little beyond its piece. The integrator then evaluates one piece's
    /// formula throughout a step and ends the step on the surface where the solution
    /// leaves the piece ([`crate::ode::Dop853`]), instead of shrinking its steps onto
    /// the kink. At most 64.
    fn switching_count(&self) -> usize {
        0
    }

    /// Writes the switching functions s_i(x, p) (`switching_count` of them) into `s`.
    fn switching(&self, _x: &[f64], _p: f64, _s: &mut [f64]) {}

    /// f on `piece`, whatever piece x lies on (the piece's formula extended). The
    /// default, for smooth fields, is [`VectorField::eval`].
    fn eval_on(&self, _piece: Piece, x: &[f64], p: f64, f: &mut [f64]) {
        self.eval(x, p, f)
    }

    /// f, df/dx and df/dp on `piece` (see [`VectorField::eval_on`]).
    fn eval_with_derivatives_on(
        &self,
        _piece: Piece,
        x: &[f64],
        p: f64,
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
        fp: &mut [f64],
    ) {
        self.eval_with_derivatives(x, p, f, jac, fp)
    }

    /// f(x, p) as a new vector (convenience for tests and set-up code).
    fn eval_vec(&self, x: &[f64], p: f64) -> Vec<f64> {
        let mut f = vec![0.0; self.dim()];
        self.eval(x, p, &mut f);
        f
    }

    /// df/dx as a new matrix (convenience for tests and set-up code).
    fn jacobian_mat(&self, x: &[f64], p: f64) -> DMatrix<f64> {
        let n = self.dim();
        let mut j = DMatrix::zeros(n, n);
        self.jacobian(x, p, &mut j);
        j
    }
}

impl<F: VectorField + ?Sized> VectorField for &F {
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn eval(&self, x: &[f64], p: f64, f: &mut [f64]) {
        (**self).eval(x, p, f)
    }
    fn jacobian(&self, x: &[f64], p: f64, jac: &mut DMatrix<f64>) {
        (**self).jacobian(x, p, jac)
    }
    fn dfdp(&self, x: &[f64], p: f64, fp: &mut [f64]) {
        (**self).dfdp(x, p, fp)
    }
    fn eval_with_derivatives(
        &self,
        x: &[f64],
        p: f64,
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
        fp: &mut [f64],
    ) {
        (**self).eval_with_derivatives(x, p, f, jac, fp)
    }
    fn switching_count(&self) -> usize {
        (**self).switching_count()
    }
    fn switching(&self, x: &[f64], p: f64, s: &mut [f64]) {
        (**self).switching(x, p, s)
    }
    fn eval_on(&self, piece: Piece, x: &[f64], p: f64, f: &mut [f64]) {
        (**self).eval_on(piece, x, p, f)
    }
    fn eval_with_derivatives_on(
        &self,
        piece: Piece,
        x: &[f64],
        p: f64,
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
        fp: &mut [f64],
    ) {
        (**self).eval_with_derivatives_on(piece, x, p, f, jac, fp)
    }
}

/// A piece of a piecewise-smooth field: bit i set where s_i >= 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Piece(pub u64);

impl Piece {
    /// The piece of the switching functions' values `s`.
    pub fn of(s: &[f64]) -> Self {
        Piece(
            s.iter()
                .enumerate()
                .filter(|(_, v)| **v >= 0.0)
                .fold(0, |bits, (i, _)| bits | 1 << i),
        )
    }

    /// Whether the piece lies on the side s_i >= 0 of surface i.
    pub fn side(self, i: usize) -> bool {
        self.0 >> i & 1 == 1
    }

    /// The neighbouring piece across surface i.
    pub fn across(self, i: usize) -> Self {
        Piece(self.0 ^ 1 << i)
    }
}

/// Central-difference Jacobian of `field` at (x, p) with relative step `rel_step`
/// (absolute for components near zero). For tests of analytic Jacobians.
pub fn jacobian_fd<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: f64,
    rel_step: f64,
) -> DMatrix<f64> {
    let n = field.dim();
    let mut j = DMatrix::zeros(n, n);
    let mut xp = x.to_vec();
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for c in 0..n {
        let h = rel_step * x[c].abs().max(1.0);
        xp[c] = x[c] + h;
        field.eval(&xp, p, &mut fp);
        xp[c] = x[c] - h;
        field.eval(&xp, p, &mut fm);
        xp[c] = x[c];
        for r in 0..n {
            j[(r, c)] = (fp[r] - fm[r]) / (2.0 * h);
        }
    }
    j
}

/// Central-difference df/dp of `field` at (x, p) with relative step `rel_step`.
pub fn dfdp_fd<F: VectorField + ?Sized>(field: &F, x: &[f64], p: f64, rel_step: f64) -> Vec<f64> {
    let h = rel_step * p.abs().max(1.0);
    let fp = field.eval_vec(x, p + h);
    let fm = field.eval_vec(x, p - h);
    fp.iter()
        .zip(&fm)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect()
}

/// A vector field given by its right-hand side alone, with df/dx and df/dp by central
/// differences: the way in for a user who has only `eval`.
///
/// The step is h = eps^(1/3) max(|x_c|, 1) (and likewise for p), which balances the
/// O(h^2) truncation error of central differences against the O(eps / h) rounding
/// error: the derivatives are good to about 1e-10 relative for a smooth, well-scaled
/// field (against 1e-16 for analytic ones), and each Jacobian costs 2n + 2 evaluations
/// of f. That is enough for Newton and for Floquet multipliers to about 1e-9; where a
/// field is not smooth (|x| x terms, switches) or badly scaled, write the derivatives.
#[derive(Debug, Clone)]
pub struct FiniteDifferences<F> {
    n: usize,
    f: F,
}

impl<F: Fn(&[f64], f64, &mut [f64])> FiniteDifferences<F> {
    /// The field x' = f(x, p) of dimension `n`; `f(x, p, out)` writes f into `out`.
    pub fn new(n: usize, f: F) -> Self {
        Self { n, f }
    }
}

/// The relative central-difference step eps^(1/3) (see [`FiniteDifferences`]).
fn fd_rel_step() -> f64 {
    f64::EPSILON.cbrt()
}

impl<F: Fn(&[f64], f64, &mut [f64])> VectorField for FiniteDifferences<F> {
    fn dim(&self) -> usize {
        self.n
    }
    fn eval(&self, x: &[f64], p: f64, f: &mut [f64]) {
        (self.f)(x, p, f)
    }
    fn jacobian(&self, x: &[f64], p: f64, jac: &mut DMatrix<f64>) {
        jac.copy_from(&jacobian_fd(self, x, p, fd_rel_step()));
    }
    fn dfdp(&self, x: &[f64], p: f64, out: &mut [f64]) {
        out.copy_from_slice(&dfdp_fd(self, x, p, fd_rel_step()));
    }
}

#[cfg(test)]
mod fd_tests {
    use super::*;
    use crate::test_problems::Brusselator;

    /// The adapter's derivatives agree with the Brusselator's analytic ones to 1e-9.
    #[test]
    fn finite_differences_match_analytic_derivatives() {
        let exact = Brusselator { a: 1.3 };
        let fd = FiniteDifferences::new(2, |x: &[f64], b: f64, f: &mut [f64]| exact.eval(x, b, f));
        for (x, b) in [([1.3, 2.0], 2.5), ([0.4, -1.0], 0.7)] {
            let (ja, jf) = (exact.jacobian_mat(&x, b), fd.jacobian_mat(&x, b));
            assert!((ja - jf).amax() < 1e-9);
            let (mut pa, mut pf) = (vec![0.0; 2], vec![0.0; 2]);
            exact.dfdp(&x, b, &mut pa);
            fd.dfdp(&x, b, &mut pf);
            assert!((pa[0] - pf[0]).abs() < 1e-9 && (pa[1] - pf[1]).abs() < 1e-9);
        }
    }
}
