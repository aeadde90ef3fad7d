//! The library's errors: one enum per algorithm (integration, Newton, Hopf location,
//! continuation), each variant carrying the numbers a user needs to see where and why a
//! computation failed, and the cause it came from ([`std::error::Error::source`]).
//! [`Error`](enum@Error) gathers them, so that one `?` serves a whole computation and a caller can
//! still match on the algorithm that failed.

use thiserror::Error;

/// Failures of the ODE integrator.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IntegrationError {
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
    /// On a switching surface of a piecewise-smooth right-hand side, a step on either
    /// piece ends on the other (a sliding motion, which a continuous field does not have).
    #[error(
        "integration cannot leave switching surface {surface} at t = {t}: steps on either side of it end on the other"
    )]
    StuckOnSurface { t: f64, surface: usize },
}

/// Failures of Newton's method.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NewtonError {
    /// Newton's method did not reach its tolerance.
    #[error(
        "Newton did not converge: {reason} after {iterations} of at most {max_iterations} iterations (residual {residual:e}, tolerance {tolerance:e})"
    )]
    Diverged {
        /// Iterations taken.
        iterations: usize,
        /// The limit that was set.
        max_iterations: usize,
        /// Why it stopped: "the residual is not finite", "the residual stalled" or
        /// "the iterations ran out".
        reason: &'static str,
        residual: f64,
        tolerance: f64,
    },
    /// The Newton matrix was singular (or numerically so).
    #[error("singular Newton matrix at iteration {iteration} (residual {residual:e})")]
    Singular { iteration: usize, residual: f64 },
}

/// Failures of Hopf location and of starting a periodic branch at a Hopf point.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum HopfError {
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
    /// The scan of [`crate::locate_hopf`] met a real eigenvalue crossing zero (the
    /// Jacobian's determinant changed sign): a fold of the equilibrium branch, where the
    /// scan's equilibria may have jumped to another sheet, so a Hopf point found beyond
    /// it need not be the branch's first.
    #[error(
        "the Hopf search met a fold of the equilibrium branch (or a branch point) between p = {p_a} and p = {p_b}: a real eigenvalue crosses zero there, so the scan cannot follow the branch; continue the equilibrium branch instead (`hopf_points`), which passes folds"
    )]
    FoldInScan { p_a: f64, p_b: f64 },
    /// The adjoint and critical eigenvectors are orthogonal, or the first orbits do not
    /// lie on one side of the Hopf point.
    #[error("degenerate Hopf point at p = {p}: {what}")]
    Degenerate { p: f64, what: String },
    /// No start amplitude gave first orbits that sit near the Hopf point and grow as the
    /// amplitude equation predicts (see `periodic::start_at_hopf`).
    #[error(
        "the periodic branch could not be started at the Hopf point p = {p_hopf}: {attempts} amplitudes down to {smallest_amplitude:e} tried; the last gave {last}"
    )]
    StartNotLocal {
        p_hopf: f64,
        attempts: usize,
        smallest_amplitude: f64,
        last: String,
    },
}

/// What a problem's guard measured when it rejected a Newton iterate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Guarded {
    /// The period of a periodic orbit.
    Period,
    /// A component of the state (its index).
    StateComponent(usize),
    /// The cosine of the angle between the velocity at a periodic orbit's start and the
    /// normal of its phase condition's hyperplane.
    PhaseCrossing,
}

/// A Newton iterate that a problem rejected before evaluating it (see
/// `ContinuationProblem::check_iterate`): `value` left [`low`, `high`].
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[error("{quantity:?} = {value} left the admissible range [{low}, {high}]")]
pub struct IterateRejection {
    /// What was measured.
    pub quantity: Guarded,
    /// Its value.
    pub value: f64,
    /// Smallest admissible value.
    pub low: f64,
    /// Largest admissible value.
    pub high: f64,
}

/// Failures of pseudo-arclength continuation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ContinuationError {
    /// The first point did not converge at fixed parameter.
    #[error("the initial point at p = {p} does not converge: {source}")]
    InitialPoint { p: f64, source: Box<Error> },
    /// A step was rejected by the problem's guard.
    #[error("iterate rejected at p = {p}: {rejection}")]
    IterateRejected { p: f64, rejection: IterateRejection },
    /// The tangent turned by more than `max_turn` in one step (or would, judged by the
    /// secant of the corrector's first update).
    #[error("the tangent turned by {turn:.3} rad > max_turn {max_turn} (p = {p}, ds = {ds:e})")]
    TangentTurned {
        p: f64,
        ds: f64,
        turn: f64,
        max_turn: f64,
    },
    /// A step of [`crate::branch::Continuation::step_landing_at`] that the tangent's
    /// estimate put short of p_end passed it: it is cut, so that a later step lands.
    #[error(
        "the step from p = {p} (ds = {ds:e}) passed p_end = {p_end} to {reached} without landing on it"
    )]
    PassedLanding {
        p: f64,
        ds: f64,
        p_end: f64,
        reached: f64,
    },
    /// The step's tangent turned back in p, but the turn located inside it is no fold
    /// (it fails the fold test of its spectrum): a step problem, cut like a failed step.
    #[error("the step from p = {p} (ds = {ds:e}) turned back at p = {at} without a fold: {reason}")]
    FalseTurn {
        p: f64,
        ds: f64,
        at: f64,
        reason: String,
    },
    /// The step size fell below `ds_min` after repeated failures.
    #[error(
        "continuation failed at step {step} (p = {p}): step size fell below ds_min = {ds_min:e}; last failure: {last}"
    )]
    StepBelowMinimum {
        step: usize,
        p: f64,
        ds_min: f64,
        last: Box<Error>,
    },
    /// Locating a special point between two accepted points failed.
    #[error("locating a {kind} after step {step} (p = {p}): {source}")]
    Locate {
        kind: String,
        step: usize,
        p: f64,
        source: Box<Error>,
    },
}

/// Failures of the fold solver ([`crate::branch::solve_fold`]).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FoldError {
    /// Newton on the minimally augmented system did not converge.
    #[error(
        "the fold solver did not converge in {iterations} iterations (p = {p}, max |R| = {residual:.2e}, fold function {fold_function:.2e})"
    )]
    Diverged {
        iterations: usize,
        p: f64,
        residual: f64,
        fold_function: f64,
    },
    /// A matrix of the solver is singular.
    #[error("the fold solver's {what} is singular at iteration {iteration} (p = {p})")]
    Singular {
        iteration: usize,
        p: f64,
        what: &'static str,
    },
    /// An iterate was rejected by the problem's guard.
    #[error("the fold solver's iterate {iteration} was rejected at p = {p}: {rejection}")]
    IterateRejected {
        iteration: usize,
        p: f64,
        rejection: IterateRejection,
    },
    /// A fold solved for from a step of a branch is not the turn that step brackets.
    #[error(
        "the fold solved for from the step between p = {pa} and p = {pb} lies at p = {p}, {why}"
    )]
    NotInStep {
        pa: f64,
        pb: f64,
        p: f64,
        why: &'static str,
    },
}

/// Every error of this crate.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// The integrator failed.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    /// Newton's method failed.
    #[error(transparent)]
    Newton(#[from] NewtonError),
    /// The eigenvalue solver failed to converge.
    #[error("eigenvalue computation failed to converge for a {n}x{n} matrix")]
    EigenFailed { n: usize },
    /// A root bracket was not a bracket, or a root finder ran out of iterations.
    #[error("root finding failed on [{a}, {b}]: {reason}")]
    RootNotBracketed {
        a: f64,
        b: f64,
        reason: &'static str,
    },
    /// Hopf location or a branch start at a Hopf point failed.
    #[error(transparent)]
    Hopf(#[from] HopfError),
    /// A continuation failed.
    #[error(transparent)]
    Continuation(#[from] ContinuationError),
    /// The fold solver failed.
    #[error(transparent)]
    Fold(#[from] FoldError),
    /// An argument a caller passed is out of its domain.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// An error read back from a serialized branch: its message.
    #[error("{0}")]
    Recorded(String),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
