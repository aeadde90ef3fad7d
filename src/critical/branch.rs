//! The branch of periodic hunting orbits that leaves the Hopf point of the trivial
//! solution: a verified start next to the Hopf point, pseudo-arclength continuation of the
//! orbits (half-period shooting with the variational equations) over a speed window, and
//! every fold and other special point met on the way, as plain data.

use super::error::{CriticalError, CriticalResult, numerical};
use super::helper::{HeldOnCpu, Helper, StopsStretch, current_cpu};
use super::linear::LinearCritical;
use super::options::{BranchOptions, TRACE_TRIVIAL_TOL};
use super::upper::{self, UpperStart, UpperStretch};
use crate::model::{Bogie, BogieParams};
use continuation::HopfPoint;
use continuation::IntegratorOptions;
use continuation::branch::{
    Branch, BranchPoint, Continuation, ContinuationParams, ContinuationProblem, Event,
    FoldLocation, FoldOptions, LocateMethod, SpecialKind, SpecialPoint, Spectrum, StopReason,
};
use continuation::periodic::{
    HopfBranchStart, HopfKind, HopfStartOptions, PeriodicOrbitProblem, start_at_hopf,
};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};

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
    /// ([`super::nonlinear::unit_pair_distances`]).
    pub fn unit_pair_distances(&self) -> [f64; 2] {
        let m: Vec<nalgebra::Complex<f64>> = self
            .multipliers
            .iter()
            .map(|m| nalgebra::Complex::new(m[0], m[1]))
            .collect();
        super::nonlinear::unit_pair_distances(&m)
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

/// The folds of a two-tier trace, located at the accurate tier: the trace only brackets
/// them (`FoldLocation::Bracket`), and each is located from the two orbits of its step
/// as the trace would have located it (`Continuation::locate_fold`: solved for from the
/// interpolated turn, which must land on the turn of that step, with Brent's method on
/// the tangent along the step as the fallback), but with the refinement's integrator and
/// Newton tolerance. The trace's own location of the same fold at its looser tolerances
/// is not needed: it cost the printed bogie 1,051 of its 8,438 variational step attempts,
/// and the refinement from it another 653.
pub(super) struct AccurateFolds {
    integrator: IntegratorOptions,
    /// The corrector of the Brent fallback: the trace's, at the refinement's tolerance.
    continuation: ContinuationParams,
    fold: FoldOptions,
}

/// A fold located at the accurate tier, with its orbit.
pub(super) type LocatedFold = (SpecialPoint, HuntingOrbit);

/// The fold solver's steps are cut to this fraction of the bracketing step's length (the
/// scaled max-norm of its chord): from the interpolated turn of a tight S of the branch
/// (several folds within a few hundredths of a m/s on random bogies) the unguarded
/// Newton iteration jumped to another fold or out of the admissible periods on 4 of the
/// seed-15 wide box's 100 bogies.
const FOLD_STEP_FRACTION: f64 = 0.5;

/// The fold solved for at the accurate tier may lie this far (relative) beyond the ends
/// of the trace's step that brackets it and still count as its turn: the trace's orbits
/// are accurate to about its tolerance, not the refinement's (seed 15's bogie 7: 4.6e-8
/// relative between the trace's step end and the accurate fold).
const TIER_SLACK: f64 = 1e-6;

impl AccurateFolds {
    /// The accurate tier of `opts` (None for one-tier options) over [v_min, v_max].
    fn of(opts: &BranchOptions, v_min: f64, v_max: f64) -> Option<Self> {
        let r = opts.refinement.as_ref()?;
        Some(Self {
            integrator: r.integrator.clone(),
            continuation: ContinuationParams {
                p_min: v_min,
                p_max: v_max,
                newton_tol: r.newton_tol,
                newton_step_tol: ContinuationParams::default().newton_step_tol,
                ..opts.continuation.clone()
            },
            fold: FoldOptions {
                residual_tol: r.newton_tol,
                param_scale: opts.continuation.param_scale,
                ..FoldOptions::default()
            },
        })
    }

    /// The fold of the step from `a` to `b` and its orbit, located with `problem` (a copy
    /// of the trace's, whose integrator is replaced by the accurate one). The
    /// result depends on `a`, `b` and the options alone, so it is the same on any thread.
    pub(super) fn locate(
        &self,
        problem: &mut PeriodicOrbitProblem<Bogie>,
        a: &BranchPoint,
        b: &BranchPoint,
        after: usize,
    ) -> CriticalResult<LocatedFold> {
        problem.set_integrator_options(self.integrator.clone());
        let chord = problem
            .scales()
            .iter()
            .zip(a.u.iter().zip(&b.u))
            .map(|(s, (x, y))| ((x - y) / s).abs())
            .fold(((a.p - b.p) / self.fold.param_scale).abs(), f64::max);
        let opts = FoldOptions {
            max_step: FOLD_STEP_FRACTION * chord,
            step_slack: TIER_SLACK,
            ..self.fold.clone()
        };
        let failed = |e: continuation::Error| {
            CriticalError::Uncertified(format!(
                "the fold the branch turns at between v = {} and {} m/s could not be located at the accurate tier: {e}",
                a.p, b.p
            ))
        };
        let sp = Continuation::new(problem, self.continuation.clone())
            .and_then(|mut cont| cont.locate_fold(a, b, after, &opts))
            .map_err(failed)?;
        let orbit = hunting_orbit(problem, &sp.u, sp.p, sp.spectrum.as_ref(), 0, 0.0)?;
        Ok((sp, orbit))
    }
}

/// The orbit `o` of the branch solved for again at its speed with `problem` (at the
/// refinement's tolerances), when the trace's transition matrix there was inaccurate (an
/// isolated orbit whose flange displacement just grazes the clearance b, where the
/// flange law's curvature jumps: its trivial multiplier measured 3.8e-6 from 1 at 75.9
/// m/s on the printed bogie at the steps of that time, 2e-8 at its neighbours). Returned only when it is accurate now and keeps its
/// stability verdict (the trace's special points rest on that verdict); otherwise the
/// branch keeps the inaccurate orbit and `analyze` traces the whole branch again.
pub(super) fn resolve_orbit(
    problem: &mut PeriodicOrbitProblem<Bogie>,
    o: &HuntingOrbit,
    newton: &continuation::NewtonOptions,
) -> Option<HuntingOrbit> {
    let mut u = problem.initial_unknowns(&o.x0, o.period, o.v).ok()?;
    problem.solve(&mut u, o.v, newton).ok()?;
    let better = hunting_orbit(
        problem,
        u.as_slice(),
        o.v,
        None,
        o.newton_iterations,
        o.step_size,
    )
    .ok()?;
    (better.trivial_defect <= TRACE_TRIVIAL_TOL && better.stable == o.stable).then_some(better)
}

/// The largest step of the branch next to its lowest fold, in the continuation's scaled
/// units (1 mm of q1 at the printed bogie's state scales, `param_scale` m/s of v: 3 for
/// `critical`, 1 for the UQ studies); see [`retrace_lowest_fold`].
pub const FOLD_NEIGHBOURHOOD_DS: f64 = 0.05;

/// Steps next to the lowest fold are traced again only where they come within this
/// speed [m/s] of it (a hidden fold farther above cannot be the lowest).
pub const FOLD_NEIGHBOURHOOD_DV: f64 = 0.05;

/// The stretch of the branch around its lowest fold with a stable side (the fold's step,
/// the one before and the one after it) traced again with steps of at most
/// [`FOLD_NEIGHBOURHOOD_DS`] and half the turn per step
/// ([`continuation::branch::retrace_stretch`]), where a step there was longer and came
/// within [`FOLD_NEIGHBOURHOOD_DV`] of the fold's speed. A tight S of
/// the branch next to the fold can hide inside one coarse step: on bogie 35 of the
/// seed-15 wide box two more folds lie within 2e-3 m/s and 0.06 mm of it, behind a step
/// of 0.42, and the lower one is the true v_NL (27.2208 m/s, not the 27.2215 the coarse
/// steps gave). Where the coarse steps were that short already (the printed bogie's sharp
/// turn) nothing is traced again.
fn retrace_lowest_fold(
    problem: &mut PeriodicOrbitProblem<Bogie>,
    branch: &mut continuation::branch::Branch,
    cp: &ContinuationParams,
) -> continuation::Result<()> {
    let pts = &branch.points;
    let stable = |i: usize| pts.get(i).and_then(|p| p.stable) == Some(true);
    let Some((after, v_fold)) = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Fold && (stable(s.after) || stable(s.after + 1)))
        .min_by(|a, b| a.p.total_cmp(&b.p))
        .map(|s| (s.after, s.p))
    else {
        return Ok(());
    };
    // The steps j (from point j - 1 to j) next to the fold's step that are long and come
    // within FOLD_NEIGHBOURHOOD_DV of its speed.
    let last = pts.len() - 1;
    let long = |j: usize| {
        pts[j].step_size > FOLD_NEIGHBOURHOOD_DS
            && pts[j - 1].p.min(pts[j].p) < v_fold + FOLD_NEIGHBOURHOOD_DV
    };
    // The branch's last point lies past the window's end, where a fine trace would stop
    // before it: the stretch ends before it.
    let steps: Vec<usize> = (after.max(1)..=(after + 2).min(last.saturating_sub(1)))
        .filter(|&j| long(j))
        .collect();
    let (Some(&first), Some(&end)) = (steps.first(), steps.last()) else {
        return Ok(());
    };
    let from = first - 1;
    let ds = FOLD_NEIGHBOURHOOD_DS.min(pts[from + 1].step_size);
    continuation::branch::retrace_finely(problem, branch, from, end, cp, ds, FOLD_NEIGHBOURHOOD_DS)
}

/// The kind of the Hopf point `lin` (sub- or supercritical) from the verified first
/// orbits next to it, as the branch start measures it, without the branch.
pub fn hopf_kind(
    params: &BogieParams,
    lin: &LinearCritical,
    opts: &BranchOptions,
) -> CriticalResult<HopfKind> {
    let opts = opts.for_bogie(params);
    let mut problem = bogie_orbit_problem(params, &opts)?;
    start_at_hopf(&mut problem, &lin.hopf, &opts.hopf_start())
        .map(|s| s.kind)
        .map_err(|source| CriticalError::Start {
            v_linear: lin.v_linear,
            source,
        })
}

/// Continues the periodic branch of the bogie from the Hopf point `lin` over
/// [v_min, v_max], from a first orbit verified to sit next to the Hopf point (its
/// amplitude shrinks until it does; see `BranchOptions::hopf_start`). Lengths in `opts`
/// are those of the printed bogie and are rescaled for `params`
/// ([`BranchOptions::for_bogie`]). `observer` sees each accepted orbit's (step, v).
/// Running out of the orbit budget (`opts.continuation.max_steps`) is an error that
/// says where the branch was.
pub fn hunting_branch(
    params: &BogieParams,
    lin: &LinearCritical,
    opts: &BranchOptions,
    v_min: f64,
    v_max: f64,
    observer: &mut dyn FnMut(usize, f64),
) -> CriticalResult<HuntingBranch> {
    let opts = opts.for_bogie(params);
    let mut problem = bogie_orbit_problem(params, &opts)?;
    // Two tiers: the trace only brackets its folds, and each is located at the accurate
    // tier from its bracket (`AccurateFolds`), on a second thread while the trace goes on.
    let accurate = AccurateFolds::of(&opts, v_min, v_max);
    let cp = ContinuationParams {
        p_min: v_min,
        p_max: v_max,
        fold_location: match accurate {
            Some(_) => FoldLocation::Bracket,
            None => FoldLocation::Solve,
        },
        ..opts.continuation.clone()
    };
    // The upper stretch from the window's top, on the helper (two tiers only: one-tier
    // analyses, the UQ studies', already keep the cores busy with their nodes).
    let upper = accurate
        .as_ref()
        .and_then(|_| UpperStart::of(lin, &opts, &cp, v_max));
    // The work after the trace runs inside the trace's thread scope, beside the helper's
    // end (`Helper::finish`).
    let finish = |problem: &mut PeriodicOrbitProblem<Bogie>,
                  traced: Traced,
                  observer: &mut dyn FnMut(usize, f64)| {
        finish_branch(
            problem,
            traced,
            lin,
            &opts,
            &cp,
            accurate.as_ref(),
            observer,
        )
    };
    trace_branch(
        &mut problem,
        (&lin.hopf, &opts.hopf_start()),
        &cp,
        accurate.as_ref(),
        upper.as_ref(),
        observer,
        finish,
    )
    .map_err(|source| CriticalError::Start {
        v_linear: lin.v_linear,
        source,
    })?
}

/// The branch as `hunting_branch` returns it, from the trace's result: the accurate
/// folds in their brackets' places, the stretches the coarse steps cannot resolve traced
/// again, every orbit's data, the stretch from the top joined.
fn finish_branch(
    problem: &mut PeriodicOrbitProblem<Bogie>,
    (start, mut branch, located, joined): Traced,
    lin: &LinearCritical,
    opts: &BranchOptions,
    cp: &ContinuationParams,
    accurate: Option<&AccurateFolds>,
    observer: &mut dyn FnMut(usize, f64),
) -> CriticalResult<HuntingBranch> {
    let (v_min, v_max) = (cp.p_min, cp.p_max);
    // The accurate folds replace their brackets (the retraces below read their speeds).
    let mut accurate_folds = Vec::with_capacity(located.len());
    let brackets = branch
        .special_points
        .iter_mut()
        .filter(|s| s.located_by == LocateMethod::Bracket);
    for (sp, fold) in brackets.zip(located) {
        let (solved, orbit) = fold?;
        *sp = solved.clone();
        accurate_folds.push((solved, orbit));
    }
    if branch.stop_reason != StopReason::Failed {
        // Stretches the coarse steps cannot resolve, traced again finely
        // (`continuation::branch::retrace_unresolved_steps`, at an eighth of the step),
        // then the lowest fold's neighbourhood:
        // - steps holding two special points: the stability between them is seen by no
        //   orbit. On bogie 94 of the seed-12 wide box a fold at 51.7937 m/s and a
        //   Neimark-Sacker point at 53.0843 m/s shared one step of 3.26 at the trace's
        //   tolerances (the corrector accepting a residual stalled at the noise); both
        //   neighbouring orbits were unstable, the stable stretch between the two points
        //   was missed, and v_NL came out as the Hopf point's 51.9850 m/s;
        // - steps between two unstable orbits whose change in unstable multipliers their
        //   special points do not account for (`Branch::hidden_stretches`). On bogie 96
        //   of the seed-16 box at steps of up to 8 the fold at 40.4111 m/s and the
        //   symmetry-breaking loss at 42.8823 m/s, not detected then, shared one step
        //   between unstable orbits at 40.88 and 43.76 m/s, and v_NL came out as
        //   42.8028 m/s. Symmetry breaking is located now (the step is crowded); the
        //   check stays for crossings no test function sees.
        // A step next to the branch's last point is left as it is; `lowest_stable_speed`
        // refuses a branch whose special points still share a step, or with a hidden
        // stretch that could reach below its v_NL.
        // The folds that a fine stretch brackets are located before the next retrace
        // reads their speeds.
        let retrace_error = |branch: &Branch, source| CriticalError::Branch {
            v_linear: lin.v_linear,
            orbits: branch.points.len(),
            last_v: branch.points.last().map_or(f64::NAN, |p| p.p),
            source,
        };
        let acc = accurate;
        continuation::branch::retrace_unresolved_steps(problem, &mut branch, cp)
            .map_err(|e| retrace_error(&branch, e))?;
        locate_brackets(problem, &mut branch, acc, &mut accurate_folds)?;
        retrace_lowest_fold(problem, &mut branch, cp).map_err(|e| retrace_error(&branch, e))?;
        locate_brackets(problem, &mut branch, acc, &mut accurate_folds)?;
    }
    let last_v = branch.points.last().map_or(f64::NAN, |p| p.p);
    let hidden = branch.hidden_stretches();
    if branch.stop_reason == StopReason::Failed {
        return Err(CriticalError::Branch {
            v_linear: lin.v_linear,
            orbits: branch.points.len(),
            last_v,
            source: branch.failure.clone().unwrap_or_else(|| {
                continuation::Error::InvalidArgument("a failure without its error".into())
            }),
        });
    }
    if branch.stop_reason == StopReason::MaxSteps {
        return Err(CriticalError::Budget {
            max_orbits: opts.continuation.max_steps,
            last_v,
            v_lo: v_min,
            v_hi: v_max,
        });
    }
    let mut orbits = Vec::with_capacity(branch.points.len());
    for pt in &branch.points {
        orbits.push(hunting_orbit(
            problem,
            &pt.u,
            pt.p,
            pt.spectrum.as_ref(),
            pt.newton_iterations,
            pt.step_size,
        )?);
    }
    let joined_at = joined.as_ref().map(|stretch| stretch.meet.p);
    if let Some(stretch) = joined {
        for orbit in stretch.orbits {
            observer(orbits.len(), orbit.v);
            orbits.push(orbit);
        }
    }
    if let Some(accurate) = &opts.refinement {
        problem.set_integrator_options(accurate.integrator.clone());
        for orbit in orbits
            .iter_mut()
            .filter(|o| o.trivial_defect > TRACE_TRIVIAL_TOL)
        {
            if let Some(better) = resolve_orbit(problem, orbit, &opts.newton) {
                *orbit = better;
            }
        }
    }
    let mut special_points = Vec::new();
    for sp in &branch.special_points {
        let same = |(s, _): &&LocatedFold| s.p == sp.p && s.u == sp.u;
        let orbit = match accurate_folds.iter().find(same) {
            Some((_, orbit)) => orbit.clone(),
            None => hunting_orbit(problem, &sp.u, sp.p, sp.spectrum.as_ref(), 0, 0.0)?,
        };
        let side = |i: usize| orbits.get(i).is_some_and(|o: &HuntingOrbit| o.stable);
        special_points.push(BranchSpecialPoint {
            kind: sp.kind,
            orbit,
            after: sp.after,
            stable_sides: (side(sp.after), side(sp.after + 1)),
            located_by: sp.located_by,
        });
    }
    let folds = special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Fold)
        .map(|s| s.orbit.clone())
        .collect();
    let fold_after = special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Fold)
        .map(|s| s.after)
        .collect();
    let other_special_points = special_points
        .iter()
        .filter(|s| s.kind != SpecialKind::Fold)
        .map(|s| (s.kind, s.orbit.v))
        .collect();
    let q1 = 2.0 * lin.hopf.eigenvector[0].norm();
    Ok(HuntingBranch {
        hopf_kind: start.kind,
        lyapunov_coefficient: start.lyapunov_coefficient,
        amplitude_order: start.amplitude_order,
        start: BranchStart {
            first_amplitude_q1: opts.start_amplitude_q1,
            amplitude_q1: start.amplitude * q1,
            relative_offset: start.relative_offset,
            attempts: start.attempts,
        },
        window: [v_min, v_max],
        orbits,
        folds,
        fold_after,
        special_points,
        other_special_points,
        stop_reason: branch.stop_reason,
        trace_rtol: opts.shooting.integrator.rtol,
        refinement_rtol: opts.refinement.as_ref().map(|r| r.integrator.rtol),
        hidden_stretches: hidden,
        joined_at,
    })
}

/// Every fold of `branch` that its trace only bracketed, located at the accurate tier
/// with a copy of `problem` (`AccurateFolds::locate`) and put in the bracket's place,
/// its orbit in `located`.
fn locate_brackets(
    problem: &PeriodicOrbitProblem<Bogie>,
    branch: &mut Branch,
    accurate: Option<&AccurateFolds>,
    located: &mut Vec<LocatedFold>,
) -> CriticalResult<()> {
    let Some(acc) = accurate else { return Ok(()) };
    for k in 0..branch.special_points.len() {
        let sp = &branch.special_points[k];
        if sp.located_by == LocateMethod::Bracket {
            let after = sp.after;
            let (a, b) = (&branch.points[after], &branch.points[after + 1]);
            // A copy: the trace's problem keeps its own integrator for the retraces.
            let (solved, orbit) = acc.locate(&mut problem.clone(), a, b, after)?;
            branch.special_points[k] = solved.clone();
            located.push((solved, orbit));
        }
    }
    Ok(())
}

/// What `trace_branch` returns: the verified start at the Hopf point, the branch, its
/// folds located at the accurate tier, and the stretch from the top where it joined.
type Traced = (
    HopfBranchStart,
    Branch,
    Vec<CriticalResult<LocatedFold>>,
    Option<UpperStretch>,
);

/// Whether the trace's point `i` (landed on v_meet) may continue into the stretch from
/// the top: it climbs there on a stable orbit, with no special point in the step that
/// landed. (Checked before the trace waits for the stretch; the stretch must then have
/// the trace's orbit at v_meet, `upper::same_orbit`.)
fn may_join(cont: &Continuation<'_, PeriodicOrbitProblem<Bogie>>, i: usize) -> bool {
    let pt = &cont.points()[i];
    let climbing = pt.tangent.last().is_some_and(|&dp| dp > 0.0);
    let landed_plainly = cont.special_points().iter().all(|s| s.after + 1 < i);
    climbing && landed_plainly && pt.stable == Some(true)
}

/// The branch of `problem` from a verified start next to the Hopf point `hopf`
/// (`start_at_hopf` with `hopf_start`) with `cp`, `observer` seeing each accepted
/// orbit; returns the start too. With `accurate` (a trace that only brackets its folds), each
/// fold it brackets is located at the accurate tier on one helper thread while the trace
/// goes on (a copy of the problem as it stood at the fold, so the result is the one a
/// later location from the same step gives); returns those folds in the order of their
/// brackets among the branch's special points. With `upper`, the helper first traces
/// the branch down from the window's top to v_meet (`critical::upper`), and the trace
/// ends at v_meet when that stretch joins it there; the stretch is returned then.
/// `then` gets the problem and that result on the trace's thread, inside the threads'
/// scope, so that the helper ends beside it (the scope joins the helper after `then`;
/// in a fresh process the blocked helper's wake-up and exit took 0.3 ms, which the
/// trace's thread used to wait for); returns what `then` returns.
fn trace_branch<R>(
    problem: &mut PeriodicOrbitProblem<Bogie>,
    (hopf, hopf_start): (&HopfPoint, &HopfStartOptions),
    cp: &ContinuationParams,
    accurate: Option<&AccurateFolds>,
    upper: Option<&UpperStart>,
    observer: &mut dyn FnMut(usize, f64),
    then: impl FnOnce(&mut PeriodicOrbitProblem<Bogie>, Traced, &mut dyn FnMut(usize, f64)) -> R,
) -> continuation::Result<R> {
    // Set when the trace no longer waits for the stretch: the helper then stops tracing it.
    let unwanted = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let trace_cpu = current_cpu();
        // The helper starts before the branch's start at the Hopf point (0.6 ms on the
        // printed bogie): its simulation needs the Hopf point alone.
        let mut helper = upper.map(|u| {
            let job = (problem.clone(), u, &unwanted);
            Helper::spawn(scope, accurate, cp, Some(job), trace_cpu)
        });
        // The trace is held on its CPU whenever a helper works beside it (from the start
        // with the stretch, or from the first fold), after the helper was spawned: a
        // thread inherits its parent's affinity.
        let mut held = helper.as_ref().map(|_| HeldOnCpu::here(trace_cpu));
        // On every way out of the trace, an error's `?` included, the stretch is no
        // longer wanted.
        let stops_stretch = StopsStretch(&unwanted);
        let start = start_at_hopf(problem, hopf, hopf_start)?;
        let mut cont = Continuation::new(problem, cp.clone())?;
        let first = cont.start(&start.u, start.p, Some(&start.direction))?;
        observer(0, first.p);
        let mut step = 1;
        let mut meet = upper.map(|u| u.v_meet);
        let mut joined = None;
        loop {
            let event = match meet {
                Some(v_meet) => cont.step_landing_at(v_meet),
                None => cont.step(),
            };
            match event {
                Event::Accepted(i) => {
                    observer(step, cont.points()[i].p);
                    step += 1;
                    if let Some(h) = helper.as_mut() {
                        h.hand_over_deferred();
                    }
                    if meet == Some(cont.points()[i].p) {
                        // Landed on v_meet: the stretch from the top joins here, or the
                        // trace goes on alone (and lands nowhere again).
                        meet = None;
                        if !may_join(&cont, i) {
                            unwanted.store(true, Ordering::Relaxed);
                        } else {
                            let pt = &cont.points()[i];
                            let stretch = helper.as_mut().and_then(Helper::stretch).filter(|s| {
                                upper::same_orbit(cont.problem(), &pt.u, &s.meet.u, pt.p)
                            });
                            if let Some(stretch) = stretch {
                                joined = Some(stretch);
                                break;
                            }
                        }
                    }
                }
                Event::Special(k) => {
                    let sp = &cont.special_points()[k];
                    if let (Some(_), LocateMethod::Bracket) = (accurate, sp.located_by) {
                        let h = helper.get_or_insert_with(|| {
                            Helper::spawn(scope, accurate, cp, None, trace_cpu)
                        });
                        held.get_or_insert_with(|| HeldOnCpu::here(trace_cpu));
                        let (a, b) = (&cont.points()[sp.after], &cont.points()[sp.after + 1]);
                        h.submit((cont.problem().clone(), a.clone(), b.clone(), sp.after));
                    }
                }
                Event::Rejected { .. } => {}
                Event::Finished(_) => break,
            }
        }
        drop(stops_stretch);
        let mut branch = cont.into_branch();
        if joined.is_some() {
            // The joined stretch takes the branch to the window's top.
            branch.stop_reason = StopReason::ParameterBound;
        }
        let located = helper.map(Helper::finish).unwrap_or_default();
        drop(held);
        Ok(then(problem, (start, branch, located, joined), observer))
    })
}
