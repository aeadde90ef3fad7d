//! The library's error type: every variant carries the numbers a user needs to see
//! where and why a computation failed.

use thiserror::Error;

/// Errors of integration, Newton solves, eigenvalue problems and bifurcation location.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// The step-size controller wanted a step below the floating-point resolution of t.
    #[error(
        "integration step size collapsed to {h:e} at t = {t} (the solution may blow up or be discontinuous there)"
    )]
    StepSizeTooSmall { t: f64, h: f64 },
    /// The integration needed more accepted steps than allowed.
    #[error("integration needed more than {max_steps} steps (stopped at t = {t} of {t_end})")]
    TooManySteps {
        t: f64,
        t_end: f64,
        max_steps: usize,
    },
    /// The state became NaN or infinite.
    #[error("integration produced a non-finite state at t = {t}")]
    NonFiniteState { t: f64 },
    /// Newton's method did not reach its tolerance.
    #[error(
        "Newton did not converge in {iterations} iterations (residual {residual:e}, tolerance {tolerance:e})"
    )]
    NewtonDiverged {
        iterations: usize,
        residual: f64,
        tolerance: f64,
    },
    /// The Newton matrix was singular (or numerically so).
    #[error("singular Newton matrix at iteration {iteration} (residual {residual:e})")]
    SingularJacobian { iteration: usize, residual: f64 },
    /// The eigenvalue solver failed to converge.
    #[error("eigenvalue computation failed to converge for a {n}x{n} matrix")]
    EigenFailed { n: usize },
    /// No complex pair of eigenvalues crosses the imaginary axis in the searched interval.
    #[error(
        "no Hopf point in p = [{p_lo}, {p_hi}]: the largest real part of a complex pair is {re_lo:e} at p = {p_lo} and {re_hi:e} at p = {p_hi}"
    )]
    NoHopfInInterval {
        p_lo: f64,
        p_hi: f64,
        re_lo: f64,
        re_hi: f64,
    },
    /// A root bracket was not a bracket, or a root finder ran out of iterations.
    #[error("root finding failed on [{a}, {b}]: {reason}")]
    RootNotBracketed {
        a: f64,
        b: f64,
        reason: &'static str,
    },
    /// A continuation step failed for good (after cutting the step to its minimum).
    #[error("continuation failed at step {step} (p = {p}, ds = {ds:e}): {reason}")]
    ContinuationFailed {
        step: usize,
        p: f64,
        ds: f64,
        reason: String,
    },
    /// No start amplitude gave first orbits that sit near the Hopf point and grow as the
    /// amplitude equation predicts (see `periodic::start_at_hopf`).
    #[error(
        "the periodic branch could not be started at the Hopf point p = {p_hopf}: {attempts} amplitudes down to {smallest_amplitude:e} tried; the last gave {last}"
    )]
    HopfStartNotLocal {
        p_hopf: f64,
        attempts: usize,
        smallest_amplitude: f64,
        last: String,
    },
    /// An argument a caller passed is out of its domain.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
