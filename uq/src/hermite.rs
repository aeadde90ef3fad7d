//! Probabilists' Hermite polynomials He_n (orthogonal for the standard normal density,
//! E[He_m He_n] = n! delta_mn) and their Gauss quadrature.

use nalgebra::{DMatrix, SymmetricEigen};

/// He_0(x), ..., He_n(x) by the three-term recurrence He_{k+1} = x He_k - k He_{k-1}.
pub fn hermite_values(n: usize, x: f64) -> Vec<f64> {
    let mut h = Vec::with_capacity(n + 1);
    h.push(1.0);
    if n >= 1 {
        h.push(x);
    }
    for k in 1..n {
        let next = x * h[k] - k as f64 * h[k - 1];
        h.push(next);
    }
    h
}

/// The norm gamma_n = E[He_n^2] = n!.
pub fn hermite_norm(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}

/// The triple product E[He_a He_b He_c] for a standard normal variable:
/// a! b! c! / ((s - a)! (s - b)! (s - c)!) with s = (a + b + c) / 2 when a + b + c is even
/// and the triangle inequality holds, else 0.
pub fn triple_product(a: usize, b: usize, c: usize) -> f64 {
    let sum = a + b + c;
    if sum % 2 == 1 {
        return 0.0;
    }
    let s = sum / 2;
    if s < a || s < b || s < c {
        return 0.0;
    }
    hermite_norm(a) * hermite_norm(b) * hermite_norm(c)
        / (hermite_norm(s - a) * hermite_norm(s - b) * hermite_norm(s - c))
}

/// E[Z^k] for a standard normal Z: (k - 1)!! for even k, 0 for odd k.
pub fn normal_moment(k: usize) -> f64 {
    if k % 2 == 1 {
        0.0
    } else {
        (1..k).step_by(2).map(|j| j as f64).product()
    }
}

/// A one-dimensional quadrature rule: nodes and weights summing to 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule1d {
    /// Nodes, ascending.
    pub nodes: Vec<f64>,
    /// Weights (probabilities), summing to 1.
    pub weights: Vec<f64>,
}

impl Rule1d {
    /// The rule applied to `f`: sum of w_i f(x_i).
    pub fn integrate(&self, f: impl Fn(f64) -> f64) -> f64 {
        self.nodes
            .iter()
            .zip(&self.weights)
            .map(|(x, w)| w * f(*x))
            .sum()
    }
}

/// The n-point Gauss-Hermite rule for the standard normal weight, exact for polynomials of
/// degree 2n - 1. Golub-Welsch: the nodes are the eigenvalues of the symmetric Jacobi
/// matrix of the recurrence (zero diagonal, off-diagonal sqrt(k)), the weights the squared
/// first components of its unit eigenvectors (times the total mass 1).
pub fn gauss_hermite(n: usize) -> Rule1d {
    assert!(n >= 1, "a Gauss rule needs at least one node");
    let mut j = DMatrix::zeros(n, n);
    for k in 1..n {
        let b = (k as f64).sqrt();
        j[(k - 1, k)] = b;
        j[(k, k - 1)] = b;
    }
    let eig = SymmetricEigen::new(j);
    let mut pairs: Vec<(f64, f64)> = (0..n)
        .map(|i| (eig.eigenvalues[i], eig.eigenvectors[(0, i)].powi(2)))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Symmetrize: the exact rule is symmetric about 0; averaging removes round-off asymmetry.
    let mut nodes: Vec<f64> = pairs.iter().map(|p| p.0).collect();
    let mut weights: Vec<f64> = pairs.iter().map(|p| p.1).collect();
    for i in 0..n / 2 {
        let (a, b) = (i, n - 1 - i);
        let x = 0.5 * (nodes[b] - nodes[a]);
        let w = 0.5 * (weights[a] + weights[b]);
        nodes[a] = -x;
        nodes[b] = x;
        weights[a] = w;
        weights[b] = w;
    }
    if n % 2 == 1 {
        nodes[n / 2] = 0.0;
    }
    let total: f64 = weights.iter().sum();
    weights.iter_mut().for_each(|w| *w /= total);
    Rule1d { nodes, weights }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_moments_up_to_degree_2n_minus_1() {
        // up to 16 points (collocation uses at most 8): beyond, Golub-Welsch weights of the
        // outermost nodes lose digits against the 1e-11 tolerance
        for n in 1..=16 {
            let r = gauss_hermite(n);
            assert!((r.weights.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            for k in 0..2 * n {
                let q: f64 = r.integrate(|x| x.powi(k as i32));
                // round-off is relative to the sum of |terms|, which odd moments cancel
                let scale: f64 = r.integrate(|x| x.abs().powi(k as i32));
                let exact = normal_moment(k);
                assert!(
                    (q - exact).abs() <= 1e-11 * scale.max(1.0),
                    "n = {n}, k = {k}: {q} vs {exact}"
                );
            }
            // and not beyond: degree 2n is off (for the even case it must differ)
            let k = 2 * n;
            let q: f64 = r.integrate(|x| x.powi(k as i32));
            assert!(
                (q - normal_moment(k)).abs() > 1e-6 * normal_moment(k),
                "n = {n} should not be exact at degree {k}"
            );
        }
    }

    #[test]
    fn hermite_polynomials_are_orthogonal_with_norm_factorial() {
        let r = gauss_hermite(12);
        for a in 0..=8 {
            for b in 0..=8 {
                let q: f64 = r
                    .nodes
                    .iter()
                    .zip(&r.weights)
                    .map(|(x, w)| {
                        let h = hermite_values(8, *x);
                        w * h[a] * h[b]
                    })
                    .sum();
                let exact = if a == b { hermite_norm(a) } else { 0.0 };
                assert!(
                    (q - exact).abs() < 1e-9 * exact.max(1.0),
                    "<He_{a}, He_{b}> = {q}"
                );
            }
        }
        assert_eq!(hermite_values(3, 2.0), vec![1.0, 2.0, 3.0, 2.0]); // He_3 = x^3 - 3x
    }

    /// The closed-form triple products against quadrature (exact for degree <= 23).
    #[test]
    fn triple_products_match_quadrature() {
        let r = gauss_hermite(12);
        for a in 0..=5 {
            for b in 0..=5 {
                for c in 0..=6 {
                    let q: f64 = r
                        .nodes
                        .iter()
                        .zip(&r.weights)
                        .map(|(x, w)| {
                            let h = hermite_values(6, *x);
                            w * h[a] * h[b] * h[c]
                        })
                        .sum();
                    let exact = triple_product(a, b, c);
                    assert!(
                        (q - exact).abs() < 1e-8 * exact.abs().max(1.0),
                        "E[He_{a} He_{b} He_{c}] = {q} vs {exact}"
                    );
                }
            }
        }
    }
}
