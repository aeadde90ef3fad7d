//! The nonlinear critical speed, defined once for every command:
//!
//! **v_NL is the lowest speed at which a stable periodic orbit of the branch from the
//! Hopf point exists.** The branch is followed from the Hopf point past every fold, over
//! the whole window [v_min, min(v_max, 1.5 v_L)], and v_NL is the lowest end of its stable
//! stretches. That end is
//! - a fold (limit point of cycles) where the branch turns and its orbits become stable:
//!   the subcritical case of the printed bogie, a later fold at a lower speed on a
//!   large-amplitude part of the branch, or a supercritical branch that folds back below
//!   v_L; or
//! - the Hopf point itself, v_NL = v_L: a supercritical Hopf point whose stable small
//!   orbits are the lowest ones (the branch never holds a stable orbit below v_L); or
//! - a period-doubling or Neimark-Sacker point where the branch's orbits lose stability
//!   (reported with its kind).
//!
//! Anything else (stable orbits down to the window's lower end, a change of stability
//! with no located bifurcation, a fold whose multipliers do not show the second +1) is an
//! explicit failure with the reason, never a number.

use super::error::{CriticalError, CriticalResult};
use super::hunting::{HuntingBranch, HuntingOrbit};
use super::linear::LinearCritical;
use continuation::branch::{LocateMethod, SpecialKind};
use continuation::periodic::HopfKind;
use serde::{Deserialize, Serialize};

pub use continuation::periodic::{
    FOLD_PAIR_MEAN_TOL, FOLD_PAIR_SPLIT_TOL, is_fold_pair, unit_pair_distances,
};

/// An orbit of the branch within this relative distance in speed of a neighbouring
/// special point counts as that point (see `lowest_stable_speed`).
pub const AT_SPECIAL_POINT: f64 = 1e-8;

/// Which case of the definition gave v_NL.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NonlinearCase {
    /// A fold of cycles where the branch's orbits become stable.
    Fold,
    /// The Hopf point: supercritical, with no stable orbit of the branch below v_L.
    HopfPoint,
    /// A period-doubling point where the branch's orbits lose stability.
    PeriodDoubling,
    /// A Neimark-Sacker point where the branch's orbits lose stability.
    NeimarkSacker,
    /// A symmetry-breaking point where the branch's (symmetric) orbits lose stability to
    /// asymmetric ones.
    SymmetryBreaking,
}

impl NonlinearCase {
    /// The case in words, for the human output.
    pub fn describe(self, kind: HopfKind) -> &'static str {
        match (self, kind) {
            (NonlinearCase::Fold, HopfKind::Subcritical) => {
                "subcritical Hopf point; v_NL is the lowest fold of the branch, where its stable hunting orbits begin"
            }
            (NonlinearCase::Fold, HopfKind::Supercritical) => {
                "supercritical Hopf point whose branch folds back below v_L; v_NL is the fold where the lowest stable hunting orbits begin"
            }
            (NonlinearCase::HopfPoint, _) => {
                "supercritical Hopf point; no stable orbit of the branch exists below v_L, so v_NL = v_L"
            }
            (NonlinearCase::PeriodDoubling, _) => {
                "the lowest stable orbits of the branch end at a period-doubling point"
            }
            (NonlinearCase::NeimarkSacker, _) => {
                "the lowest stable orbits of the branch end at a Neimark-Sacker point"
            }
            (NonlinearCase::SymmetryBreaking, _) => {
                "the lowest stable orbits of the branch end at a symmetry-breaking point (asymmetric orbits branch off there)"
            }
        }
    }
}

/// A fold met on the branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldReport {
    /// Speed [m/s].
    pub v: f64,
    /// Period of the orbit at the fold [s].
    pub period: f64,
    /// max |q1| at the fold [m].
    pub amplitude_q1: f64,
    /// Stability of the orbits just before and just after it along the branch.
    pub stable_before: bool,
    /// See `stable_before`.
    pub stable_after: bool,
    /// |mu - 1| of the multiplier second closest to +1 (the trivial one is the first).
    pub second_unit_multiplier_distance: f64,
    /// |mean - 1| of the two multipliers closest to +1 (see [`FOLD_PAIR_MEAN_TOL`]).
    #[serde(default)]
    pub unit_pair_mean_distance: f64,
}

/// The nonlinear critical speed and the orbit that defines it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NonlinearCritical {
    /// Nonlinear critical speed v_NL [m/s].
    pub v_nonlinear: f64,
    /// Which case of the definition applies.
    pub case: NonlinearCase,
    /// Period of the orbit at v_NL [s] (the Hopf period for [`NonlinearCase::HopfPoint`]).
    pub fold_period: f64,
    /// max |q1| of that orbit [m] (0 for [`NonlinearCase::HopfPoint`]).
    pub fold_amplitude_q1: f64,
    /// Its multipliers (re, im) (empty for [`NonlinearCase::HopfPoint`]).
    pub fold_multipliers: Vec<[f64; 2]>,
    /// A point of that orbit (empty for [`NonlinearCase::HopfPoint`]).
    pub fold_x0: Vec<f64>,
    /// Every fold met on the branch, in order along it.
    pub folds: Vec<FoldReport>,
    /// Sub- or supercritical Hopf point.
    pub hopf_kind: HopfKind,
    /// Leading amplitude-equation coefficient / omega.
    pub lyapunov_coefficient: f64,
    /// Its measured order.
    pub amplitude_order: f64,
    /// The largest |mu_trivial - 1| along the computed branch (the multiplier closest
    /// to 1; ill-conditioned next to the Hopf point and at folds, see `max_trivial_defect`).
    pub max_trivial_multiplier_distance: f64,
    /// The largest |mu_trivial - 1| on the part of the branch from the Hopf point to the
    /// orbit that defines v_NL.
    pub trivial_multiplier_distance_to_v_nl: f64,
    /// The largest backward error of the trivial eigenpair (`HuntingOrbit::trivial_defect`)
    /// along the computed branch: the accuracy diagnostic the gates use.
    #[serde(default)]
    pub max_trivial_defect: f64,
    /// The same from the Hopf point to the orbit that defines v_NL (the accuracy of the
    /// number itself; beyond it, in hard flange contact at high speed, only the stability
    /// verdicts and the turns matter).
    #[serde(default)]
    pub trivial_defect_to_v_nl: f64,
    /// How v_NL was found, in words.
    pub method: String,
    /// Orbits computed on the way.
    pub orbits_computed: usize,
}

/// A candidate for the lowest stable speed.
#[derive(Debug, Clone, Copy)]
enum Candidate {
    Hopf,
    Special(usize),
    Orbit(usize),
}

impl Candidate {
    /// The candidate's speed [m/s].
    fn speed(self, lin: &LinearCritical, branch: &HuntingBranch) -> f64 {
        match self {
            Candidate::Hopf => lin.v_linear,
            Candidate::Special(k) => branch.special_points[k].orbit.v,
            Candidate::Orbit(i) => branch.orbits[i].v,
        }
    }

    /// The index of the last orbit up to the candidate.
    fn last_orbit(self, branch: &HuntingBranch) -> usize {
        match self {
            Candidate::Hopf => 0,
            Candidate::Special(k) => branch.special_points[k].after + 1,
            Candidate::Orbit(i) => i,
        }
    }
}

/// Applies the definition to a branch traced from `lin` (see the module documentation):
/// the branch's start is checked, the lowest end of its stable stretches found, and that
/// end reported if it is a verified special point.
pub fn lowest_stable_speed(
    lin: &LinearCritical,
    branch: &HuntingBranch,
) -> CriticalResult<NonlinearCritical> {
    check_start(lin, branch)?;
    check_resolved_steps(branch)?;
    let folds = fold_reports(branch);
    let Some(best) = lowest_candidate(lin, branch) else {
        let [v_lo, v_hi] = branch.window;
        return Err(CriticalError::Uncertified(format!(
            "no stable periodic orbit on the branch from the Hopf point at {} m/s within [{v_lo}, {v_hi}] m/s ({} orbits, {} folds): the hunting branch never becomes stable in the window",
            lin.v_linear,
            branch.orbits.len(),
            folds.len()
        )));
    };
    check_hidden_stretches(branch, best.speed(lin, branch))?;
    let window = method_of_trace(branch, folds.len());
    let report = Report {
        lin,
        branch,
        folds,
        upto: best.last_orbit(branch),
    };
    match best {
        Candidate::Hopf => {
            let below = branch
                .orbits
                .iter()
                .map(|o| o.v)
                .fold(f64::INFINITY, f64::min);
            Ok(report.result(
                lin.v_linear,
                NonlinearCase::HopfPoint,
                None,
                format!(
                    "supercritical Hopf point, no stable orbit of the branch below v_L (lowest orbit of the branch at {below:.6} m/s); {window}"
                ),
            ))
        }
        Candidate::Special(k) => special_point_result(&report, k, &window),
        Candidate::Orbit(i) => Err(stability_change_without_a_point(branch, i)),
    }
}

/// The verdict at the Hopf point and the first orbit's stability must agree.
fn check_start(lin: &LinearCritical, branch: &HuntingBranch) -> CriticalResult<()> {
    let first = branch
        .orbits
        .first()
        .ok_or_else(|| CriticalError::Uncertified("the periodic branch has no orbit".into()))?;
    let supercritical = branch.hopf_kind == HopfKind::Supercritical;
    if supercritical != first.stable {
        return Err(CriticalError::Uncertified(format!(
            "the Hopf point at v_L = {} m/s is {:?} but the first orbit of its branch (v = {} m/s, max |q1| = {:.3e} m) is {}: the start is not trustworthy",
            lin.v_linear,
            branch.hopf_kind,
            first.v,
            first.amplitude_q1,
            if first.stable { "stable" } else { "unstable" }
        )));
    }
    Ok(())
}

/// Two special points between the same two orbits: the stability of the branch between
/// them is seen by no orbit (`retrace_unresolved_steps` traces such steps again finely;
/// one that still holds two is refused).
fn check_resolved_steps(branch: &HuntingBranch) -> CriticalResult<()> {
    let (sps, orbits) = (&branch.special_points, &branch.orbits);
    if let Some(w) = sps.windows(2).find(|w| w[0].after == w[1].after) {
        let k = w[0].after;
        return Err(CriticalError::Uncertified(format!(
            "a {:?} point at v = {} m/s and a {:?} point at v = {} m/s lie between the same two orbits of the branch (at {} and {} m/s), even after tracing that step again finely: the stability of the branch between them is unknown",
            w[0].kind,
            w[0].orbit.v,
            w[1].kind,
            w[1].orbit.v,
            orbits[k].v,
            orbits.get(k + 1).map_or(f64::NAN, |o| o.v),
        )));
    }
    Ok(())
}

/// The lowest end of the branch's stable stretches: over each maximal run of stable
/// orbits [i, j], its orbits, the Hopf point where the run starts there, and the special
/// points on or inside its boundaries (a special point `after` k lies between orbits k
/// and k + 1).
fn lowest_candidate(lin: &LinearCritical, branch: &HuntingBranch) -> Option<Candidate> {
    let orbits = &branch.orbits;
    let mut best: Option<Candidate> = None;
    let mut consider = |c: Candidate| {
        if best.is_none_or(|b| c.speed(lin, branch) < b.speed(lin, branch)) {
            best = Some(c);
        }
    };
    for run in branch.stable_runs() {
        let (i, j) = (run.start, run.end - 1);
        if i == 0 {
            consider(Candidate::Hopf);
        }
        // An orbit next to a special point and at its speed to within the integration
        // noise is that point (a fine trace puts orbits 3e-9 m/s from a fold, on either
        // side of the fold's located speed): the special point stands for it.
        let at_special = |k: usize| {
            branch.special_points.iter().any(|sp| {
                (sp.after == k || sp.after + 1 == k)
                    && (orbits[k].v - sp.orbit.v).abs() <= AT_SPECIAL_POINT * sp.orbit.v.abs()
            })
        };
        run.filter(|&k| !at_special(k))
            .for_each(|k| consider(Candidate::Orbit(k)));
        for (k, sp) in branch.special_points.iter().enumerate() {
            if sp.after + 1 >= i && sp.after <= j {
                consider(Candidate::Special(k));
            }
        }
    }
    best
}

/// Every fold of the branch, as reported.
fn fold_reports(branch: &HuntingBranch) -> Vec<FoldReport> {
    branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Fold)
        .map(|s| FoldReport {
            v: s.orbit.v,
            period: s.orbit.period,
            amplitude_q1: s.orbit.amplitude_q1,
            stable_before: s.stable_sides.0,
            stable_after: s.stable_sides.1,
            second_unit_multiplier_distance: s.orbit.second_unit_multiplier_distance(),
            unit_pair_mean_distance: s.orbit.unit_pair_distances()[0],
        })
        .collect()
}

/// A step between two unstable orbits that may hide a stable stretch (its unstable
/// multipliers change in a way its special points do not explain), even after it was
/// traced again finely: refused where its speeds reach below the v_NL found, `v_best`.
fn check_hidden_stretches(branch: &HuntingBranch, v_best: f64) -> CriticalResult<()> {
    let orbits = &branch.orbits;
    for &j in &branch.hidden_stretches {
        let lowest = branch
            .special_points
            .iter()
            .filter(|sp| sp.after == j)
            .map(|sp| sp.orbit.v)
            .chain(
                [j, j + 1]
                    .into_iter()
                    .filter_map(|i| orbits.get(i).map(|o| o.v)),
            )
            .fold(f64::INFINITY, f64::min);
        if lowest < v_best {
            return Err(CriticalError::Uncertified(format!(
                "between the unstable orbits at {} and {} m/s the number of unstable multipliers changes in a way the special points there do not account for, even after tracing that step again finely: a stable stretch may lie inside, down to {lowest} m/s, below the {v_best} m/s found",
                orbits[j].v,
                orbits.get(j + 1).map_or(f64::NAN, |o| o.v),
            )));
        }
    }
    Ok(())
}

/// How the branch was traced, in words.
fn method_of_trace(branch: &HuntingBranch, folds: usize) -> String {
    let [v_lo, v_hi] = branch.window;
    let joined = branch.joined_at.map_or_else(String::new, |v| {
        format!(
            "; above {v:.4} m/s traced down from a stable orbit at {v_hi:.4} m/s (found by simulation) on a second thread and joined to the trace there"
        )
    });
    format!(
        "continuation of the periodic orbits from the Hopf point over [{v_lo}, {v_hi:.4}] m/s ({} orbits, {folds} folds; half-period shooting with the variational equations, rtol {:e}{joined})",
        branch.orbits.len(),
        branch.trace_rtol
    )
}

/// What every result of the definition shares: the branch, its folds and the orbits up
/// to v_NL (`upto`), whose accuracy is that of the number.
struct Report<'a> {
    lin: &'a LinearCritical,
    branch: &'a HuntingBranch,
    folds: Vec<FoldReport>,
    upto: usize,
}

impl Report<'_> {
    /// The result v_NL = `v` of `case`, at `orbit` (None at the Hopf point).
    fn result(
        &self,
        v: f64,
        case: NonlinearCase,
        orbit: Option<&HuntingOrbit>,
        method: String,
    ) -> NonlinearCritical {
        let (lin, branch) = (self.lin, self.branch);
        let upto_v_nl = |d: fn(&HuntingOrbit) -> f64| {
            branch
                .orbits
                .iter()
                .take(self.upto + 1)
                .map(d)
                .fold(0.0, f64::max)
        };
        NonlinearCritical {
            trivial_multiplier_distance_to_v_nl: upto_v_nl(|o| o.trivial_multiplier_distance),
            trivial_defect_to_v_nl: upto_v_nl(|o| o.trivial_defect),
            max_trivial_defect: branch.max_trivial_defect(),
            v_nonlinear: v,
            case,
            fold_period: orbit.map_or(lin.hopf_period, |o| o.period),
            fold_amplitude_q1: orbit.map_or(0.0, |o| o.amplitude_q1),
            fold_multipliers: orbit.map_or_else(Vec::new, |o| o.multipliers.clone()),
            fold_x0: orbit.map_or_else(Vec::new, |o| o.x0.clone()),
            folds: self.folds.clone(),
            hopf_kind: branch.hopf_kind,
            lyapunov_coefficient: branch.lyapunov_coefficient,
            amplitude_order: branch.amplitude_order,
            max_trivial_multiplier_distance: branch.max_trivial_multiplier_distance(),
            method,
            orbits_computed: branch.orbits.len(),
        }
    }
}

/// v_NL at the branch's special point `k`, if it is a verified fold of cycles (its two
/// multipliers at +1, solved for) or another bifurcation of periodic orbits.
fn special_point_result(
    report: &Report<'_>,
    k: usize,
    window: &str,
) -> CriticalResult<NonlinearCritical> {
    let branch = report.branch;
    let sp = &branch.special_points[k];
    let case = match sp.kind {
        SpecialKind::Fold => NonlinearCase::Fold,
        SpecialKind::PeriodDoubling => NonlinearCase::PeriodDoubling,
        SpecialKind::NeimarkSacker => NonlinearCase::NeimarkSacker,
        SpecialKind::SymmetryBreaking => NonlinearCase::SymmetryBreaking,
        SpecialKind::Hopf | SpecialKind::User(_) => {
            return Err(CriticalError::Uncertified(format!(
                "a {:?} point on a branch of periodic orbits",
                sp.kind
            )));
        }
    };
    if case == NonlinearCase::Fold {
        let pair = sp.orbit.unit_pair_distances();
        if !is_fold_pair(pair) {
            return Err(CriticalError::Uncertified(format!(
                "the lowest turn of the branch, at v = {} m/s, is not a verified fold of cycles: its two multipliers closest to +1 have their mean {:.2e} from +1 and the second {:.2e} (tolerances {FOLD_PAIR_MEAN_TOL:e}, {FOLD_PAIR_SPLIT_TOL:e})",
                sp.orbit.v, pair[0], pair[1]
            )));
        }
    }
    let located = match sp.located_by {
        LocateMethod::FoldSolver => match branch.refinement_rtol {
            Some(r) => {
                format!("solved for by Newton on the minimally augmented fold system at rtol {r:e}")
            }
            None => "solved for by Newton on the minimally augmented fold system".into(),
        },
        LocateMethod::Brent => "located by Brent's method on the branch".into(),
        LocateMethod::Bracket => {
            return Err(CriticalError::Uncertified(format!(
                "the lowest turn of the branch, near v = {} m/s, was bracketed by its steps and never solved for",
                sp.orbit.v
            )));
        }
    };
    Ok(report.result(
        sp.orbit.v,
        case,
        Some(&sp.orbit),
        format!("{window}; {located}"),
    ))
}

/// The failure where the lowest stable speed is an orbit `i` of the branch, not a
/// special point: stable orbits down to the window's end, or a stability change that no
/// located bifurcation explains.
fn stability_change_without_a_point(branch: &HuntingBranch, i: usize) -> CriticalError {
    let o = &branch.orbits[i];
    let v_lo = branch.window[0];
    if i + 1 == branch.orbits.len() && o.v <= v_lo {
        return CriticalError::Uncertified(format!(
            "stable hunting orbits of the branch continue down to the lower end of the window, v = {} m/s (max |q1| = {:.3e} m): v_NL lies below {v_lo} m/s; lower --v-range",
            o.v, o.amplitude_q1
        ));
    }
    CriticalError::Uncertified(format!(
        "the branch's orbits change stability near v = {} m/s without a located bifurcation (fold, period doubling, Neimark-Sacker or symmetry breaking): the lowest stable speed cannot be certified",
        o.v
    ))
}
