//! Time-dependent UQ of the bogie at constant speed (the paper's section 3.1 and Fig. 3):
//! mean and variance of q1(t, Z) by Galerkin gPC, by collocation on tensor Gauss-Hermite
//! nodes, and by Monte Carlo.

use super::error::{Result, StudyError};
use super::galerkin::GalerkinBogie;
use super::inputs::RandomInputs;
use crate::model::{Bogie, BogieParams};
use continuation::flow::FieldOde;
use continuation::{Dop853, IntegratorOptions, VectorField};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;
use uq::cubature::{Cubature, tensor_rule};
use uq::moments::weighted_moments;
use uq::sampling::monte_carlo;

/// Settings of a transient study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransientOptions {
    /// Speed [m/s].
    pub v: f64,
    /// End time [s].
    pub t_end: f64,
    /// Output interval [s].
    pub dt: f64,
    /// Initial state (deterministic).
    pub x0: [f64; 4],
    /// Total degree of the gPC basis.
    pub order: usize,
    /// Collocation nodes per dimension.
    pub scm_points: usize,
    /// Quadrature points per dimension for the Galerkin projection (None: 2 order + 1).
    pub quad_points: Option<usize>,
    /// Monte Carlo sample counts.
    pub mc_samples: Vec<usize>,
    /// Monte Carlo seed.
    pub seed: u64,
}

impl Default for TransientOptions {
    fn default() -> Self {
        Self {
            v: 50.0,
            t_end: 4.0,
            dt: 0.01,
            x0: [0.001, 0.0, 0.0, 0.0],
            order: 4,
            scm_points: 6,
            quad_points: None,
            mc_samples: vec![100, 500, 1000],
            seed: 1,
        }
    }
}

/// Mean and variance of q1 over the output grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MomentSeries {
    /// E[q1(t)] [m].
    pub mean_q1: Vec<f64>,
    /// Var[q1(t)] [m^2].
    pub var_q1: Vec<f64>,
    /// Wall time [s].
    pub wall_time_s: f64,
    /// Deterministic solves (1 for gPC: one coupled system).
    pub solves: usize,
}

fn integrator() -> Dop853 {
    Dop853::new(IntegratorOptions::with_tolerances(1e-9, 1e-13))
}

/// The output grid 0, dt, 2 dt, ... up to t_end.
pub fn output_grid(t_end: f64, dt: f64) -> Vec<f64> {
    let n = (t_end / dt).round() as usize;
    let mut t: Vec<f64> = (0..=n)
        .map(|i| i as f64 * dt)
        .filter(|&t| t < t_end - 1e-12 * t_end)
        .collect();
    t.push(t_end);
    t
}

/// q1(t) for one parameter set.
fn trajectory_q1(
    params: &BogieParams,
    opts: &TransientOptions,
    t: &[f64],
) -> continuation::Result<Vec<f64>> {
    let mut ode = FieldOde::new(Bogie::new(params.clone()), opts.v);
    let ys = integrator().sample(&mut ode, 0.0, &opts.x0, t)?;
    Ok(ys.iter().map(|y| y[0]).collect())
}

/// Deterministic solves at the nodes of `rule`, in parallel, and their weighted moments.
fn node_moments(
    inputs: &RandomInputs,
    base: &BogieParams,
    rule: &Cubature,
    opts: &TransientOptions,
    t: &[f64],
    unbiased: bool,
) -> Result<MomentSeries> {
    let start = Instant::now();
    let runs: Vec<Vec<f64>> = rule
        .nodes
        .par_iter()
        .map(|z| {
            let p = inputs.params_at(base, z)?;
            trajectory_q1(&p, opts, t).map_err(|source| StudyError::Realization {
                z: z.clone(),
                source,
            })
        })
        .collect::<Result<_>>()?;
    let (mean_q1, var_q1) = weighted_moments(&runs, &rule.weights, unbiased);
    Ok(MomentSeries {
        mean_q1,
        var_q1,
        wall_time_s: start.elapsed().as_secs_f64(),
        solves: runs.len(),
    })
}

/// Collocation on a cubature rule (each node an independent deterministic solve).
pub fn collocation(
    inputs: &RandomInputs,
    base: &BogieParams,
    rule: &Cubature,
    opts: &TransientOptions,
    t: &[f64],
) -> Result<MomentSeries> {
    node_moments(inputs, base, rule, opts, t, false)
}

/// Monte Carlo with `samples` realizations (unbiased variance, eq. 5).
pub fn monte_carlo_series(
    inputs: &RandomInputs,
    base: &BogieParams,
    samples: usize,
    opts: &TransientOptions,
    t: &[f64],
) -> Result<MomentSeries> {
    let z = monte_carlo(inputs.dim(), samples, opts.seed);
    let rule = Cubature {
        weights: vec![1.0 / samples as f64; samples],
        nodes: z,
    };
    node_moments(inputs, base, &rule, opts, t, true)
}

/// Galerkin gPC of total degree `opts.order`: one coupled system of 4 K equations.
pub fn galerkin(
    inputs: &RandomInputs,
    base: &BogieParams,
    opts: &TransientOptions,
    t: &[f64],
) -> Result<(MomentSeries, usize)> {
    let start = Instant::now();
    let g = GalerkinBogie::new(base, inputs, opts.order, opts.quad_points)?;
    let x0 = g.deterministic_state(&opts.x0);
    let mut ode = FieldOde::new(&g, opts.v);
    let ys = integrator()
        .sample(&mut ode, 0.0, &x0, t)
        .map_err(|source| StudyError::Galerkin { source })?;
    let (mean_q1, var_q1) = ys.iter().map(|y| g.moments(y, 0)).unzip();
    let equations = g.dim();
    Ok((
        MomentSeries {
            mean_q1,
            var_q1,
            wall_time_s: start.elapsed().as_secs_f64(),
            solves: 1,
        },
        equations,
    ))
}

/// Everything behind Fig. 3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransientResult {
    /// The settings.
    pub options: TransientOptions,
    /// The uncertain parameters.
    pub params: Vec<String>,
    /// Size of the Galerkin system (4 K).
    pub equations: usize,
    /// Output times [s].
    pub t: Vec<f64>,
    /// Galerkin gPC.
    pub gpc: MomentSeries,
    /// Collocation on scm_points^d tensor nodes.
    pub scm: MomentSeries,
    /// Monte Carlo, one entry per sample count (in `options.mc_samples` order).
    pub mc: Vec<MomentSeries>,
}

/// Runs gPC, collocation and Monte Carlo for the same problem.
pub fn transient(
    inputs: &RandomInputs,
    base: &BogieParams,
    opts: &TransientOptions,
) -> Result<TransientResult> {
    let t = output_grid(opts.t_end, opts.dt);
    let (gpc, equations) = galerkin(inputs, base, opts, &t)?;
    let scm = collocation(
        inputs,
        base,
        &tensor_rule(inputs.dim(), opts.scm_points),
        opts,
        &t,
    )?;
    let mc = opts
        .mc_samples
        .iter()
        .map(|&m| monte_carlo_series(inputs, base, m, opts, &t))
        .collect::<Result<_>>()?;
    Ok(TransientResult {
        options: opts.clone(),
        params: inputs.names(),
        equations,
        t,
        gpc,
        scm,
        mc,
    })
}
