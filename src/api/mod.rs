//! Entry points for programs that call bifur as a library instead of as a command: the
//! Python package (`python/`) and the model server ([`crate::serve`]). Parameters are
//! given by name, results come back as the command's JSON records or as plain numbers,
//! and every failure is an [`ApiError`] whose [`kind`](ApiError::kind) a caller can
//! branch on (bad input, a numerical failure of a named kind, an interruption).

pub mod batch;
pub mod critical;
pub mod params;
pub mod study;

use crate::critical::CriticalError;
use crate::studies::error::StudyError;

/// Why a call gave no result.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// Bad input: the message names the value (the command's exit code 2, Python's
    /// `ValueError`, the server's `InvalidInput`).
    #[error("{0}")]
    Input(String),
    /// The analysis failed, with its kind ([`CriticalError::kind`]).
    #[error(transparent)]
    Critical(#[from] CriticalError),
    /// A study failed.
    #[error(transparent)]
    Study(#[from] StudyError),
    /// A gradient the analysis has no defining system for (v_NL at a period-doubling,
    /// torus or symmetry-breaking point).
    #[error("{0}")]
    NoGradient(String),
    /// The caller asked to stop (Ctrl-C) before the work was done.
    #[error("interrupted before the work was done")]
    Interrupted,
}

impl ApiError {
    /// A short name of the kind of failure: "input", "interrupted", a critical-speed
    /// failure's kind ("no_hopf", "start", "branch", "budget", ...) or "study".
    pub fn kind(&self) -> &'static str {
        match self {
            ApiError::Input(_) => "input",
            ApiError::Critical(e) => e.kind(),
            ApiError::Study(StudyError::Critical(e)) => e.kind(),
            ApiError::Study(StudyError::Options(_) | StudyError::Inputs(_)) => "input",
            ApiError::Study(_) => "study",
            ApiError::NoGradient(_) => "no_gradient",
            ApiError::Interrupted => "interrupted",
        }
    }

    /// Whether the caller's input is at fault (rather than the numerics).
    pub fn is_input(&self) -> bool {
        self.kind() == "input"
    }
}

/// Shorthand for results of the API.
pub type ApiResult<T> = Result<T, ApiError>;
