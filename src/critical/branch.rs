//! The branch of periodic hunting orbits that leaves the Hopf point of the trivial
//! solution: a verified start next to the Hopf point, pseudo-arclength continuation of the
//! orbits (half-period shooting with the variational equations) over a speed window, and
//! every fold and other special point met on the way, as plain data.

use super::error::{CriticalError, CriticalResult};
use super::helper::{Helper, StopsStretch};
use super::hunting::{
    BranchSpecialPoint, BranchStart, HuntingBranch, HuntingOrbit, bogie_orbit_problem,
    hunting_orbit,
};
use super::linear::LinearCritical;
use super::options::{BranchOptions, TRACE_TRIVIAL_TOL};
use super::tiers::{AccurateFolds, LocatedFold, resolve_orbit};
use super::upper::{self, UpperStart, UpperStretch};
use crate::model::{Bogie, BogieParams};
use continuation::HopfPoint;
use continuation::branch::{
    Branch, Continuation, ContinuationParams, Event, FoldLocation, LocateMethod, SpecialKind,
    StopReason,
};
use continuation::periodic::{
    HopfBranchStart, HopfKind, HopfStartOptions, PeriodicOrbitProblem, start_at_hopf,
};
use std::sync::atomic::{AtomicBool, Ordering};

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
    if !matches!(branch.stop_reason, StopReason::Failed(_)) {
        retrace_unresolved(problem, &mut branch, lin, cp, accurate, &mut accurate_folds)?;
    }
    check_stop(&branch, lin, opts, cp)?;
    let hidden = branch.hidden_stretches();
    let joined_at = joined.as_ref().map(|stretch| stretch.meet.p);
    let orbits = branch_orbits(problem, &branch, joined, opts, observer)?;
    let special_points = special_point_orbits(problem, &branch, &orbits, &accurate_folds)?;
    let of_kind = |fold: bool| {
        special_points
            .iter()
            .filter(move |s| (s.kind == SpecialKind::Fold) == fold)
    };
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
        window: [cp.p_min, cp.p_max],
        orbits,
        folds: of_kind(true).map(|s| s.orbit.clone()).collect(),
        fold_after: of_kind(true).map(|s| s.after).collect(),
        other_special_points: of_kind(false).map(|s| (s.kind, s.orbit.v)).collect(),
        special_points,
        stop_reason: branch.stop_reason,
        trace_rtol: opts.shooting.integrator.rtol,
        refinement_rtol: opts.refinement.as_ref().map(|r| r.integrator.rtol),
        hidden_stretches: hidden,
        joined_at,
    })
}

/// Traces again the stretches the coarse steps cannot resolve
/// (`continuation::branch::retrace_unresolved_steps`, at an eighth of the step), then
/// the lowest fold's neighbourhood; the folds a fine stretch brackets are located before
/// the next retrace reads their speeds. Unresolved steps are those holding two special
/// points (the stability between them is seen by no orbit: the fold and Neimark-Sacker
/// point of the seed-12 box's bogie 94) and those between two unstable orbits whose
/// change in unstable multipliers their special points do not account for
/// (`Branch::hidden_stretches`: the seed-16 box's bogie 96 at long steps). A step next
/// to the branch's last point is left as it is; `lowest_stable_speed` refuses a branch
/// whose special points still share a step, or with a hidden stretch that could reach
/// below its v_NL.
fn retrace_unresolved(
    problem: &mut PeriodicOrbitProblem<Bogie>,
    branch: &mut Branch,
    lin: &LinearCritical,
    cp: &ContinuationParams,
    accurate: Option<&AccurateFolds>,
    accurate_folds: &mut Vec<LocatedFold>,
) -> CriticalResult<()> {
    let retrace_error = |branch: &Branch, source| CriticalError::Branch {
        v_linear: lin.v_linear,
        orbits: branch.points.len(),
        last_v: branch.points.last().map_or(f64::NAN, |p| p.p),
        source,
    };
    continuation::branch::retrace_unresolved_steps(problem, branch, cp)
        .map_err(|e| retrace_error(branch, e))?;
    locate_brackets(problem, branch, accurate, accurate_folds)?;
    retrace_lowest_fold(problem, branch, cp).map_err(|e| retrace_error(branch, e))?;
    locate_brackets(problem, branch, accurate, accurate_folds)
}

/// A branch that failed or used its orbit budget is an error that says where it was.
fn check_stop(
    branch: &Branch,
    lin: &LinearCritical,
    opts: &BranchOptions,
    cp: &ContinuationParams,
) -> CriticalResult<()> {
    let last_v = branch.points.last().map_or(f64::NAN, |p| p.p);
    match &branch.stop_reason {
        StopReason::Failed(source) => Err(CriticalError::Branch {
            v_linear: lin.v_linear,
            orbits: branch.points.len(),
            last_v,
            source: (**source).clone(),
        }),
        StopReason::MaxSteps => Err(CriticalError::Budget {
            max_orbits: opts.continuation.max_steps,
            last_v,
            v_lo: cp.p_min,
            v_hi: cp.p_max,
        }),
        _ => Ok(()),
    }
}

/// Every orbit's data, the joined stretch from the top appended (`observer` sees its
/// orbits), and the orbits the trace left inaccurate solved for again at the accurate
/// tier.
fn branch_orbits(
    problem: &mut PeriodicOrbitProblem<Bogie>,
    branch: &Branch,
    joined: Option<UpperStretch>,
    opts: &BranchOptions,
    observer: &mut dyn FnMut(usize, f64),
) -> CriticalResult<Vec<HuntingOrbit>> {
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
    Ok(orbits)
}

/// The branch's special points with their orbits (the accurate tier's where it located
/// them) and the stability on each side.
fn special_point_orbits(
    problem: &mut PeriodicOrbitProblem<Bogie>,
    branch: &Branch,
    orbits: &[HuntingOrbit],
    accurate_folds: &[LocatedFold],
) -> CriticalResult<Vec<BranchSpecialPoint>> {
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
    Ok(special_points)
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
        // The helper starts before the branch's start at the Hopf point (0.6 ms on the
        // printed bogie): its simulation needs the Hopf point alone.
        let mut helper = upper.map(|u| {
            let job = (problem.clone(), u, &unwanted);
            Helper::spawn(scope, accurate, cp, Some(job))
        });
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
                        let h =
                            helper.get_or_insert_with(|| Helper::spawn(scope, accurate, cp, None));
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
        Ok(then(problem, (start, branch, located, joined), observer))
    })
}
