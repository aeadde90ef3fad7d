//! The critical-speed quantity of the studies: v_L and v_NL at one input point, with the
//! accuracy checks and the retry policy, as the `uq` engine evaluates it: cold (the whole
//! branch traced from the Hopf point) or warm (the neighbour's folds solved for at the new
//! point, see `crate::critical::warm`), falling back to cold when a warm result cannot be
//! certified.

pub use crate::critical::warm::SpeedPath;
use crate::critical::warm::{FoldSeed, WarmOptions, seed_from_branch, warm_nonlinear};
use crate::critical::{
    BranchOptions, CriticalAnalysis, CriticalError, CriticalOptions, CriticalResult, LinearOutcome,
    NonlinearCase, analyze, linear_outcome,
};
use crate::model::BogieParams;
use crate::studies::inputs::InputsError;
use continuation::periodic::HopfKind;
use serde::{Deserialize, Serialize};

/// The critical speeds at one input point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CriticalSpeeds {
    /// Linear critical speed [m/s].
    pub v_linear: f64,
    /// Nonlinear critical speed [m/s].
    pub v_nonlinear: f64,
    /// How v_NL was computed.
    #[serde(default)]
    pub path: SpeedPath,
}

/// What one point of a chain hands to the next: its coordinates and its folds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeState {
    /// The point's standard normal coordinates.
    pub z: Vec<f64>,
    /// How it was computed.
    pub path: SpeedPath,
    /// Why a warm start was refused there (with [`SpeedPath::Fallback`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refusal: Option<String>,
    /// Its folds (None when v_NL is not a fold a warm start can follow).
    pub seed: Option<FoldSeed>,
    /// v_NL = v_L there (a supercritical Hopf point without a stable orbit below it).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub supercritical: bool,
}

/// The largest backward error of the trivial eigenpair (`HuntingOrbit::trivial_defect`,
/// the trivial multiplier's accuracy where it is well conditioned) accepted from the Hopf
/// point to the orbit that defines v_NL before a point counts as inaccurate.
pub const TRIVIAL_DEFECT_TOL: f64 = 1e-6;

/// The largest such defect accepted on the rest of the branch (up to 1.5 v_L), where
/// the number does not come from and only stability verdicts matter: a verdict could
/// only flip for a multiplier within this distance of the unit circle, where the branch
/// is at a bifurcation anyway. Measured: up to 3e-6 in hard flange contact at 4 sigma.
pub const BRANCH_TRIVIAL_DEFECT_TOL: f64 = 1e-4;

/// How a point whose critical speeds failed is retried: once, with the continuation's
/// steps divided by `step_divisor` (`ds_min` by `ds_min_divisor`), the orbit budget
/// multiplied by `budget_factor`, and full error control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RetryPolicy {
    /// Retry at all.
    pub enabled: bool,
    /// ds and ds_max are divided by this.
    pub step_divisor: f64,
    /// ds_min is divided by this.
    pub ds_min_divisor: f64,
    /// The orbit budget is multiplied by this.
    pub budget_factor: usize,
}

impl Default for RetryPolicy {
    fn default() -> Self {
        Self {
            enabled: true,
            step_divisor: 4.0,
            ds_min_divisor: 100.0,
            budget_factor: 4,
        }
    }
}

/// v_L and v_NL for one parameter set, by the one definition of `crate::critical`
/// (the whole branch, the lowest stable orbit), in the window `copts`. A failure that
/// finer steps can cure ([`CriticalError::retryable`]: a failed, inaccurate or
/// over-budget branch, an uncertified stability change) is retried once as `retry`
/// says; a missing Hopf point or a failed start is reported at once.
pub fn critical_speeds(
    params: &BogieParams,
    copts: &CriticalOptions,
    opts: &BranchOptions,
    retry: &RetryPolicy,
) -> CriticalResult<CriticalSpeeds> {
    cold_speeds(params, copts, opts, retry).map(|(v, _)| v)
}

/// [`critical_speeds`] with the seed of the folds for a warm start of a neighbour.
pub fn cold_speeds(
    params: &BogieParams,
    copts: &CriticalOptions,
    opts: &BranchOptions,
    retry: &RetryPolicy,
) -> CriticalResult<(CriticalSpeeds, Option<FoldSeed>)> {
    cold_analysis(params, copts, opts, retry).map(|(v, seed, _)| (v, seed))
}

/// What kind of v_NL a point has: its case, the Hopf point's kind and which fold of the
/// branch (by position along it) v_NL is. Where it changes between two points, v_NL may
/// have a kink (a fold handing over to the Hopf point) or a jump (another fold becoming
/// the lowest) between them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Character {
    /// The case of v_NL.
    pub case: NonlinearCase,
    /// The Hopf point's kind.
    pub hopf_kind: HopfKind,
    /// The position of v_NL's fold among the branch's folds below v_L, in the order along
    /// the branch (case fold): where it changes, another fold has become the lowest.
    pub fold_index: Option<usize>,
}

impl Character {
    /// A short label: "fold/subcritical/0", "hopf_point/supercritical".
    pub fn label(&self) -> String {
        let case = serde_json::to_value(self.case)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let kind = serde_json::to_value(self.hopf_kind)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        match self.fold_index {
            Some(i) => format!("{case}/{kind}/{i}"),
            None => format!("{case}/{kind}"),
        }
    }
}

/// [`cold_speeds`] with the point's [`Character`].
pub fn cold_analysis(
    params: &BogieParams,
    copts: &CriticalOptions,
    opts: &BranchOptions,
    retry: &RetryPolicy,
) -> CriticalResult<(CriticalSpeeds, Option<FoldSeed>, Character)> {
    let checked = |o: &BranchOptions| {
        let (lin, nl, branch) = match analyze(params, copts, o, None, &mut |_, _| {})? {
            CriticalAnalysis::NoHopf(n) => return Err(CriticalError::NoHopf { reason: n.reason }),
            CriticalAnalysis::Found {
                linear,
                nonlinear,
                branch,
            } => (linear, nonlinear, branch),
        };
        if nl.trivial_defect_to_v_nl > TRIVIAL_DEFECT_TOL {
            return Err(CriticalError::Inaccurate {
                where_: "between the Hopf point and v_NL",
                distance: nl.trivial_defect_to_v_nl,
                tolerance: TRIVIAL_DEFECT_TOL,
            });
        }
        if nl.max_trivial_defect > BRANCH_TRIVIAL_DEFECT_TOL {
            return Err(CriticalError::Inaccurate {
                where_: "on the branch",
                distance: nl.max_trivial_defect,
                tolerance: BRANCH_TRIVIAL_DEFECT_TOL,
            });
        }
        let seed = seed_from_branch(params, o, &branch, &nl);
        Ok((lin, nl, seed))
    };
    // The folds above v_L do not count: next to a generalized Hopf point a tiny fold
    // pair sits just above v_L, which the continuation resolves at some points and
    // steps over at others; v_NL's fold is below v_L.
    let character = |nl: &crate::critical::NonlinearCritical, v_l: f64| Character {
        case: nl.case,
        hopf_kind: nl.hopf_kind,
        fold_index: (nl.case == NonlinearCase::Fold)
            .then(|| {
                nl.folds
                    .iter()
                    .filter(|f| f.v < v_l)
                    .position(|f| f.v == nl.v_nonlinear)
            })
            .flatten(),
    };
    let (lin, nl, seed) = match checked(opts) {
        Ok(r) => r,
        Err(first) if first.retryable() && retry.enabled => {
            let mut fine = opts.clone();
            fine.continuation.ds /= retry.step_divisor;
            fine.continuation.ds_max /= retry.step_divisor;
            fine.continuation.ds_min /= retry.ds_min_divisor;
            fine.continuation.max_steps *= retry.budget_factor;
            fine.shooting.integrator.error_components = 0;
            // Last, `bifur critical`'s own (two-tier, accurate) options: next to a
            // generalized Hopf point the branch leaves the Hopf point almost along it,
            // which the one-tier options of the studies cannot follow at any step (21 of
            // 20,000 samples of lambda ~ U(0.03, 0.40) within 1e-3 of it). Only points
            // that failed both ways get here, so no other number changes.
            let accurate = BranchOptions::default();
            checked(&fine)
                .or_else(|e| {
                    if *opts != accurate {
                        checked(&accurate).map_err(|_| e)
                    } else {
                        Err(e)
                    }
                })
                .map_err(|e| CriticalError::Retried {
                    first: Box::new(first),
                    retry: Box::new(e),
                    step_divisor: retry.step_divisor,
                })?
        }
        Err(first) => return Err(first),
    };
    Ok((
        CriticalSpeeds {
            v_linear: lin.v_linear,
            v_nonlinear: nl.v_nonlinear,
            path: SpeedPath::Cold,
        },
        seed,
        character(&nl, lin.v_linear),
    ))
}

/// The critical speeds at the point `z` of a chain whose previous point left `prev`:
/// warm from its folds when it has them, cold otherwise or when the warm result is
/// refused. `params_at` maps coordinates to parameters (the straight line between two
/// points in z is the line between their parameters for the affine inputs of the
/// studies). Returns the speeds and the state for the next point.
pub fn chained_speeds(
    z: &[f64],
    prev: Option<&NodeState>,
    params_at: &dyn Fn(&[f64]) -> Result<BogieParams, InputsError>,
    copts: &CriticalOptions,
    opts: &BranchOptions,
    retry: &RetryPolicy,
) -> (Result<CriticalSpeeds, ChainError>, Option<NodeState>) {
    let params = match params_at(z) {
        Ok(p) => p,
        Err(e) => return (Err(ChainError::Input(e)), None),
    };
    let mut refusal = None;
    if let Some((seed, z0)) = prev.and_then(|s| s.seed.as_ref().map(|seed| (seed, &s.z))) {
        match warm(&params, z, z0, seed, params_at, copts, opts) {
            Ok((speeds, next)) => {
                let state = NodeState {
                    z: z.to_vec(),
                    path: SpeedPath::Warm,
                    refusal: None,
                    seed: Some(next),
                    supercritical: false,
                };
                return (Ok(speeds), Some(state));
            }
            Err(e) => refusal = Some(e.to_string()),
        }
    }
    let path = if refusal.is_some() {
        SpeedPath::Fallback
    } else {
        SpeedPath::Cold
    };
    if prev.is_some_and(|s| s.supercritical) {
        if let Some(done) = supercritical_again(&params, z, copts) {
            return done;
        }
    }
    match cold_analysis(&params, copts, opts, retry) {
        Ok((speeds, seed, character)) => (
            Ok(CriticalSpeeds { path, ..speeds }),
            Some(NodeState {
                z: z.to_vec(),
                path,
                refusal,
                seed,
                supercritical: character.case == NonlinearCase::HopfPoint,
            }),
        ),
        Err(e) => (Err(ChainError::Critical(e)), None),
    }
}

/// After a supercritical neighbour (v_NL = v_L, no fold to follow), the branch traced
/// first with `bifur critical`'s two-tier options, half the work of the studies'
/// one-tier trace for such a branch (7.9 against 16 ms of CPU on lambda ~ U(0.25, 0.40)):
/// where the point is still supercritical, v_NL = v_L, which no branch option changes
/// (the same number, bit for bit). Anything else (a fold, a failure) returns None, and
/// the point is traced at the study's own options, so every fold is the study's.
fn supercritical_again(
    params: &BogieParams,
    z: &[f64],
    copts: &CriticalOptions,
) -> Option<(Result<CriticalSpeeds, ChainError>, Option<NodeState>)> {
    let once = RetryPolicy {
        enabled: false,
        ..RetryPolicy::default()
    };
    let (speeds, seed, character) =
        cold_analysis(params, copts, &supercritical_options(), &once).ok()?;
    (character.case == NonlinearCase::HopfPoint).then(|| {
        (
            Ok(CriticalSpeeds {
                path: SpeedPath::Cold,
                ..speeds
            }),
            Some(NodeState {
                z: z.to_vec(),
                path: SpeedPath::Cold,
                refusal: None,
                seed,
                supercritical: true,
            }),
        )
    })
}

/// The warm path of [`chained_speeds`].
fn warm(
    params: &BogieParams,
    z: &[f64],
    z0: &[f64],
    seed: &FoldSeed,
    params_at: &dyn Fn(&[f64]) -> Result<BogieParams, InputsError>,
    copts: &CriticalOptions,
    opts: &BranchOptions,
) -> CriticalResult<(CriticalSpeeds, FoldSeed)> {
    let lin = match linear_outcome(params, copts)? {
        LinearOutcome::Hopf(l) => l,
        LinearOutcome::None(n) => return Err(CriticalError::NoHopf { reason: n.reason }),
    };
    let path = |s: f64| {
        let zs: Vec<f64> = z0.iter().zip(z).map(|(a, b)| a + s * (b - a)).collect();
        params_at(&zs)
    };
    let (v_nl, next, _) = warm_nonlinear(seed, &path, &lin, opts, &WarmOptions::default())?;
    if v_nl < copts.v_min {
        return Err(CriticalError::Uncertified(format!(
            "warm start refused: the fold at {v_nl} m/s lies below the window's {} m/s",
            copts.v_min
        )));
    }
    Ok((
        CriticalSpeeds {
            v_linear: lin.v_linear,
            v_nonlinear: v_nl,
            path: SpeedPath::Warm,
        },
        next,
    ))
}

/// Why a point of a chain has no critical speeds.
#[derive(Debug)]
pub enum ChainError {
    /// The coordinates give no valid parameter set.
    Input(InputsError),
    /// The (cold) analysis failed.
    Critical(CriticalError),
}

impl std::fmt::Display for ChainError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ChainError::Input(e) => e.fmt(f),
            ChainError::Critical(e) => e.fmt(f),
        }
    }
}

impl uq::engine::NodeError for ChainError {
    fn kind(&self) -> String {
        match self {
            ChainError::Input(_) => "input".into(),
            ChainError::Critical(e) => e.kind().into(),
        }
    }
}

impl uq::engine::NodeError for CriticalError {
    fn kind(&self) -> String {
        CriticalError::kind(self).into()
    }
}

/// `bifur critical`'s two-tier options without the stretch traced down from the top on a
/// second thread (in a study every core already has its points).
fn supercritical_options() -> BranchOptions {
    BranchOptions {
        upper_split: None,
        ..BranchOptions::default()
    }
}
