//! The model's parameters by name: the table a caller can list, and a parameter set
//! from name-value pairs, checked as `--set` checks them (the same messages).

use super::{ApiError, ApiResult};
use crate::critical::CriticalOptions;
use crate::model::{BogieParams, ParamError};
use serde::Serialize;

/// One model parameter as `bifur params --json` lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParameterInfo {
    /// Its name in docs/model.md, `--set` and the Python keywords.
    pub name: &'static str,
    /// Its SI unit ("-" for a number).
    pub unit: &'static str,
    /// The printed value.
    pub default: f64,
    /// What it is, and how it is coupled to others.
    pub meaning: &'static str,
    /// Derived from other parameters (beta, kappa): set through those.
    pub derived: bool,
}

/// Every model parameter, in the order of docs/model.md.
pub fn parameter_table() -> Vec<ParameterInfo> {
    let p = BogieParams::default();
    BogieParams::names()
        .into_iter()
        .map(|name| ParameterInfo {
            name,
            unit: BogieParams::unit(name).unwrap_or(""),
            default: p.get(name).unwrap_or(f64::NAN),
            meaning: BogieParams::meaning(name).unwrap_or(""),
            derived: BogieParams::is_derived(name),
        })
        .collect()
}

/// The printed parameters with `overrides` applied in order and the result validated;
/// the first bad name or value is an [`ApiError::Input`] with `--set`'s message.
pub fn params_with<S: AsRef<str>>(overrides: &[(S, f64)]) -> ApiResult<BogieParams> {
    let mut p = BogieParams::default();
    apply(&mut p, overrides)?;
    Ok(p)
}

/// Applies `overrides` to `p` and validates the result.
pub fn apply<S: AsRef<str>>(p: &mut BogieParams, overrides: &[(S, f64)]) -> ApiResult<()> {
    set_values(p, overrides).map_err(|e| ApiError::Input(e.to_string()))
}

/// [`apply`] with the model's own error.
pub fn set_values<S: AsRef<str>>(
    p: &mut BogieParams,
    overrides: &[(S, f64)],
) -> Result<(), ParamError> {
    for (name, value) in overrides {
        p.set(name.as_ref(), *value)?;
    }
    p.validate()
}

/// The critical-speed window [lo, hi] (None: the command's default 5-300 m/s).
pub fn window(v_range: Option<[f64; 2]>) -> ApiResult<CriticalOptions> {
    let mut o = CriticalOptions::default();
    if let Some([lo, hi]) = v_range {
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
            return Err(ApiError::Input(format!(
                "v_range ({lo}, {hi}): needs 0 < lo < hi [m/s]"
            )));
        }
        o.v_min = lo;
        o.v_max = hi;
    }
    Ok(o)
}
