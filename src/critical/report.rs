//! The critical speeds as one JSON object: the record `bifur critical --json` prints,
//! the Python package's `critical()` returns and the model server reads its numbers from.
//! One function writes it, so the three cannot drift apart.

use super::gradient::Sensitivities;
use super::verify::Verification;
use super::{HuntingBranch, LinearCritical, NoHopf, NonlinearCritical};
use crate::model::BogieParams;
use serde_json::{Value, json};

/// The record of a found Hopf point and v_NL (docs/cli.md lists the keys), with the
/// sensitivities and the verification when they were computed.
pub fn found_report(
    params: &BogieParams,
    lin: &LinearCritical,
    nl: &NonlinearCritical,
    branch: &HuntingBranch,
    sensitivities: Option<&Sensitivities>,
    verification: Option<&Verification>,
) -> Value {
    let mut out = json!({
        "v_linear": lin.v_linear,
        "hopf_omega": lin.hopf_omega,
        "hopf_period": lin.hopf_period,
        "v_nonlinear": nl.v_nonlinear,
        "case": nl.case,
        "folds": nl.folds,
        "fold_period": nl.fold_period,
        "fold_amplitude_q1": nl.fold_amplitude_q1,
        "fold_multipliers": nl.fold_multipliers,
        "hopf_kind": nl.hopf_kind,
        "lyapunov_coefficient": nl.lyapunov_coefficient,
        "lyapunov_order": nl.amplitude_order,
        "branch_start": branch.start,
        "branch_window": branch.window,
        "max_trivial_multiplier_distance": nl.max_trivial_multiplier_distance,
        "max_trivial_defect": nl.max_trivial_defect,
        "orbits_computed": nl.orbits_computed,
        "method": nl.method,
        "verification": verification,
        "params": params,
    });
    if let Some(s) = sensitivities {
        out["gradient"] = json!({"v_linear": s.v_linear, "v_nonlinear": s.v_nonlinear});
        out["elasticity"] =
            json!({"v_linear": s.elasticity_linear, "v_nonlinear": s.elasticity_nonlinear});
        out["gradient_unavailable"] = json!(s.v_nonlinear_unavailable);
    }
    out
}

/// The record without a Hopf point in the window: both speeds null, and why.
pub fn no_hopf_report(none: &NoHopf, params: &BogieParams) -> Value {
    json!({
        "v_linear": null,
        "v_nonlinear": null,
        "reason": none.reason,
        "v_range": [none.v_min, none.v_max],
        "max_real_part": none.max_real_part,
        "max_complex_real_part": none.max_complex_real_part,
        "params": params,
    })
}
