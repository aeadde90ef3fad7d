//! Cubature rules for independent standard normal inputs in d dimensions: tensor products
//! of Gauss-Hermite rules, and Smolyak sparse grids built from the same rules by the
//! combination technique with merged nodes.

use crate::hermite::{Rule1d, gauss_hermite};
use crate::multi_index::{binomial, total_degree};
use std::collections::BTreeMap;

/// A cubature rule: nodes z in R^d and weights (summing to 1; sparse-grid weights may be
/// negative).
#[derive(Debug, Clone, PartialEq)]
pub struct Cubature {
    /// The nodes, each of dimension d.
    pub nodes: Vec<Vec<f64>>,
    /// The weights.
    pub weights: Vec<f64>,
}

impl Cubature {
    /// The rule's approximation of E[g(Z)].
    pub fn integrate(&self, g: impl Fn(&[f64]) -> f64) -> f64 {
        self.nodes
            .iter()
            .zip(&self.weights)
            .map(|(z, w)| w * g(z))
            .sum()
    }
}

fn tensor_of(rules: &[&Rule1d]) -> Cubature {
    let mut nodes = vec![Vec::new()];
    let mut weights = vec![1.0];
    for r in rules {
        let mut nn = Vec::with_capacity(nodes.len() * r.nodes.len());
        let mut nw = Vec::with_capacity(nodes.len() * r.nodes.len());
        for (z, w) in nodes.iter().zip(&weights) {
            for (x, v) in r.nodes.iter().zip(&r.weights) {
                let mut zz = z.clone();
                zz.push(*x);
                nn.push(zz);
                nw.push(w * v);
            }
        }
        nodes = nn;
        weights = nw;
    }
    Cubature { nodes, weights }
}

/// The tensor Gauss-Hermite rule with `points` nodes per dimension in d dimensions
/// (exact for polynomials of degree 2 points - 1 in each variable).
pub fn tensor_rule(d: usize, points: usize) -> Cubature {
    let r = gauss_hermite(points);
    tensor_of(&vec![&r; d])
}

/// The Smolyak sparse grid of level l >= 0 in d dimensions on Gauss-Hermite rules U^i
/// with i points (exact to degree 2 i - 1). Combination technique, with q = l + d and
/// indices i_k >= 1:
///
/// ```text
/// A(l, d) = sum over q - d + 1 <= |i| <= q of (-1)^(q - |i|) C(d - 1, q - |i|) U^{i_1} x ... x U^{i_d}
/// ```
///
/// exact for all polynomials of total degree <= 2 l + 1. Coinciding nodes of the
/// component grids are merged (their weights added).
pub fn sparse_grid(d: usize, level: usize) -> Cubature {
    let q = level + d;
    let rules: Vec<Rule1d> = (1..=level + 1).map(gauss_hermite).collect();
    let mut merged: BTreeMap<Vec<i64>, (Vec<f64>, f64)> = BTreeMap::new();
    // alpha = i - 1 runs over |alpha| <= level; the bounds on |i| select the terms.
    for alpha in total_degree(d, level) {
        let s = alpha.iter().sum::<usize>() + d; // |i|
        if s + d < q + 1 {
            continue;
        }
        let k = q - s;
        if k > d - 1 {
            continue;
        }
        let coef = if k % 2 == 0 { 1.0 } else { -1.0 } * binomial(d - 1, k);
        let comp: Vec<&Rule1d> = alpha.iter().map(|&a| &rules[a]).collect();
        let grid = tensor_of(&comp);
        for (z, w) in grid.nodes.into_iter().zip(grid.weights) {
            let key: Vec<i64> = z.iter().map(|x| (x * 1e12).round() as i64).collect();
            merged.entry(key).or_insert_with(|| (z.clone(), 0.0)).1 += coef * w;
        }
    }
    let (nodes, weights) = merged.into_values().unzip();
    Cubature { nodes, weights }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// E[prod Z_i^{k_i}] for independent standard normals.
    fn moment(k: &[usize]) -> f64 {
        k.iter()
            .map(|&k| {
                if k % 2 == 1 {
                    0.0
                } else {
                    (1..k).step_by(2).map(|j| j as f64).product()
                }
            })
            .product()
    }

    fn monomial(z: &[f64], k: &[usize]) -> f64 {
        z.iter().zip(k).map(|(x, &e)| x.powi(e as i32)).product()
    }

    #[test]
    fn tensor_rule_is_exact_per_variable() {
        let c = tensor_rule(3, 4);
        assert_eq!(c.nodes.len(), 64);
        for k in crate::multi_index::tensor(3, 7) {
            let q = c.integrate(|z| monomial(z, &k));
            assert!((q - moment(&k)).abs() < 1e-9 * moment(&k).max(1.0), "{k:?}");
        }
    }

    /// Exact for every monomial of total degree <= 2 l + 1, and the node counts of the
    /// merged grids (hand-counted: d = 2: 5 nodes at level 1, 13 at level 2; d = 3: 7 at
    /// level 1; level 0 is the single node at the origin).
    #[test]
    fn sparse_grid_exactness_and_node_counts() {
        for d in 1..=4 {
            for level in 0..=4 {
                let g = sparse_grid(d, level);
                assert!((g.weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                for k in total_degree(d, 2 * level + 1) {
                    let q = g.integrate(|z| monomial(z, &k));
                    let exact = moment(&k);
                    assert!(
                        (q - exact).abs() < 1e-8 * exact.max(1.0),
                        "d {d} level {level} {k:?}: {q} vs {exact}"
                    );
                }
            }
        }
        assert_eq!(sparse_grid(2, 0).nodes.len(), 1);
        assert_eq!(sparse_grid(2, 1).nodes.len(), 5);
        assert_eq!(sparse_grid(2, 2).nodes.len(), 13);
        assert_eq!(sparse_grid(3, 1).nodes.len(), 7);
        assert_eq!(sparse_grid(1, 3).nodes.len(), 4);
        // Gauss-Hermite rules are not nested, so in 3-D the sparse grid saves nothing
        // (25, 69, 165 nodes at levels 2, 3, 4 against 27, 64, 125 for the tensor rule of
        // the same 1-D degree); it pays off in higher dimension: 389 against 4096 in 6-D.
        assert_eq!(sparse_grid(3, 4).nodes.len(), 165);
        assert_eq!(sparse_grid(6, 3).nodes.len(), 389);
    }
}
