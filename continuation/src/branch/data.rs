//! Branches as plain data: points, special points and why the continuation stopped.

use super::problem::Spectrum;
use nalgebra::DVector;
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

impl BranchPoint {
    /// (u, p) as one vector, the continuation's unknowns y.
    pub fn joined(&self) -> DVector<f64> {
        DVector::from_iterator(self.u.len() + 1, self.u.iter().copied().chain([self.p]))
    }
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
    /// Symmetry breaking of an orbit traced with a symmetry: a real eigenvalue of the
    /// half-period map crosses -1 (a multiplier of the full orbit crosses +1 without a
    /// fold); asymmetric orbits branch off.
    SymmetryBreaking,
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
    /// The period there, for a problem of periodic orbits
    /// ([`ContinuationProblem::period_of`](super::ContinuationProblem::period_of)).
    #[serde(default)]
    pub period: Option<f64>,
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
    /// Bracketed by the two points only, at the linear interpolation of the test
    /// function (a fold with `FoldLocation::Bracket`): not on the branch, to be solved
    /// for by the caller.
    Bracket,
}

/// Why a continuation ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The parameter left [p_min, p_max].
    ParameterBound,
    /// `max_steps` steps were taken.
    MaxSteps,
    /// The caller stopped it (`Continuation::stop`).
    Stopped,
    /// The branch ended at a special point of the problem's own
    /// ([`ContinuationProblem::end_of_branch`](super::ContinuationProblem::end_of_branch)):
    /// periodic orbits that collapse onto an equilibrium at a Hopf point, reported as the
    /// branch's last special point.
    EndPoint,
    /// A problem of periodic orbits reached its period bound (`period_max`): the last
    /// point's period and the bound.
    PeriodBound {
        /// The last point's period.
        period: f64,
        /// The bound it reached.
        bound: f64,
    },
    /// The orbits approach a homoclinic orbit: the period grows without bound while the
    /// parameter converges (at the last point, a relative change of the parameter below
    /// the problem's threshold per relative change of the period). The last point's
    /// parameter and period.
    Homoclinic {
        /// The last point's parameter, close to the homoclinic orbit's.
        p: f64,
        /// The last point's period.
        period: f64,
    },
    /// A step failed for good, with what failed after the last point (serialized as its
    /// message, read back as [`Error::Recorded`](crate::Error::Recorded)).
    Failed(#[serde(with = "recorded")] Box<crate::error::Error>),
}

/// An error in a serialized branch: its message.
mod recorded {
    use crate::error::Error;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(e: &Error, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&e.to_string())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Box<Error>, D::Error> {
        Ok(Box::new(Error::Recorded(String::deserialize(d)?)))
    }
}

/// How a branch ends where the problem says so
/// ([`ContinuationProblem::end_of_branch`](super::ContinuationProblem::end_of_branch)).
#[derive(Debug, Clone, PartialEq)]
pub struct BranchEnd {
    /// Why.
    pub reason: StopReason,
    /// The special point it ends at, if any (its `after` is set by the continuation).
    pub special: Option<SpecialPoint>,
}

/// A special point that a test function announced between two points but that was not
/// confirmed: its location failed, or the located point does not pass the kind's test
/// (see docs/method.md). It is not among the branch's special points; the branch goes on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unconfirmed {
    /// The kind the test function announced.
    pub kind: SpecialKind,
    /// It lies between branch points `after` and `after + 1`.
    pub after: usize,
    /// The parameter where it was looked for (the located point's, or the step's start).
    pub p: f64,
    /// Why it is not a special point.
    pub reason: String,
}

/// A computed branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// The accepted points in order.
    pub points: Vec<BranchPoint>,
    /// Located and confirmed special points, in order along the branch.
    pub special_points: Vec<SpecialPoint>,
    /// Announced special points that were not confirmed, in order along the branch.
    #[serde(default)]
    pub unconfirmed: Vec<Unconfirmed>,
    /// Why it stopped (with [`StopReason::Failed`]: what failed, after the last point).
    pub stop_reason: StopReason,
}

impl Branch {
    /// The located folds, in order along the branch.
    pub fn folds(&self) -> impl Iterator<Item = &SpecialPoint> {
        self.special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::Fold)
    }

    /// The steps j (from point j to point j + 1) across which the number of unstable
    /// directions ([`Spectrum::unstable_dimension`]) changes in a way the special points
    /// located in the step do not account for. A fold or a period doubling moves one
    /// eigenvalue or multiplier across the stability boundary (so does a symmetry
    /// breaking), a Hopf or Neimark-Sacker point two; a change larger than theirs
    /// together, or of the other parity, means a crossing that no test function saw,
    /// and the stability of the branch inside the step is unknown. Steps without both
    /// spectra are not judged. Crossings that cancel within a step (out and back in) are
    /// invisible here.
    pub fn unexplained_stability_changes(&self) -> Vec<usize> {
        let dims: Vec<Option<usize>> = self
            .points
            .iter()
            .map(|pt| pt.spectrum.as_ref().map(Spectrum::unstable_dimension))
            .collect();
        (0..self.points.len().saturating_sub(1))
            .filter(|&j| {
                let (Some(a), Some(b)) = (dims[j], dims[j + 1]) else {
                    return false;
                };
                let explained: usize = self
                    .special_points
                    .iter()
                    .filter(|sp| sp.after == j)
                    .map(|sp| match sp.kind {
                        SpecialKind::Fold
                        | SpecialKind::PeriodDoubling
                        | SpecialKind::SymmetryBreaking => 1,
                        SpecialKind::Hopf | SpecialKind::NeimarkSacker => 2,
                        SpecialKind::User(_) => 0,
                    })
                    .sum();
                let change = a.abs_diff(b);
                change > explained || (explained - change) % 2 == 1
            })
            .collect()
    }

    /// The [`Branch::unexplained_stability_changes`] between two unstable points: a
    /// stable stretch of the branch may lie inside, seen by no point.
    pub fn hidden_stretches(&self) -> Vec<usize> {
        let unstable = |i: usize| self.points[i].stable == Some(false);
        self.unexplained_stability_changes()
            .into_iter()
            .filter(|&j| unstable(j) && unstable(j + 1))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::branch::SpectrumKind;
    use nalgebra::Complex;

    /// A point with `unstable` multipliers outside the unit circle (of three beside the
    /// trivial one).
    fn point(p: f64, unstable: usize) -> BranchPoint {
        let mut values = vec![Complex::new(1.0, 0.0)];
        values.extend((0..3).map(|k| Complex::new(if k < unstable { 2.0 } else { 0.5 }, 0.0)));
        BranchPoint {
            p,
            u: vec![],
            tangent: vec![],
            spectrum: Some(Spectrum {
                kind: SpectrumKind::Multipliers,
                values,
                trivial_defect: None,
                half_period: None,
            }),
            stable: Some(unstable == 0),
            newton_iterations: 1,
            step_size: 0.1,
        }
    }

    fn special(kind: SpecialKind, after: usize) -> SpecialPoint {
        SpecialPoint {
            kind,
            p: 0.0,
            u: vec![],
            spectrum: None,
            period: None,
            after,
            test_value: 0.0,
            p_uncertainty: 0.0,
            located_by: LocateMethod::Brent,
        }
    }

    /// Changes of the unstable dimension are matched against the special points of their
    /// step (in magnitude and parity): a fold explains one, a Neimark-Sacker point two;
    /// nothing explains a change without a special point, and a fold between two points
    /// with one unstable multiplier each (its crossing undone by an unseen one) leaves
    /// one crossing unexplained.
    #[test]
    fn stability_changes_are_matched_to_special_points() {
        let dims = [0, 1, 1, 3, 3, 2, 1, 1];
        let branch = Branch {
            points: dims
                .iter()
                .enumerate()
                .map(|(i, &d)| point(i as f64, d))
                .collect(),
            special_points: vec![
                special(SpecialKind::Fold, 0),          // 0 -> 1: explained
                special(SpecialKind::NeimarkSacker, 2), // 1 -> 3: explained
                special(SpecialKind::Fold, 5),          // 2 -> 1: explained
                special(SpecialKind::Fold, 6),          // 1 -> 1: one crossing unseen
            ],
            unconfirmed: vec![],
            stop_reason: StopReason::ParameterBound,
        };
        // step 4 (3 -> 2) has no special point; step 6 a fold that changes nothing.
        assert_eq!(branch.unexplained_stability_changes(), vec![4, 6]);
    }
}
