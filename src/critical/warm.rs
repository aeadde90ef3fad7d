//! v_NL at a new parameter point from a neighbour's folds, without tracing the branch
//! again: each fold of the neighbour's branch is solved for directly at the new
//! parameters (`continuation::branch::solve_fold`, the minimally augmented system),
//! along the straight line between the two parameter vectors in as many steps as it
//! takes, and v_NL is the lowest of them that begins a stable stretch, by the same
//! definition as the cold trace ([`super::nonlinear`]).
//!
//! A warm result is only returned when it is verified, otherwise the caller traces the
//! branch from the Hopf point ([`super::analyze`]):
//! - every fold of the neighbour converged, with max |R| and the fold function small;
//! - at each, the two multipliers closest to +1 are a fold's pair at +1 (`is_fold_pair`)
//!   (a fold of cycles: the trivial multiplier and the fold's form a Jordan block at +1,
//!   which rounding splits into 1 +- delta, delta ~ sqrt(error)) and the trivial
//!   eigenpair's defect |M f - f| / |f| is within `trivial_tol` (the accuracy of the
//!   monodromy matrix, which the split pair cannot show);
//! - each fold still turns the same way (the curvature p'' of the branch keeps its sign
//!   and does not collapse: the branch turns there) and keeps its number of multipliers
//!   outside the unit circle, so the stable stretches the folds bound are the same;
//! - the fold that gives v_NL is the same one as at the neighbour: when another fold
//!   crosses below it along the path, the warm result is refused (the cold trace then
//!   decides which fold is lowest, with the whole branch in view);
//! - v_NL lies below v_L, as for the neighbour (a subcritical Hopf point).
//!
//! What the check cannot see is a pair of folds born between the two points (a cusp of
//! the branch away from every known fold). Neighbours are close (the study chains nodes
//! by nearest neighbours), every chain descends from a branch traced whole (the centre's),
//! and the study records which path each node took. A generalized Hopf point crossed on
//! the way is harmless: the stable stretch it creates starts at v_L, and v_NL < v_L is
//! required.

use super::error::{CriticalError, CriticalResult, numerical};
use super::hunting::{HuntingBranch, bogie_orbit_problem};
use super::linear::LinearCritical;
use super::nonlinear::{
    FOLD_PAIR_MEAN_TOL, FOLD_PAIR_SPLIT_TOL, NonlinearCase, NonlinearCritical, is_fold_pair,
    unit_pair_distances,
};
use super::options::{BranchOptions, amplitude_scale};
use crate::model::BogieParams;
use continuation::Error as LibError;
use continuation::branch::{FoldBorders, FoldOptions, SpecialKind, singular_borders, solve_fold};
use continuation::periodic::{HopfKind, PeriodicOrbitProblem};
use nalgebra::{Complex, DVector};
use serde::{Deserialize, Serialize};

/// How a point's v_NL was computed (in a study's node JSON and `bifur curve`'s).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedPath {
    /// The branch traced from the Hopf point (a chain's first point, or no usable seed).
    #[default]
    Cold,
    /// The neighbour's folds solved for here, and certified.
    Warm,
    /// A warm start was refused (its reason is in the checkpoint's node state) and the
    /// branch was traced.
    Fallback,
}

impl std::fmt::Display for SpeedPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SpeedPath::Cold => "cold",
            SpeedPath::Warm => "warm",
            SpeedPath::Fallback => "fallback",
        })
    }
}

/// One fold of a solved branch, as a warm start needs it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedFold {
    /// Speed [m/s].
    pub v: f64,
    /// Period [s].
    pub period: f64,
    /// A point of the orbit (the shooting start).
    pub x0: Vec<f64>,
    /// Borders of the fold system (close to the null vectors there).
    pub borders: FoldBorders,
    /// Curvature v'' of the branch there (sign: + at a local minimum of v).
    pub curvature: f64,
    /// Non-trivial multipliers outside the unit circle, the two at +1 not counted.
    pub unstable: usize,
    /// For the two multipliers closest to +1 (the trivial one and the fold's): |their
    /// mean - 1| and the larger of their distances from +1.
    pub unit_distances: [f64; 2],
    /// The backward error of the trivial eigenpair there
    /// (`PeriodicOrbitProblem::trivial_defect`).
    #[serde(default)]
    pub trivial_defect: f64,
}

/// What a solved point hands to its neighbour: every fold of its branch, in order along
/// it, and which one gave v_NL.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldSeed {
    /// The folds.
    pub folds: Vec<SeedFold>,
    /// Index in `folds` of the fold that gave v_NL.
    pub v_nl_fold: usize,
}

/// How a warm solve went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WarmReport {
    /// Steps along the straight line between the parameter vectors (1: a direct solve).
    pub path_steps: usize,
    /// Fold-solver iterations over all folds and steps.
    pub iterations: usize,
}

/// Options of the warm solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct WarmOptions {
    /// The fold solver's tolerances.
    pub fold: FoldOptions,
    /// Largest number of halvings of the path step before giving up.
    pub max_halvings: usize,
    /// Largest backward error of the trivial eigenpair accepted at a fold.
    pub trivial_tol: f64,
}

impl Default for WarmOptions {
    fn default() -> Self {
        Self {
            fold: FoldOptions {
                residual_tol: 1e-11,
                p_tol: 1e-10,
                u_tol: 1e-7,
                max_iter: 8,
                ..FoldOptions::default()
            },
            max_halvings: 3,
            trivial_tol: 1e-6,
        }
    }
}

/// The multipliers at a fold of cycles: ([|mean of the two closest to +1, minus 1|,
/// the larger distance of those two from +1], the number of the others outside the unit
/// circle). At a fold the trivial multiplier and the fold's form a Jordan block at +1,
/// which rounding splits into 1 +- delta with delta ~ sqrt(error): neither is "the
/// trivial one", but their mean is +1 to the accuracy of the monodromy matrix.
fn fold_spectrum(multipliers: &[Complex<f64>]) -> ([f64; 2], usize) {
    let mut m: Vec<Complex<f64>> = multipliers.to_vec();
    m.sort_by(|a, b| (a - 1.0).norm().total_cmp(&(b - 1.0).norm()));
    if m.len() < 2 {
        return ([f64::NAN; 2], 0);
    }
    let outside = m.iter().skip(2).filter(|x| x.norm() > 1.0).count();
    (unit_pair_distances(&m), outside)
}

/// The solved fold of one seed fold at given parameters.
struct Solved {
    fold: SeedFold,
    iterations: usize,
}

/// Solves the fold `seed` of `problem` (already at the target parameters) from the seed's
/// orbit, speed and borders.
fn solve_one(
    problem: &mut PeriodicOrbitProblem<crate::model::Bogie>,
    seed: &SeedFold,
    opts: &FoldOptions,
) -> Result<Solved, LibError> {
    let u = problem.initial_unknowns(&seed.x0, seed.period, seed.v)?;
    let s = solve_fold(problem, &u, seed.v, &seed.borders, opts)?;
    let solved_u = DVector::from_column_slice(&s.u);
    let spectrum = problem.multiplier_spectrum(&solved_u, s.p)?;
    let (unit_distances, unstable) = fold_spectrum(&spectrum.values);
    Ok(Solved {
        iterations: s.iterations(),
        fold: SeedFold {
            v: s.p,
            period: problem.period(&solved_u),
            x0: problem.segment_start(&solved_u, 0).to_vec(),
            borders: s.borders,
            curvature: s.curvature,
            unstable,
            unit_distances,
            trivial_defect: spectrum.trivial_defect.unwrap_or(f64::NAN),
        },
    })
}

/// The seed of a cold result: every fold of `branch` with borders from the singular
/// vectors of the shooting Jacobian there, and the fold of `nl`. None when v_NL is not
/// a fold of a subcritical branch without other special points (the cases a warm start
/// does not handle; the neighbours then trace their branches too).
pub fn seed_from_branch(
    params: &BogieParams,
    opts: &BranchOptions,
    branch: &HuntingBranch,
    nl: &NonlinearCritical,
) -> Option<FoldSeed> {
    if nl.case != NonlinearCase::Fold
        || branch.hopf_kind != HopfKind::Subcritical
        || branch
            .special_points
            .iter()
            .any(|s| s.kind != SpecialKind::Fold)
    {
        return None;
    }
    let opts = opts.for_bogie(params);
    let mut problem = bogie_orbit_problem(params, &opts).ok()?;
    let mut folds = Vec::new();
    let mut v_nl_fold = None;
    for sp in &branch.special_points {
        let o = &sp.orbit;
        let u = problem.initial_unknowns(&o.x0, o.period, o.v).ok()?;
        let borders = singular_borders(&mut problem, &u, o.v).ok()?;
        // One solve at the fold itself gives the curvature and the spectrum.
        let solved = solve_one(
            &mut problem,
            &SeedFold {
                v: o.v,
                period: o.period,
                x0: o.x0.clone(),
                borders,
                curvature: f64::NAN,
                unstable: 0,
                unit_distances: [f64::NAN; 2],
                trivial_defect: f64::NAN,
            },
            &fold_options(&WarmOptions::default(), params),
        )
        .ok()?;
        if o.v == nl.v_nonlinear {
            v_nl_fold = Some(folds.len());
        }
        folds.push(solved.fold);
    }
    Some(FoldSeed {
        v_nl_fold: v_nl_fold?,
        folds,
    })
}

/// Why a warm solve was refused.
fn refused(what: String) -> CriticalError {
    CriticalError::Uncertified(format!("warm start refused: {what}"))
}

/// The parameters on the straight line between two points of a warm start, at s in
/// [0, 1], or why there are none there (the caller's error).
pub type ParamsPath<'a, E> = dyn Fn(f64) -> Result<BogieParams, E> + 'a;

/// v_NL at `path(1)` from the seed solved at `path(0)`, where `path(s)` gives the
/// parameters on the straight line between the two points, with `lin` the linear
/// critical speed at `path(1)`. Returns the speed and the seed for the next point, or
/// the reason the warm result cannot be certified (see the module documentation).
pub fn warm_nonlinear<E: std::fmt::Display>(
    seed: &FoldSeed,
    path: &ParamsPath<'_, E>,
    lin: &LinearCritical,
    opts: &BranchOptions,
    wopts: &WarmOptions,
) -> CriticalResult<(f64, FoldSeed, WarmReport)> {
    let mut last_err = None;
    for halvings in 0..=wopts.max_halvings {
        let steps = 1usize << halvings;
        match walk(seed, path, steps, opts, wopts) {
            Ok((folds, iterations)) => {
                let report = WarmReport {
                    path_steps: steps,
                    iterations,
                };
                return certify(seed, folds, lin, wopts).map(|(v, s)| (v, s, report));
            }
            Err(e) => last_err = Some(e),
        }
    }
    Err(refused(format!(
        "the fold solver did not follow the folds along the path in {} steps: {}",
        1usize << wopts.max_halvings,
        last_err.map_or_else(|| "no attempt".into(), |e| e.to_string())
    )))
}

/// The fold solver's options for `params`: the residual (in the state's units) scaled
/// like the state, by [`amplitude_scale`], as the branch's own tolerances are.
fn fold_options(wopts: &WarmOptions, params: &BogieParams) -> FoldOptions {
    FoldOptions {
        residual_tol: wopts.fold.residual_tol * amplitude_scale(params),
        ..wopts.fold.clone()
    }
}

/// Solves every seed fold at path(k / steps), k = 1..steps.
fn walk<E: std::fmt::Display>(
    seed: &FoldSeed,
    path: &ParamsPath<'_, E>,
    steps: usize,
    opts: &BranchOptions,
    wopts: &WarmOptions,
) -> CriticalResult<(Vec<SeedFold>, usize)> {
    let mut folds = seed.folds.clone();
    let mut iterations = 0;
    for k in 1..=steps {
        let s = k as f64 / steps as f64;
        let params =
            path(s).map_err(|e| refused(format!("the parameters at {s} of the path: {e}")))?;
        let bopts = opts.for_bogie(&params);
        let mut problem = bogie_orbit_problem(&params, &bopts)?;
        let fold_opts = fold_options(wopts, &params);
        for f in folds.iter_mut() {
            let s = solve_one(&mut problem, f, &fold_opts)
                .map_err(numerical(format!("the fold near v = {:.6} m/s", f.v)))?;
            iterations += s.iterations;
            *f = s.fold;
        }
    }
    Ok((folds, iterations))
}

/// The checks of the module documentation on the folds solved at the target.
fn certify(
    seed: &FoldSeed,
    folds: Vec<SeedFold>,
    lin: &LinearCritical,
    wopts: &WarmOptions,
) -> CriticalResult<(f64, FoldSeed)> {
    for (old, new) in seed.folds.iter().zip(&folds) {
        let [mean, second] = new.unit_distances;
        let defect = new.trivial_defect;
        if !(defect <= wopts.trivial_tol && is_fold_pair(new.unit_distances)) {
            return Err(refused(format!(
                "the fold near v = {:.6} m/s has its two multipliers closest to +1 with their mean {mean:.2e} and the second {second:.2e} from it, and a trivial eigenpair defect of {defect:.2e} (tolerances {FOLD_PAIR_MEAN_TOL:e}, {FOLD_PAIR_SPLIT_TOL:e}, {:e})",
                new.v, wopts.trivial_tol
            )));
        }
        if old.curvature.signum() != new.curvature.signum()
            || new.curvature.abs() < 1e-3 * old.curvature.abs()
        {
            return Err(refused(format!(
                "the fold near v = {:.6} m/s changed its turn (curvature {:.3e} -> {:.3e})",
                new.v, old.curvature, new.curvature
            )));
        }
        if old.unstable != new.unstable {
            return Err(refused(format!(
                "the fold near v = {:.6} m/s has {} multipliers outside the unit circle, the neighbour's {}",
                new.v, new.unstable, old.unstable
            )));
        }
    }
    // The lowest fold that begins a stable stretch (a local minimum of v with no other
    // multiplier outside the unit circle), as in the cold definition.
    let lowest = folds
        .iter()
        .enumerate()
        .filter(|(_, f)| f.unstable == 0 && f.curvature > 0.0)
        .min_by(|a, b| a.1.v.total_cmp(&b.1.v))
        .map(|(i, _)| i);
    if lowest != Some(seed.v_nl_fold) {
        return Err(refused(format!(
            "the lowest stable fold is no longer the neighbour's ({:?} instead of {})",
            lowest, seed.v_nl_fold
        )));
    }
    let v_nl = folds[seed.v_nl_fold].v;
    if v_nl >= lin.v_linear {
        return Err(refused(format!(
            "the fold at {v_nl} m/s is not below v_L = {} m/s",
            lin.v_linear
        )));
    }
    Ok((
        v_nl,
        FoldSeed {
            folds,
            v_nl_fold: seed.v_nl_fold,
        },
    ))
}
