//! A stretch of a computed branch traced again with finer steps and spliced in.
//!
//! Pseudo-arclength steps see a branch only at their ends: a tight S (two folds close
//! together) inside one step leaves both ends with the same direction of the parameter,
//! and its folds go unseen. Where a branch's folds decide a result (the lowest fold of a
//! branch of periodic orbits is a critical speed), the stretch around them can be traced
//! again at steps small enough to resolve such structure, and the finer points and special
//! points replace the coarse ones there.

use super::data::{Branch, StopReason};
use super::params::ContinuationParams;
use super::problem::ContinuationProblem;
use super::solver::{Continuation, Event};
use crate::error::{Error, Result};
use nalgebra::DVector;

/// Traces `branch` again from its point `from` with `params` until it passes its point
/// `to` (the first fine point beyond the hyperplane through `to` orthogonal to its
/// tangent, in the continuation's scaled norm), and replaces the points strictly between
/// them, and the special points located there, by the fine ones. Special points after
/// `to` move with their points. Returns the number of fine points now between `from` and
/// `to`.
///
/// `to` should not be followed by a special point (`after == to`): such a point could
/// be met again by the fine trace's last step. A fine trace that fails, or that ends
/// before it passes `to` (the parameter bounds of `params`, its step budget), is an
/// error and leaves `branch` as it was.
pub fn retrace_stretch<P: ContinuationProblem>(
    problem: &mut P,
    branch: &mut Branch,
    from: usize,
    to: usize,
    params: ContinuationParams,
) -> Result<usize> {
    if !(from < to && to < branch.points.len()) {
        return Err(Error::InvalidArgument(format!(
            "the stretch from point {from} to point {to} is not on a branch of {} points",
            branch.points.len()
        )));
    }
    let start = &branch.points[from];
    let target = &branch.points[to];
    let (u0, p0) = (DVector::from_column_slice(&start.u), start.p);
    let direction = DVector::from_column_slice(&start.tangent);
    let y_to = target.joined();
    let t_to = DVector::from_column_slice(&target.tangent);
    // The start is a solution of the problem as it stood when it was accepted: tell the
    // problem again (for periodic orbits this moves the phase reference back to it).
    problem.accept(&u0, p0)?;
    let mut cont = Continuation::new(problem, params)?;
    cont.start(&u0, p0, Some(&direction))?;
    let mut passed = None;
    loop {
        match cont.step() {
            Event::Accepted(i) => {
                if cont.scaled_dot(&(cont.points()[i].joined() - &y_to), &t_to) > 0.0 {
                    passed = Some(i);
                    cont.stop();
                }
            }
            Event::Finished(_) => break,
            Event::Special(_) | Event::Rejected { .. } => {}
        }
    }
    let fine = cont.into_branch();
    if let StopReason::Failed(e) = fine.stop_reason {
        return Err(*e);
    }
    let Some(beyond) = passed else {
        return Err(Error::InvalidArgument(format!(
            "the fine trace from p = {p0} stopped ({:?}) after {} points, before it passed the point at p = {}",
            fine.stop_reason,
            fine.points.len(),
            target.p
        )));
    };
    // Fine points 1..beyond lie between `from` and `to`; the fine start is `from` again.
    let kept = beyond - 1;
    let shift = |i: usize| i + from + kept + 1 - to;
    let mut points = branch.points[..=from].to_vec();
    points.extend(fine.points[1..beyond].iter().cloned());
    points.extend(branch.points[to..].iter().cloned());
    let mut special = Vec::new();
    special.extend(
        branch
            .special_points
            .iter()
            .filter(|s| s.after < from)
            .cloned(),
    );
    // A fine special point in the step that passed `to` is placed just before `to`.
    special.extend(
        fine.special_points
            .iter()
            .filter(|s| s.after < beyond)
            .map(|s| {
                let mut s = s.clone();
                s.after += from;
                s
            }),
    );
    special.extend(
        branch
            .special_points
            .iter()
            .filter(|s| s.after >= to)
            .map(|s| {
                let mut s = s.clone();
                s.after = shift(s.after);
                s
            }),
    );
    branch.points = points;
    branch.special_points = special;
    Ok(kept)
}

/// The branch from its point `from` past its point `to` (moved on past any special
/// point that follows it, which the fine trace's last step could meet again) traced
/// again with first step `ds`, steps of at most `ds_max` and half the turn per step of
/// `params`, and spliced in ([`retrace_stretch`]). Nothing is done where the stretch
/// would reach the branch's last point, which may lie past the window's end, where a
/// fine trace stops before reaching it.
pub fn retrace_finely<P: ContinuationProblem>(
    problem: &mut P,
    branch: &mut Branch,
    from: usize,
    mut to: usize,
    params: &ContinuationParams,
    ds: f64,
    ds_max: f64,
) -> Result<()> {
    while branch.special_points.iter().any(|s| s.after == to) {
        to += 1;
    }
    if to + 1 >= branch.points.len() {
        return Ok(());
    }
    let fine = ContinuationParams {
        max_turn: 0.5 * params.max_turn,
        ds: ds.max(params.ds_min),
        ds_max: ds_max.max(params.ds_min),
        ..params.clone()
    };
    retrace_stretch(problem, branch, from, to, fine)?;
    Ok(())
}

/// The steps of `branch` (j: from point j to point j + 1) that the steps did not
/// resolve: those holding two or more special points (the stability between them is
/// seen by no point), and those between two unstable points whose change in unstable
/// directions their special points do not account for
/// ([`Branch::hidden_stretches`]), where a stable stretch may lie inside.
pub fn unresolved_steps(branch: &Branch) -> Vec<usize> {
    // Special points are in order along the branch: neighbours with the same `after`.
    let mut steps: Vec<usize> = branch
        .special_points
        .windows(2)
        .filter(|w| w[0].after == w[1].after)
        .map(|w| w[0].after)
        .chain(branch.hidden_stretches())
        .collect();
    steps.sort_unstable();
    steps.dedup();
    steps
}

/// Each of the [`unresolved_steps`] of `branch` traced again at an eighth of its length
/// and half the turn per step of `params` ([`retrace_finely`]), from the branch's end
/// backwards, so that splicing one does not move the next. A step next to the branch's
/// last point is left as it is; the caller can see what remains unresolved by asking
/// again.
pub fn retrace_unresolved_steps<P: ContinuationProblem>(
    problem: &mut P,
    branch: &mut Branch,
    params: &ContinuationParams,
) -> Result<()> {
    for &from in unresolved_steps(branch).iter().rev() {
        let ds = branch.points[from + 1].step_size / 8.0;
        retrace_finely(problem, branch, from, from + 1, params, ds, ds)?;
    }
    Ok(())
}
