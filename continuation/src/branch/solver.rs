//! Pseudo-arclength continuation: tangent predictor, Newton corrector on the bordered
//! system, adaptive steps, and detection of special points between accepted points.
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

use super::data::{Branch, BranchPoint, SpecialKind, SpecialPoint, StopReason};
use super::detect::spectral_tests;
use super::params::ContinuationParams;
use super::problem::{ContinuationProblem, Spectrum};
use crate::error::{Error, Result};
use crate::roots::brent;
use nalgebra::{DMatrix, DVector};

/// A test function of (y, tangent, spectrum) whose zero is a special point.
type TestFn = dyn Fn(&DVector<f64>, &DVector<f64>, &Option<Spectrum>) -> f64;

/// A solution on the branch with its tangent and Newton count.
#[derive(Debug, Clone)]
struct State {
    y: DVector<f64>,
    t: DVector<f64>,
    iterations: usize,
}

/// Runs a continuation. See the module documentation; `observer` sees every accepted point.
pub struct Continuation<'a, P: ContinuationProblem> {
    problem: &'a mut P,
    params: ContinuationParams,
    w: DVector<f64>,
    n: usize,
}

impl<'a, P: ContinuationProblem> Continuation<'a, P> {
    /// A continuation of `problem` with `params`.
    pub fn new(problem: &'a mut P, params: ContinuationParams) -> Result<Self> {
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
        if !(params.ds > 0.0
            && params.ds_min > 0.0
            && params.ds_min <= params.ds
            && params.ds <= params.ds_max)
        {
            return Err(Error::InvalidArgument(format!(
                "continuation steps must satisfy 0 < ds_min <= ds <= ds_max (ds_min {}, ds {}, ds_max {})",
                params.ds_min, params.ds, params.ds_max
            )));
        }
        let mut w = DVector::zeros(n + 1);
        for i in 0..n {
            w[i] = 1.0 / (scales[i] * scales[i]);
        }
        w[n] = 1.0 / (params.param_scale * params.param_scale);
        Ok(Self {
            problem,
            params,
            w,
            n,
        })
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

    /// Newton on R(u, p) = 0, <y - base, t_base>_W = s, from `guess`.
    fn correct(
        &mut self,
        guess: DVector<f64>,
        base: &DVector<f64>,
        t_base: &DVector<f64>,
        s: f64,
    ) -> Result<(DVector<f64>, DMatrix<f64>, usize)> {
        let n = self.n;
        let mut y = guess;
        let mut r = DVector::zeros(n);
        let mut jac = DMatrix::zeros(n, n + 1);
        let wt = t_base.component_mul(&self.w);
        for it in 0..=self.params.newton_max_iter {
            let (u, p) = self.split(&y);
            self.problem
                .check_iterate(&u, p)
                .map_err(|reason| Error::ContinuationFailed {
                    step: 0,
                    p,
                    ds: s,
                    reason,
                })?;
            self.problem.residual_jacobian(&u, p, &mut r, &mut jac)?;
            let arc = self.dot(&(&y - base), t_base) - s;
            let res = r.amax().max(arc.abs());
            if !res.is_finite() {
                return Err(Error::NewtonDiverged {
                    iterations: it,
                    residual: res,
                    tolerance: self.params.newton_tol,
                });
            }
            if res <= self.params.newton_tol {
                return Ok((y, jac, it));
            }
            if it == self.params.newton_max_iter {
                return Err(Error::NewtonDiverged {
                    iterations: it,
                    residual: res,
                    tolerance: self.params.newton_tol,
                });
            }
            let mut a = DMatrix::zeros(n + 1, n + 1);
            a.view_mut((0, 0), (n, n + 1)).copy_from(&jac);
            a.row_mut(n).copy_from(&wt.transpose());
            let mut rhs = DVector::zeros(n + 1);
            rhs.rows_mut(0, n).copy_from(&r);
            rhs[n] = arc;
            let dy = a.lu().solve(&rhs).ok_or(Error::SingularJacobian {
                iteration: it,
                residual: res,
            })?;
            y -= &dy;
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

    /// The unit tangent at a point with Jacobian `jac`, oriented like `t_old`.
    fn tangent(&self, jac: &DMatrix<f64>, t_old: &DVector<f64>) -> Result<DVector<f64>> {
        let n = self.n;
        let mut a = DMatrix::zeros(n + 1, n + 1);
        a.view_mut((0, 0), (n, n + 1)).copy_from(jac);
        a.row_mut(n)
            .copy_from(&t_old.component_mul(&self.w).transpose());
        let mut rhs = DVector::zeros(n + 1);
        rhs[n] = 1.0;
        let t = a.lu().solve(&rhs).ok_or(Error::SingularJacobian {
            iteration: 0,
            residual: 0.0,
        })?;
        let norm = self.dot(&t, &t).sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(Error::SingularJacobian {
                iteration: 0,
                residual: 0.0,
            });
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

    /// Continues from the solution (u0, p0) in the direction `direction` (a guess of the
    /// tangent (du, dp); `None` means increasing p).
    pub fn run(
        mut self,
        u0: &DVector<f64>,
        p0: f64,
        direction: Option<&DVector<f64>>,
        observer: &mut dyn FnMut(&BranchPoint),
    ) -> Result<Branch> {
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
        let (y, jac, iterations) =
            self.correct(y0.clone(), &y0, &e_p, 0.0)
                .map_err(|e| Error::ContinuationFailed {
                    step: 0,
                    p: p0,
                    ds: 0.0,
                    reason: format!("the initial point does not converge: {e}"),
                })?;
        let t = self.tangent(&jac, &t_guess)?;
        let mut cur = State { y, t, iterations };
        self.accept(&mut cur)?;
        let first = self.point(&cur, 0.0)?;
        observer(&first);
        let mut points = vec![first];
        let mut special = Vec::new();
        let mut ds = self.params.ds;
        let mut stop_reason = StopReason::MaxSteps;
        let mut step = 0;
        while step < self.params.max_steps {
            let guess = &cur.y + &cur.t * ds;
            let attempt = self
                .correct(guess, &cur.y, &cur.t, ds)
                .and_then(|(y, jac, it)| {
                    let t = self.tangent(&jac, &cur.t)?;
                    let turn = self.dot(&t, &cur.t).clamp(-1.0, 1.0).acos();
                    if turn > self.params.max_turn {
                        return Err(Error::ContinuationFailed {
                            step,
                            p: y[n],
                            ds,
                            reason: format!(
                                "the tangent turned by {turn:.3} rad > max_turn {}",
                                self.params.max_turn
                            ),
                        });
                    }
                    Ok(State {
                        y,
                        t,
                        iterations: it,
                    })
                });
            let next = match attempt {
                Ok(next) => next,
                Err(e) => {
                    ds *= self.params.shrink;
                    if ds < self.params.ds_min {
                        return Err(Error::ContinuationFailed {
                            step: step + 1,
                            p: cur.y[n],
                            ds,
                            reason: format!(
                                "step size fell below ds_min = {}; last failure: {e}",
                                self.params.ds_min
                            ),
                        });
                    }
                    continue;
                }
            };
            step += 1;
            let mut next = next;
            self.accept(&mut next)?;
            let p = next.y[n];
            let point = self.point(&next, ds)?;
            if self.params.detect {
                let found = self.detect(
                    &cur,
                    &next,
                    ds,
                    points.last().expect("a first point"),
                    &point,
                    points.len() - 1,
                )?;
                let fold = found.iter().any(|s| s.kind == SpecialKind::Fold);
                special.extend(found);
                if fold && self.params.stop_at_fold {
                    observer(&point);
                    points.push(point);
                    stop_reason = StopReason::Fold;
                    break;
                }
            }
            observer(&point);
            points.push(point);
            let out_of_bounds = p < self.params.p_min || p > self.params.p_max;
            cur = next;
            if out_of_bounds {
                stop_reason = StopReason::ParameterBound;
                break;
            }
            if cur.iterations <= self.params.easy_iterations {
                ds = (ds * self.params.grow).min(self.params.ds_max);
            }
        }
        Ok(Branch {
            points,
            special_points: special,
            stop_reason,
        })
    }

    /// Special points between two accepted neighbours.
    fn detect(
        &mut self,
        a: &State,
        b: &State,
        ds: f64,
        pa: &BranchPoint,
        pb: &BranchPoint,
        after: usize,
    ) -> Result<Vec<SpecialPoint>> {
        let n = self.n;
        let mut found = Vec::new();
        if a.t[n].signum() != b.t[n].signum() && a.t[n] != 0.0 {
            let sp = self.locate(
                a,
                ds,
                a.t[n],
                b.t[n],
                SpecialKind::Fold,
                &|_, t, _| t[t.len() - 1],
                after,
            )?;
            found.push(sp);
        }
        if let (Some(sa), Some(sb)) = (&pa.spectrum, &pb.spectrum) {
            for test in spectral_tests(sa.kind) {
                if test.count(sa) != test.count(sb) {
                    let (ga, gb) = (test.value(sa), test.value(sb));
                    if ga.is_finite() && gb.is_finite() && ga.signum() != gb.signum() {
                        let kind = test.kind();
                        let f = move |_: &DVector<f64>, _: &DVector<f64>, s: &Option<Spectrum>| {
                            s.as_ref().map_or(f64::NAN, |s| test.value(s))
                        };
                        found.push(self.locate(a, ds, ga, gb, kind, &f, after)?);
                    }
                }
            }
        }
        Ok(found)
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
        g: &TestFn,
        after: usize,
    ) -> Result<SpecialPoint> {
        let n = self.n;
        let needs_spectrum = kind != SpecialKind::Fold;
        let mut history: Vec<f64> = Vec::new();
        let s_star = brent(
            |s| {
                let (y, jac, _) = self.correct(&a.y + &a.t * s, &a.y, &a.t, s)?;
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
        .map_err(|e| Error::ContinuationFailed {
            step: after + 1,
            p: a.y[n],
            ds,
            reason: format!("locating a {kind:?}: {e}"),
        })?;
        // Make sure the returned data belong to s_star (Brent's last evaluation may not).
        let (y, jac, _) = self.correct(&a.y + &a.t * s_star, &a.y, &a.t, s_star)?;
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
            u: u.as_slice().to_vec(),
            spectrum,
            after,
            test_value: value,
            p_uncertainty,
        })
    }
}

/// Shorthand: continue `problem` from (u0, p0); see [`Continuation::run`].
pub fn continuation<P: ContinuationProblem>(
    problem: &mut P,
    u0: &DVector<f64>,
    p0: f64,
    direction: Option<&DVector<f64>>,
    params: ContinuationParams,
    observer: &mut dyn FnMut(&BranchPoint),
) -> Result<Branch> {
    Continuation::new(problem, params)?.run(u0, p0, direction, observer)
}
