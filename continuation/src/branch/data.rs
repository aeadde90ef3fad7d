//! Branches as plain data: points, special points and why the continuation stopped.

use super::problem::Spectrum;
use serde::{Deserialize, Serialize};

/// One accepted point of a branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchPoint {
    /// Parameter value.
    pub p: f64,
    /// The unknowns.
    pub u: Vec<f64>,
    /// The unit tangent (du, dp) in the scaled norm; its last entry is dp/ds.
    pub tangent: Vec<f64>,
    /// Spectrum, when the problem has one.
    pub spectrum: Option<Spectrum>,
    /// Whether the solution is stable (None without a spectrum).
    pub stable: Option<bool>,
    /// Newton iterations of the corrector.
    pub newton_iterations: usize,
    /// The arclength step that reached this point.
    pub step_size: f64,
}

/// The kind of a special point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpecialKind {
    /// Limit point: the branch turns back in the parameter.
    Fold,
    /// Hopf point of an equilibrium: a complex pair of eigenvalues crosses the imaginary axis.
    Hopf,
    /// Period doubling: a Floquet multiplier crosses -1.
    PeriodDoubling,
    /// Neimark-Sacker: a complex pair of multipliers crosses the unit circle.
    NeimarkSacker,
    /// A zero of the caller's test function number k (see `Continuation::add_test`).
    User(usize),
}

/// A located special point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecialPoint {
    /// Its kind.
    pub kind: SpecialKind,
    /// Parameter value.
    pub p: f64,
    /// The unknowns there.
    pub u: Vec<f64>,
    /// Spectrum there, when the problem has one.
    pub spectrum: Option<Spectrum>,
    /// It lies between branch points `after` and `after + 1`.
    pub after: usize,
    /// The test function's value at the located point (zero up to the tolerance).
    pub test_value: f64,
    /// Parameter change in the last refinement step (an error estimate of p).
    pub p_uncertainty: f64,
    /// How it was located.
    #[serde(default)]
    pub located_by: LocateMethod,
}

/// How a special point was located.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LocateMethod {
    /// Newton on the minimally augmented fold system (`solve_fold`).
    FoldSolver,
    /// Brent's method in the arclength on the test function.
    #[default]
    Brent,
}

/// Why a continuation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The parameter left [p_min, p_max].
    ParameterBound,
    /// `max_steps` steps were taken.
    MaxSteps,
    /// The caller stopped it (`Continuation::stop`).
    Stopped,
    /// A step failed for good; the error is in [`Branch::failure`].
    Failed,
}

/// A computed branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// The accepted points in order.
    pub points: Vec<BranchPoint>,
    /// Located special points, in order along the branch.
    pub special_points: Vec<SpecialPoint>,
    /// Why it stopped.
    pub stop_reason: StopReason,
    /// With [`StopReason::Failed`]: what failed, after the last point.
    #[serde(skip)]
    pub failure: Option<crate::error::Error>,
}

impl Branch {
    /// The located folds, in order along the branch.
    pub fn folds(&self) -> impl Iterator<Item = &SpecialPoint> {
        self.special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::Fold)
    }
}
