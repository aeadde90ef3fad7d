//! The knobs of pseudo-arclength continuation, with defaults that suit problems whose
//! unknowns the problem has scaled to order one (see [`ContinuationProblem::scales`]).
//!
//! [`ContinuationProblem::scales`]: super::ContinuationProblem::scales

use serde::{Deserialize, Serialize};

/// Pseudo-arclength continuation parameters (BifurcationKit's names where they exist).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ContinuationParams {
    /// Initial step in the scaled arclength.
    pub ds: f64,
    /// Smallest step before the continuation gives up.
    pub ds_min: f64,
    /// Largest step.
    pub ds_max: f64,
    /// Stop when the parameter leaves [p_min, p_max].
    pub p_min: f64,
    /// See `p_min`.
    pub p_max: f64,
    /// Largest number of continuation steps.
    pub max_steps: usize,
    /// The parameter's typical size in the arclength norm: the norm of a step (du, dp) is
    /// sqrt(sum (du_i / scale_i)^2 + (dp / param_scale)^2). Larger values let the state
    /// dominate the step (useful where the branch turns sharply in the state while the
    /// parameter barely moves, as at a fold).
    pub param_scale: f64,
    /// Newton iterations of the corrector before the step is cut.
    pub newton_max_iter: usize,
    /// The corrector has converged when max |R| is at most this ...
    pub newton_tol: f64,
    /// ... or the scaled update is at most this.
    pub newton_step_tol: f64,
    /// The step grows by this factor after an easy step (at most `easy_iterations`).
    pub grow: f64,
    /// The step grows by up to this factor after an easy step whose tangent turned by
    /// less than max_turn / 4 (the growth aims at that turn).
    pub grow_max: f64,
    /// Newton iterations that count as easy.
    pub easy_iterations: usize,
    /// The step shrinks by this factor after a failure.
    pub shrink: f64,
    /// A step whose tangent turns by more than this angle (rad) is cut (keeps the
    /// continuation from cutting corners or jumping branches).
    pub max_turn: f64,
    /// Locate special points (folds; Hopf for equilibria; period doubling and
    /// Neimark-Sacker for periodic orbits) along the branch.
    pub detect: bool,
    /// Relative tolerance on the parameter of a located special point.
    pub locate_tol: f64,
    /// A step's corrector starts with a coarse evaluation
    /// ([`super::ContinuationProblem::residual_jacobian_coarse`]) when the residual
    /// expected at its predictor exceeds this: the first residual of the last step,
    /// scaled by the square of the ratio of the step sizes (a tangent predictor is off
    /// by O(ds^2)). A coarse residual at or below it is evaluated again accurately at the
    /// same iterate. None: every evaluation is accurate.
    pub coarse_first_above: Option<f64>,
    /// How a fold the steps bracket (the tangent's p component changes sign) is
    /// located.
    pub fold_location: FoldLocation,
}

impl Default for ContinuationParams {
    fn default() -> Self {
        Self {
            ds: 0.05,
            ds_min: 1e-9,
            ds_max: 0.5,
            p_min: f64::MIN,
            p_max: f64::MAX,
            max_steps: 500,
            param_scale: 1.0,
            newton_max_iter: 8,
            newton_tol: 1e-10,
            newton_step_tol: 1e-12,
            grow: 1.5,
            grow_max: 4.0,
            easy_iterations: 3,
            shrink: 0.5,
            max_turn: 0.3,
            detect: true,
            locate_tol: 1e-10,
            coarse_first_above: None,
            fold_location: FoldLocation::Solve,
        }
    }
}

/// How the continuation locates a fold between two accepted points.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FoldLocation {
    /// Solved for ([`super::solve_fold_in_step`], the minimally augmented system), with
    /// Brent's method on the tangent's p component as the fallback, whose point the
    /// fold system then polishes (`Continuation::locate_fold`).
    #[default]
    Solve,
    /// Only bracketed: reported where the linear interpolation of the tangent's p
    /// component between the two points vanishes (`LocateMethod::Bracket`, no spectrum),
    /// for a caller that solves for it itself, at other tolerances or on another thread
    /// ([`super::solve_fold_in_step`] with the two points).
    Bracket,
}
