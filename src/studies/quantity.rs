//! The critical-speed quantity of the studies: v_L and v_NL at one input point, with the
//! accuracy checks and the retry policy, as the `uq` engine evaluates it.

use crate::critical::{
    BranchOptions, CriticalError, CriticalOptions, CriticalResult,
    critical_speeds as analyze_speeds,
};
use crate::model::BogieParams;
use serde::{Deserialize, Serialize};

/// The critical speeds at one input point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CriticalSpeeds {
    /// Linear critical speed [m/s].
    pub v_linear: f64,
    /// Nonlinear critical speed [m/s].
    pub v_nonlinear: f64,
}

/// The largest |mu_trivial - 1| accepted from the Hopf point to the orbit that defines
/// v_NL before a point counts as inaccurate.
pub const TRIVIAL_MULTIPLIER_TOL: f64 = 1e-6;

/// The largest |mu_trivial - 1| accepted on the rest of the branch (up to 1.5 v_L), where
/// the number does not come from and only stability verdicts matter: a verdict could
/// only flip for a multiplier within this distance of the unit circle, where the branch
/// is at a bifurcation anyway. Measured: up to 3e-6 in hard flange contact at 4 sigma.
pub const BRANCH_TRIVIAL_MULTIPLIER_TOL: f64 = 1e-4;

/// How a point whose critical speeds failed is retried: once, with the continuation's
/// steps divided by `step_divisor` (`ds_min` by `ds_min_divisor`), the orbit budget
/// multiplied by `budget_factor`, and full error control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RetryPolicy {
    /// Retry at all.
    pub enabled: bool,
    /// ds and ds_max are divided by this.
    pub step_divisor: f64,
    /// ds_min is divided by this.
    pub ds_min_divisor: f64,
    /// The orbit budget is multiplied by this.
    pub budget_factor: usize,
}

impl Default for RetryPolicy {
    fn default() -> Self {
        Self {
            enabled: true,
            step_divisor: 4.0,
            ds_min_divisor: 100.0,
            budget_factor: 4,
        }
    }
}

/// v_L and v_NL for one parameter set, by the one definition of `crate::critical`
/// (the whole branch, the lowest stable orbit), in the window `copts`. A failure that
/// finer steps can cure ([`CriticalError::retryable`]: a failed, inaccurate or
/// over-budget branch, an uncertified stability change) is retried once as `retry`
/// says; a missing Hopf point or a failed start is reported at once.
pub fn critical_speeds(
    params: &BogieParams,
    copts: &CriticalOptions,
    opts: &BranchOptions,
    retry: &RetryPolicy,
) -> CriticalResult<CriticalSpeeds> {
    let checked = |o: &BranchOptions| {
        let (lin, nl) = analyze_speeds(params, copts, o)?;
        if nl.trivial_multiplier_distance_to_v_nl > TRIVIAL_MULTIPLIER_TOL {
            return Err(CriticalError::Inaccurate {
                where_: "between the Hopf point and v_NL",
                distance: nl.trivial_multiplier_distance_to_v_nl,
                tolerance: TRIVIAL_MULTIPLIER_TOL,
            });
        }
        if nl.max_trivial_multiplier_distance > BRANCH_TRIVIAL_MULTIPLIER_TOL {
            return Err(CriticalError::Inaccurate {
                where_: "on the branch",
                distance: nl.max_trivial_multiplier_distance,
                tolerance: BRANCH_TRIVIAL_MULTIPLIER_TOL,
            });
        }
        Ok((lin, nl))
    };
    let (lin, nl) = match checked(opts) {
        Ok(r) => r,
        Err(first) if first.retryable() && retry.enabled => {
            let mut fine = opts.clone();
            fine.continuation.ds /= retry.step_divisor;
            fine.continuation.ds_max /= retry.step_divisor;
            fine.continuation.ds_min /= retry.ds_min_divisor;
            fine.continuation.max_steps *= retry.budget_factor;
            fine.shooting.integrator.error_components = 0;
            checked(&fine).map_err(|e| CriticalError::Retried {
                first: Box::new(first),
                retry: Box::new(e),
                step_divisor: retry.step_divisor,
            })?
        }
        Err(first) => return Err(first),
    };
    Ok(CriticalSpeeds {
        v_linear: lin.v_linear,
        v_nonlinear: nl.v_nonlinear,
    })
}

impl uq::engine::NodeError for CriticalError {
    fn kind(&self) -> String {
        CriticalError::kind(self).into()
    }
}
