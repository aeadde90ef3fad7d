//! The accurate tier of a two-tier trace: the folds the trace brackets, located at the
//! refinement's tolerances, and single orbits solved for again there.

use super::error::{CriticalError, CriticalResult};
use super::hunting::{HuntingOrbit, hunting_orbit};
use super::options::{BranchOptions, TRACE_TRIVIAL_TOL};
use crate::model::Bogie;
use continuation::IntegratorOptions;
use continuation::branch::{
    BranchPoint, Continuation, ContinuationParams, ContinuationProblem, FoldOptions, SpecialPoint,
};
use continuation::periodic::PeriodicOrbitProblem;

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
    pub(super) fn of(opts: &BranchOptions, v_min: f64, v_max: f64) -> Option<Self> {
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
