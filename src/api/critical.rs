//! The critical speeds of one parameter set as the command's JSON record (`bifur
//! critical --json`, with `--gradient` when asked), and as plain numbers with their
//! gradient for the model server.

use super::{ApiError, ApiResult};
use crate::critical::gradient::{sensitivities, sensitivities_over};
use crate::critical::report::{found_report, no_hopf_report};
use crate::critical::{BranchOptions, CriticalAnalysis, CriticalError, CriticalOptions, analyze};
use crate::diagram::{Diagram, DiagramError, figure_options};
use crate::model::BogieParams;
use serde_json::Value;

/// How one analysis runs: the speed window and the branch options of `bifur critical`
/// (its defaults), and whether the gradients are wanted.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CriticalRequest {
    /// The speed window.
    pub window: CriticalOptions,
    /// The branch options (`BranchOptions::default()`: `bifur critical`'s).
    pub branch: BranchOptions,
    /// Also the sensitivities to every settable parameter.
    pub gradient: bool,
}

/// `bifur critical`'s analysis of `params` with the request's window and options.
fn analysis(params: &BogieParams, request: &CriticalRequest) -> ApiResult<CriticalAnalysis> {
    Ok(analyze(
        params,
        &request.window,
        &request.branch,
        None,
        &mut |_, _| {},
    )?)
}

/// The record `bifur critical --json` prints for `params` (with `--gradient` when
/// `request.gradient`): the same analysis, the same keys, the same numbers.
pub fn critical_record(params: &BogieParams, request: &CriticalRequest) -> ApiResult<Value> {
    match analysis(params, request)? {
        CriticalAnalysis::NoHopf(none) => Ok(no_hopf_report(&none, params)),
        CriticalAnalysis::Found {
            linear,
            nonlinear,
            branch,
        } => {
            let s = request
                .gradient
                .then(|| sensitivities(params, &linear, &nonlinear, &request.branch))
                .transpose()?;
            Ok(found_report(
                params,
                &linear,
                &nonlinear,
                &branch,
                s.as_ref(),
                None,
            ))
        }
    }
}

/// The gradients of v_L and v_NL with respect to chosen parameters (one entry per
/// parameter, in their order), v_NL's where the analysis has a defining system for it.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedGradients {
    /// dv_L / dtheta [m/s per SI unit].
    pub v_linear: Vec<f64>,
    /// dv_NL / dtheta, or why there is none (v_NL at a period-doubling, torus or
    /// symmetry-breaking point).
    pub v_nonlinear: Result<Vec<f64>, String>,
}

/// v_L and v_NL of `params` [m/s], and with `wrt` their gradients with respect to
/// those parameters. No Hopf point in the window is an error of kind "no_hopf" here: a
/// caller of a function R^d -> R^2 needs both numbers.
pub fn speeds_and_gradient(
    params: &BogieParams,
    request: &CriticalRequest,
    wrt: Option<&[&str]>,
) -> ApiResult<([f64; 2], Option<SpeedGradients>)> {
    let (lin, nl) = match analysis(params, request)? {
        CriticalAnalysis::NoHopf(n) => {
            return Err(CriticalError::NoHopf { reason: n.reason }.into());
        }
        CriticalAnalysis::Found {
            linear, nonlinear, ..
        } => (linear, nonlinear),
    };
    let speeds = [lin.v_linear, nl.v_nonlinear];
    let Some(names) = wrt else {
        return Ok((speeds, None));
    };
    let s = sensitivities_over(params, &lin, &nl, &request.branch, names)?;
    let row = |g: &std::collections::BTreeMap<String, f64>| -> Vec<f64> {
        names.iter().map(|n| g[*n]).collect()
    };
    let v_nonlinear = match &s.v_nonlinear {
        Some(g) => Ok(row(g)),
        None => Err(format!(
            "no gradient of v_NL here: {}",
            s.v_nonlinear_unavailable.clone().unwrap_or_default()
        )),
    };
    Ok((
        speeds,
        Some(SpeedGradients {
            v_linear: row(&s.v_linear),
            v_nonlinear,
        }),
    ))
}

/// `bifur diagram`'s numbers over [v_min, v_max] (no ramp).
pub fn diagram(
    params: &BogieParams,
    v_min: f64,
    v_max: f64,
    window: &CriticalOptions,
) -> ApiResult<Diagram> {
    if !(v_min.is_finite() && v_max.is_finite() && v_min > 0.0 && v_max > v_min) {
        return Err(ApiError::Input(format!(
            "v_min {v_min}, v_max {v_max}: needs 0 < v_min < v_max [m/s]"
        )));
    }
    let opts = figure_options();
    crate::diagram::diagram(params, v_min, v_max, window, &opts, None, &mut |_, _| {}).map_err(
        |e| match e {
            DiagramError::NoHopf { reason } => CriticalError::NoHopf { reason }.into(),
            DiagramError::Critical(c) => c.into(),
            DiagramError::Ramp(r) => ApiError::Input(r.to_string()),
        },
    )
}
