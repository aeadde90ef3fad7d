//! The dimension-adaptive Smolyak construction of Gerstner and Griebel (2003,
//! "Dimension-adaptive tensor-product quadrature"), driven by the hierarchical surplus
//! of the pseudo-spectral projection (Conrad and Marzouk 2013).
//!
//! The set of levels grows one index at a time: the active index with the largest
//! surplus moves to the old set and its forward neighbours whose backward neighbours are
//! all old join the active set. The surplus of an index beta is the chaos
//! Delta_beta = sum over e in {0,1}^d of (-1)^|e| P_(beta - e) (P the tensor
//! projections); its indicator is its L2 norm (the square root of its variance plus its
//! mean squared) over the current standard deviation, the largest over the outputs.
//! The construction stops when the active indicators sum to less than the tolerance (the
//! estimate of the relative error of the standard deviation; the variance's is about
//! twice it) or when the node budget is spent, which the result says.
//!
//! Like every adaptive construction it can be fooled: an input with no effect of its own
//! but an interaction with another is found late (its interaction index becomes
//! admissible only after its own first level is refined, which a zero surplus delays).
//!
//! The function is evaluated in batches (every new node of one step at once), so a
//! caller can evaluate a batch in parallel.

use crate::chaos::Chaos;
use crate::cubature::{Family, tensor_grid};
use crate::pseudo_spectral::{NodeTable, add_scaled, chaos_from, tensor_projection};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};

/// Settings of the construction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveOptions {
    /// Stop when the active indicators sum to less than this.
    pub tolerance: f64,
    /// Stop before a step would exceed this many nodes.
    pub max_nodes: usize,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        // the estimate is conservative: at 1e-2 the variances of the critical speeds in
        // 3 to 9 dimensions are within 1e-6 of the reference (`bifur grids`)
        Self {
            tolerance: 1e-2,
            max_nodes: 5000,
        }
    }
}

/// One step of the construction, for a convergence history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveStep {
    /// Nodes evaluated so far.
    pub nodes: usize,
    /// The error estimate (the sum of the active indicators).
    pub error_estimate: f64,
    /// The mean of each output then.
    pub means: Vec<f64>,
    /// The variance of each output then.
    pub variances: Vec<f64>,
}

/// The outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveResult {
    /// The chaos of each output.
    pub chaos: Vec<Chaos>,
    /// The set of levels (old and active indices).
    pub set: Vec<Vec<usize>>,
    /// Every evaluated node, in evaluation order.
    pub nodes: Vec<Vec<f64>>,
    /// The outputs at each node.
    pub values: Vec<Vec<f64>>,
    /// The final error estimate.
    pub error_estimate: f64,
    /// Whether the tolerance was met (false: the budget ran out or no index could be
    /// refined).
    pub converged: bool,
    /// The estimate after each step.
    pub history: Vec<AdaptiveStep>,
}

type Coefficients = BTreeMap<Vec<usize>, f64>;

/// The batch evaluator: the outputs at each node of a batch, or why it failed (`E`, the
/// caller's error, returned inside [`AdaptiveError::Evaluation`]).
pub type BatchEval<'a, E> = dyn FnMut(&[Vec<f64>]) -> Result<Vec<Vec<f64>>, E> + 'a;

/// Why an adaptive construction failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AdaptiveError<E> {
    /// No input or no output.
    #[error(
        "an adaptive grid needs at least one input and one output (got {inputs} and {outputs})"
    )]
    Empty { inputs: usize, outputs: usize },
    /// The evaluator returned the wrong number of results.
    #[error(
        "the evaluator returned {results} results for {nodes} nodes (each with {outputs} outputs expected)"
    )]
    WrongResults {
        results: usize,
        nodes: usize,
        outputs: usize,
    },
    /// The evaluator failed on a batch of `nodes` nodes.
    #[error("{source}")]
    Evaluation {
        /// The size of the batch.
        nodes: usize,
        /// The evaluator's error.
        source: E,
    },
}

struct State<'a, E> {
    family: Family,
    outputs: usize,
    table: NodeTable,
    nodes: Vec<Vec<f64>>,
    values: Vec<Vec<f64>>,
    projections: HashMap<Vec<usize>, Vec<Coefficients>>,
    eval: &'a mut BatchEval<'a, E>,
}

impl<E> State<'_, E> {
    /// Evaluates the nodes of the tensor grids of `betas` not yet known, in one batch.
    fn evaluate(&mut self, betas: &[Vec<usize>]) -> Result<(), AdaptiveError<E>> {
        let mut batch: Vec<Vec<f64>> = Vec::new();
        let mut pending = NodeTable::new();
        for beta in betas {
            for z in tensor_grid(self.family, beta).nodes {
                if !self.table.contains(&z) && !pending.contains(&z) {
                    pending.insert(&z, Vec::new());
                    batch.push(z);
                }
            }
        }
        if batch.is_empty() {
            return Ok(());
        }
        let out = (self.eval)(&batch).map_err(|source| AdaptiveError::Evaluation {
            nodes: batch.len(),
            source,
        })?;
        if out.len() != batch.len() || out.iter().any(|v| v.len() != self.outputs) {
            return Err(AdaptiveError::WrongResults {
                results: out.len(),
                nodes: batch.len(),
                outputs: self.outputs,
            });
        }
        for (z, v) in batch.into_iter().zip(out) {
            self.table.insert(&z, v.clone());
            self.nodes.push(z);
            self.values.push(v);
        }
        Ok(())
    }

    fn projection(&mut self, beta: &[usize]) -> &Vec<Coefficients> {
        if !self.projections.contains_key(beta) {
            let table = &self.table;
            let p = (0..self.outputs)
                .map(|k| tensor_projection(self.family, beta, &|z| table.get(z, k)))
                .collect();
            self.projections.insert(beta.to_vec(), p);
        }
        &self.projections[beta]
    }

    /// The surplus Delta_beta of each output.
    fn surplus(&mut self, beta: &[usize]) -> Vec<Coefficients> {
        let d = beta.len();
        let mut out = vec![Coefficients::new(); self.outputs];
        for mask in 0u32..(1 << d) {
            if (0..d).any(|k| (mask >> k) & 1 == 1 && beta[k] == 0) {
                continue;
            }
            let back: Vec<usize> = (0..d)
                .map(|k| beta[k] - ((mask >> k) & 1) as usize)
                .collect();
            let sign = if mask.count_ones() % 2 == 0 {
                1.0
            } else {
                -1.0
            };
            let p = self.projection(&back).clone();
            for (o, pk) in out.iter_mut().zip(&p) {
                add_scaled(o, pk, sign);
            }
        }
        out
    }
}

/// The variance of a chaos given by its coefficients.
fn variance_of(c: &Coefficients) -> f64 {
    c.iter()
        .filter(|(a, _)| a.iter().any(|&k| k > 0))
        .map(|(a, v)| v * v * crate::chaos::basis_norm(a))
        .sum()
}

/// The L2 norm of a chaos given by its coefficients.
fn l2(c: &Coefficients) -> f64 {
    c.iter()
        .map(|(a, v)| v * v * crate::chaos::basis_norm(a))
        .sum::<f64>()
        .sqrt()
}

/// Builds the adaptive approximation of a function of d standard normal inputs with
/// `outputs` outputs (Gerstner and Griebel's dimension-adaptive construction driven by
/// the surplus of the sparse pseudo-spectral projection). `eval` gets a batch of nodes
/// and returns their outputs (or why it failed, which ends the construction with that
/// error). Each step refines the active index with the largest indicator (the L2 norm of
/// its surplus over the output's standard deviation) until the indicators' sum falls
/// below `opts.tolerance` or the next step would exceed `opts.max_nodes`.
pub fn adaptive<E>(
    family: Family,
    d: usize,
    outputs: usize,
    opts: &AdaptiveOptions,
    eval: &mut BatchEval<'_, E>,
) -> Result<AdaptiveResult, AdaptiveError<E>> {
    if d == 0 || outputs == 0 {
        return Err(AdaptiveError::Empty { inputs: d, outputs });
    }
    let mut st = State {
        family,
        outputs,
        table: NodeTable::new(),
        nodes: Vec::new(),
        values: Vec::new(),
        projections: HashMap::new(),
        eval,
    };
    let root = vec![0; d];
    st.evaluate(std::slice::from_ref(&root))?;
    // the running sum of surpluses is the current approximation
    let mut grid = Grid {
        total: st.surplus(&root),
        old: Vec::new(),
        active: BTreeMap::new(),
        surpluses: HashMap::new(),
    };
    grid.surpluses.insert(root.clone(), grid.total.clone());
    grid.active.insert(root, f64::INFINITY);
    let mut history = Vec::new();
    let mut converged = false;
    loop {
        let estimate = grid.rescale();
        history.push(AdaptiveStep {
            nodes: st.nodes.len(),
            error_estimate: estimate,
            means: grid
                .total
                .iter()
                .map(|c| c.get(&vec![0; d]).copied().unwrap_or(0.0))
                .collect(),
            variances: grid.total.iter().map(variance_of).collect(),
        });
        if estimate <= opts.tolerance && !grid.old.is_empty() {
            converged = true;
            break;
        }
        let Some(best) = grid.most_important(family, d) else {
            break;
        };
        let candidates = grid.forward_neighbours(&best, family, d);
        if st.nodes.len() + st.new_nodes(&candidates) > opts.max_nodes {
            // put the index back: the set stays downward closed and the estimate honest
            grid.old.pop();
            grid.active.insert(best, 0.0);
            break;
        }
        st.evaluate(&candidates)?;
        for c in candidates {
            let s = st.surplus(&c);
            for (t, sk) in grid.total.iter_mut().zip(&s) {
                add_scaled(t, sk, 1.0);
            }
            grid.surpluses.insert(c.clone(), s);
            grid.active.insert(c, 0.0);
        }
    }
    let error_estimate = grid.rescale();
    let mut set = grid.old;
    set.extend(grid.active.into_keys());
    Ok(AdaptiveResult {
        chaos: grid.total.into_iter().map(|c| chaos_from(c, d)).collect(),
        set,
        nodes: st.nodes,
        values: st.values,
        error_estimate,
        converged,
        history,
    })
}

/// The state of the construction: the approximation (the sum of the surpluses), the
/// old (refined) indices, the active ones with their indicators, and every surplus.
struct Grid {
    total: Vec<Coefficients>,
    old: Vec<Vec<usize>>,
    active: BTreeMap<Vec<usize>, f64>,
    surpluses: HashMap<Vec<usize>, Vec<Coefficients>>,
}

impl Grid {
    /// The active indicators re-scaled by the current standard deviations; returns their
    /// sum, the error estimate.
    fn rescale(&mut self) -> f64 {
        let sd: Vec<f64> = self
            .total
            .iter()
            .map(|c| {
                let v = variance_of(c);
                // an output (nearly) constant: measure its surpluses against 1e-8 of its
                // size, so that round-off (1e-16) does not count as variation
                let size = c.values().map(|x| x.abs()).sum::<f64>();
                v.sqrt().max(1e-8 * size).max(f64::MIN_POSITIVE)
            })
            .collect();
        for (beta, eta) in self.active.iter_mut() {
            *eta = self.surpluses[beta]
                .iter()
                .zip(&sd)
                .map(|(c, sd)| l2(c) / sd)
                .fold(0.0, f64::max);
        }
        self.active.values().sum()
    }

    /// The active index with the largest indicator that can still be refined, moved to
    /// the old set.
    fn most_important(&mut self, family: Family, d: usize) -> Option<Vec<usize>> {
        let refinable =
            |beta: &Vec<usize>| (0..d).any(|k| family.max_level().is_none_or(|m| beta[k] < m));
        let best = self
            .active
            .iter()
            .filter(|(b, _)| refinable(b))
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(b, _)| b.clone())?;
        self.active.remove(&best);
        self.old.push(best.clone());
        Some(best)
    }

    /// The forward neighbours of `best` that keep the set downward closed and are not
    /// active yet.
    fn forward_neighbours(&self, best: &[usize], family: Family, d: usize) -> Vec<Vec<usize>> {
        let is_old = |b: &[usize]| self.old.iter().any(|o| o == b);
        let mut candidates = Vec::new();
        for k in 0..d {
            if family.max_level().is_some_and(|m| best[k] >= m) {
                continue;
            }
            let mut fwd = best.to_vec();
            fwd[k] += 1;
            let admissible = (0..d).all(|j| {
                fwd[j] == 0 || {
                    let mut b = fwd.clone();
                    b[j] -= 1;
                    is_old(&b)
                }
            });
            if admissible && !self.active.contains_key(&fwd) {
                candidates.push(fwd);
            }
        }
        candidates
    }
}

impl<E> State<'_, E> {
    /// How many nodes the tensor grids of `candidates` add to those known.
    fn new_nodes(&self, candidates: &[Vec<usize>]) -> usize {
        let mut seen = NodeTable::new();
        candidates
            .iter()
            .flat_map(|b| tensor_grid(self.family, b).nodes)
            .filter(|z| {
                let fresh = !self.table.contains(z) && !seen.contains(z);
                seen.insert(z, Vec::new());
                fresh
            })
            .count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cubature::{isotropic_set, set_nodes};
    use crate::pseudo_spectral::pseudo_spectral;

    /// f = exp(sum a_i z_i): mean exp(|a|^2/2), variance exp(2|a|^2) - exp(|a|^2).
    fn exponential(a: &[f64]) -> (impl Fn(&[f64]) -> f64 + '_, f64, f64) {
        let s2: f64 = a.iter().map(|x| x * x).sum();
        (
            move |z: &[f64]| z.iter().zip(a).map(|(z, a)| z * a).sum::<f64>().exp(),
            (0.5 * s2).exp(),
            (2.0 * s2).exp() - s2.exp(),
        )
    }

    /// On an anisotropic function in 6 dimensions the adaptive grid reaches a variance
    /// accuracy of 1e-4 with fewer nodes than the isotropic grid of the first level that
    /// does (measured: 525 nodes and 4.9e-6 at the tolerance 1e-2, against 689 nodes and
    /// 2.3e-5 for level 3), and its error estimate bounds the error.
    #[test]
    fn adaptive_beats_isotropic_on_an_anisotropic_function() {
        let a = [0.4, 0.2, 0.1, 0.05, 0.02, 0.01];
        let (f, mean, var) = exponential(&a);
        let mut eval = |zs: &[Vec<f64>]| Ok::<_, String>(zs.iter().map(|z| vec![f(z)]).collect());
        let opts = AdaptiveOptions {
            tolerance: 1e-2,
            max_nodes: 5000,
        };
        let r = adaptive(Family::GenzKeister, 6, 1, &opts, &mut eval).unwrap();
        assert!(r.converged);
        let c = &r.chaos[0];
        let err = (c.variance() / var - 1.0).abs();
        assert!(err < 1e-4, "adaptive variance error {err}");
        assert!(r.error_estimate > err && r.error_estimate <= 1e-2);
        assert!((c.mean() - mean).abs() < 1e-6 * mean);
        // the isotropic level needed for the same accuracy
        let mut iso_nodes = None;
        for level in 1..=4 {
            let set = isotropic_set(Family::GenzKeister, 6, level);
            let iso = pseudo_spectral(Family::GenzKeister, &set, &f);
            if (iso.variance() / var - 1.0).abs() < 1e-4 {
                iso_nodes = Some(set_nodes(Family::GenzKeister, &set).len());
                break;
            }
        }
        let iso_nodes = iso_nodes.expect("an isotropic level reaches 1e-4");
        assert!(
            r.nodes.len() < iso_nodes,
            "adaptive {} vs isotropic {iso_nodes}",
            r.nodes.len()
        );
        assert_eq!(r.nodes.len(), r.values.len());
        // the set is downward closed
        for b in &r.set {
            for k in 0..6 {
                if b[k] > 0 {
                    let mut c = b.clone();
                    c[k] -= 1;
                    assert!(r.set.contains(&c), "{b:?} without {c:?}");
                }
            }
        }
    }

    /// A polynomial in the reach of the grid is recovered exactly and the construction
    /// stops (the surpluses vanish); a budget too small is reported as not converged.
    #[test]
    fn exact_for_polynomials_and_honest_about_budgets() {
        let f = |z: &[f64]| 1.0 + z[0] + 0.5 * z[1] * z[1] + 0.1 * z[2] + 0.1 * z[0] * z[2];
        let mut eval =
            |zs: &[Vec<f64>]| Ok::<_, String>(zs.iter().map(|z| vec![f(z), 2.0]).collect());
        let r = adaptive(
            Family::GenzKeister,
            3,
            2,
            &AdaptiveOptions::default(),
            &mut eval,
        )
        .unwrap();
        assert!(r.converged);
        // variance 1 + 0.25 * 2 + 0.01 + 0.01
        assert!((r.chaos[0].variance() - 1.52).abs() < 1e-12);
        assert!((r.chaos[0].mean() - 1.5).abs() < 1e-12);
        assert!((r.chaos[1].mean() - 2.0).abs() < 1e-12);
        let (g, _, _) = exponential(&[1.0, 1.0]);
        let mut eval = |zs: &[Vec<f64>]| Ok::<_, String>(zs.iter().map(|z| vec![g(z)]).collect());
        let r = adaptive(
            Family::GenzKeister,
            2,
            1,
            &AdaptiveOptions {
                tolerance: 1e-12,
                max_nodes: 30,
            },
            &mut eval,
        )
        .unwrap();
        assert!(!r.converged && r.nodes.len() <= 30);
        let mut failing = |_: &[Vec<f64>]| Err("no".to_string());
        let e = adaptive(
            Family::GenzKeister,
            2,
            1,
            &AdaptiveOptions::default(),
            &mut failing,
        )
        .unwrap_err();
        assert_eq!(
            e,
            AdaptiveError::Evaluation {
                nodes: 1,
                source: "no".to_string()
            }
        );
    }
}
