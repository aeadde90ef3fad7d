//! The linear critical speed v_L: the Hopf point of the trivial solution x = 0, the speed
//! where the hunting mode's complex pair of eigenvalues of the Jacobian crosses the
//! imaginary axis (the paper's section 2.1). A window without a crossing is a physical
//! outcome (the trivial solution is stable throughout, or no oscillatory mode exists),
//! reported as such rather than as a failure.

use super::error::{CriticalError, CriticalResult, numerical};
use super::options::CriticalOptions;
use crate::model::{Bogie, BogieParams};
use continuation::equilibrium::solve_equilibrium;
use continuation::error::HopfError;
use continuation::{Error as ContError, HopfPoint, locate_hopf};
use serde::{Deserialize, Serialize};

/// The linear critical speed with the Hopf data behind it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearCritical {
    /// Linear critical speed v_L [m/s].
    pub v_linear: f64,
    /// Angular frequency of the hunting mode at v_L [rad/s].
    pub hopf_omega: f64,
    /// Period 2 pi / omega [s].
    pub hopf_period: f64,
    /// The full Hopf point (equilibrium, critical eigenvector).
    pub hopf: HopfPoint,
}

/// Why there is no Hopf point of the trivial solution in the speed window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoHopf {
    /// The window searched [m/s].
    pub v_min: f64,
    /// See `v_min`.
    pub v_max: f64,
    /// Largest real part of any eigenvalue of the Jacobian at x = 0 at v_min and v_max [1/s].
    pub max_real_part: [f64; 2],
    /// Largest real part of a complex pair at v_min and v_max [1/s] (None: no pair).
    pub max_complex_real_part: [Option<f64>; 2],
    /// What that means, in words.
    pub reason: String,
}

/// v_L, or why there is none in the window.
#[derive(Debug, Clone, PartialEq)]
pub enum LinearOutcome {
    /// The Hopf point.
    Hopf(LinearCritical),
    /// No complex pair crosses the imaginary axis in the window.
    None(NoHopf),
}

/// The linear critical speed of the bogie with parameters `params`, or an error when the
/// window holds no Hopf point (see [`linear_outcome`] for the reason as data).
pub fn linear_critical_speed(
    params: &BogieParams,
    opts: &CriticalOptions,
) -> CriticalResult<LinearCritical> {
    match linear_outcome(params, opts)? {
        LinearOutcome::Hopf(l) => Ok(l),
        LinearOutcome::None(n) => Err(CriticalError::NoHopf { reason: n.reason }),
    }
}

/// The Hopf point of the trivial solution in [v_min, v_max], or the reason it has none.
pub fn linear_outcome(
    params: &BogieParams,
    opts: &CriticalOptions,
) -> CriticalResult<LinearOutcome> {
    let bogie = Bogie::new(params.clone());
    match locate_hopf(&bogie, &[0.0; 4], opts.v_min, opts.v_max, &opts.hopf) {
        Ok(hopf) => Ok(LinearOutcome::Hopf(LinearCritical {
            v_linear: hopf.p,
            hopf_omega: hopf.omega,
            hopf_period: hopf.period,
            hopf,
        })),
        Err(ContError::Hopf(HopfError::NoHopfInInterval { .. })) => {
            Ok(LinearOutcome::None(no_hopf(&bogie, opts)?))
        }
        Err(e) => Err(numerical(format!(
            "locating the Hopf point of the trivial solution between {} and {} m/s",
            opts.v_min, opts.v_max
        ))(e)),
    }
}

/// The spectrum of x = 0 at both ends of the window, in words.
fn no_hopf(bogie: &Bogie, opts: &CriticalOptions) -> CriticalResult<NoHopf> {
    let tol = opts.hopf.imag_tol;
    let mut max_re = [0.0; 2];
    let mut max_complex = [None; 2];
    for (k, v) in [opts.v_min, opts.v_max].into_iter().enumerate() {
        let eq = solve_equilibrium(bogie, &[0.0; 4], v, &opts.hopf.newton)
            .map_err(numerical(format!("the trivial solution at v = {v} m/s")))?;
        max_re[k] = eq
            .eigenvalues
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        max_complex[k] = eq
            .eigenvalues
            .iter()
            .filter(|l| l.im.abs() > tol * (1.0 + l.norm()))
            .map(|l| l.re)
            .reduce(f64::max);
    }
    let (lo, hi) = (opts.v_min, opts.v_max);
    let reason = if max_complex.iter().all(Option::is_none) {
        format!(
            "no oscillatory mode: every eigenvalue of the Jacobian at x = 0 is real at {lo} and at {hi} m/s, so no Hopf point (and no hunting branch) exists in [{lo}, {hi}] m/s"
        )
    } else if max_re.iter().all(|r| *r < 0.0) {
        format!(
            "the trivial solution is stable over the whole range [{lo}, {hi}] m/s: no complex pair crosses the imaginary axis (largest real part {:.3e} 1/s at {lo} m/s, {:.3e} 1/s at {hi} m/s)",
            max_re[0], max_re[1]
        )
    } else if max_re[0] >= 0.0 {
        format!(
            "the trivial solution is already unstable at {lo} m/s (an eigenvalue with real part {:.3e} 1/s): v_L lies below the range, or stability is lost through a real eigenvalue; lower --v-range",
            max_re[0]
        )
    } else {
        format!(
            "no complex pair crosses the imaginary axis in [{lo}, {hi}] m/s, but an eigenvalue has real part {:.3e} 1/s at {hi} m/s: the trivial solution loses stability through a real eigenvalue (no Hopf point, no hunting branch)",
            max_re[1]
        )
    };
    Ok(NoHopf {
        v_min: lo,
        v_max: hi,
        max_real_part: max_re,
        max_complex_real_part: max_complex,
        reason,
    })
}
