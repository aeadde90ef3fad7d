//! The hunting branch as plain data: its orbits, special points and start, and how a
//! shooting solution of the bogie becomes one of its orbits. The tracing stages
//! (`branch`, `tiers`, `upper`) and the definition of v_NL (`nonlinear`) all build on
//! these types.

use super::error::{CriticalResult, numerical};
use super::options::BranchOptions;
use crate::model::{Bogie, BogieParams};
use continuation::branch::{LocateMethod, SpecialKind, Spectrum, StopReason};
use continuation::periodic::{HopfKind, PeriodicOrbitProblem};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// One periodic orbit of the hunting branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HuntingOrbit {
    /// Speed v [m/s].
    pub v: f64,
    /// Period [s].
    pub period: f64,
    /// max |q1| over the orbit [m].
    pub amplitude_q1: f64,
    /// max |q2| over the orbit [rad].
    pub amplitude_q2: f64,
    /// Whether the orbit is stable.
    pub stable: bool,
    /// Floquet multipliers (re, im), the trivial one included.
    pub multipliers: Vec<[f64; 2]>,
    /// |mu_trivial - 1| of the multiplier closest to 1 (ill-conditioned where a second
    /// multiplier is near +1: at a fold and next to the Hopf point).
    pub trivial_multiplier_distance: f64,
    /// The backward error of the trivial eigenpair, |D (M f(x0) - f(x0))| / |D f(x0)|
    /// (`continuation::periodic::PeriodicOrbitProblem::trivial_defect`): the accuracy
    /// diagnostic of the orbit and its monodromy matrix, well conditioned at folds.
    #[serde(default)]
    pub trivial_defect: f64,
    /// Newton iterations of the corrector.
    pub newton_iterations: usize,
    /// Arclength step that reached the orbit.
    pub step_size: f64,
    /// A point of the orbit (q1 [m], q2 [rad], q1' [m/s], q2' [rad/s]), the start of
    /// the shooting interval.
    #[serde(default)]
    pub x0: Vec<f64>,
}

impl HuntingOrbit {
    /// The distance from +1 of the multiplier second closest to +1: zero at a fold of
    /// cycles, where a second multiplier joins the trivial one.
    pub fn second_unit_multiplier_distance(&self) -> f64 {
        self.unit_pair_distances()[1]
    }

    /// (|mean - 1|, |mu_2 - 1|) of the two multipliers closest to +1
    /// ([`continuation::periodic::unit_pair_distances`]).
    pub fn unit_pair_distances(&self) -> [f64; 2] {
        let m: Vec<nalgebra::Complex<f64>> = self
            .multipliers
            .iter()
            .map(|m| nalgebra::Complex::new(m[0], m[1]))
            .collect();
        continuation::periodic::unit_pair_distances(&m)
    }
}

/// A special point of the branch (fold, period doubling, Neimark-Sacker) with its orbit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchSpecialPoint {
    /// Its kind.
    pub kind: SpecialKind,
    /// The orbit there.
    pub orbit: HuntingOrbit,
    /// It lies between `orbits[after]` and `orbits[after + 1]`.
    pub after: usize,
    /// Whether the orbits on either side along the branch are stable: (orbits[after],
    /// orbits[after + 1]).
    pub stable_sides: (bool, bool),
    /// How it was located (a fold by the fold solver, with Brent's method on the
    /// tangent as the fallback).
    #[serde(default)]
    pub located_by: LocateMethod,
}

/// How the branch was started at the Hopf point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchStart {
    /// max |q1| of the first orbit tried [m].
    pub first_amplitude_q1: f64,
    /// max |q1| of the first orbit accepted [m] (linear estimate).
    pub amplitude_q1: f64,
    /// (v_1 - v_L) / v_L of the first orbit.
    pub relative_offset: f64,
    /// Amplitudes tried.
    pub attempts: usize,
}

/// The periodic branch from the Hopf point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HuntingBranch {
    /// The Hopf point's kind.
    pub hopf_kind: HopfKind,
    /// Leading amplitude-equation coefficient / omega (see `continuation::periodic`).
    pub lyapunov_coefficient: f64,
    /// Measured order of that term (3 for smooth fields; 2 here, since the creep law is
    /// not twice differentiable at zero creepage).
    pub amplitude_order: f64,
    /// The verified start.
    pub start: BranchStart,
    /// The speed window the branch was followed in [m/s].
    pub window: [f64; 2],
    /// The orbits along the branch.
    pub orbits: Vec<HuntingOrbit>,
    /// Located folds (limit points of cycles), in order along the branch.
    pub folds: Vec<HuntingOrbit>,
    /// For each fold, the index of the orbit it follows in `orbits`.
    pub fold_after: Vec<usize>,
    /// Every located special point (folds included), in order along the branch.
    pub special_points: Vec<BranchSpecialPoint>,
    /// Other special points (period doubling, Neimark-Sacker) as (kind, v).
    pub other_special_points: Vec<(SpecialKind, f64)>,
    /// Why the continuation stopped.
    pub stop_reason: StopReason,
    /// The integrator's relative tolerance along the branch (the folds may be refined
    /// at a tighter one, `BranchOptions::refinement`).
    #[serde(default)]
    pub trace_rtol: f64,
    /// The relative tolerance the folds were refined at, if they were.
    #[serde(default)]
    pub refinement_rtol: Option<f64>,
    /// Steps j (from orbit j to j + 1) between two unstable orbits that may hide a
    /// stable stretch even after they were traced again finely: the number of unstable
    /// multipliers changes across them in a way their special points do not account
    /// for (`continuation::branch::Branch::hidden_stretches`).
    #[serde(default)]
    pub hidden_stretches: Vec<usize>,
    /// The speed [m/s] above which the orbits were traced down from a stable orbit at the
    /// window's top (found by simulation) on a second thread and joined to the trace
    /// there, where both computed one orbit (`BranchOptions::upper_split`); None when
    /// the trace went all the way.
    #[serde(default)]
    pub joined_at: Option<f64>,
}

impl HuntingBranch {
    /// The maximal stretches of consecutive stable orbits, as index ranges into `orbits`.
    pub fn stable_runs(&self) -> Vec<std::ops::Range<usize>> {
        let mut runs = Vec::new();
        let mut start = None;
        for (i, o) in self.orbits.iter().enumerate() {
            match (o.stable, start) {
                (true, None) => start = Some(i),
                (false, Some(s)) => {
                    runs.push(s..i);
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            runs.push(s..self.orbits.len());
        }
        runs
    }

    /// The largest |mu_trivial - 1| along the branch.
    pub fn max_trivial_multiplier_distance(&self) -> f64 {
        self.orbits
            .iter()
            .map(|o| o.trivial_multiplier_distance)
            .fold(0.0, f64::max)
    }

    /// The largest backward error of the trivial eigenpair along the branch (the
    /// accuracy gate of `critical::analyze`).
    pub fn max_trivial_defect(&self) -> f64 {
        self.orbits
            .iter()
            .map(|o| o.trivial_defect)
            .fold(0.0, f64::max)
    }
}

/// The shooting problem of the bogie: half-period shooting with the symmetry S = -I
/// (the orbits satisfy x(t + T/2) = -x(t) because f is odd).
pub fn bogie_orbit_problem(
    params: &BogieParams,
    opts: &BranchOptions,
) -> CriticalResult<PeriodicOrbitProblem<Bogie>> {
    let s = -DMatrix::<f64>::identity(4, 4);
    PeriodicOrbitProblem::new(Bogie::new(params.clone()), opts.shooting.clone(), Some(s))
        .map_err(numerical("setting up the shooting problem"))
}

/// The orbit data of a branch point or special point; `spectrum` (the multipliers the
/// continuation already computed there) avoids integrating the orbit's variational
/// equations again.
pub(super) fn hunting_orbit(
    problem: &mut PeriodicOrbitProblem<Bogie>,
    u: &[f64],
    v: f64,
    spectrum: Option<&Spectrum>,
    newton_iterations: usize,
    step_size: f64,
) -> CriticalResult<HuntingOrbit> {
    let orbit = problem
        .orbit_from(u, v, spectrum)
        .map_err(numerical(format!("the orbit at v = {v} m/s")))?;
    Ok(HuntingOrbit {
        v,
        period: orbit.period,
        amplitude_q1: orbit.max_abs[0],
        amplitude_q2: orbit.max_abs[1],
        stable: orbit.stable,
        multipliers: orbit.multipliers.iter().map(|m| [m.re, m.im]).collect(),
        trivial_multiplier_distance: orbit.trivial_multiplier_distance,
        trivial_defect: orbit.trivial_defect,
        newton_iterations,
        step_size,
        x0: orbit.segment_starts.first().cloned().unwrap_or_default(),
    })
}
