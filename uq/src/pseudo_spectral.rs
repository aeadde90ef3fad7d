//! The sparse pseudo-spectral projection onto a Hermite chaos (Conrad and Marzouk 2013,
//! "Adaptive Smolyak pseudospectral approximations"): each component tensor rule of a
//! Smolyak set projects only onto the polynomials its nodes integrate exactly against
//! each other (degree <= floor(D/2) per dimension for a rule exact to degree D), and the
//! projections are combined with the Smolyak coefficients. Unlike one projection of all
//! nodes onto a total-degree basis, this reproduces every polynomial in the span exactly
//! and does not alias.

use crate::chaos::{Chaos, basis_norm};
use crate::cubature::{Family, combination_coefficients, node_key, tensor_grid};
use crate::hermite::hermite_values;
use std::collections::{BTreeMap, HashMap};

/// The chaos coefficients of one tensor rule's projection: the rule at levels `beta`
/// onto the Hermite polynomials of degree <= floor(D(beta_k)/2) in each dimension.
/// `f` gives the function's value at a node.
pub fn tensor_projection(
    family: Family,
    beta: &[usize],
    f: &dyn Fn(&[f64]) -> f64,
) -> BTreeMap<Vec<usize>, f64> {
    let grid = tensor_grid(family, beta);
    let caps: Vec<usize> = beta.iter().map(|&l| family.degree(l) / 2).collect();
    let basis = crate::multi_index::tensor_capped(&caps);
    let max_degree = caps.iter().copied().max().unwrap_or(0);
    let mut coef = vec![0.0; basis.len()];
    for (z, w) in grid.nodes.iter().zip(&grid.weights) {
        let fz = w * f(z);
        let h: Vec<Vec<f64>> = z.iter().map(|&x| hermite_values(max_degree, x)).collect();
        for (c, alpha) in coef.iter_mut().zip(&basis) {
            *c += fz
                * alpha
                    .iter()
                    .enumerate()
                    .map(|(i, &a)| h[i][a])
                    .product::<f64>();
        }
    }
    basis
        .into_iter()
        .zip(coef)
        .map(|(alpha, c)| {
            let g = basis_norm(&alpha);
            (alpha, c / g)
        })
        .collect()
}

/// Adds `scale` times the coefficients `b` to `a`.
pub fn add_scaled(a: &mut BTreeMap<Vec<usize>, f64>, b: &BTreeMap<Vec<usize>, f64>, scale: f64) {
    for (alpha, c) in b {
        *a.entry(alpha.clone()).or_insert(0.0) += scale * c;
    }
}

/// A chaos from a map of coefficients (the zero index first, then graded).
pub fn chaos_from(coefficients: BTreeMap<Vec<usize>, f64>, d: usize) -> Chaos {
    let mut pairs: Vec<(Vec<usize>, f64)> = coefficients.into_iter().collect();
    if pairs.is_empty() {
        pairs.push((vec![0; d], 0.0));
    }
    pairs.sort_by(|a, b| {
        let (sa, sb) = (a.0.iter().sum::<usize>(), b.0.iter().sum::<usize>());
        sa.cmp(&sb).then_with(|| b.0.cmp(&a.0))
    });
    let (indices, coefficients) = pairs.into_iter().unzip();
    Chaos {
        indices,
        coefficients,
    }
}

/// The sparse pseudo-spectral projection of `f` over a downward-closed set.
pub fn pseudo_spectral(family: Family, set: &[Vec<usize>], f: &dyn Fn(&[f64]) -> f64) -> Chaos {
    let d = set.first().map_or(0, |b| b.len());
    let mut total = BTreeMap::new();
    for (beta, c) in combination_coefficients(set) {
        add_scaled(&mut total, &tensor_projection(family, &beta, f), c);
    }
    chaos_from(total, d)
}

/// Values at nodes looked up by [`node_key`].
#[derive(Debug, Clone, Default)]
pub struct NodeTable {
    values: HashMap<Vec<i64>, Vec<f64>>,
}

impl NodeTable {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }
    /// Records the outputs at z.
    pub fn insert(&mut self, z: &[f64], outputs: Vec<f64>) {
        self.values.insert(node_key(z), outputs);
    }
    /// Whether z has been evaluated.
    pub fn contains(&self, z: &[f64]) -> bool {
        self.values.contains_key(&node_key(z))
    }
    /// Output `k` at z (panics if z was never evaluated: a logic error).
    pub fn get(&self, z: &[f64], k: usize) -> f64 {
        self.values[&node_key(z)][k]
    }
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.values.len()
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pseudo-spectral projection reproduces a polynomial in its span exactly,
    /// coefficient by coefficient, on an anisotropic set.
    #[test]
    fn pseudo_spectral_projection_is_exact_in_its_span() {
        // f = 2 + He_1(z0) He_2(z1) - 0.5 He_4(z0) + He_1(z2)
        let f = |z: &[f64]| {
            let h0 = hermite_values(4, z[0]);
            let h1 = hermite_values(2, z[1]);
            2.0 + h0[1] * h1[2] - 0.5 * h0[4] + z[2]
        };
        let set = vec![
            vec![0, 0, 0],
            vec![1, 0, 0],
            vec![2, 0, 0],
            vec![0, 1, 0],
            vec![1, 1, 0],
            vec![0, 0, 1],
        ];
        let c = pseudo_spectral(Family::GenzKeister, &set, &f);
        assert!((c.mean() - 2.0).abs() < 1e-12);
        // variance 1!2! + 0.25 * 4! + 1 = 2 + 6 + 1 = 9
        assert!((c.variance() - 9.0).abs() < 1e-10, "{}", c.variance());
        assert!((c.sobol_first(2) - 1.0 / 9.0).abs() < 1e-12);
        for z in [[0.3, -1.0, 2.0], [1.5, 0.5, -0.2]] {
            assert!((c.eval(&z) - f(&z)).abs() < 1e-10);
        }
        // and with Gauss-Hermite rules too (the same construction, not nested)
        let c = pseudo_spectral(
            Family::GaussHermite,
            &[
                vec![0, 0, 0],
                vec![1, 0, 0],
                vec![2, 0, 0],
                vec![3, 0, 0],
                vec![4, 0, 0],
                vec![0, 1, 0],
                vec![0, 2, 0],
                vec![1, 1, 0],
                vec![1, 2, 0],
                vec![0, 0, 1],
            ],
            &f,
        );
        assert!((c.variance() - 9.0).abs() < 1e-10, "{}", c.variance());
    }
}
