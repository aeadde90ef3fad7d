//! Stochastic Galerkin (generalized polynomial chaos) for the bogie at constant speed, the
//! paper's eq. 9: q(t, Z) ~ sum_k x_k(t) Psi_k(Z) over the Hermite basis of total degree
//! <= N in the d uncertain parameters, and x_k' = E[f(q_N, Z) Psi_k] / gamma_k.
//!
//! The uncertain k6, k4, D2 enter linearly (k6 q2, k4 q1, D2 q1'), and each is
//! mu + sigma Z_i = mu Psi_0 + sigma Psi_{e_i}, so their terms project exactly through the
//! triple products E[Z_i Psi_j Psi_k] (the "multiplication matrices" below). The creep and
//! flange forces are not polynomial; they are projected with a tensor Gauss-Hermite rule
//! (pseudo-spectral Galerkin). Why 2N + 1 points per dimension are enough: the creep law
//! is, below saturation, a polynomial of degree 3 in the creepages (u - u^2/3 + u^3/27
//! times the direction), so with q_N of degree N the integrand f(q_N) Psi_k has degree at
//! most 3N + N = 4N in each variable, which a (2N + 1)-point rule integrates exactly (it is
//! exact to degree 4N + 1). The |xi| in u and the flange law are not polynomial; for them
//! the rule is a high-order quadrature of a C1 integrand, and `tests/gpc.rs` checks that
//! doubling the points changes the moments by far less than the Galerkin truncation.

use super::error::OptionsError;
use super::inputs::RandomInputs;
use crate::model::{Bogie, BogieParams};
use continuation::VectorField;
use nalgebra::{DMatrix, DVector};
use uq::chaos::{basis_norm, basis_values};
use uq::cubature::{Cubature, tensor_rule};
use uq::multi_index::total_degree;
use uq::product::multiplication_matrix;

/// The nonzero entries (row, state, value) of a matrix.
type Entries = Vec<(usize, usize, f64)>;

/// One suspension term q A_q x: A_q's entries, the mean and standard deviation of q, and
/// the multiplication matrix of its Z when q is uncertain.
type SuspensionTerm = (Entries, f64, f64, Option<DMatrix<f64>>);

/// The nonzero entries of `a`.
fn entries(a: &DMatrix<f64>) -> Entries {
    (0..a.nrows())
        .flat_map(|r| (0..a.ncols()).map(move |c| (r, c)))
        .filter(|&(r, c)| a[(r, c)] != 0.0)
        .map(|(r, c)| (r, c, a[(r, c)]))
        .collect()
}

/// The Galerkin system of the bogie: 4 K equations for the chaos coefficients, stored
/// state-major (x[j K + k] = coefficient k of state j).
#[derive(Debug, Clone)]
pub struct GalerkinBogie {
    /// The chaos basis (total degree <= N).
    pub indices: Vec<Vec<usize>>,
    /// The bogie without its suspension terms (k4 = D2 = k6 = 0): K x + n(x).
    nonlinear: Bogie,
    /// The entries of the kinematics K (`Bogie::affine_parts`).
    kinematics: Entries,
    /// The rows of f where the creep and flange forces act (projected by quadrature).
    nonlinear_rows: Vec<usize>,
    /// The suspension terms: (A_q entries (row, state, a), mean, std, multiplication
    /// matrix of its Z when q is uncertain).
    linear: Vec<SuspensionTerm>,
    /// Quadrature for the non-polynomial forces, with Psi_k at its nodes.
    rule: Cubature,
    psi: Vec<Vec<f64>>,
    gammas: Vec<f64>,
}

impl GalerkinBogie {
    /// The system of total degree `order` for uncertain `inputs` (a subset of k6, k4, D2)
    /// around `base`, with `quad_points` Gauss-Hermite points per dimension for the
    /// creep and flange forces (None: 2 order + 1).
    pub fn new(
        base: &BogieParams,
        inputs: &RandomInputs,
        order: usize,
        quad_points: Option<usize>,
    ) -> Result<Self, OptionsError> {
        let d = inputs.dim();
        let normals = inputs
            .independent_normals()
            .ok_or(OptionsError::NotIndependentNormals)?;
        let indices = total_degree(d, order);
        let parts = Bogie::new(base.clone()).affine_parts();
        let mut nonlinear = base.clone();
        let mut linear = Vec::new();
        for (name, a) in &parts.suspension {
            let terms = entries(a);
            let (mean, std, matrix) = match inputs.inputs.iter().position(|g| g.name == *name) {
                Some(i) => {
                    let (mean, std) = normals[i];
                    (mean, std, Some(multiplication_matrix(&indices, i)))
                }
                None => (
                    base.get(name)
                        .expect("the affine parts name model parameters"),
                    0.0,
                    None,
                ),
            };
            nonlinear
                .set(name, 0.0)
                .expect("a suspension parameter may be 0 in the nonlinear part");
            linear.push((terms, mean, std, matrix));
        }
        if let Some(g) = inputs
            .inputs
            .iter()
            .find(|g| !parts.suspension.iter().any(|(n, _)| *n == g.name))
        {
            return Err(OptionsError::GalerkinParameter {
                name: g.name.clone(),
            });
        }
        let rule = tensor_rule(d, quad_points.unwrap_or(2 * order + 1));
        let psi = rule
            .nodes
            .iter()
            .map(|z| basis_values(&indices, z))
            .collect();
        let gammas = indices.iter().map(|a| basis_norm(a)).collect();
        Ok(Self {
            indices,
            nonlinear: Bogie::new(nonlinear),
            kinematics: entries(&parts.kinematics),
            nonlinear_rows: parts.nonlinear_rows,
            linear,
            rule,
            psi,
            gammas,
        })
    }

    /// Number of basis polynomials K.
    pub fn basis_size(&self) -> usize {
        self.indices.len()
    }

    /// Coefficients of a deterministic initial state (all in Psi_0).
    pub fn deterministic_state(&self, x0: &[f64; 4]) -> Vec<f64> {
        let k = self.basis_size();
        let mut x = vec![0.0; 4 * k];
        for j in 0..4 {
            x[j * k] = x0[j];
        }
        x
    }

    /// Mean and variance of state j from the coefficients.
    pub fn moments(&self, x: &[f64], j: usize) -> (f64, f64) {
        let k = self.basis_size();
        let c = &x[j * k..(j + 1) * k];
        let var = c
            .iter()
            .zip(&self.gammas)
            .skip(1)
            .map(|(c, g)| c * c * g)
            .sum();
        (c[0], var)
    }

    /// Adds the nonlinear forces' projection (and optionally its Jacobian and v-derivative).
    fn project(
        &self,
        x: &[f64],
        v: f64,
        f: &mut [f64],
        mut jac: Option<&mut DMatrix<f64>>,
        mut fp: Option<&mut [f64]>,
    ) {
        let k = self.basis_size();
        let mut q = [0.0; 4];
        let mut fq = [0.0; 4];
        let mut jq = DMatrix::zeros(4, 4);
        let mut fpq = [0.0; 4];
        for (psi, w) in self.psi.iter().zip(&self.rule.weights) {
            for (j, qj) in q.iter_mut().enumerate() {
                *qj = (0..k).map(|l| x[j * k + l] * psi[l]).sum();
            }
            if jac.is_some() || fp.is_some() {
                self.nonlinear
                    .eval_with_derivatives(&q, v, &mut fq, &mut jq, &mut fpq);
            } else {
                self.nonlinear.eval(&q, v, &mut fq);
            }
            // the kinematic rows are exact in `linear_part`; project the others here
            for &j in &self.nonlinear_rows {
                for (kk, pk) in psi.iter().enumerate() {
                    let c = w * pk / self.gammas[kk];
                    f[j * k + kk] += c * fq[j];
                    if let Some(fp) = fp.as_deref_mut() {
                        fp[j * k + kk] += c * fpq[j];
                    }
                    if let Some(jac) = jac.as_deref_mut() {
                        for i in 0..4 {
                            let a = c * jq[(j, i)];
                            if a != 0.0 {
                                for (l, pl) in psi.iter().enumerate() {
                                    jac[(j * k + kk, i * k + l)] += a * pl;
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    /// The exact part: kinematics and the suspension terms.
    fn linear_part(&self, x: &[f64], f: &mut [f64], jac: Option<&mut DMatrix<f64>>) {
        let k = self.basis_size();
        for &(r, c, a) in &self.kinematics {
            for l in 0..k {
                f[r * k + l] += a * x[c * k + l];
            }
        }
        for (entries, mean, std, m) in &self.linear {
            for &(row, state, a) in entries {
                let xs = DVector::from_column_slice(&x[state * k..(state + 1) * k]);
                let mut prod = xs.clone() * *mean;
                if let Some(m) = m {
                    prod += m * &xs * *std;
                }
                for l in 0..k {
                    f[row * k + l] += a * prod[l];
                }
            }
        }
        if let Some(jac) = jac {
            for &(r, c, a) in &self.kinematics {
                for l in 0..k {
                    jac[(r * k + l, c * k + l)] += a;
                }
            }
            for (entries, mean, std, m) in &self.linear {
                for &(row, state, a) in entries {
                    for r in 0..k {
                        jac[(row * k + r, state * k + r)] += a * mean;
                        if let Some(m) = m {
                            for c in 0..k {
                                jac[(row * k + r, state * k + c)] += a * std * m[(r, c)];
                            }
                        }
                    }
                }
            }
        }
    }
}

impl VectorField for GalerkinBogie {
    fn dim(&self) -> usize {
        4 * self.basis_size()
    }

    fn eval(&self, x: &[f64], v: f64, f: &mut [f64]) {
        f.fill(0.0);
        self.linear_part(x, f, None);
        self.project(x, v, f, None, None);
    }

    fn jacobian(&self, x: &[f64], v: f64, jac: &mut DMatrix<f64>) {
        let mut f = vec![0.0; self.dim()];
        let mut fp = vec![0.0; self.dim()];
        self.eval_with_derivatives(x, v, &mut f, jac, &mut fp);
    }

    fn dfdp(&self, x: &[f64], v: f64, fp: &mut [f64]) {
        let mut f = vec![0.0; self.dim()];
        let mut jac = DMatrix::zeros(self.dim(), self.dim());
        self.eval_with_derivatives(x, v, &mut f, &mut jac, fp);
    }

    fn eval_with_derivatives(
        &self,
        x: &[f64],
        v: f64,
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
        fp: &mut [f64],
    ) {
        f.fill(0.0);
        jac.fill(0.0);
        fp.fill(0.0);
        self.linear_part(x, f, Some(jac));
        self.project(x, v, f, Some(jac), Some(fp));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::inputs::Preset;
    use continuation::system::jacobian_fd;

    /// u' = -Z u, Z ~ N(0, 1): the Galerkin system x' = -M x of degree P has the solution
    /// exp(-M t) x0 (checked against nalgebra's matrix exponential of its own matrix), and
    /// its mean converges to the exact E[u] = exp(t^2 / 2) as P grows.
    #[test]
    fn galerkin_of_linear_decay_against_closed_forms() {
        let t = 1.0;
        let exact = (t * t / 2.0f64).exp();
        let mut last_err = f64::INFINITY;
        for p in [2, 4, 6, 8] {
            let idx = total_degree(1, p);
            let m = multiplication_matrix(&idx, 0);
            let mut x0 = DVector::zeros(p + 1);
            x0[0] = 1.0;
            let ode =
                continuation::test_problems::LinearSystem::new(-&m, DMatrix::zeros(p + 1, p + 1));
            let x = continuation::flow(
                &ode,
                x0.as_slice(),
                0.0,
                t,
                &mut continuation::Dop853::new(continuation::IntegratorOptions::with_tolerances(
                    1e-12, 1e-14,
                )),
            )
            .unwrap();
            let expm = (-&m * t).exp() * &x0;
            for i in 0..=p {
                assert!((x[i] - expm[i]).abs() < 1e-10, "P = {p}, coefficient {i}");
            }
            let err = (x[0] - exact).abs();
            assert!(err < last_err, "P = {p}: mean error {err} did not shrink");
            last_err = err;
        }
        assert!(last_err < 1e-6, "{last_err}");
        // Z He_j = He_{j+1} + j He_{j-1}: the matrix has 1 below and j above the diagonal
        let m = multiplication_matrix(&total_degree(1, 5), 0);
        for r in 0..6 {
            for c in 0..6 {
                let expected = if r == c + 1 {
                    1.0
                } else if c == r + 1 {
                    c as f64
                } else {
                    0.0
                };
                assert!(
                    (m[(r, c)] - expected).abs() < 1e-14,
                    "M[{r},{c}] = {}",
                    m[(r, c)]
                );
            }
        }
        // in 2-D, Z_2 acts on the second index only
        let idx = total_degree(2, 2);
        let m2 = multiplication_matrix(&idx, 1);
        let find = |a: [usize; 2]| idx.iter().position(|b| b[..] == a[..]).unwrap();
        assert!((m2[(find([1, 1]), find([1, 0]))] - 1.0).abs() < 1e-14);
        assert!((m2[(find([1, 0]), find([1, 1]))] - 1.0).abs() < 1e-14);
        assert_eq!(m2[(find([1, 1]), find([0, 1]))], 0.0);
    }

    #[test]
    fn jacobian_is_the_derivative_of_the_projection() {
        let base = BogieParams::default();
        let inputs = RandomInputs::preset(&["k6", "k4"], Preset::IndependentSides).unwrap();
        let g = GalerkinBogie::new(&base, &inputs, 2, None).unwrap();
        let k = g.basis_size();
        let mut x = g.deterministic_state(&[0.004, 0.001, 0.02, -0.01]);
        for (i, xi) in x.iter_mut().enumerate() {
            if i % k != 0 {
                *xi = 1e-4 * ((i * 37 % 11) as f64 - 5.0) / 5.0;
            }
        }
        let ja = g.jacobian_mat(&x, 60.0);
        let jn = jacobian_fd(&g, &x, 60.0, 1e-7);
        let scale = ja.abs().max();
        assert!(
            (&ja - &jn).abs().max() < 1e-5 * scale,
            "{}",
            (&ja - &jn).abs().max() / scale
        );
    }
}
