//! The interface between a continuation algorithm and what it continues: a problem
//! R(u, p) = 0 of N equations in N unknowns u and one parameter p, with its Jacobian, its
//! scaling and its stability data.

use crate::error::{IterateRejection, Result};
use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// The multiplier closest to 1 (the trivial multiplier of an autonomous periodic orbit)
/// and its index.
pub fn trivial_multiplier(multipliers: &[Complex<f64>]) -> Option<(usize, Complex<f64>)> {
    multipliers
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| (a.1 - 1.0).norm().total_cmp(&(b.1 - 1.0).norm()))
}

/// The largest |mean - 1| of the two multipliers closest to +1 at a fold of cycles. A
/// fold has two multipliers at +1 (the trivial one and the fold's) forming a Jordan
/// block, which an integration error e splits into 1 +- sqrt(c e): the distance of each
/// from +1 is ill-conditioned, their mean is not, so the mean carries the tight test.
/// The margin covers the folds of the wide parameter box at rtol 1e-9 to 1e-11 (see
/// docs/decisions.md).
pub const FOLD_PAIR_MEAN_TOL: f64 = 1e-4;

/// The largest distance from +1 of either multiplier of a fold's pair: a split sqrt(c e)
/// of up to 1e-2 allows c e up to 1e-4; a turn whose second multiplier lies farther from
/// +1 is no fold.
pub const FOLD_PAIR_SPLIT_TOL: f64 = 1e-2;

/// (|mean - 1|, |mu_2 - 1|) of the two multipliers mu_1, mu_2 closest to +1 (NaN for
/// fewer than two).
pub fn unit_pair_distances(multipliers: &[Complex<f64>]) -> [f64; 2] {
    let mut m = multipliers.to_vec();
    m.sort_by(|a, b| (a - 1.0).norm().total_cmp(&(b - 1.0).norm()));
    match m.as_slice() {
        [a, b, ..] => [((a + b) * 0.5 - 1.0).norm(), (b - 1.0).norm()],
        _ => [f64::NAN; 2],
    }
}

/// Whether [`unit_pair_distances`] show the two multipliers of a fold of cycles at +1
/// ([`FOLD_PAIR_MEAN_TOL`], [`FOLD_PAIR_SPLIT_TOL`]).
pub fn is_fold_pair([mean, second]: [f64; 2]) -> bool {
    mean <= FOLD_PAIR_MEAN_TOL && second <= FOLD_PAIR_SPLIT_TOL
}

/// What kind of spectrum decides stability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpectrumKind {
    /// Eigenvalues of a Jacobian (equilibria): stable when all real parts are negative.
    Eigenvalues,
    /// Floquet multipliers (periodic orbits): stable when all but the trivial multiplier
    /// lie inside the unit circle.
    Multipliers,
}

/// The spectrum of a solution, for stability verdicts and bifurcation test functions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spectrum {
    /// Eigenvalues or multipliers.
    pub kind: SpectrumKind,
    /// The values (for multipliers: including the trivial one).
    pub values: Vec<Complex<f64>>,
    /// For the multipliers of a periodic orbit, the backward error of the trivial
    /// eigenpair (1, f(x_0)): |D (M v - v)| / |D v| for the orbit's velocity v = f(x_0),
    /// its monodromy matrix M and the problem's state scales D (see
    /// `periodic::PeriodicOrbitProblem::trivial_defect`). None where it does not apply.
    #[serde(default)]
    pub trivial_defect: Option<f64>,
    /// For an orbit traced over half its period with a symmetry S (x(t + T/2) = S x(t)):
    /// the eigenvalues of the half-period map S Phi(T/2), whose squares are `values`
    /// (the trivial one is +1). A real one crossing -1 is a symmetry-breaking
    /// bifurcation, which the full multipliers show only as a multiplier crossing +1
    /// without a fold. None otherwise.
    #[serde(default)]
    pub half_period: Option<Vec<Complex<f64>>>,
}

impl Spectrum {
    /// The index of the trivial multiplier (closest to 1), for multipliers.
    pub fn trivial_index(&self) -> Option<usize> {
        match self.kind {
            SpectrumKind::Eigenvalues => None,
            SpectrumKind::Multipliers => trivial_multiplier(&self.values).map(|(i, _)| i),
        }
    }

    /// The values without the trivial multiplier.
    pub fn nontrivial(&self) -> Vec<Complex<f64>> {
        let skip = self.trivial_index();
        self.values
            .iter()
            .enumerate()
            .filter(|(i, _)| Some(*i) != skip)
            .map(|(_, v)| *v)
            .collect()
    }

    /// Number of unstable directions (eigenvalues with positive real part, or
    /// non-trivial multipliers outside the unit circle).
    pub fn unstable_dimension(&self) -> usize {
        match self.kind {
            SpectrumKind::Eigenvalues => self.values.iter().filter(|l| l.re > 0.0).count(),
            SpectrumKind::Multipliers => {
                self.nontrivial().iter().filter(|m| m.norm() > 1.0).count()
            }
        }
    }

    /// Whether the solution is linearly stable.
    pub fn is_stable(&self) -> bool {
        self.unstable_dimension() == 0
    }

    /// Whether this is the spectrum of a fold (limit point), or why not: for
    /// multipliers, the two closest to +1 are a fold's pair at +1
    /// ([`is_fold_pair`]: the trivial multiplier and the one that crosses
    /// +1); for eigenvalues, a real one at zero, within [`FOLD_EIGENVALUE_TOL`] of the
    /// largest modulus (at least 1).
    pub fn fold_check(&self) -> std::result::Result<(), String> {
        match self.kind {
            SpectrumKind::Multipliers => {
                let pair = unit_pair_distances(&self.values);
                if is_fold_pair(pair) {
                    Ok(())
                } else {
                    Err(format!(
                        "its two multipliers closest to +1 have their mean {:.2e} from +1 and the second {:.2e} (a fold's pair: below {:e} and {:e})",
                        pair[0], pair[1], FOLD_PAIR_MEAN_TOL, FOLD_PAIR_SPLIT_TOL
                    ))
                }
            }
            SpectrumKind::Eigenvalues => {
                let scale = self.values.iter().map(|l| l.norm()).fold(1.0, f64::max);
                let smallest = self
                    .values
                    .iter()
                    .filter(|l| crate::eigen::is_real(l))
                    .map(|l| l.re.abs())
                    .fold(f64::INFINITY, f64::min);
                if smallest <= FOLD_EIGENVALUE_TOL * scale {
                    Ok(())
                } else {
                    Err(format!(
                        "its real eigenvalue closest to zero is {smallest:.2e} from it (a fold's: below {:.1e})",
                        FOLD_EIGENVALUE_TOL * scale
                    ))
                }
            }
        }
    }
}

/// At a located fold of equilibria one real eigenvalue is zero up to the location's
/// error (the fold solver's residual, about 1e-10 of the largest eigenvalue); a turn
/// whose smallest real eigenvalue is farther from zero than this times the largest
/// modulus is no fold.
pub const FOLD_EIGENVALUE_TOL: f64 = 1e-6;

/// A problem R(u, p) = 0 to continue in p.
pub trait ContinuationProblem {
    /// Number of unknowns N (and of equations), not counting the parameter.
    fn dim(&self) -> usize;

    /// Writes R(u, p) (length N) and the Jacobian [dR/du | dR/dp] (N x (N + 1)).
    fn residual_jacobian(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        r: &mut DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> Result<()>;

    /// R and its Jacobian as [`ContinuationProblem::residual_jacobian`] writes them, but
    /// computed more cheaply and less accurately where the problem can (a shooting problem
    /// integrates at looser tolerances). The corrector asks for it only at a predictor
    /// expected to be far from the branch, where the first Newton update needs a
    /// direction, not the last digits, and it never accepts a point on a coarse
    /// evaluation (see [`super::ContinuationParams::coarse_first_above`]). Default: the
    /// accurate evaluation.
    fn residual_jacobian_coarse(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        r: &mut DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> Result<()> {
        self.residual_jacobian(u, p, r, jac)
    }

    /// The typical size of each unknown: the arclength norm measures u_i / scale_i, so
    /// that unknowns of different units weigh alike. Default: all 1.
    fn scales(&self) -> DVector<f64> {
        DVector::from_element(self.dim(), 1.0)
    }

    /// Rejects a wild Newton iterate before it is evaluated (say what left which range);
    /// the continuation then cuts its step. Default: everything is admissible.
    fn check_iterate(
        &self,
        _u: &DVector<f64>,
        _p: f64,
    ) -> std::result::Result<(), IterateRejection> {
        Ok(())
    }

    /// Called once a point is accepted on the branch (e.g. to move a phase-condition
    /// reference to it). Returns whether the equations changed (the point still solves
    /// them, but the tangent must be recomputed).
    fn accept(&mut self, _u: &DVector<f64>, _p: f64) -> Result<bool> {
        Ok(false)
    }

    /// Where the branch ends at the accepted solution (u, p), reached by a step of
    /// length `ds` and heading along the unit `tangent` (du/ds, dp/ds): how it ends, or
    /// None (the default) to go on. Periodic orbits end where they collapse onto an
    /// equilibrium at a Hopf point, at a period bound, or approaching a homoclinic orbit.
    fn end_of_branch(
        &mut self,
        _u: &DVector<f64>,
        _p: f64,
        _tangent: &DVector<f64>,
        _ds: f64,
    ) -> Result<Option<super::data::BranchEnd>> {
        Ok(None)
    }

    /// The period of the solution with unknowns `u`, for a problem of periodic orbits
    /// (None, the default, for others): special points carry it.
    fn period_of(&self, _u: &[f64]) -> Option<f64> {
        None
    }

    /// The spectrum at a solution (u, p), if the problem has one.
    fn spectrum(&mut self, _u: &DVector<f64>, _p: f64) -> Result<Option<Spectrum>> {
        Ok(None)
    }
}
