//! Why a critical speed could not be given, as data: a caller (the UQ engine) can match on
//! the kind, decide whether a retry with finer steps can help, and record it in a node's
//! JSON; the message carries the numbers.

use thiserror::Error;

/// Why v_L or v_NL could not be given.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CriticalError {
    /// No Hopf point of the trivial solution in the window (a physical outcome where one
    /// critical speed is asked for).
    #[error("no linear critical speed: {reason}")]
    NoHopf {
        /// What the spectrum at the window's ends says.
        reason: String,
    },
    /// A numerical step of the analysis failed (equilibria, the Hopf point, the branch's
    /// shooting problem).
    #[error("{context}: {source}")]
    Numerical {
        /// Where.
        context: String,
        /// The library's error.
        source: continuation::Error,
    },
    /// The periodic branch could not be started next to the Hopf point.
    #[error("starting the periodic branch at the Hopf point v = {v_linear} m/s: {source}")]
    Start {
        /// v_L [m/s].
        v_linear: f64,
        /// The library's error.
        source: continuation::Error,
    },
    /// The continuation failed partway, after `orbits` orbits.
    #[error(
        "continuing the periodic branch from the Hopf point at {v_linear} m/s: after {orbits} orbits, the last at v = {last_v:.6} m/s: {source}"
    )]
    Branch {
        /// v_L [m/s].
        v_linear: f64,
        /// Orbits computed before the failure.
        orbits: usize,
        /// Speed of the last orbit [m/s].
        last_v: f64,
        /// The library's error.
        source: continuation::Error,
    },
    /// The orbit budget ran out inside the window.
    #[error(
        "the orbit budget of {max_orbits} orbits was used up with the periodic branch at v = {last_v:.6} m/s, inside the window [{v_lo}, {v_hi}] m/s (raise the budget or narrow --v-range)"
    )]
    Budget {
        /// The budget.
        max_orbits: usize,
        /// Where the branch was [m/s].
        last_v: f64,
        /// The window [m/s].
        v_lo: f64,
        /// See `v_lo`.
        v_hi: f64,
    },
    /// The branch does not let the definition of v_NL give a certified number (stable
    /// orbits below the window, a stability change without a bifurcation, a turn that is
    /// not a verified fold, a contradicting Hopf verdict).
    #[error("{0}")]
    Uncertified(String),
    /// A retryable failure that failed again with finer steps: both, typed.
    #[error("{first}; and again with steps / {step_divisor}: {retry}")]
    Retried {
        /// The first failure.
        first: Box<CriticalError>,
        /// The failure of the retry.
        retry: Box<CriticalError>,
        /// How much smaller the retry's steps were.
        step_divisor: f64,
    },
    /// The branch is not accurate enough (the trivial multiplier drifted from 1).
    #[error(
        "the trivial Floquet eigenpair (1, f(x0)) has a defect |M f - f| / |f| of {distance:.1e} {where_} (tolerance {tolerance:e})"
    )]
    Inaccurate {
        /// Where on the branch.
        where_: &'static str,
        /// The largest backward error of the trivial eigenpair there.
        distance: f64,
        /// The tolerance.
        tolerance: f64,
    },
}

impl CriticalError {
    /// A short name of the kind, for node records: "no_hopf", "numerical", "start",
    /// "branch", "budget", "uncertified", "inaccurate" (for a failed retry, the retry's).
    pub fn kind(&self) -> &'static str {
        match self {
            CriticalError::NoHopf { .. } => "no_hopf",
            CriticalError::Numerical { .. } => "numerical",
            CriticalError::Start { .. } => "start",
            CriticalError::Branch { .. } => "branch",
            CriticalError::Budget { .. } => "budget",
            CriticalError::Uncertified(_) => "uncertified",
            CriticalError::Inaccurate { .. } => "inaccurate",
            CriticalError::Retried { retry, .. } => retry.kind(),
        }
    }

    /// Whether smaller continuation steps and tighter error control can help: a failed
    /// or inaccurate branch, a used-up budget (with the retry's larger budget) or an
    /// uncertified stability change can; a missing Hopf point or a failed start cannot.
    pub fn retryable(&self) -> bool {
        matches!(
            self,
            CriticalError::Branch { .. }
                | CriticalError::Budget { .. }
                | CriticalError::Uncertified(_)
                | CriticalError::Inaccurate { .. }
        )
    }
}

/// Shorthand for results of the critical-speed analysis.
pub type CriticalResult<T> = std::result::Result<T, CriticalError>;

/// Attaches a context to a library error.
pub(crate) fn numerical(
    context: impl Into<String>,
) -> impl FnOnce(continuation::Error) -> CriticalError {
    let context = context.into();
    move |source| CriticalError::Numerical { context, source }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A failed retry keeps both failures typed, reports the retry's kind and is not
    /// retried again; a missing Hopf point is never retried.
    #[test]
    fn retried_failures_keep_their_kinds() {
        let budget = CriticalError::Budget {
            max_orbits: 10,
            last_v: 60.0,
            v_lo: 5.0,
            v_hi: 100.0,
        };
        let inaccurate = CriticalError::Inaccurate {
            where_: "on the branch",
            distance: 2e-4,
            tolerance: 1e-4,
        };
        assert!(budget.retryable() && inaccurate.retryable());
        let r = CriticalError::Retried {
            first: Box::new(budget),
            retry: Box::new(inaccurate),
            step_divisor: 4.0,
        };
        assert_eq!(r.kind(), "inaccurate");
        assert!(!r.retryable());
        let msg = r.to_string();
        assert!(
            msg.contains("orbit budget of 10")
                && msg.contains("steps / 4")
                && msg.contains("2.0e-4"),
            "{msg}"
        );
        assert!(!CriticalError::NoHopf { reason: "x".into() }.retryable());
    }
}
