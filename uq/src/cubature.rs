//! Cubature rules for independent standard normal inputs in d dimensions: tensor products
//! of one-dimensional rules, and Smolyak constructions on any downward-closed set of
//! multi-indices (levels per dimension) by the combination technique with merged nodes:
//! isotropic sparse grids, and the sets an adaptive construction builds. With a nested
//! family (Genz-Keister) the component grids share their nodes, so a sparse grid needs
//! far fewer evaluations than with Gauss-Hermite rules.

use crate::genz_keister;
use crate::hermite::{Rule1d, gauss_hermite};
use std::collections::{BTreeMap, HashSet};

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

/// A family of one-dimensional rules for the standard normal weight, by level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// Gauss-Hermite with level + 1 nodes (exact to degree 2 level + 1); not nested.
    GaussHermite,
    /// Genz-Keister with 1, 3, 9, 19, 35 nodes (levels 0-4); nested.
    GenzKeister,
}

impl Family {
    /// The rule of `level`.
    pub fn rule(self, level: usize) -> Rule1d {
        match self {
            Family::GaussHermite => gauss_hermite(level + 1),
            Family::GenzKeister => genz_keister::genz_keister(level),
        }
    }

    /// The degree to which the rule of `level` is exact.
    pub fn degree(self, level: usize) -> usize {
        match self {
            Family::GaussHermite => 2 * level + 1,
            Family::GenzKeister => genz_keister::degree(level),
        }
    }

    /// The highest level available (None: unbounded).
    pub fn max_level(self) -> Option<usize> {
        match self {
            Family::GaussHermite => None,
            Family::GenzKeister => Some(genz_keister::LEVELS - 1),
        }
    }
}

/// The key under which a node is merged and looked up (coordinates rounded to 1e-12).
pub fn node_key(z: &[f64]) -> Vec<i64> {
    z.iter().map(|x| (x * 1e12).round() as i64).collect()
}

/// The tensor product of the family's rules at the levels `beta`.
pub fn tensor_grid(family: Family, beta: &[usize]) -> Cubature {
    let mut nodes = vec![Vec::with_capacity(beta.len())];
    let mut weights = vec![1.0];
    for &l in beta {
        let r = family.rule(l);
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

/// The Smolyak combination coefficients of a downward-closed set:
/// c_beta = sum over e in {0,1}^d with beta + e in the set of (-1)^|e|; only the
/// nonzero ones are returned, in the set's order.
pub fn combination_coefficients(set: &[Vec<usize>]) -> Vec<(Vec<usize>, f64)> {
    let members: HashSet<&[usize]> = set.iter().map(|b| b.as_slice()).collect();
    let mut out = Vec::new();
    for beta in set {
        let d = beta.len();
        let mut c = 0.0;
        let mut probe = beta.clone();
        for mask in 0u32..(1 << d) {
            for (k, p) in probe.iter_mut().enumerate() {
                *p = beta[k] + ((mask >> k) & 1) as usize;
            }
            if members.contains(probe.as_slice()) {
                c += if mask.count_ones() % 2 == 0 {
                    1.0
                } else {
                    -1.0
                };
            }
        }
        if c != 0.0 {
            out.push((beta.clone(), c));
        }
    }
    out
}

/// The merged Smolyak cubature of a downward-closed set.
pub fn smolyak(family: Family, set: &[Vec<usize>]) -> Cubature {
    let mut merged: BTreeMap<Vec<i64>, (Vec<f64>, f64)> = BTreeMap::new();
    for (beta, c) in combination_coefficients(set) {
        let g = tensor_grid(family, &beta);
        for (z, w) in g.nodes.into_iter().zip(g.weights) {
            merged.entry(node_key(&z)).or_insert_with(|| (z, 0.0)).1 += c * w;
        }
    }
    let (nodes, weights) = merged.into_values().unzip();
    Cubature { nodes, weights }
}

/// The distinct nodes of the component grids of a set (every node any tensor rule of
/// the set uses, including those whose merged weight cancels), in first-seen order.
pub fn set_nodes(family: Family, set: &[Vec<usize>]) -> Vec<Vec<f64>> {
    let mut seen = HashSet::new();
    let mut out = Vec::new();
    for beta in set {
        for z in tensor_grid(family, beta).nodes {
            if seen.insert(node_key(&z)) {
                out.push(z);
            }
        }
    }
    out
}

/// The isotropic set of level L: all beta with |beta| <= L (levels capped by the
/// family's highest).
pub fn isotropic_set(family: Family, d: usize, level: usize) -> Vec<Vec<usize>> {
    crate::multi_index::total_degree(d, level)
        .into_iter()
        .filter(|b| family.max_level().is_none_or(|m| b.iter().all(|&l| l <= m)))
        .collect()
}

/// The tensor Gauss-Hermite rule with `points` nodes per dimension in d dimensions
/// (exact for polynomials of degree 2 points - 1 in each variable).
pub fn tensor_rule(d: usize, points: usize) -> Cubature {
    tensor_grid(Family::GaussHermite, &vec![points - 1; d])
}

/// The Smolyak sparse grid of level l >= 0 in d dimensions on Gauss-Hermite rules U^i
/// with i points (exact to degree 2 i - 1): the combination technique on the set
/// |alpha| <= l of levels alpha = i - 1, exact for all polynomials of total degree
/// <= 2 l + 1. Coinciding nodes of the component grids are merged (their weights added).
pub fn sparse_grid(d: usize, level: usize) -> Cubature {
    smolyak(
        Family::GaussHermite,
        &isotropic_set(Family::GaussHermite, d, level),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multi_index::total_degree;

    /// E[prod Z_i^{k_i}] for independent standard normals.
    /// E[prod Z_i^{k_i}] for independent standard normals.
    fn moment(k: &[usize]) -> f64 {
        k.iter()
            .map(|&k| crate::hermite::normal_moment(k))
            .product()
    }

    fn monomial(z: &[f64], k: &[usize]) -> f64 {
        z.iter().zip(k).map(|(x, &e)| x.powi(e as i32)).product()
    }

    /// The rule integrates every monomial of total degree <= `degree` in d variables
    /// (relative to max(1, the moment)).
    fn assert_exact(g: &Cubature, d: usize, degree: usize, tol: f64) {
        for k in total_degree(d, degree) {
            let (q, exact) = (g.integrate(|z| monomial(z, &k)), moment(&k));
            assert!(
                (q - exact).abs() < tol * exact.max(1.0),
                "d {d}, degree {degree}, {k:?}: {q} vs {exact}"
            );
        }
    }

    /// The isotropic grid of `family` at `level` in d dimensions.
    fn isotropic(family: Family, d: usize, level: usize) -> Cubature {
        smolyak(family, &isotropic_set(family, d, level))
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
                assert_exact(&g, d, 2 * level + 1, 1e-8);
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

    /// The nested isotropic grid is exact for total degree 2L+1 (the exactness of the
    /// Smolyak construction on rules exact to degree >= 2l+1 at level l), and saves
    /// nodes over the non-nested one at the same guaranteed total degree: 3-D 147
    /// against 165, 6-D 689 against 1,433 (small counts hand-checked from the new nodes
    /// per level, 1, 2, 6, 10, 16).
    #[test]
    fn nested_isotropic_grids_are_exact_and_smaller() {
        for d in 1..=4 {
            for level in 0..=4 {
                let g = isotropic(Family::GenzKeister, d, level);
                assert!((g.weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                assert_exact(&g, d, 2 * level + 1, 1e-9);
            }
        }
        let gk = |d, l| isotropic(Family::GenzKeister, d, l).nodes.len();
        let gh = |d, l| isotropic(Family::GaussHermite, d, l).nodes.len();
        assert_eq!(gk(1, 4), 35);
        assert_eq!(gk(2, 1), 5);
        // d = 3, L = 2: 1 + 3*2 + 3*6 + 3*2*2 = 37 (new nodes per level 1, 2, 6, 10, 16)
        assert_eq!(gk(3, 2), 37);
        // at the same guaranteed total degree, 9: the nested level 3 against the
        // Gauss-Hermite level 4, in 3 and 6 dimensions
        assert_exact(&isotropic(Family::GenzKeister, 3, 3), 3, 9, 1e-9);
        assert_eq!((gk(3, 3), gh(3, 4)), (147, 165));
        assert_eq!((gk(6, 3), gh(6, 4)), (689, 1433));
    }

    #[test]
    fn combination_coefficients_of_the_classical_formula() {
        // isotropic: c = (-1)^(L - |b|) C(d - 1, L - |b|) for L - d + 1 <= |b| <= L
        let set = isotropic_set(Family::GaussHermite, 3, 3);
        for (b, c) in combination_coefficients(&set) {
            let k = 3 - b.iter().sum::<usize>();
            let expect = if k % 2 == 0 { 1.0 } else { -1.0 } * crate::multi_index::binomial(2, k);
            assert_eq!(c, expect, "{b:?}");
        }
    }
}
