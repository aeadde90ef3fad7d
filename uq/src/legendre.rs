//! Rules on [0, 1] with probability weights for the uniform measure, which is what a
//! bounded input's conditional measure on an element becomes in its probability
//! coordinate u = F(x): Gauss-Legendre (the highest degree for its nodes) and Fejer's
//! second rule (nested: the rule of 2n + 1 nodes contains the one of n, so a refinement
//! keeps every value computed; open, so no node sits on an element's boundary).

use crate::hermite::Rule1d;

/// The n-point Gauss-Legendre rule on [0, 1], weights summing to 1, exact for
/// polynomials of degree 2n - 1. Nodes by Newton's method on P_n from the asymptotic
/// guesses cos(pi (i - 1/4) / (n + 1/2)), weights 2 / ((1 - x^2) P_n'(x)^2) on [-1, 1].
pub fn gauss_legendre(n: usize) -> Rule1d {
    assert!(n >= 1, "a Gauss rule needs at least one node");
    let mut pairs = Vec::with_capacity(n);
    for i in 0..n.div_ceil(2) {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre_and_derivative(n, x);
            dp = d;
            let step = p / d;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre_and_derivative(n, x);
        dp = if d.is_finite() { d } else { dp };
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        pairs.push((x, w));
    }
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    for (i, &(x, w)) in pairs.iter().enumerate() {
        // x > 0 descending from the largest: mirror onto both ends of [0, 1]
        nodes[n - 1 - i] = 0.5 * (1.0 + x);
        nodes[i] = 0.5 * (1.0 - x);
        weights[n - 1 - i] = 0.5 * w;
        weights[i] = 0.5 * w;
    }
    if n % 2 == 1 {
        nodes[n / 2] = 0.5;
    }
    let total: f64 = weights.iter().sum();
    weights.iter_mut().for_each(|w| *w /= total);
    Rule1d { nodes, weights }
}

/// Fejer's second rule with n = 2^k - 1 nodes on [0, 1] (weights summing to 1): the
/// nodes (1 - cos(j pi / (n + 1))) / 2, j = 1..n, exact for polynomials of degree n - 1
/// (n for odd n), converging like Clenshaw-Curtis for smooth functions. Weights
/// w_j = 4 sin(t_j) / (n + 1) sum_{k=1}^{(n+1)/2} sin((2k - 1) t_j) / (2k - 1) on [-1, 1].
pub fn fejer2(n: usize) -> Rule1d {
    assert!(n >= 1, "a rule needs at least one node");
    let m = n + 1;
    let mut nodes = Vec::with_capacity(n);
    let mut weights = Vec::with_capacity(n);
    for j in 1..=n {
        let t = std::f64::consts::PI * j as f64 / m as f64;
        let sum: f64 = (1..=m / 2)
            .map(|k| {
                let k = (2 * k - 1) as f64;
                (k * t).sin() / k
            })
            .sum();
        nodes.push(0.5 * (1.0 - t.cos()));
        weights.push(2.0 * t.sin() / m as f64 * sum);
    }
    let total: f64 = weights.iter().sum();
    weights.iter_mut().for_each(|w| *w /= total);
    Rule1d { nodes, weights }
}

/// P_n(x) and P_n'(x) by the three-term recurrence.
fn legendre_and_derivative(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

/// The polynomial through given nodes, by barycentric Lagrange interpolation: its
/// weights are computed once (O(n^2)), each value then costs O(n).
#[derive(Debug, Clone, PartialEq)]
pub struct Barycentric {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl Barycentric {
    /// The interpolant on `nodes` (distinct).
    pub fn new(nodes: &[f64]) -> Self {
        let weights = nodes
            .iter()
            .enumerate()
            .map(|(j, xj)| {
                nodes
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| *k != j)
                    .fold(1.0, |w, (_, xk)| w / (xj - xk))
            })
            .collect();
        Self {
            nodes: nodes.to_vec(),
            weights,
        }
    }

    /// The value at `x` of the polynomial through (nodes, `values`): exact at the nodes.
    pub fn eval(&self, values: &[f64], x: f64) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for ((xj, wj), vj) in self.nodes.iter().zip(&self.weights).zip(values) {
            let d = x - xj;
            if d == 0.0 {
                return *vj;
            }
            let t = wj / d;
            num += t * vj;
            den += t;
        }
        num / den
    }
}

/// The value at `x` of the polynomial through (nodes, values) (one-off: a
/// [`Barycentric`] built and evaluated once).
pub fn interpolate(nodes: &[f64], values: &[f64], x: f64) -> f64 {
    Barycentric::new(nodes).eval(values, x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact for x^k up to k = 2n - 1 (int_0^1 x^k dx = 1 / (k + 1)), symmetric, and the
    /// 5-point nodes are the closed form's.
    #[test]
    fn exact_to_degree_2n_minus_1() {
        for n in 1..=40 {
            let r = gauss_legendre(n);
            assert!((r.weights.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            for k in 0..2 * n {
                let q: f64 = r.integrate(|x| x.powi(k as i32));
                assert!(
                    (q - 1.0 / (k as f64 + 1.0)).abs() < 1e-13,
                    "n {n} k {k}: {q}"
                );
            }
            for i in 0..n {
                assert!((r.nodes[i] + r.nodes[n - 1 - i] - 1.0).abs() < 1e-15);
            }
        }
        let r = gauss_legendre(5);
        let x = (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
        assert!((r.nodes[3] - 0.5 * (1.0 + x)).abs() < 1e-15);
    }

    /// Fejer's second rule: nested (every node of n is one of 2n + 1), exact for x^k up
    /// to degree n - 1, and spectrally accurate for exp.
    #[test]
    fn fejer_is_nested_and_exact() {
        for k in 1..=7 {
            let n = (1 << k) - 1;
            let r = fejer2(n);
            for d in 0..n {
                let q: f64 = r.integrate(|x| x.powi(d as i32));
                assert!(
                    (q - 1.0 / (d as f64 + 1.0)).abs() < 1e-13,
                    "n {n} degree {d}: {q}"
                );
            }
            let finer = fejer2(2 * n + 1);
            for x in &r.nodes {
                assert!(finer.nodes.iter().any(|y| (x - y).abs() < 1e-15));
            }
        }
        let r = fejer2(15);
        let q: f64 = r.integrate(|x| x.exp());
        assert!((q - (1f64.exp() - 1.0)).abs() < 1e-14);
    }

    #[test]
    fn interpolation_is_exact_for_polynomials_of_the_rule() {
        let r = gauss_legendre(6);
        let f = |x: f64| 3.0 * x.powi(5) - x * x + 0.5;
        let v: Vec<f64> = r.nodes.iter().map(|&x| f(x)).collect();
        for x in [0.0, 0.1, 0.37, 0.99, 1.0] {
            assert!((interpolate(&r.nodes, &v, x) - f(x)).abs() < 1e-12);
        }
    }
}
