//! The critical speeds as curves in a second parameter q: v_L(q), the Hopf point of the
//! trivial solution, and v_NL(q), the fold of cycles that defines the nonlinear critical
//! speed, over [from, to], with the bistable band between them.
//!
//! How the curves are followed:
//! - v_NL: the fold is continued in (v, q). At the grid value nearest the nominal q the
//!   whole branch is traced from the Hopf point (the cold definition); from there the fold
//!   system is solved at each next value of q from the previous fold (the predictor is the
//!   previous fold, the corrector Newton on the minimally augmented system, the q step
//!   halved along the way when Newton needs it), in both directions. Each point is
//!   certified as a warm UQ node is (`crate::critical::warm`); a refused point is traced
//!   cold, and the curve goes on from there.
//! - v_L: the Hopf point is located at every q by the same scan and Brent refinement as
//!   `critical` (a few hundred microseconds): a continuation would save nothing and could
//!   miss a second Hopf point crossing below the first.
//! - `at` values are grid points of their own, so their speeds are computed exactly there
//!   (AUTO's user points).
//! - Codimension-two points: where the Hopf point changes from sub- to supercritical (a
//!   generalized Hopf point, where a fold curve is born from the Hopf curve), located by
//!   bisection in q on the Hopf point's kind (measured at every point from the first
//!   orbits next to it) to 1e-6 of the grid step. The fold that gives v_NL need not end
//!   there: past it the branch may still fold back below v_L (a supercritical Hopf point
//!   whose branch folds back), and v_NL stays that fold while it lies below v_L.

use crate::critical::CriticalError;
use crate::critical::warm::{FoldSeed, SpeedPath, WarmOptions, seed_from_branch, warm_nonlinear};
use crate::critical::{
    BranchOptions, CriticalAnalysis, CriticalOptions, LinearOutcome, NonlinearCase, analyze,
    hopf_kind, linear_outcome,
};
use crate::model::{BogieParams, ParamError};
/// Why a curve could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurveError {
    /// The parameter is none of the model's.
    #[error("unknown parameter '{0}'")]
    UnknownParameter(String),
    /// A value of the parameter gives no valid bogie.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The analysis at a grid point failed.
    #[error(transparent)]
    Critical(#[from] CriticalError),
    /// No Hopf point between two grid points of different Hopf kinds.
    #[error("no Hopf point at {param} = {value}: {reason}")]
    NoHopfAt {
        param: String,
        value: f64,
        reason: String,
    },
    /// The Hopf kind could not be measured next to a generalized Hopf point (the
    /// amplitude equation degenerates there and the start may be refused).
    #[error("locating the generalized Hopf point near {param} = {value}: {source}")]
    Codim2 {
        param: String,
        value: f64,
        source: Box<CriticalError>,
    },
}

type Result<T> = std::result::Result<T, CurveError>;
use continuation::periodic::HopfKind;
use serde::{Deserialize, Serialize};

/// One point of the Hopf curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HopfCurvePoint {
    /// The parameter's value.
    pub value: f64,
    /// v_L [m/s].
    pub v_linear: f64,
    /// Angular frequency there [rad/s].
    pub omega: f64,
}

/// One point of the fold curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldCurvePoint {
    /// The parameter's value.
    pub value: f64,
    /// v_NL [m/s].
    pub v_nonlinear: f64,
    /// Period of the orbit at the fold [s].
    pub period: f64,
    /// "warm" (the fold continued from the previous point), "cold" (the branch traced
    /// from the Hopf point) or "fallback" (a warm step refused, then traced).
    pub path: SpeedPath,
}

/// Both speeds at a value named with `--at`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AtPoint {
    /// The parameter's value.
    pub value: f64,
    /// v_L [m/s] (None without a Hopf point).
    pub v_linear: Option<f64>,
    /// v_NL [m/s] (None where no fold gives it).
    pub v_nonlinear: Option<f64>,
}

/// A codimension-two point met on the way.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Codim2Point {
    /// "generalized_hopf": the Hopf point changes between sub- and supercritical, where
    /// the fold curve meets the Hopf curve.
    pub kind: String,
    /// The parameter's value (midpoint of the final bracket).
    pub value: f64,
    /// Half the width of the final bracket.
    pub uncertainty: f64,
}

/// A point of the grid where no speed could be given, with the reason.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveGap {
    /// The parameter's value.
    pub value: f64,
    /// Why.
    pub reason: String,
}

/// The critical-speed curves in one parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticalCurve {
    /// The parameter's name.
    pub param: String,
    /// Its unit.
    pub unit: String,
    /// Its nominal value (the base parameters').
    pub nominal: f64,
    /// The Hopf curve, in increasing q.
    pub hopf: Vec<HopfCurvePoint>,
    /// The fold curve, in increasing q.
    pub fold: Vec<FoldCurvePoint>,
    /// The speeds at the `at` values.
    pub at: Vec<AtPoint>,
    /// Codimension-two points.
    pub codim2: Vec<Codim2Point>,
    /// Grid points without a fold (supercritical Hopf point, failures), with reasons.
    pub gaps: Vec<CurveGap>,
    /// The other parameters.
    pub params: BogieParams,
}

/// Options of the curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveOptions {
    /// Grid points over [from, to] (besides the `at` values).
    pub points: usize,
    /// Where the critical speeds are looked for.
    pub critical: CriticalOptions,
    /// How the branch and the folds are computed.
    pub branch: BranchOptions,
}

impl Default for CurveOptions {
    fn default() -> Self {
        Self {
            points: 41,
            critical: CriticalOptions::default(),
            branch: BranchOptions::fold_search(),
        }
    }
}

/// What one grid point gave.
enum PointResult {
    Fold {
        v: f64,
        period: f64,
        path: SpeedPath,
        seed: Option<FoldSeed>,
    },
    NoFold(String),
}

/// The curves of `param` over [from, to] around `base`, with the speeds at `at`.
/// `progress` sees (points done, points). The grid is traced from the point nearest the
/// nominal value up, then from there down, each point warm from its neighbour's fold
/// where that is certified; generalized Hopf points are located between neighbours of
/// different Hopf kinds.
pub fn critical_curve(
    base: &BogieParams,
    param: &str,
    from: f64,
    to: f64,
    at: &[f64],
    opts: &CurveOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<CriticalCurve> {
    let Some(nominal) = base.get(param) else {
        return Err(CurveError::UnknownParameter(param.into()));
    };
    let mut grid: Vec<f64> = (0..opts.points.max(2))
        .map(|i| from + (to - from) * i as f64 / (opts.points.max(2) - 1) as f64)
        .chain(at.iter().copied())
        .collect();
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    let curve = Curve { base, param, opts };
    for &q in &grid {
        curve.params_at(q)?;
    }
    let n = grid.len();
    let start = (0..n)
        .min_by(|&a, &b| {
            (grid[a] - nominal)
                .abs()
                .total_cmp(&(grid[b] - nominal).abs())
        })
        .expect("a grid of at least two points");
    let mut points = CurvePoints {
        hopf: vec![None; n],
        kinds: vec![None; n],
        fold: vec![None; n],
        gaps: Vec::new(),
    };
    let mut done = 0;
    // The downward run starts from the start point's fold, found on the upward run.
    let mut start_prev: Option<(f64, FoldSeed)> = None;
    let runs: [Vec<usize>; 2] = [(start..n).collect(), (0..start).rev().collect()];
    for (r, run) in runs.into_iter().enumerate() {
        let mut prev: Option<(f64, FoldSeed)> = if r == 0 { None } else { start_prev.take() };
        for i in run {
            prev = curve.point(&mut points, i, grid[i], prev.as_ref())?;
            if i == start {
                start_prev = prev.clone();
            }
            done += 1;
            progress(done, n);
        }
    }
    let codim2 = curve.kind_changes(&grid, &points.kinds)?;
    points.gaps.sort_by(|a, b| a.value.total_cmp(&b.value));
    let at = at.iter().map(|&q| points.at(&grid, q)).collect();
    Ok(CriticalCurve {
        param: param.into(),
        unit: BogieParams::unit(param).unwrap_or("").into(),
        nominal,
        hopf: points.hopf.into_iter().flatten().collect(),
        fold: points.fold.into_iter().flatten().collect(),
        at,
        codim2,
        gaps: points.gaps,
        params: base.clone(),
    })
}

/// What a curve is computed for: the base bogie, the parameter and the options.
struct Curve<'a> {
    base: &'a BogieParams,
    param: &'a str,
    opts: &'a CurveOptions,
}

/// The results at the grid's points, by index, as they are computed.
struct CurvePoints {
    hopf: Vec<Option<HopfCurvePoint>>,
    kinds: Vec<Option<HopfKind>>,
    fold: Vec<Option<FoldCurvePoint>>,
    gaps: Vec<CurveGap>,
}

impl CurvePoints {
    /// Both speeds at the grid value `q`.
    fn at(&self, grid: &[f64], q: f64) -> AtPoint {
        let i = grid
            .iter()
            .position(|&g| g == q)
            .expect("at values are grid points");
        let v_linear = self.hopf[i].as_ref().map(|h| h.v_linear);
        AtPoint {
            value: q,
            v_linear,
            v_nonlinear: self.fold[i].as_ref().map(|f| f.v_nonlinear).or_else(|| {
                // v_NL = v_L at a supercritical Hopf point with no fold below it
                (self.kinds[i] == Some(HopfKind::Supercritical))
                    .then_some(v_linear)
                    .flatten()
            }),
        }
    }
}

impl Curve<'_> {
    /// The bogie at the parameter value `q`, checked.
    fn params_at(&self, q: f64) -> Result<BogieParams> {
        let mut p = self.base.clone();
        p.set(self.param, q)?;
        p.validate()?;
        Ok(p)
    }

    /// Both speeds at grid point `i` (value `q`) into `points`, warm from `prev` (the
    /// neighbour's value and fold) where that is certified, cold otherwise; returns what
    /// the next point starts from.
    fn point(
        &self,
        points: &mut CurvePoints,
        i: usize,
        q: f64,
        prev: Option<&(f64, FoldSeed)>,
    ) -> Result<Option<(f64, FoldSeed)>> {
        let params = self.params_at(q)?;
        let lin = match linear_outcome(&params, &self.opts.critical)? {
            LinearOutcome::Hopf(l) => l,
            LinearOutcome::None(no) => {
                points.gaps.push(CurveGap {
                    value: q,
                    reason: no.reason,
                });
                return Ok(None);
            }
        };
        points.hopf[i] = Some(HopfCurvePoint {
            value: q,
            v_linear: lin.v_linear,
            omega: lin.hopf_omega,
        });
        let warm = prev.and_then(|(q0, seed)| {
            let path = |s: f64| {
                let mut p = self.base.clone();
                p.set(self.param, q0 + s * (q - q0))?;
                Ok::<_, crate::model::ParamError>(p)
            };
            let (v, next, _) = warm_nonlinear(
                seed,
                &path,
                &lin,
                &self.opts.branch,
                &WarmOptions::default(),
            )
            .ok()?;
            points.kinds[i] = hopf_kind(&params, &lin, &self.opts.branch).ok();
            Some(PointResult::Fold {
                v,
                period: next.folds[next.v_nl_fold].period,
                path: SpeedPath::Warm,
                seed: Some(next),
            })
        });
        let result = warm.unwrap_or_else(|| {
            let path = if prev.is_some() {
                SpeedPath::Fallback
            } else {
                SpeedPath::Cold
            };
            let (r, kind) = cold_point(&params, self.opts, path);
            points.kinds[i] = kind;
            r
        });
        Ok(match result {
            PointResult::Fold {
                v,
                period,
                path,
                seed,
            } => {
                points.fold[i] = Some(FoldCurvePoint {
                    value: q,
                    v_nonlinear: v,
                    period,
                    path,
                });
                seed.map(|s| (q, s))
            }
            PointResult::NoFold(reason) => {
                points.gaps.push(CurveGap { value: q, reason });
                None
            }
        })
    }

    /// The generalized Hopf points between neighbours of different Hopf kinds.
    fn kind_changes(&self, grid: &[f64], kinds: &[Option<HopfKind>]) -> Result<Vec<Codim2Point>> {
        let mut codim2 = Vec::new();
        for i in 1..grid.len() {
            if let (Some(a), Some(b)) = (kinds[i - 1], kinds[i]) {
                if a != b {
                    codim2.push(locate_kind_change(
                        self.base,
                        self.param,
                        grid[i - 1],
                        grid[i],
                        a,
                        self.opts,
                    )?);
                }
            }
        }
        Ok(codim2)
    }
}

/// The cold definition at one point: the fold that gives v_NL, or why there is none.
fn cold_point(
    params: &BogieParams,
    opts: &CurveOptions,
    path: SpeedPath,
) -> (PointResult, Option<HopfKind>) {
    match analyze(params, &opts.critical, &opts.branch, None, &mut |_, _| {}) {
        Ok(CriticalAnalysis::Found {
            nonlinear, branch, ..
        }) => {
            let kind = Some(nonlinear.hopf_kind);
            if nonlinear.case != NonlinearCase::Fold {
                let reason = format!(
                    "v_NL is not a fold here ({:?}, {:?} Hopf point): {}",
                    nonlinear.case, nonlinear.hopf_kind, nonlinear.method
                );
                return (PointResult::NoFold(reason), kind);
            }
            let seed = seed_from_branch(params, &opts.branch, &branch, &nonlinear);
            (
                PointResult::Fold {
                    v: nonlinear.v_nonlinear,
                    period: nonlinear.fold_period,
                    path,
                    seed,
                },
                kind,
            )
        }
        Ok(CriticalAnalysis::NoHopf(n)) => (PointResult::NoFold(n.reason), None),
        Err(e) => (PointResult::NoFold(e.to_string()), None),
    }
}

/// Near a generalized Hopf point the Hopf point's kind is the sign of a tiny offset of
/// the branch's first orbits from v_L, which carries the orbits' noise: the located
/// conicity moves by 3e-8 (2e-7 relative) with the bracket the bisection starts from and
/// with rounding-level changes of the model. The bisection stops at this relative
/// bracket, and the uncertainty it reports is half its last bracket plus this much
/// (relative), which covers that noise five times.
const KIND_NOISE: f64 = 1e-6;

/// Bisection in q on the Hopf point's kind between q_a (kind `a`) and q_b.
fn locate_kind_change(
    base: &BogieParams,
    param: &str,
    mut qa: f64,
    mut qb: f64,
    a: HopfKind,
    opts: &CurveOptions,
) -> Result<Codim2Point> {
    let noise = KIND_NOISE * qa.abs().max(qb.abs());
    let tol = (1e-6 * (qb - qa).abs()).max(noise).max(f64::MIN_POSITIVE);
    while (qb - qa).abs() > tol {
        let mid = 0.5 * (qa + qb);
        let mut p = base.clone();
        p.set(param, mid)?;
        let lin = match linear_outcome(&p, &opts.critical)? {
            LinearOutcome::Hopf(l) => l,
            LinearOutcome::None(n) => {
                return Err(CurveError::NoHopfAt {
                    param: param.into(),
                    value: mid,
                    reason: n.reason,
                });
            }
        };
        let kind = hopf_kind(&p, &lin, &opts.branch).map_err(|source| CurveError::Codim2 {
            param: param.into(),
            value: mid,
            source: Box::new(source),
        })?;
        if kind == a {
            qa = mid;
        } else {
            qb = mid;
        }
    }
    Ok(Codim2Point {
        kind: "generalized_hopf".into(),
        value: 0.5 * (qa + qb),
        uncertainty: 0.5 * (qb - qa).abs() + noise,
    })
}
