//! The many-parameter sensitivity study: v_L and v_NL under m, I, k4, k6, D2, muN, Gpiab,
//! lambda and a uncertain (lognormal, 5 % standard deviation each by default, or any
//! independent inputs), with first-order and total Sobol indices from the chaos of the
//! adaptive nested sparse grid, checked against pick-freeze estimators (Saltelli's
//! first-order, Jansen's total) on direct Monte Carlo samples of the model with
//! bootstrap standard errors, and the
//! isotropic grids' node counts for the same accuracy.

use super::error::{OptionsError, Result};
use super::grids::{
    GridEstimate, SpeedCache, adaptive_estimate, first_step_within, sparse_estimate,
    variance_within,
};
use super::inputs::RandomInputs;
use super::plan::StudyOptions;
use crate::model::BogieParams;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;
use uq::adaptive::{AdaptiveOptions, AdaptiveStep};
use uq::chaos::Chaos;
use uq::sampling::monte_carlo;

/// Settings of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensitivityOptions {
    /// The adaptive grid's tolerance (its error estimate, conservative: see
    /// `uq::adaptive`) and node budget.
    pub adaptive: AdaptiveOptions,
    /// The largest isotropic level computed for comparison (0: none).
    pub isotropic_max_level: usize,
    /// Base samples N of the pick-freeze check (N (d + 2) model evaluations; 0: none).
    pub check_samples: usize,
    /// Bootstrap resamples for the check's standard errors.
    pub bootstrap: usize,
    /// Seed of the check's samples and of the bootstrap.
    pub seed: u64,
    /// The relative variance accuracy whose node counts are compared.
    pub accuracy: f64,
    /// How each point is computed.
    pub study: StudyOptions,
}

impl Default for SensitivityOptions {
    fn default() -> Self {
        Self {
            adaptive: AdaptiveOptions {
                tolerance: 1e-2,
                max_nodes: 5000,
            },
            isotropic_max_level: 3,
            check_samples: 512,
            bootstrap: 500,
            seed: 1,
            accuracy: 1e-4,
            study: StudyOptions::default(),
        }
    }
}

/// The Sobol indices of one output from the chaos.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpectralIndices {
    /// Mean [m/s].
    pub mean: f64,
    /// Variance [(m/s)^2].
    pub variance: f64,
    /// First-order indices by parameter.
    pub first: BTreeMap<String, f64>,
    /// Total indices by parameter.
    pub total: BTreeMap<String, f64>,
    /// Sum of the first-order indices (<= 1).
    pub first_sum: f64,
    /// Sum of the total indices (>= the first-order sum).
    pub total_sum: f64,
}

/// An estimate with its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WithError {
    /// The estimate.
    pub value: f64,
    /// Its standard error (bootstrap).
    pub std_error: f64,
}

/// The pick-freeze (Saltelli first-order, Jansen total) estimates of one output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampledIndices {
    /// First-order indices by parameter.
    pub first: BTreeMap<String, WithError>,
    /// Total indices by parameter.
    pub total: BTreeMap<String, WithError>,
    /// The largest |chaos - sampled| / standard error over the indices.
    pub max_deviation_in_std_errors: f64,
}

/// The node counts of the grids for one accuracy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeCounts {
    /// The relative accuracy of the variances (both outputs) compared.
    pub accuracy: f64,
    /// The reference variances [v_L, v_NL]: the most accurate grid (the finer of the
    /// adaptive grid and the highest isotropic level).
    pub reference_variances: [f64; 2],
    /// The adaptive grid's nodes at the first step from which both variances stay
    /// within the accuracy (None: never).
    pub adaptive_nodes: Option<usize>,
    /// The adaptive grid's nodes when it stopped at its tolerance.
    pub adaptive_nodes_at_tolerance: usize,
    /// The nodes of the lowest isotropic level within the accuracy (None: no level
    /// computed is).
    pub isotropic_nodes: Option<usize>,
    /// That level.
    pub isotropic_level: Option<usize>,
}

/// The outcome of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensitivityResult {
    /// The uncertain inputs.
    pub inputs: RandomInputs,
    /// v_L from the adaptive grid's chaos.
    pub v_linear: SpectralIndices,
    /// v_NL from the adaptive grid's chaos.
    pub v_nonlinear: SpectralIndices,
    /// The adaptive grid: its estimate, whether it met its tolerance, its error
    /// estimate and history.
    pub adaptive: GridEstimate,
    /// Whether the adaptive grid met its tolerance.
    pub adaptive_converged: bool,
    /// Its final error estimate.
    pub adaptive_error_estimate: f64,
    /// Its history (nodes, estimate, means, variances after each step).
    pub adaptive_history: Vec<AdaptiveStep>,
    /// The isotropic sparse grids computed for comparison.
    pub isotropic: Vec<GridEstimate>,
    /// Node counts for the requested accuracy.
    pub node_counts: NodeCounts,
    /// The pick-freeze check [v_L, v_NL] (None when not run).
    pub sampled: Option<[SampledIndices; 2]>,
    /// Base samples of the check.
    pub check_samples: usize,
    /// Model evaluations in all.
    pub evaluations: usize,
    /// Wall time [s].
    pub wall_time_s: f64,
    /// The settings.
    pub options: SensitivityOptions,
}

fn spectral(c: &Chaos, names: &[String]) -> SpectralIndices {
    let first: BTreeMap<String, f64> = names
        .iter()
        .enumerate()
        .map(|(i, n)| (n.clone(), c.sobol_first(i)))
        .collect();
    let total: BTreeMap<String, f64> = names
        .iter()
        .enumerate()
        .map(|(i, n)| (n.clone(), c.sobol_total(i)))
        .collect();
    SpectralIndices {
        mean: c.mean(),
        variance: c.variance(),
        first_sum: first.values().sum(),
        total_sum: total.values().sum(),
        first,
        total,
    }
}

/// The pick-freeze estimators recommended by Saltelli et al. (2010, "Variance based
/// sensitivity analysis of model output", Comput. Phys. Commun. 181) from f(A), f(B) and
/// f(AB_i) (AB_i: A with column i from B) on the rows `rows`: first-order
/// S_i = sum f(B) (f(AB_i) - f(A)) / (N V) (Saltelli's; Jansen's first-order form has
/// several times its spread) and total T_i = sum (f(A) - f(AB_i))^2 / (2 N V)
/// (Jansen's), V the variance of f(A) and f(B) pooled.
fn pick_freeze(fa: &[f64], fb: &[f64], fab: &[Vec<f64>], rows: &[usize]) -> Indices {
    let n = rows.len() as f64;
    let pooled: Vec<f64> = rows.iter().flat_map(|&j| [fa[j], fb[j]]).collect();
    let stats = uq::estimators::sample_stats(&pooled);
    // a constant output has no variance to share: its indices are 0, not NaN
    let v = if stats.variance > 0.0 {
        stats.variance
    } else {
        f64::INFINITY
    };
    // f(B) centred: the estimator's spread grows with the mean otherwise (v_NL ~ 64 m/s)
    let first = fab
        .iter()
        .map(|f| {
            rows.iter()
                .map(|&j| (fb[j] - stats.mean) * (f[j] - fa[j]))
                .sum::<f64>()
                / (n * v)
        })
        .collect();
    let total = fab
        .iter()
        .map(|f| rows.iter().map(|&j| (fa[j] - f[j]).powi(2)).sum::<f64>() / (2.0 * n * v))
        .collect();
    (first, total)
}

/// First-order and total indices of every input.
type Indices = (Vec<f64>, Vec<f64>);

/// The pick-freeze check of both outputs with bootstrap standard errors.
fn sampled_indices(
    cache: &mut SpeedCache,
    opts: &SensitivityOptions,
    names: &[String],
    chaos: &[Chaos],
) -> Result<[SampledIndices; 2]> {
    let d = names.len();
    let n = opts.check_samples;
    let ab = monte_carlo(2 * d, n, opts.seed);
    let a: Vec<Vec<f64>> = ab.iter().map(|x| x[..d].to_vec()).collect();
    let b: Vec<Vec<f64>> = ab.iter().map(|x| x[d..].to_vec()).collect();
    let mut points = a.clone();
    points.extend(b.iter().cloned());
    for i in 0..d {
        points.extend(a.iter().zip(&b).map(|(x, y)| {
            let mut p = x.clone();
            p[i] = y[i];
            p
        }));
    }
    let v = cache.speeds(&points, Some("pick-freeze check"))?;
    let rows: Vec<usize> = (0..n).collect();
    let mut rng_state = opts.seed ^ 0xB007_5742;
    // bootstrap row sets, shared by both outputs
    let resamples: Vec<Vec<usize>> = (0..opts.bootstrap)
        .map(|_| {
            (0..n)
                .map(|_| {
                    // SplitMix64
                    rng_state = rng_state.wrapping_add(0x9E37_79B9_7F4A_7C15);
                    let mut x = rng_state;
                    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                    ((x ^ (x >> 31)) % n as u64) as usize
                })
                .collect()
        })
        .collect();
    let out = [0, 1].map(|k| {
        let col = |start: usize| -> Vec<f64> { v[start..start + n].iter().map(|x| x[k]).collect() };
        let (fa, fb) = (col(0), col(n));
        let fab: Vec<Vec<f64>> = (0..d).map(|i| col((2 + i) * n)).collect();
        let (first, total) = pick_freeze(&fa, &fb, &fab, &rows);
        let boot: Vec<Indices> = resamples
            .iter()
            .map(|r| pick_freeze(&fa, &fb, &fab, r))
            .collect();
        let se = |pick: &dyn Fn(&Indices) -> f64| {
            let x: Vec<f64> = boot.iter().map(pick).collect();
            uq::estimators::sample_stats(&x).variance.sqrt()
        };
        let mut worst: f64 = 0.0;
        let mut fm = BTreeMap::new();
        let mut tm = BTreeMap::new();
        for i in 0..d {
            let s1 = WithError {
                value: first[i],
                std_error: se(&|b| b.0[i]),
            };
            let st = WithError {
                value: total[i],
                std_error: se(&|b| b.1[i]),
            };
            // an index that is exactly 0 (v_L does not depend on muN) has no spread
            let dev = |spectral: f64, e: &WithError| {
                let diff = (spectral - e.value).abs();
                if diff < 1e-12 {
                    0.0
                } else {
                    diff / e.std_error
                }
            };
            worst = worst
                .max(dev(chaos[k].sobol_first(i), &s1))
                .max(dev(chaos[k].sobol_total(i), &st));
            fm.insert(names[i].clone(), s1);
            tm.insert(names[i].clone(), st);
        }
        SampledIndices {
            first: fm,
            total: tm,
            max_deviation_in_std_errors: worst,
        }
    });
    Ok(out)
}

/// Runs the study.
pub fn sensitivity(
    inputs: &RandomInputs,
    base: &BogieParams,
    opts: &SensitivityOptions,
) -> Result<SensitivityResult> {
    if !inputs.correlations.is_empty() {
        return Err(OptionsError::CorrelatedSobol.into());
    }
    let start = Instant::now();
    let names = inputs.names();
    let mut cache = SpeedCache::new(inputs, base, &opts.study);
    eprintln!(
        "sensitivity: adaptive grid in {} dimensions to the tolerance {:e}",
        names.len(),
        opts.adaptive.tolerance
    );
    let (adaptive, r) = adaptive_estimate(&mut cache, &opts.adaptive)?;
    let mut isotropic = Vec::new();
    for level in 1..=opts.isotropic_max_level {
        eprintln!("sensitivity: isotropic sparse grid, level {level}");
        isotropic.push(sparse_estimate(&mut cache, level)?.0);
    }
    // the reference: the grid with the most nodes
    let reference = isotropic
        .iter()
        .chain(std::iter::once(&adaptive))
        .max_by_key(|g| g.nodes)
        .map(|g| g.variances)
        .expect("the adaptive grid at least");
    let within = |v: &[f64]| {
        v.iter()
            .zip(&reference)
            .all(|(x, r)| variance_within(*x, *r, opts.accuracy))
    };
    let adaptive_nodes = first_step_within(&r.history, &reference, opts.accuracy);
    let iso = isotropic.iter().find(|g| within(&g.variances));
    let node_counts = NodeCounts {
        accuracy: opts.accuracy,
        reference_variances: reference,
        adaptive_nodes,
        adaptive_nodes_at_tolerance: adaptive.nodes,
        isotropic_nodes: iso.map(|g| g.nodes),
        isotropic_level: iso.map(|g| g.size.parse().unwrap_or(0)),
    };
    let sampled = if opts.check_samples >= 2 {
        eprintln!(
            "sensitivity: pick-freeze check, {} model evaluations",
            opts.check_samples * (names.len() + 2)
        );
        Some(sampled_indices(&mut cache, opts, &names, &r.chaos)?)
    } else {
        None
    };
    Ok(SensitivityResult {
        inputs: inputs.clone(),
        v_linear: spectral(&r.chaos[0], &names),
        v_nonlinear: spectral(&r.chaos[1], &names),
        adaptive,
        adaptive_converged: r.converged,
        adaptive_error_estimate: r.error_estimate,
        adaptive_history: r.history,
        isotropic,
        node_counts,
        sampled,
        check_samples: opts.check_samples,
        evaluations: cache.evaluations,
        wall_time_s: start.elapsed().as_secs_f64(),
        options: opts.clone(),
    })
}
