//! Pseudo-arclength continuation of any one-parameter problem, with special points
//! (fold; Hopf for equilibria; period doubling and Neimark-Sacker for periodic orbits)
//! detected and located along the branch.

mod data;
mod detect;
mod fold;
mod params;
mod problem;
mod retrace;
mod solver;

pub use data::{
    Branch, BranchEnd, BranchPoint, LocateMethod, SpecialKind, SpecialPoint, StopReason,
    Unconfirmed,
};
pub use detect::{SPECTRAL_ZERO_TOL, SpectralTest};
pub use fold::{
    FoldBorders, FoldIteration, FoldOptions, FoldSolution, fold_bracket, initial_borders,
    polish_fold_in_step, singular_borders, solve_fold, solve_fold_in_step,
};
pub use params::{ContinuationParams, FoldLocation};
pub use problem::{
    ContinuationProblem, FOLD_EIGENVALUE_TOL, FOLD_PAIR_MEAN_TOL, FOLD_PAIR_SPLIT_TOL, Spectrum,
    SpectrumKind, is_fold_pair, trivial_multiplier, unit_pair_distances,
};
pub use retrace::{retrace_finely, retrace_stretch, retrace_unresolved_steps, unresolved_steps};
pub use solver::{Continuation, Event, Proceed, TestFunction, continuation};
