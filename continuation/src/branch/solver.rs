//! Pseudo-arclength continuation as a stepper: tangent predictor, Newton corrector on the
//! bordered system, adaptive steps, and detection of special points between accepted
//! points. [`Continuation::step`] advances by one event (a point accepted, a special point
//! located, a step rejected with its reason, the end with its [`StopReason`]), so a caller
//! can observe every attempt, stop the run, or add its own [`TestFunction`];
//! [`Continuation::run`] is a thin loop over it. A failure mid-branch ends the run with
//! [`StopReason::Failed`] and keeps every point computed before it.
//!
//! With y = (u, p), a scaled inner product <a, b>_W = sum a_i b_i / s_i^2 (s the problem's
//! scales, and `param_scale` for p) and the unit tangent t at the last point y0, the
//! corrector solves
//!
//! ```text
//! R(u, p) = 0,    <y - y0, t>_W = ds
//! ```
//!
//! by Newton on the bordered matrix [dR/du dR/dp ; (W t)^T]. The tangent at a new point is
//! the solution of [J ; (W t_old)^T] t = [0 ; 1], normalized in the W-norm, so its
//! orientation follows the old one through folds.

use super::data::{
    Branch, BranchEnd, BranchPoint, LocateMethod, SpecialKind, SpecialPoint, StopReason,
    Unconfirmed,
};
use super::detect::spectral_tests;
use super::fold::{FoldOptions, fold_bracket, polish_fold_in_step, solve_fold_in_step};
use super::params::{ContinuationParams, FoldLocation};
use super::problem::{ContinuationProblem, Spectrum};
use crate::error::{ContinuationError, Error, NewtonError, Result};
use crate::roots::brent;
use nalgebra::{DMatrix, DVector};
use std::collections::VecDeque;

/// A test function of (y, tangent, spectrum) whose zero is a special point.
type TestFn<'f> = dyn Fn(&DVector<f64>, &DVector<f64>, &Option<Spectrum>) -> f64 + 'f;

/// A caller's test function: a special point lies where its value changes sign between
/// two accepted points; it is then located by Brent's method in the arclength and
/// reported as [`SpecialKind::User`] with the test's index.
pub trait TestFunction {
    /// The value at a solution y = (u, p) with unit tangent `tangent` and `spectrum`.
    fn value(&self, y: &[f64], tangent: &[f64], spectrum: Option<&Spectrum>) -> f64;
}

impl<F: Fn(&[f64], &[f64], Option<&Spectrum>) -> f64> TestFunction for F {
    fn value(&self, y: &[f64], tangent: &[f64], spectrum: Option<&Spectrum>) -> f64 {
        self(y, tangent, spectrum)
    }
}

/// The examined turn of a step, with the step's end point (its spectrum computed before
/// the point was accepted).
enum Turn {
    Fold(SpecialPoint, BranchPoint),
    Unconfirmed(Unconfirmed, BranchPoint),
    End(BranchEnd, BranchPoint),
}

/// What one call of [`Continuation::step`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// A point was accepted: its index in [`Continuation::points`].
    Accepted(usize),
    /// A special point was located between the last two accepted points: its index in
    /// [`Continuation::special_points`] (reported before the point that follows it).
    Special(usize),
    /// A step failed and was cut; the continuation goes on with the smaller step.
    Rejected {
        /// Parameter of the point the step left from.
        p: f64,
        /// The step that failed.
        ds: f64,
        /// Why.
        reason: Error,
    },
    /// The continuation has ended (every further call returns this again).
    Finished(StopReason),
}

/// A solution on the branch with its tangent and Newton count.
#[derive(Debug, Clone)]
struct State {
    y: DVector<f64>,
    t: DVector<f64>,
    iterations: usize,
}

/// A corrector whose residual stalls at no more than this many times `newton_tol` has
/// converged to the integration noise: its residual cannot fall further at the
/// integrator's tolerance, and taking the iterate as it is avoids failing a step that
/// is as accurate as the integration allows (docs/decisions.md).
const STALL_ACCEPTANCE: f64 = 10.0;

/// A continuation of one problem; see the module documentation.
pub struct Continuation<'a, P: ContinuationProblem> {
    problem: &'a mut P,
    params: ContinuationParams,
    w: DVector<f64>,
    n: usize,
    cur: Option<State>,
    points: Vec<BranchPoint>,
    special: Vec<SpecialPoint>,
    unconfirmed: Vec<Unconfirmed>,
    tests: Vec<Box<dyn TestFunction + 'a>>,
    test_values: Vec<f64>,
    pending: VecDeque<Event>,
    ds: f64,
    step: usize,
    finished: Option<StopReason>,
    /// (residual, step) of the last step's predictor: what the next predictor's
    /// residual is expected from.
    first_residual: Option<(f64, f64)>,
}

impl<'a, P: ContinuationProblem> Continuation<'a, P> {
    /// A continuation of `problem` with `params`.
    pub fn new(problem: &'a mut P, mut params: ContinuationParams) -> Result<Self> {
        let n = problem.dim();
        let scales = problem.scales();
        if scales.len() != n
            || scales.iter().any(|s| !(*s > 0.0 && s.is_finite()))
            || params.param_scale.is_nan()
            || params.param_scale <= 0.0
        {
            return Err(Error::InvalidArgument(
                "continuation scales must be positive and finite".into(),
            ));
        }
        if !(params.ds > 0.0 && params.ds_min > 0.0 && params.ds_min <= params.ds_max) {
            return Err(Error::InvalidArgument(format!(
                "continuation steps must satisfy 0 < ds and 0 < ds_min <= ds_max (ds_min {}, ds {}, ds_max {})",
                params.ds_min, params.ds, params.ds_max
            )));
        }
        // A first step outside [ds_min, ds_max] starts at the nearer bound.
        params.ds = params.ds.clamp(params.ds_min, params.ds_max);
        if let Some(above) = params.coarse_first_above {
            // A coarse residual above the threshold must never pass as converged.
            if !(above > params.newton_tol && above.is_finite()) {
                return Err(Error::InvalidArgument(format!(
                    "coarse_first_above {above} must be finite and above newton_tol {}",
                    params.newton_tol
                )));
            }
        }
        let mut w = DVector::zeros(n + 1);
        for i in 0..n {
            w[i] = 1.0 / (scales[i] * scales[i]);
        }
        w[n] = 1.0 / (params.param_scale * params.param_scale);
        let ds = params.ds;
        Ok(Self {
            problem,
            params,
            w,
            n,
            cur: None,
            points: Vec::new(),
            special: Vec::new(),
            unconfirmed: Vec::new(),
            tests: Vec::new(),
            test_values: Vec::new(),
            pending: VecDeque::new(),
            ds,
            step: 0,
            finished: None,
            first_residual: None,
        })
    }

    /// The continuation's scaled inner product of two (u, p) vectors.
    pub(crate) fn scaled_dot(&self, a: &DVector<f64>, b: &DVector<f64>) -> f64 {
        self.dot(a, b)
    }

    fn dot(&self, a: &DVector<f64>, b: &DVector<f64>) -> f64 {
        a.iter()
            .zip(b.iter())
            .zip(self.w.iter())
            .map(|((x, y), w)| x * y * w)
            .sum()
    }

    fn split(&self, y: &DVector<f64>) -> (DVector<f64>, f64) {
        (y.rows(0, self.n).into_owned(), y[self.n])
    }

    /// Newton on R(u, p) = 0, <y - base, t_base>_W = s, from `guess`; with `landing`,
    /// p = landing instead of the arclength equation (a step that ends on a given
    /// parameter value, [`Continuation::step_landing_at`]). `max_turn` is given
    /// for a regular step of the branch (its first update is checked against it, and its
    /// predictor may be evaluated coarsely, see `ContinuationParams::coarse_first_above`);
    /// the returned iterate and Jacobian are always from an accurate evaluation.
    fn correct(
        &mut self,
        guess: DVector<f64>,
        base: &DVector<f64>,
        t_base: &DVector<f64>,
        s: f64,
        max_turn: Option<f64>,
        landing: Option<f64>,
    ) -> Result<(DVector<f64>, DMatrix<f64>, usize)> {
        let n = self.n;
        let mut y = guess;
        let mut r = DVector::zeros(n);
        let mut jac = DMatrix::zeros(n, n + 1);
        let wt = match landing {
            Some(_) => DVector::from_fn(n + 1, |i, _| if i == n { 1.0 } else { 0.0 }),
            None => t_base.component_mul(&self.w),
        };
        let mut last_res = f64::INFINITY;
        for it in 0..=self.params.newton_max_iter {
            let (u, p) = self.split(&y);
            self.problem
                .check_iterate(&u, p)
                .map_err(|rejection| ContinuationError::IterateRejected { p, rejection })?;
            let arc = match landing {
                Some(p_end) => p - p_end,
                None => self.dot(&(&y - base), t_base) - s,
            };
            let res = self.evaluate(&u, p, arc, (it, s, max_turn), &mut r, &mut jac)?;
            if let (0, Some(_)) = (it, max_turn) {
                self.first_residual = Some((res, s));
            }
            if !res.is_finite() {
                return Err(Error::Newton(NewtonError::Diverged {
                    iterations: it,
                    max_iterations: self.params.newton_max_iter,
                    reason: "the residual is not finite",
                    residual: res,
                    tolerance: self.params.newton_tol,
                }));
            }
            if res <= self.params.newton_tol {
                return Ok((y, jac, it));
            }
            // A corrector whose residual grows, or shrinks by less than half from the
            // second iteration on, is not converging at this step size: give up now and
            // let the step be cut, instead of paying for the remaining iterations. A
            // residual that stalls within STALL_ACCEPTANCE times the tolerance has reached
            // the integration noise: the iterate is taken as it is (with its Jacobian,
            // at hand).
            let stalled = it >= 1 && res > last_res || it >= 2 && res > 0.5 * last_res;
            if stalled && res <= STALL_ACCEPTANCE * self.params.newton_tol {
                return Ok((y, jac, it));
            }
            last_res = res;
            if it == self.params.newton_max_iter || stalled {
                return Err(Error::Newton(NewtonError::Diverged {
                    iterations: it,
                    max_iterations: self.params.newton_max_iter,
                    reason: if stalled {
                        "the residual stalled"
                    } else {
                        "the iterations ran out"
                    },
                    residual: res,
                    tolerance: self.params.newton_tol,
                }));
            }
            let mut a = DMatrix::zeros(n + 1, n + 1);
            a.view_mut((0, 0), (n, n + 1)).copy_from(&jac);
            a.row_mut(n).copy_from(&wt.transpose());
            let mut rhs = DVector::zeros(n + 1);
            rhs.rows_mut(0, n).copy_from(&r);
            rhs[n] = arc;
            let dy = a.lu().solve(&rhs).ok_or(NewtonError::Singular {
                iteration: it,
                residual: res,
            })?;
            y -= &dy;
            if let Some(p_end) = landing {
                // The constraint is linear: p = p_end exactly, not up to the rounding of
                // the solve (the caller compares the point's parameter with p_end).
                y[n] = p_end;
            }
            if let (0, Some(max_turn)) = (it, max_turn) {
                self.check_turn(&y, base, t_base, s, max_turn)?;
            }
            if self.dot(&dy, &dy).sqrt() <= self.params.newton_step_tol
                && r.amax() <= 1e3 * self.params.newton_tol
            {
                let (u, p) = self.split(&y);
                self.problem.residual_jacobian(&u, p, &mut r, &mut jac)?;
                return Ok((y, jac, it + 1));
            }
        }
        unreachable!("the loop returns at its last iteration")
    }

    /// The corrector's residual max(|R|, |arc|) at (u, p), with R and its Jacobian in
    /// `r` and `jac`. A regular step's predictor (iteration 0 of a step with `max_turn`)
    /// whose residual is expected far from the branch is evaluated coarsely; a coarse
    /// residual that is small after all is not used, and the point is evaluated again
    /// accurately.
    fn evaluate(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        arc: f64,
        (it, s, max_turn): (usize, f64, Option<f64>),
        r: &mut DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> Result<f64> {
        let expected_far = |above: f64| {
            it == 0
                && max_turn.is_some()
                && self
                    .first_residual
                    .is_some_and(|(r0, s0)| r0 * (s / s0).powi(2) > above)
        };
        let coarse_res = match self.params.coarse_first_above {
            Some(above) if expected_far(above) => {
                self.problem.residual_jacobian_coarse(u, p, r, jac)?;
                Some(r.amax().max(arc.abs())).filter(|res| *res > above)
            }
            _ => None,
        };
        Ok(match coarse_res {
            Some(res) => res,
            None => {
                self.problem.residual_jacobian(u, p, r, jac)?;
                r.amax().max(arc.abs())
            }
        })
    }

    /// The first update already shows how far the branch turns over this step: the
    /// secant from the base to the corrected point `y` makes half the tangent's turn with
    /// the base tangent (exactly so on a circle). A step that turns more than `max_turn`
    /// is cut now, one integration in, not after the corrector has converged (or failed,
    /// far off the branch) and the tangent is known.
    fn check_turn(
        &self,
        y: &DVector<f64>,
        base: &DVector<f64>,
        t_base: &DVector<f64>,
        s: f64,
        max_turn: f64,
    ) -> Result<()> {
        let secant = y - base;
        let len = self.dot(&secant, &secant).sqrt();
        let turn = 2.0 * (self.dot(&secant, t_base) / len).clamp(-1.0, 1.0).acos();
        if len > 0.0 && turn > max_turn {
            return Err(ContinuationError::TangentTurned {
                p: y[self.n],
                ds: s,
                turn,
                max_turn,
            }
            .into());
        }
        Ok(())
    }

    /// The unit tangent at a point with Jacobian `jac`, oriented like `t_old`.
    fn tangent(&self, jac: &DMatrix<f64>, t_old: &DVector<f64>) -> Result<DVector<f64>> {
        let n = self.n;
        let mut a = DMatrix::zeros(n + 1, n + 1);
        a.view_mut((0, 0), (n, n + 1)).copy_from(jac);
        a.row_mut(n)
            .copy_from(&t_old.component_mul(&self.w).transpose());
        let mut rhs = DVector::zeros(n + 1);
        rhs[n] = 1.0;
        let t = a.lu().solve(&rhs).ok_or(NewtonError::Singular {
            iteration: 0,
            residual: 0.0,
        })?;
        let norm = self.dot(&t, &t).sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(Error::Newton(NewtonError::Singular {
                iteration: 0,
                residual: 0.0,
            }));
        }
        Ok(t / norm)
    }

    fn point(&mut self, st: &State, ds: f64) -> Result<BranchPoint> {
        let (u, p) = self.split(&st.y);
        let spectrum = self.problem.spectrum(&u, p)?;
        Ok(BranchPoint {
            p,
            u: u.as_slice().to_vec(),
            tangent: st.t.as_slice().to_vec(),
            stable: spectrum.as_ref().map(Spectrum::is_stable),
            spectrum,
            newton_iterations: st.iterations,
            step_size: ds,
        })
    }

    /// Tells the problem that `st` is on the branch; if that changed its equations (a
    /// moved phase reference), the tangent is recomputed for the new equations.
    fn accept(&mut self, st: &mut State) -> Result<()> {
        let (u, p) = self.split(&st.y);
        if self.problem.accept(&u, p)? {
            let mut r = DVector::zeros(self.n);
            let mut jac = DMatrix::zeros(self.n, self.n + 1);
            self.problem.residual_jacobian(&u, p, &mut r, &mut jac)?;
            st.t = self.tangent(&jac, &st.t)?;
        }
        Ok(())
    }

    /// Starts the continuation at the solution (u0, p0), corrected at fixed p, heading in
    /// `direction` (a guess of the tangent (du, dp); `None` means increasing p). Returns
    /// the first point. A first point that does not converge is an error (there is no
    /// branch yet).
    pub fn start(
        &mut self,
        u0: &DVector<f64>,
        p0: f64,
        direction: Option<&DVector<f64>>,
    ) -> Result<&BranchPoint> {
        let n = self.n;
        if u0.len() != n {
            return Err(Error::InvalidArgument(format!(
                "initial unknowns have {} entries, the problem {n}",
                u0.len()
            )));
        }
        let mut y0 = DVector::zeros(n + 1);
        y0.rows_mut(0, n).copy_from(u0);
        y0[n] = p0;
        let t_guess = match direction {
            Some(d) if d.len() == n + 1 => d.clone(),
            Some(d) => {
                return Err(Error::InvalidArgument(format!(
                    "direction has {} entries, expected {}",
                    d.len(),
                    n + 1
                )));
            }
            None => {
                let mut e = DVector::zeros(n + 1);
                e[n] = 1.0;
                e
            }
        };
        // The first point: corrected at fixed p (the hyperplane orthogonal to e_p).
        let mut e_p = DVector::zeros(n + 1);
        e_p[n] = self.params.param_scale * self.params.param_scale;
        let (y, jac, iterations) = self
            .correct(y0.clone(), &y0, &e_p, 0.0, None, None)
            .map_err(|e| ContinuationError::InitialPoint {
                p: p0,
                source: Box::new(e),
            })?;
        let t = self.tangent(&jac, &t_guess)?;
        let mut cur = State { y, t, iterations };
        self.accept(&mut cur)?;
        let first = self.point(&cur, 0.0)?;
        self.test_values = self.user_values(&cur, &first);
        self.points = vec![first];
        self.special.clear();
        self.unconfirmed.clear();
        self.pending.clear();
        self.cur = Some(cur);
        self.ds = self.params.ds;
        self.step = 0;
        self.finished = None;
        Ok(&self.points[0])
    }

    /// Adds a test function; its special points are reported as
    /// `SpecialKind::User(k)`, k the order in which the tests were added (from 0).
    pub fn add_test(&mut self, test: impl TestFunction + 'a) -> usize {
        self.tests.push(Box::new(test));
        if let (Some(cur), Some(last)) = (&self.cur, self.points.last()) {
            let k = self.tests.len() - 1;
            let v = self.tests[k].value(cur.y.as_slice(), cur.t.as_slice(), last.spectrum.as_ref());
            self.test_values.push(v);
        }
        self.tests.len() - 1
    }

    /// Ends the continuation: the next [`Continuation::step`] returns
    /// `Finished(StopReason::Stopped)`.
    pub fn stop(&mut self) {
        self.finish(StopReason::Stopped);
    }

    /// The accepted points so far.
    pub fn points(&self) -> &[BranchPoint] {
        &self.points
    }

    /// The special points located so far.
    pub fn special_points(&self) -> &[SpecialPoint] {
        &self.special
    }

    /// The announced special points that were not confirmed so far.
    pub fn unconfirmed(&self) -> &[Unconfirmed] {
        &self.unconfirmed
    }

    /// The current step size.
    pub fn step_size(&self) -> f64 {
        self.ds
    }

    fn finish(&mut self, reason: StopReason) {
        if self.finished.is_none() {
            self.finished = Some(reason.clone());
            self.pending.push_back(Event::Finished(reason));
        }
    }

    fn fail(&mut self, e: Error) {
        self.finish(StopReason::Failed(Box::new(e)));
    }

    fn user_values(&self, st: &State, pt: &BranchPoint) -> Vec<f64> {
        self.tests
            .iter()
            .map(|t| t.value(st.y.as_slice(), st.t.as_slice(), pt.spectrum.as_ref()))
            .collect()
    }

    /// Advances by one event (see [`Event`]). Before [`Continuation::start`] it returns
    /// `Finished(Failed)`.
    pub fn step(&mut self) -> Event {
        self.advance_to(None)
    }

    /// [`Continuation::step`], except that a step whose predictor would pass `p_end` (from
    /// the last point's side) is shortened to end on it: its corrector solves R(u, p) = 0
    /// at p = p_end (as AUTO-07p's user points), from the predictor along the tangent to
    /// p_end, with the regular step's checks (turn, special points, bounds). Where two
    /// computations of one branch are to meet at a given parameter value, both land on
    /// it. A step that does not reach p_end is a regular one.
    pub fn step_landing_at(&mut self, p_end: f64) -> Event {
        self.advance_to(Some(p_end))
    }

    fn advance_to(&mut self, p_end: Option<f64>) -> Event {
        if let Some(e) = self.pending.pop_front() {
            return e;
        }
        if let Some(r) = &self.finished {
            return Event::Finished(r.clone());
        }
        let Some(cur) = self.cur.clone() else {
            self.fail(Error::InvalidArgument(
                "step() called before start()".into(),
            ));
            return self.step();
        };
        if self.step >= self.params.max_steps {
            self.finish(StopReason::MaxSteps);
            return self.step();
        }
        let n = self.n;
        // A step that would pass p_end lands on it: the predictor's length to p_end.
        let ahead = p_end
            .map(|p_end| (p_end, (p_end - cur.y[n]) / cur.t[n]))
            .filter(|&(_, to_end)| to_end > 0.0);
        let landing = ahead.filter(|&(_, to_end)| to_end < self.ds);
        let ds = landing.map_or(self.ds, |(_, to_end)| to_end);
        let step = self.step;
        let attempt = self
            .attempt_step(&cur, ds, ahead, landing)
            .and_then(|next| Ok((self.examine_turn(&cur, &next, ds)?, next)));
        let (turn, mut next) = match attempt {
            Ok(done) => done,
            Err(e) => return self.reject_step(&cur, ds, step, e),
        };
        self.step += 1;
        if let Err(e) = self.advance(&cur, &mut next, ds, turn) {
            self.fail(e);
            return self.step();
        }
        let p = next.y[n];
        let out_of_bounds = p < self.params.p_min || p > self.params.p_max;
        let easy = next.iterations <= self.params.easy_iterations;
        // After an easy step the step grows by `grow`, or faster where the tangent has
        // barely turned (up to `grow_max`, aiming at a turn of max_turn / 4 per step):
        // out of a tight bend of the branch the steps recover in a few steps, not
        // dozens.
        let turn = self.dot(&next.t, &cur.t).clamp(-1.0, 1.0).acos();
        let by_turn = 0.25 * self.params.max_turn / turn.max(1e-12);
        self.cur = Some(next);
        if out_of_bounds {
            self.finish(StopReason::ParameterBound);
        } else if easy {
            let g = by_turn.clamp(self.params.grow, self.params.grow_max.max(self.params.grow));
            self.ds = (self.ds * g).min(self.params.ds_max);
        }
        self.step()
    }

    /// The corrected point of a step of length `ds` from `cur`, landing on p_end where
    /// `landing` says so, with its tangent; an error where the corrector fails, the
    /// tangent turns by more than `max_turn`, or a regular step passes the p_end it was
    /// `ahead` of. (Where the branch's slope dp/ds grows along the step, the tangent's
    /// estimate of the length to p_end is too long and a regular step can pass p_end:
    /// such a step is cut like a failed one, until it stops short of p_end and a later
    /// one lands; a forced landing at the estimated length can loop, its corrector failing
    /// and the cut step passing p_end again. Where the tangent points away from p_end, the branch turned within the
    /// step: it is a regular one.)
    fn attempt_step(
        &mut self,
        cur: &State,
        ds: f64,
        ahead: Option<(f64, f64)>,
        landing: Option<(f64, f64)>,
    ) -> Result<State> {
        let n = self.n;
        let mut guess = &cur.y + &cur.t * ds;
        if let Some((p_end, _)) = landing {
            guess[n] = p_end;
        }
        let max_turn = self.params.max_turn;
        let (y, jac, it) = self.correct(
            guess,
            &cur.y,
            &cur.t,
            ds,
            Some(max_turn),
            landing.map(|(p_end, _)| p_end),
        )?;
        let t = self.tangent(&jac, &cur.t)?;
        let turn = self.dot(&t, &cur.t).clamp(-1.0, 1.0).acos();
        if turn > max_turn {
            return Err(ContinuationError::TangentTurned {
                p: y[n],
                ds,
                turn,
                max_turn,
            }
            .into());
        }
        match ahead {
            Some((pe, _)) if landing.is_none() && (y[n] - pe) * (cur.y[n] - pe) < 0.0 => {
                Err(ContinuationError::PassedLanding {
                    p: cur.y[n],
                    ds,
                    p_end: pe,
                    reached: y[n],
                }
                .into())
            }
            _ => Ok(State {
                y,
                t,
                iterations: it,
            }),
        }
    }

    /// A failed step of length `ds` from `cur` (the `step`-th): the step is cut, a turn
    /// too large by about the factor it exceeds max_turn by (the turn grows like the
    /// step, between shrink and shrink^2), any other failure by shrink; below ds_min the
    /// continuation fails.
    fn reject_step(&mut self, cur: &State, ds: f64, step: usize, e: Error) -> Event {
        let n = self.n;
        self.ds = ds
            * match &e {
                Error::Continuation(ContinuationError::TangentTurned { turn, .. }) => {
                    (self.params.max_turn / turn)
                        .clamp(self.params.shrink.powi(2), self.params.shrink)
                }
                _ => self.params.shrink,
            };
        if self.ds < self.params.ds_min {
            self.fail(
                ContinuationError::StepBelowMinimum {
                    step: step + 1,
                    p: cur.y[n],
                    ds_min: self.params.ds_min,
                    last: Box::new(e.clone()),
                }
                .into(),
            );
        }
        Event::Rejected {
            p: cur.y[n],
            ds,
            reason: e,
        }
    }

    /// The turn of the step from `cur` to `next` (its tangent's p component changed
    /// sign), examined before `next` is accepted (the problem's equations are still the
    /// step's): None without one (or with detection off); a fold where the located turn
    /// passes its spectrum's fold test ([`Spectrum::fold_check`]; a problem without a
    /// spectrum, or a fold only bracketed, is taken at its word); the branch's end where
    /// the turn is one ([`ContinuationProblem::end_of_branch`], e.g. orbits collapsing
    /// at a Hopf point turn there); an unconfirmed fold where its location failed. A turn
    /// that fails the fold test is an error ([`ContinuationError::FalseTurn`]): the step
    /// is cut like a failed one.
    fn examine_turn(&mut self, cur: &State, next: &State, ds: f64) -> Result<Option<Turn>> {
        let n = self.n;
        if !self.params.detect || cur.t[n] == 0.0 || cur.t[n].signum() == next.t[n].signum() {
            return Ok(None);
        }
        let after = self.points.len() - 1;
        let pa = self.points[after].clone();
        let pb = self.point(next, ds)?;
        let sp = match self.params.fold_location {
            FoldLocation::Bracket => {
                return Ok(Some(Turn::Fold(fold_bracket(&pa, &pb, after), pb)));
            }
            FoldLocation::Solve => {
                let opts = FoldOptions {
                    residual_tol: self.params.newton_tol,
                    param_scale: self.params.param_scale,
                    ..FoldOptions::default()
                };
                match self.locate_fold(&pa, &pb, after, &opts) {
                    Ok(sp) => sp,
                    Err(e) => {
                        let unconfirmed = Unconfirmed {
                            kind: SpecialKind::Fold,
                            after,
                            p: pa.p,
                            reason: e.to_string(),
                        };
                        return Ok(Some(Turn::Unconfirmed(unconfirmed, pb)));
                    }
                }
            }
        };
        let u = DVector::from_column_slice(&sp.u);
        if let Some(end) = self.problem.end_of_branch(&u, sp.p, &next.t, ds)? {
            return Ok(Some(Turn::End(end, pb)));
        }
        match sp.spectrum.as_ref().map(Spectrum::fold_check) {
            Some(Err(reason)) => Err(ContinuationError::FalseTurn {
                p: cur.y[n],
                ds,
                at: sp.p,
                reason,
            }
            .into()),
            _ => Ok(Some(Turn::Fold(sp, pb))),
        }
    }

    /// Accepts `next` after `cur` with its examined `turn`: its point, the special points
    /// between them, the events, and the branch's end if it ends there.
    fn advance(
        &mut self,
        cur: &State,
        next: &mut State,
        ds: f64,
        turn: Option<Turn>,
    ) -> Result<()> {
        self.accept(next)?;
        let after = self.points.len() - 1;
        let mut found = Vec::new();
        let mut end = None;
        let point = match turn {
            None => self.point(next, ds)?,
            Some(turn) => {
                // The spectrum does not depend on the phase reference; the tangent may.
                let (mut pb, kept) = match turn {
                    Turn::Fold(sp, pb) => (pb, Some(sp)),
                    Turn::Unconfirmed(u, pb) => {
                        self.unconfirmed.push(u);
                        (pb, None)
                    }
                    Turn::End(e, pb) => {
                        end = Some(e);
                        (pb, None)
                    }
                };
                pb.tangent = next.t.as_slice().to_vec();
                found.extend(kept);
                pb
            }
        };
        if self.params.detect && end.is_none() {
            let last = self.points[after].clone();
            self.detect(cur, ds, &last, &point, after, &mut found);
        }
        let values = self.user_values(next, &point);
        // `locate` needs `&mut self`: the tests are taken out while it runs.
        let tests = std::mem::take(&mut self.tests);
        for (k, test) in tests.iter().enumerate() {
            let (ga, gb) = (self.test_values[k], values[k]);
            if ga.is_finite() && gb.is_finite() && ga != 0.0 && ga.signum() != gb.signum() {
                let g = |y: &DVector<f64>, t: &DVector<f64>, s: &Option<Spectrum>| {
                    test.value(y.as_slice(), t.as_slice(), s.as_ref())
                };
                let kind = SpecialKind::User(k);
                match self.locate(cur, ds, ga, gb, kind, &g, after) {
                    Ok(sp) => found.push(sp),
                    Err(e) => self.unconfirmed.push(Unconfirmed {
                        kind,
                        after,
                        p: cur.y[self.n],
                        reason: e.to_string(),
                    }),
                }
            }
        }
        self.tests = tests;
        self.test_values = values;
        for sp in found {
            self.special.push(sp);
            self.pending
                .push_back(Event::Special(self.special.len() - 1));
        }
        self.points.push(point);
        self.pending
            .push_back(Event::Accepted(self.points.len() - 1));
        if end.is_none() {
            let (u, p) = self.split(&next.y);
            end = self.problem.end_of_branch(&u, p, &next.t, ds)?;
        }
        if let Some(BranchEnd { reason, special }) = end {
            if let Some(mut sp) = special {
                sp.after = self.points.len() - 1;
                self.special.push(sp);
                self.pending
                    .push_back(Event::Special(self.special.len() - 1));
            }
            self.finish(reason);
        }
        Ok(())
    }

    /// Continues from the solution (u0, p0) in the direction `direction` until the
    /// continuation finishes; `observer` sees every accepted point and may stop the run
    /// by returning `ControlFlow::Break(())` (an observer returning `()` never stops it;
    /// the branch then ends with `StopReason::Stopped`). A failure after the first point
    /// ends the branch with `StopReason::Failed`, which holds the error; only a first
    /// point that does not converge is an error.
    pub fn run<R: Proceed>(
        mut self,
        u0: &DVector<f64>,
        p0: f64,
        direction: Option<&DVector<f64>>,
        observer: &mut dyn FnMut(&BranchPoint) -> R,
    ) -> Result<Branch> {
        if observer(self.start(u0, p0, direction)?).stops() {
            self.stop();
        }
        loop {
            match self.step() {
                Event::Accepted(i) => {
                    if observer(&self.points[i]).stops() {
                        self.stop();
                    }
                }
                Event::Finished(_) => break,
                Event::Special(_) | Event::Rejected { .. } => {}
            }
        }
        Ok(self.into_branch())
    }

    /// The problem, with the equations of the last accepted point (e.g. its phase
    /// reference): a copy can solve for a bracketed fold elsewhere
    /// ([`super::solve_fold_in_step`]).
    pub fn problem(&self) -> &P {
        self.problem
    }

    /// The branch computed so far.
    pub fn into_branch(self) -> Branch {
        Branch {
            points: self.points,
            special_points: self.special,
            unconfirmed: self.unconfirmed,
            stop_reason: self.finished.unwrap_or(StopReason::Stopped),
        }
    }

    /// The spectral special points between two accepted neighbours (from `a`, the
    /// state of `pa`, by a step `ds` to `pb`), confirmed ([`SpectralTest::confirm`]) into
    /// `found` or recorded as unconfirmed.
    fn detect(
        &mut self,
        a: &State,
        ds: f64,
        pa: &BranchPoint,
        pb: &BranchPoint,
        after: usize,
        found: &mut Vec<SpecialPoint>,
    ) {
        let (Some(sa), Some(sb)) = (&pa.spectrum, &pb.spectrum) else {
            return;
        };
        for &test in spectral_tests(sa.kind) {
            if test.count(sa) == test.count(sb) {
                continue;
            }
            let (ga, gb) = (test.value(sa), test.value(sb));
            if !(ga.is_finite() && gb.is_finite() && ga.signum() != gb.signum()) {
                continue;
            }
            let kind = test.kind();
            let f = move |_: &DVector<f64>, _: &DVector<f64>, s: &Option<Spectrum>| {
                s.as_ref().map_or(f64::NAN, |s| test.value(s))
            };
            let located = self.locate(a, ds, ga, gb, kind, &f, after).and_then(|sp| {
                let spectrum = sp.spectrum.as_ref().expect("a located point's spectrum");
                test.confirm(spectrum, sp.test_value)
                    .map(|()| sp.clone())
                    .map_err(|reason| Error::Recorded(format!("at p = {}: {reason}", sp.p)))
            });
            match located {
                Ok(sp) => found.push(sp),
                Err(e) => self.unconfirmed.push(Unconfirmed {
                    kind,
                    after,
                    p: pa.p,
                    reason: e.to_string(),
                }),
            }
        }
    }

    /// The fold that the step from `a` to `b` (neighbours on a branch of this
    /// continuation's problem, whose tangents' p components have opposite signs; `after`
    /// is the index of `a`) brackets, located as the continuation locates its folds with
    /// `FoldLocation::Solve`: solved for with `opts` ([`super::solve_fold_in_step`]), or,
    /// where that fails or lands outside the step, by Brent's method on the tangent's p
    /// component in the arclength from `a`, which stays on the step (its corrector at
    /// this continuation's parameters), and the fold system solved again from Brent's
    /// point ([`super::polish_fold_in_step`]; Brent's own point where that fails or
    /// leaves the step). The points may come from another trace of the
    /// same branch, e.g. at looser tolerances: this is how a caller locates a fold that
    /// a trace only bracketed (`FoldLocation::Bracket`).
    pub fn locate_fold(
        &mut self,
        a: &BranchPoint,
        b: &BranchPoint,
        after: usize,
        opts: &FoldOptions,
    ) -> Result<SpecialPoint> {
        let n = self.n;
        match solve_fold_in_step(self.problem, a, b, after, opts) {
            Ok(sp) => Ok(sp),
            Err(_) => {
                let state = State {
                    y: a.joined(),
                    t: DVector::from_column_slice(&a.tangent),
                    iterations: a.newton_iterations,
                };
                let fold_test = |_: &DVector<f64>, t: &DVector<f64>, _: &Option<Spectrum>| t[n];
                let brent = self.locate(
                    &state,
                    b.step_size,
                    a.tangent[n],
                    b.tangent[n],
                    SpecialKind::Fold,
                    &fold_test,
                    after,
                )?;
                // Brent's point is as accurate as its corrector; the fold system from there
                // gives the fold's last digits where it stays on the step.
                Ok(polish_fold_in_step(self.problem, a, b, &brent, opts).unwrap_or(brent))
            }
        }
    }

    /// Brent's method in the arclength from `a` for a zero of the test function `g`.
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &mut self,
        a: &State,
        ds: f64,
        ga: f64,
        gb: f64,
        kind: SpecialKind,
        g: &TestFn<'_>,
        after: usize,
    ) -> Result<SpecialPoint> {
        let n = self.n;
        let needs_spectrum = kind != SpecialKind::Fold;
        let mut history: Vec<f64> = Vec::new();
        let s_star = brent(
            |s| {
                let (y, jac, _) = self.correct(&a.y + &a.t * s, &a.y, &a.t, s, None, None)?;
                let t = self.tangent(&jac, &a.t)?;
                let spectrum = if needs_spectrum {
                    let (u, p) = self.split(&y);
                    self.problem.spectrum(&u, p)?
                } else {
                    None
                };
                let value = g(&y, &t, &spectrum);
                history.push(y[n]);
                Ok(value)
            },
            0.0,
            ds,
            ga,
            gb,
            1e-13 * ds,
        )
        .map_err(|e| ContinuationError::Locate {
            kind: format!("{kind:?}"),
            step: after + 1,
            p: a.y[n],
            source: Box::new(e),
        })?;
        // Make sure the returned data belong to s_star (Brent's last evaluation may not).
        let (y, jac, _) = self.correct(&a.y + &a.t * s_star, &a.y, &a.t, s_star, None, None)?;
        let (u, p) = self.split(&y);
        let spectrum = self.problem.spectrum(&u, p)?;
        let t = self.tangent(&jac, &a.t)?;
        let value = g(&y, &t, &spectrum);
        let k = history.len();
        let p_uncertainty = if k >= 2 {
            (history[k - 1] - history[k - 2]).abs()
        } else {
            f64::NAN
        };
        Ok(SpecialPoint {
            kind,
            p,
            period: self.problem.period_of(u.as_slice()),
            u: u.as_slice().to_vec(),
            spectrum,
            after,
            test_value: value,
            p_uncertainty,
            located_by: LocateMethod::Brent,
        })
    }
}

/// What an observer of [`Continuation::run`] returns: `()` (go on) or a
/// `ControlFlow<()>` whose `Break` stops the run after the point it saw.
pub trait Proceed {
    /// Whether the run stops here.
    fn stops(&self) -> bool;
}

impl Proceed for () {
    fn stops(&self) -> bool {
        false
    }
}

impl Proceed for std::ops::ControlFlow<()> {
    fn stops(&self) -> bool {
        self.is_break()
    }
}

/// Shorthand: continue `problem` from (u0, p0); see [`Continuation::run`].
pub fn continuation<P: ContinuationProblem, R: Proceed>(
    problem: &mut P,
    u0: &DVector<f64>,
    p0: f64,
    direction: Option<&DVector<f64>>,
    params: ContinuationParams,
    observer: &mut dyn FnMut(&BranchPoint) -> R,
) -> Result<Branch> {
    Continuation::new(problem, params)?.run(u0, p0, direction, observer)
}
