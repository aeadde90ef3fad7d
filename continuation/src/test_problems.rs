//! Reference systems with answers in closed form, shared by the tests and benchmarks of
//! this crate and of its users.

use crate::system::VectorField;
use nalgebra::{DMatrix, DVector, DVectorView};

/// The Brusselator x' = a - (b + 1) x + x^2 y, y' = b x - x^2 y with parameter p = b.
/// Equilibrium (a, b/a); Hopf point at b = 1 + a^2 with frequency omega = a.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Brusselator {
    /// The constant a > 0.
    pub a: f64,
}

impl VectorField for Brusselator {
    fn dim(&self) -> usize {
        2
    }
    fn eval(&self, x: &[f64], b: f64, f: &mut [f64]) {
        let (u, v) = (x[0], x[1]);
        f[0] = self.a - (b + 1.0) * u + u * u * v;
        f[1] = b * u - u * u * v;
    }
    fn jacobian(&self, x: &[f64], b: f64, j: &mut DMatrix<f64>) {
        let (u, v) = (x[0], x[1]);
        j[(0, 0)] = -(b + 1.0) + 2.0 * u * v;
        j[(0, 1)] = u * u;
        j[(1, 0)] = b - 2.0 * u * v;
        j[(1, 1)] = -u * u;
    }
    fn dfdp(&self, x: &[f64], _b: f64, fp: &mut [f64]) {
        fp[0] = -x[0];
        fp[1] = x[0];
    }
}

/// The Hopf normal form with a quintic term, shifted to p0: in polar coordinates
/// r' = r (mu + c3 r^2 + c5 r^4), theta' = omega, with mu = p - p0.
/// The origin has eigenvalues mu +- i omega (Hopf at p = p0, subcritical when c3 > 0).
/// Periodic orbits are circles with mu + c3 r^2 + c5 r^4 = 0; for c3 > 0 > c5 the fold
/// of cycles is at r^2 = -c3 / (2 c5), mu = c3^2 / (4 c5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HopfNormalForm {
    /// Parameter value of the Hopf point.
    pub p0: f64,
    /// Angular frequency.
    pub omega: f64,
    /// Cubic coefficient (first Lyapunov coefficient up to a positive factor).
    pub c3: f64,
    /// Quintic coefficient.
    pub c5: f64,
}

impl VectorField for HopfNormalForm {
    fn dim(&self) -> usize {
        2
    }
    fn eval(&self, x: &[f64], p: f64, f: &mut [f64]) {
        let r2 = x[0] * x[0] + x[1] * x[1];
        let g = p - self.p0 + self.c3 * r2 + self.c5 * r2 * r2;
        f[0] = g * x[0] - self.omega * x[1];
        f[1] = self.omega * x[0] + g * x[1];
    }
    fn jacobian(&self, x: &[f64], p: f64, j: &mut DMatrix<f64>) {
        let r2 = x[0] * x[0] + x[1] * x[1];
        let g = p - self.p0 + self.c3 * r2 + self.c5 * r2 * r2;
        let dg = 2.0 * self.c3 + 4.0 * self.c5 * r2; // dg/dx_i = dg * x_i
        j[(0, 0)] = g + dg * x[0] * x[0];
        j[(0, 1)] = -self.omega + dg * x[0] * x[1];
        j[(1, 0)] = self.omega + dg * x[0] * x[1];
        j[(1, 1)] = g + dg * x[1] * x[1];
    }
    fn dfdp(&self, x: &[f64], _p: f64, fp: &mut [f64]) {
        fp[0] = x[0];
        fp[1] = x[1];
    }
}

/// [`HopfNormalForm`] in (x1, x2) with a transverse direction
/// z' = (p - p_sb + kappa r^2) z - z^3, r^2 = x1^2 + x2^2: odd in x = (x1, x2, z), so
/// S = -I maps orbits to orbits, and the normal form's circles (z = 0) are symmetric,
/// x(t + T/2) = -x(t). Along a circle z is decoupled with the constant rate
/// sigma = p - p_sb + kappa r^2, so the half-period map's eigenvalue in z is
/// -exp(sigma T / 2): it crosses -1 where sigma = 0 (a symmetry-breaking bifurcation,
/// asymmetric orbits with z != 0 branch off; at p = p_sb for kappa = 0), where the full
/// multiplier exp(sigma T) crosses +1 without a fold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymmetricHopf {
    /// The planar part.
    pub planar: HopfNormalForm,
    /// The parameter of the symmetry breaking at r = 0.
    pub p_sb: f64,
    /// How the transverse rate grows with the squared amplitude.
    pub kappa: f64,
}

impl SymmetricHopf {
    fn sigma(&self, x: &[f64], p: f64) -> f64 {
        p - self.p_sb + self.kappa * (x[0] * x[0] + x[1] * x[1])
    }
}

impl VectorField for SymmetricHopf {
    fn dim(&self) -> usize {
        3
    }
    fn eval(&self, x: &[f64], p: f64, f: &mut [f64]) {
        self.planar.eval(&x[..2], p, &mut f[..2]);
        f[2] = self.sigma(x, p) * x[2] - x[2].powi(3);
    }
    fn jacobian(&self, x: &[f64], p: f64, j: &mut DMatrix<f64>) {
        let mut planar = DMatrix::zeros(2, 2);
        self.planar.jacobian(&x[..2], p, &mut planar);
        j.fill(0.0);
        j.view_mut((0, 0), (2, 2)).copy_from(&planar);
        j[(2, 0)] = 2.0 * self.kappa * x[0] * x[2];
        j[(2, 1)] = 2.0 * self.kappa * x[1] * x[2];
        j[(2, 2)] = self.sigma(x, p) - 3.0 * x[2] * x[2];
    }
    fn dfdp(&self, x: &[f64], p: f64, fp: &mut [f64]) {
        self.planar.dfdp(&x[..2], p, &mut fp[..2]);
        fp[2] = x[2];
    }
}

/// The Rossler system x' = -y - z, y' = x + a y, z' = b + z (x - c) with parameter p = c.
/// With a = b = 0.2 its stable periodic orbit goes through the first period doubling of
/// its cascade near c = 2.83 (the classic route to the Rossler attractor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rossler {
    /// The constant a.
    pub a: f64,
    /// The constant b.
    pub b: f64,
}

impl VectorField for Rossler {
    fn dim(&self) -> usize {
        3
    }
    fn eval(&self, x: &[f64], c: f64, f: &mut [f64]) {
        f[0] = -x[1] - x[2];
        f[1] = x[0] + self.a * x[1];
        f[2] = self.b + x[2] * (x[0] - c);
    }
    fn jacobian(&self, x: &[f64], c: f64, j: &mut DMatrix<f64>) {
        j.copy_from_slice(&[0.0, 1.0, x[2], -1.0, self.a, 0.0, -1.0, 0.0, x[0] - c]);
    }
    fn dfdp(&self, x: &[f64], _c: f64, fp: &mut [f64]) {
        fp[0] = 0.0;
        fp[1] = 0.0;
        fp[2] = -x[2];
    }
}

/// The linear system x' = (A + p B) x: its flow is the matrix exponential.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSystem {
    /// The matrix A.
    pub a: DMatrix<f64>,
    /// The parameter direction B.
    pub b: DMatrix<f64>,
}

impl LinearSystem {
    /// x' = (A + p B) x; A and B square of equal size.
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>) -> Self {
        assert!(
            a.is_square() && a.shape() == b.shape(),
            "A and B must be square and equal in size"
        );
        Self { a, b }
    }
}

impl VectorField for LinearSystem {
    fn dim(&self) -> usize {
        self.a.nrows()
    }
    fn eval(&self, x: &[f64], p: f64, f: &mut [f64]) {
        let x = DVectorView::from_slice(x, self.dim());
        let fx: DVector<f64> = &self.a * x + p * (&self.b * x);
        f.copy_from_slice(fx.as_slice());
    }
    fn jacobian(&self, _x: &[f64], p: f64, j: &mut DMatrix<f64>) {
        j.copy_from(&(&self.a + p * &self.b));
    }
    fn dfdp(&self, x: &[f64], _p: f64, fp: &mut [f64]) {
        let fx = &self.b * DVectorView::from_slice(x, self.dim());
        fp.copy_from_slice(fx.as_slice());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::{dfdp_fd, jacobian_fd};

    fn check<F: VectorField>(f: &F, x: &[f64], p: f64) {
        let (ja, jn) = (f.jacobian_mat(x, p), jacobian_fd(f, x, p, 1e-6));
        assert!((&ja - &jn).abs().max() < 1e-7 * ja.abs().max().max(1.0));
        let mut fp = vec![0.0; f.dim()];
        f.dfdp(x, p, &mut fp);
        for (a, b) in fp.iter().zip(dfdp_fd(f, x, p, 1e-6)) {
            assert!((a - b).abs() < 1e-7);
        }
    }

    #[test]
    fn analytic_derivatives_match_differences() {
        check(&Brusselator { a: 1.5 }, &[0.7, 2.3], 2.9);
        check(
            &HopfNormalForm {
                p0: 0.4,
                omega: 2.0,
                c3: 1.0,
                c5: -0.8,
            },
            &[0.3, -0.6],
            0.1,
        );
    }
}

/// AUTO-07p's demo `ab`, the A -> B reaction of Uppal, Ray and Poore: u1' = -u1 + D (1 -
/// u1) e^u2, u2' = -u2 + D B (1 - u1) e^u2 - beta u2, with parameter D. On the equilibrium
/// branch u1 = (1 + beta) u2 / B and D = u1 e^(-u2) / (1 - u1); its Hopf points have
/// trace zero, B u1^2 - (B + 1 + beta) u1 + (2 + beta) = 0 ([`AbReaction::hopf_u1`]).
#[derive(Debug, Clone, Copy)]
pub struct AbReaction {
    /// B.
    pub b: f64,
    /// beta.
    pub beta: f64,
}

impl AbReaction {
    /// The u1 of the Hopf points (the roots of the trace's quadratic), ascending.
    pub fn hopf_u1(&self) -> [f64; 2] {
        let (b, q) = (self.b, 1.0 + self.b + self.beta);
        let root = (q * q - 4.0 * b * (2.0 + self.beta)).sqrt();
        [(q - root) / (2.0 * b), (q + root) / (2.0 * b)]
    }

    /// D on the equilibrium branch at u1.
    pub fn d_at(&self, u1: f64) -> f64 {
        let u2 = self.b * u1 / (1.0 + self.beta);
        u1 * (-u2).exp() / (1.0 - u1)
    }
}

impl VectorField for AbReaction {
    fn dim(&self) -> usize {
        2
    }
    fn eval(&self, x: &[f64], d: f64, f: &mut [f64]) {
        let e = x[1].exp();
        f[0] = -x[0] + d * (1.0 - x[0]) * e;
        f[1] = -x[1] + d * self.b * (1.0 - x[0]) * e - self.beta * x[1];
    }
    fn jacobian(&self, x: &[f64], d: f64, j: &mut DMatrix<f64>) {
        let e = x[1].exp();
        j[(0, 0)] = -1.0 - d * e;
        j[(0, 1)] = d * (1.0 - x[0]) * e;
        j[(1, 0)] = -d * self.b * e;
        j[(1, 1)] = -1.0 + d * self.b * (1.0 - x[0]) * e - self.beta;
    }
    fn dfdp(&self, x: &[f64], _d: f64, fp: &mut [f64]) {
        let e = x[1].exp();
        fp[0] = (1.0 - x[0]) * e;
        fp[1] = self.b * (1.0 - x[0]) * e;
    }
}

/// The Lorenz system x' = sigma (y - x), y' = rho x - y - x z, z' = x y - beta z with
/// parameter rho (AUTO-07p's demo `lor`). Its equilibria C+- = (+-w, +-w, rho - 1), w =
/// sqrt(beta (rho - 1)), lose stability at the subcritical Hopf point
/// [`Lorenz::hopf_rho`]; the unstable cycles born there shrink in rho to a homoclinic
/// orbit of the origin (rho = 13.9265... for sigma = 10, beta = 8/3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lorenz {
    /// sigma.
    pub sigma: f64,
    /// beta.
    pub beta: f64,
}

impl Lorenz {
    /// rho at the Hopf point of C+-: sigma (sigma + beta + 3) / (sigma - beta - 1).
    pub fn hopf_rho(&self) -> f64 {
        self.sigma * (self.sigma + self.beta + 3.0) / (self.sigma - self.beta - 1.0)
    }

    /// The equilibrium C+ at rho.
    pub fn c_plus(&self, rho: f64) -> [f64; 3] {
        let w = (self.beta * (rho - 1.0)).sqrt();
        [w, w, rho - 1.0]
    }
}

impl VectorField for Lorenz {
    fn dim(&self) -> usize {
        3
    }
    fn eval(&self, x: &[f64], rho: f64, f: &mut [f64]) {
        f[0] = self.sigma * (x[1] - x[0]);
        f[1] = rho * x[0] - x[1] - x[0] * x[2];
        f[2] = x[0] * x[1] - self.beta * x[2];
    }
    fn jacobian(&self, x: &[f64], rho: f64, j: &mut DMatrix<f64>) {
        let s = self.sigma;
        j.copy_from_slice(&[-s, rho - x[2], x[1], s, -1.0, x[0], 0.0, -x[0], -self.beta]);
    }
    fn dfdp(&self, x: &[f64], _rho: f64, fp: &mut [f64]) {
        fp[0] = 0.0;
        fp[1] = x[0];
        fp[2] = 0.0;
    }
}
