//! Hunting risk against speed: P(v_NL <= v) (a hunting orbit exists at v, so a large
//! enough disturbance can start hunting) and P(v_L <= v) (straight running itself is
//! unstable) over a range of speeds, from a chaos surrogate of the critical speeds
//! sampled many times, with a band and a check against direct Monte Carlo runs of the
//! model; and the speed at which a chosen risk is reached (the quantile a speed limit is
//! set from).
//!
//! The band at each speed is the 95 % Wilson interval of the surrogate's own sampling,
//! widened on both sides by the surrogate's truncation error, estimated as the change
//! of the probability from the surrogate one order lower. The direct Monte Carlo check
//! gives its own 95 % Wilson interval; the two agree when the surrogate's probability
//! lies inside it.

use super::error::{OptionsError, Result};
use super::grids::{SpeedCache, sparse_estimate, tensor_estimate};
use super::inputs::RandomInputs;
use super::study::{Method, StudyOptions, run_study};
use crate::model::BogieParams;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;
use uq::chaos::Chaos;
use uq::estimators::{quantile_interval, wilson_interval};
use uq::sampling::monte_carlo;

/// The 95 % normal quantile.
const Z95: f64 = 1.959_963_984_540_054;

/// Settings of a risk study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RiskOptions {
    /// The speeds [m/s].
    pub speeds: Vec<f64>,
    /// The surrogate's method (scm or sparse) and order (level); the one lower order
    /// estimates its truncation error.
    pub method: Method,
    /// Order (SCM, at least 2) or level (sparse, 2 to 4).
    pub order: usize,
    /// Samples of the surrogate.
    pub surrogate_samples: usize,
    /// Direct Monte Carlo runs of the model for the check (0: none).
    pub mc_samples: usize,
    /// The speeds of the check [m/s] (empty: where the surrogate's P(v_NL <= v) is
    /// nearest 0.05, 0.25, 0.5, 0.75 and 0.95).
    pub check_speeds: Vec<f64>,
    /// A risk whose speed to report (P(v_NL <= v) = risk, and the same for v_L).
    pub risk: Option<f64>,
    /// Seed of the samples.
    pub seed: u64,
    /// How each point is computed.
    pub study: StudyOptions,
}

/// A probability with its 95 % band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// Lower end.
    pub lower: f64,
    /// Upper end.
    pub upper: f64,
}

/// The direct Monte Carlo check at one speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloCheck {
    /// The speed [m/s].
    pub speed: f64,
    /// Direct Monte Carlo P(v_NL <= v).
    pub p_nonlinear: f64,
    /// Its 95 % Wilson interval.
    pub p_nonlinear_band: Band,
    /// Direct Monte Carlo P(v_L <= v).
    pub p_linear: f64,
    /// Its 95 % Wilson interval.
    pub p_linear_band: Band,
    /// The surrogate's P(v_NL <= v) there.
    pub surrogate_p_nonlinear: f64,
    /// The surrogate's P(v_L <= v) there.
    pub surrogate_p_linear: f64,
    /// Whether both surrogate probabilities lie inside the Monte Carlo intervals.
    pub agrees: bool,
}

/// The speed at which a risk is reached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RiskSpeed {
    /// The risk.
    pub risk: f64,
    /// v with P(v_NL <= v) = risk [m/s].
    pub v_nonlinear: f64,
    /// Its 95 % band [m/s].
    pub v_nonlinear_band: Band,
    /// v with P(v_L <= v) = risk [m/s].
    pub v_linear: f64,
    /// Its 95 % band [m/s].
    pub v_linear_band: Band,
}

/// The surrogate behind the curves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurrogateInfo {
    /// "scm" or "sparse".
    pub method: Method,
    /// Its order (level).
    pub order: usize,
    /// Model evaluations of it and of the one an order lower (a point they share counted
    /// once).
    pub evaluations: usize,
    /// Samples drawn from it.
    pub samples: usize,
    /// Mean and standard deviation of v_NL [m/s].
    pub v_nonlinear_mean_std: [f64; 2],
    /// Mean and standard deviation of v_L [m/s].
    pub v_linear_mean_std: [f64; 2],
}

/// The outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RiskResult {
    /// The speeds [m/s].
    pub speeds: Vec<f64>,
    /// P(v_NL <= v) at each speed, from the surrogate.
    pub p_nonlinear: Vec<f64>,
    /// Its 95 % band (surrogate sampling and truncation).
    pub p_nonlinear_band: Vec<Band>,
    /// P(v_L <= v) at each speed, from the surrogate.
    pub p_linear: Vec<f64>,
    /// Its 95 % band.
    pub p_linear_band: Vec<Band>,
    /// The direct Monte Carlo checks.
    pub monte_carlo: Vec<MonteCarloCheck>,
    /// Direct Monte Carlo runs behind the checks.
    pub monte_carlo_samples: usize,
    /// Whether every check agrees.
    pub all_checks_agree: bool,
    /// The speed of the requested risk.
    pub risk: Option<RiskSpeed>,
    /// The uncertain inputs.
    pub inputs: RandomInputs,
    /// How the probabilities were computed, in words.
    pub method: String,
    /// The surrogate.
    pub surrogate: SurrogateInfo,
    /// Wall time [s].
    pub wall_time_s: f64,
}

/// The surrogate's values at the samples, sorted.
fn sorted_samples(chaos: &Chaos, z: &[Vec<f64>]) -> Vec<f64> {
    let mut v: Vec<f64> = z.par_iter().map(|z| chaos.eval(z)).collect();
    v.par_sort_unstable_by(f64::total_cmp);
    v
}

/// The number of values <= x in a sorted sample.
fn count_le(sorted: &[f64], x: f64) -> usize {
    sorted.partition_point(|&v| v <= x)
}

/// Runs the risk study: the chaos surrogates of `opts.order` and one order below
/// (whose difference estimates the truncation error), sampled `surrogate_samples` times,
/// the probability curves with their bands, the direct Monte Carlo check and the speed of
/// a given risk.
pub fn risk(inputs: &RandomInputs, base: &BogieParams, opts: &RiskOptions) -> Result<RiskResult> {
    let start = Instant::now();
    if !matches!(opts.method, Method::Scm | Method::Sparse) {
        return Err(OptionsError::RiskMethod.into());
    }
    if opts.order < 2 {
        return Err(OptionsError::RiskOrder(opts.order).into());
    }
    if opts.speeds.is_empty() {
        return Err(OptionsError::NoSpeeds.into());
    }
    // both surrogates through one cache of computed points: the nested sparse grid of
    // the lower level is part of the higher one's, and each point is computed once
    let mut cache = SpeedCache::new(inputs, base, &opts.study);
    let mut surrogate_at = |order| {
        eprintln!("risk: surrogate of order {order}");
        if opts.method == Method::Scm {
            tensor_estimate(&mut cache, order)
        } else {
            sparse_estimate(&mut cache, order)
        }
    };
    let (high, [hl, hn]) = surrogate_at(opts.order)?;
    let (_, [ll, ln]) = surrogate_at(opts.order - 1)?;
    let evaluations = cache.evaluations;
    let n = opts.surrogate_samples;
    eprintln!("risk: {n} samples of the surrogates");
    let z = monte_carlo(inputs.dim(), n, opts.seed.wrapping_add(1));
    let samples = Samples {
        linear: sorted_samples(&hl, &z),
        nonlinear: sorted_samples(&hn, &z),
        linear_lower: sorted_samples(&ll, &z),
        nonlinear_lower: sorted_samples(&ln, &z),
    };
    drop(z);
    let (p_nonlinear, p_nonlinear_band) =
        probability_curve(&opts.speeds, &samples.nonlinear, &samples.nonlinear_lower);
    let (p_linear, p_linear_band) =
        probability_curve(&opts.speeds, &samples.linear, &samples.linear_lower);
    let monte_carlo = monte_carlo_check(inputs, base, opts, &samples)?;
    let risk = opts.risk.map(|r| samples.risk_speed(r));
    let all_checks_agree = monte_carlo.iter().all(|c| c.agrees);
    let method = format!(
        "{} chaos of order {} sampled {n} times (band: 95 % Wilson interval of that sampling widened by the change from order {}); check: {} direct Monte Carlo runs, 95 % Wilson intervals",
        opts.method.title(),
        opts.order,
        opts.order - 1,
        opts.mc_samples
    );
    Ok(RiskResult {
        speeds: opts.speeds.clone(),
        p_nonlinear,
        p_nonlinear_band,
        p_linear,
        p_linear_band,
        monte_carlo,
        monte_carlo_samples: opts.mc_samples,
        all_checks_agree,
        risk,
        inputs: inputs.clone(),
        method,
        surrogate: SurrogateInfo {
            method: opts.method,
            order: opts.order,
            evaluations,
            samples: n,
            v_nonlinear_mean_std: [high.means[1], high.variances[1].sqrt()],
            v_linear_mean_std: [high.means[0], high.variances[0].sqrt()],
        },
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// The sorted samples of both surrogates (and of those one order lower) at one set of
/// germ points.
struct Samples {
    linear: Vec<f64>,
    nonlinear: Vec<f64>,
    linear_lower: Vec<f64>,
    nonlinear_lower: Vec<f64>,
}

impl Samples {
    /// The speeds where P(v_NL <= v) and P(v_L <= v) reach `r`, each with its quantile
    /// interval widened by the change from the lower order.
    fn risk_speed(&self, r: f64) -> RiskSpeed {
        let speed = |s: &[f64], t: &[f64]| {
            let (lo, q, hi) = quantile_interval(s, r, Z95);
            let truncation = (q - quantile_interval(t, r, Z95).1).abs();
            (
                q,
                Band {
                    lower: lo - truncation,
                    upper: hi + truncation,
                },
            )
        };
        let (vn, bn) = speed(&self.nonlinear, &self.nonlinear_lower);
        let (vl, bl) = speed(&self.linear, &self.linear_lower);
        RiskSpeed {
            risk: r,
            v_nonlinear: vn,
            v_nonlinear_band: bn,
            v_linear: vl,
            v_linear_band: bl,
        }
    }
}

/// P(v <= speed) at each of `speeds` from the sorted sample `s`, with the Wilson
/// interval of that sampling widened on both sides by the change from the sample `t` of
/// the surrogate one order lower.
fn probability_curve(speeds: &[f64], s: &[f64], t: &[f64]) -> (Vec<f64>, Vec<Band>) {
    let n = s.len();
    speeds
        .iter()
        .map(|&v| {
            let k = count_le(s, v);
            let p = k as f64 / n as f64;
            let truncation = (p - count_le(t, v) as f64 / n as f64).abs();
            let (lo, hi) = wilson_interval(k, n, Z95);
            (
                p,
                Band {
                    lower: (lo - truncation).max(0.0),
                    upper: (hi + truncation).min(1.0),
                },
            )
        })
        .unzip()
}

/// Direct Monte Carlo of the model at the check speeds (by default where the
/// surrogate's P(v_NL <= v) is near 5, 25, 50, 75 and 95 %), each probability with its
/// 95 % Wilson interval and whether the surrogate lies inside both.
fn monte_carlo_check(
    inputs: &RandomInputs,
    base: &BogieParams,
    opts: &RiskOptions,
    samples: &Samples,
) -> Result<Vec<MonteCarloCheck>> {
    if opts.mc_samples < 2 {
        return Ok(Vec::new());
    }
    let (sn, sl) = (&samples.nonlinear, &samples.linear);
    let n = sn.len();
    let check_speeds = if opts.check_speeds.is_empty() {
        let mut v: Vec<f64> = [0.05, 0.25, 0.5, 0.75, 0.95]
            .iter()
            .map(|&q| {
                let v = sn[((q * n as f64) as usize).min(n - 1)];
                // to 0.25 m/s, the default speed grid's resolution
                (v * 4.0).round() / 4.0
            })
            .collect();
        // a narrow distribution can round two quantiles to one speed
        v.dedup();
        v
    } else {
        opts.check_speeds.clone()
    };
    eprintln!("risk: {} direct Monte Carlo runs", opts.mc_samples);
    let mc = run_study(
        inputs,
        base,
        &StudyOptions {
            method: Method::Mc,
            samples: opts.mc_samples,
            seed: opts.seed,
            ..opts.study.clone()
        },
    )?;
    let vals = |f: fn(&super::study::NodeRecord) -> Option<f64>| -> Vec<f64> {
        mc.nodes.iter().filter_map(f).collect()
    };
    let (ml, mn) = (vals(|r| r.v_linear), vals(|r| r.v_nonlinear));
    let p_at = |s: &[f64], v: f64| count_le(s, v) as f64 / n as f64;
    Ok(check_speeds
        .into_iter()
        .map(|v| {
            let prob = |vals: &[f64]| {
                let k = vals.iter().filter(|&&x| x <= v).count();
                let (lo, hi) = wilson_interval(k, vals.len(), Z95);
                (
                    k as f64 / vals.len() as f64,
                    Band {
                        lower: lo,
                        upper: hi,
                    },
                )
            };
            let ((pn, bn), (pl, bl)) = (prob(&mn), prob(&ml));
            let (sn_v, sl_v) = (p_at(sn, v), p_at(sl, v));
            let inside = |p: f64, b: &Band| p >= b.lower && p <= b.upper;
            MonteCarloCheck {
                speed: v,
                p_nonlinear: pn,
                p_nonlinear_band: bn,
                p_linear: pl,
                p_linear_band: bl,
                surrogate_p_nonlinear: sn_v,
                surrogate_p_linear: sl_v,
                agrees: inside(sn_v, &bn) && inside(sl_v, &bl),
            }
        })
        .collect())
}
