//! Folds (limit points) solved for directly: Newton on the minimally augmented system of
//! any [`ContinuationProblem`] R(u, p) = 0, the formulation of MatCont's LP and LPC curves
//! and BifurcationKit's `FoldProblemMinimallyAugmented`.
//!
//! With A = dR/du (N x N) and borders b, c, the bordered system
//!
//! ```text
//! [ A    b ] [ w ]   [ 0 ]          [ A^T  c ] [ w* ]   [ 0 ]
//! [ c^T  0 ] [ g ] = [ 1 ]          [ b^T  0 ] [ g  ] = [ 1 ]
//! ```
//!
//! defines the scalar g(u, p), which vanishes exactly where A is singular; w and w* are
//! then its right and left null vectors. The fold is the solution of the N + 1 equations
//! R(u, p) = 0, g(u, p) = 0 in the N + 1 unknowns (u, p). The bordered matrix stays
//! regular at the fold as long as b has a component along w* and c along w; the borders
//! start as b = dR/dp (which the fold's transversality condition keeps out of the range
//! of A) and c = the branch tangent, and are replaced by the computed null vectors after
//! each solve, so a warm start of a nearby fold inherits good ones.
//!
//! The Newton matrix needs the gradient of g, g_z = -w*^T (dA/dz) w for z in (u, p). By
//! the symmetry of second derivatives, the row vector w*^T (dA/dz) w over all z is the
//! derivative of w*^T [dR/du | dR/dp] in the direction (w, 0), which this module takes by
//! a forward difference of the problem's own Jacobian, from the iterate's Jacobian to one
//! more evaluation at u + e w: two Jacobian evaluations per iteration. For shooting that
//! is one more integration of the variational equations, which is what "differencing the
//! variational flow" costs; analytic second-order variational equations would add
//! N^2 (N + 1) components to every integration for the same row vector. The difference
//! step h is at most `fd_step` in the scaled norm of the problem's unknowns: the
//! truncation error is O(h) and the rounding error O(tol / h) for an integrator of
//! tolerance tol, so the first step, `fd_step` = 1e-4, puts both near 1e-4 relative for
//! a tolerance of 1e-9. From the second iteration on h follows the error Newton
//! is expected to leave (the last update times the last contraction, down to
//! fd_step / 100), so that the gradient's error shrinks with the updates and the
//! convergence stays quadratic. An error in the gradient only slows Newton down; it does
//! not move the solution, which R = 0 and g = 0 alone define, so a central difference
//! (one evaluation more per iteration) buys nothing (docs/decisions.md).
//!
//! The same directional derivative gives the curvature of the branch at the fold (to
//! the difference's O(fd_step) relative),
//! p'' = -w*^T R_uu[w, w] / (w*^T R_p) for the unit null vector w: a fold with p'' > 0 is
//! a local minimum of p along the branch, one with p'' < 0 a local maximum, and a
//! nonzero p'' is what makes it a fold (the branch turns there) rather than an inflection.

use super::data::{BranchPoint, LocateMethod, SpecialKind, SpecialPoint};
use super::problem::ContinuationProblem;
use crate::error::{Error, FoldError, Result};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// The fold solver's error estimate takes the quadratic model of Newton's convergence
/// (the error left is theta^2 of the last update, theta the contraction of the last two
/// updates) only where theta is below the inverse of this, and then with this safety
/// factor, 10 theta^2; the linear model (theta of the update) otherwise. Near quadratic
/// convergence the linear model overestimates the error by 1/theta and costs a Newton
/// iteration that the quadratic one does not (docs/decisions.md).
const QUADRATIC_SAFETY: f64 = 10.0;

/// Tolerances and limits of the fold solver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FoldOptions {
    /// Converged when max |R| is at most this ...
    pub residual_tol: f64,
    /// ... and the error of p left after the last Newton update is at most this
    /// (absolute; estimated from the update and the contraction rate of the last two
    /// updates, see [`QUADRATIC_SAFETY`]) ...
    pub p_tol: f64,
    /// ... and likewise for every unknown, relative to its scale.
    pub u_tol: f64,
    /// Largest number of Newton iterations.
    pub max_iter: usize,
    /// Largest step of the forward difference for the gradient of g, in the scaled norm
    /// (the first iteration's; later ones follow Newton's expected error down to a
    /// hundredth of it).
    pub fd_step: f64,
    /// An update larger than this in the scaled max-norm of (u, p) (p scaled by
    /// `param_scale`) is cut to this length: a guard against a wild first step from a
    /// poor guess.
    pub max_step: f64,
    /// The parameter's scale in that norm.
    pub param_scale: f64,
    /// [`solve_fold_in_step`]: how far beyond the step's ends in p (relative to |p|) the
    /// fold may lie and still count as the step's extreme: the accuracy of the step's
    /// points, which may come from a looser trace than the solve.
    pub step_slack: f64,
}

impl Default for FoldOptions {
    fn default() -> Self {
        Self {
            residual_tol: 1e-10,
            p_tol: 1e-10,
            u_tol: 1e-8,
            max_iter: 12,
            fd_step: 1e-4,
            max_step: f64::MAX,
            param_scale: 1.0,
            step_slack: 1e-9,
        }
    }
}

/// The borders of the bordered system (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldBorders {
    /// The column border b (length N), close to the left null vector.
    pub b: Vec<f64>,
    /// The row border c (length N), close to the right null vector.
    pub c: Vec<f64>,
}

/// One Newton iteration of the fold solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FoldIteration {
    /// max |R| at the iterate.
    pub residual: f64,
    /// The fold function g at the iterate.
    pub fold_function: f64,
    /// |dp| of the update that followed.
    pub dp: f64,
    /// Scaled max-norm of the update of u that followed.
    pub du: f64,
}

/// A solved fold as plain data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldSolution {
    /// The unknowns at the fold.
    pub u: Vec<f64>,
    /// The parameter at the fold.
    pub p: f64,
    /// max |R| there.
    pub residual: f64,
    /// The fold function g there (zero up to the solver's accuracy).
    pub fold_function: f64,
    /// The right null vector of dR/du, of unit scaled norm: the branch tangent there.
    pub null_vector: Vec<f64>,
    /// The left null vector, with w*^T dR/dp = 1.
    pub left_null_vector: Vec<f64>,
    /// p'' along the branch in the scaled arclength (see the module documentation):
    /// positive at a local minimum of p, negative at a local maximum. Measured at the
    /// last iterate before the solution.
    pub curvature: f64,
    /// Borders for the next solve of a nearby fold (the null vectors found here).
    pub borders: FoldBorders,
    /// Every iteration, for the convergence history.
    pub history: Vec<FoldIteration>,
}

impl FoldSolution {
    /// Newton iterations taken.
    pub fn iterations(&self) -> usize {
        self.history.len()
    }
}

/// Borders for a first solve: b = dR/dp and c = `tangent` (the u part of the branch
/// tangent, or any vector close to the null vector), both normalized.
pub fn initial_borders<P: ContinuationProblem>(
    problem: &mut P,
    u: &DVector<f64>,
    p: f64,
    tangent: &[f64],
) -> Result<FoldBorders> {
    let n = problem.dim();
    let mut r = DVector::zeros(n);
    let mut jac = DMatrix::zeros(n, n + 1);
    problem.residual_jacobian(u, p, &mut r, &mut jac)?;
    let unit = |v: Vec<f64>| {
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v.into_iter().map(|x| x / norm).collect::<Vec<f64>>()
    };
    Ok(FoldBorders {
        b: unit(jac.column(n).iter().copied().collect()),
        c: unit(tangent[..n].to_vec()),
    })
}

/// The bordered solves at one point: (w, w*, g), w with c^T w = 1 and w* with b^T w* = 1.
fn null_vectors(
    a: &DMatrix<f64>,
    borders: &FoldBorders,
) -> Option<(DVector<f64>, DVector<f64>, f64)> {
    let n = a.nrows();
    let mut m = DMatrix::zeros(n + 1, n + 1);
    m.view_mut((0, 0), (n, n)).copy_from(a);
    for i in 0..n {
        m[(i, n)] = borders.b[i];
        m[(n, i)] = borders.c[i];
    }
    let mut e = DVector::zeros(n + 1);
    e[n] = 1.0;
    let lu = m.clone().lu();
    let right = lu.solve(&e)?;
    let left = m.transpose().lu().solve(&e)?;
    if !(right.iter().all(|x| x.is_finite()) && left.iter().all(|x| x.is_finite())) {
        return None;
    }
    Some((
        right.rows(0, n).into_owned(),
        left.rows(0, n).into_owned(),
        right[n],
    ))
}

/// Solves for the fold of `problem` from the guess (u, p), with `borders` (from
/// [`initial_borders`] or a previous [`FoldSolution`]). Each iteration costs two
/// evaluations of the problem's Jacobian (see the module documentation). The problem's
/// `check_iterate` guards every iterate.
pub fn solve_fold<P: ContinuationProblem>(
    problem: &mut P,
    u: &DVector<f64>,
    p: f64,
    borders: &FoldBorders,
    opts: &FoldOptions,
) -> Result<FoldSolution> {
    let n = problem.dim();
    if u.len() != n || borders.b.len() != n || borders.c.len() != n {
        return Err(Error::InvalidArgument(format!(
            "fold solver: {} unknowns and borders of {} and {} for a problem of {n}",
            u.len(),
            borders.b.len(),
            borders.c.len()
        )));
    }
    let scales = problem.scales();
    let mut borders = borders.clone();
    let (mut u, mut p) = (u.clone(), p);
    let mut r = DVector::zeros(n);
    let mut jac = DMatrix::zeros(n, n + 1);
    let mut history: Vec<FoldIteration> = Vec::new();
    let mut curvature = f64::NAN;
    for iteration in 0..=opts.max_iter {
        problem
            .check_iterate(&u, p)
            .map_err(|rejection| FoldError::IterateRejected {
                iteration,
                p,
                rejection,
            })?;
        problem.residual_jacobian(&u, p, &mut r, &mut jac)?;
        let residual = r.amax();
        let a = jac.columns(0, n).into_owned();
        let (w, w_left, g) =
            null_vectors(&a, &borders).ok_or_else(|| singular(iteration, p, "bordered matrix"))?;
        let diverged = || {
            Error::Fold(FoldError::Diverged {
                iterations: iteration,
                p,
                residual,
                fold_function: g,
            })
        };
        if !(residual.is_finite() && g.is_finite()) {
            return Err(diverged());
        }
        let at = Iterate {
            u: &u,
            p,
            r: &r,
            jac: &jac,
            w: &w,
            w_left: &w_left,
            g,
            iteration,
        };
        if converged(&history, residual, opts) {
            return Ok(at.solution(&scales, curvature, history));
        }
        if iteration == opts.max_iter {
            return Err(diverged());
        }
        let (dy, curv) = newton_update(problem, &at, &history, &scales, opts)?;
        curvature = curv;
        let du = dy
            .iter()
            .take(n)
            .zip(scales.iter())
            .map(|(d, s)| (d / s).abs())
            .fold(0.0, f64::max);
        history.push(FoldIteration {
            residual,
            fold_function: g,
            dp: dy[n].abs(),
            du,
        });
        u -= dy.rows(0, n);
        p -= dy[n];
        // The borders follow the null vectors, so that the bordered matrix stays well
        // conditioned however far the guess was.
        borders = FoldBorders {
            b: unit(&w_left),
            c: unit(&w),
        };
    }
    unreachable!("the loop returns at its last iteration")
}

/// One iterate of the fold solver: the point, its residual and Jacobian [R_u | R_p], the
/// right and left null vectors of the bordered system and the fold function g.
struct Iterate<'a> {
    u: &'a DVector<f64>,
    p: f64,
    r: &'a DVector<f64>,
    jac: &'a DMatrix<f64>,
    w: &'a DVector<f64>,
    w_left: &'a DVector<f64>,
    g: f64,
    iteration: usize,
}

impl Iterate<'_> {
    /// The iterate as the fold's solution: the null vectors normalized (w in the scaled
    /// norm, w* with w*^T R_p = 1) and the borders for a next solve.
    fn solution(
        &self,
        scales: &DVector<f64>,
        curvature: f64,
        history: Vec<FoldIteration>,
    ) -> FoldSolution {
        let n = self.u.len();
        let w_norm = scaled_norm(self.w, scales);
        let rp_dot = self.w_left.dot(&self.jac.column(n));
        FoldSolution {
            u: self.u.as_slice().to_vec(),
            p: self.p,
            residual: self.r.amax(),
            fold_function: self.g,
            borders: FoldBorders {
                b: unit(self.w_left),
                c: unit(self.w),
            },
            null_vector: (self.w / w_norm).as_slice().to_vec(),
            left_null_vector: (self.w_left / rp_dot).as_slice().to_vec(),
            curvature,
            history,
        }
    }
}

fn singular(iteration: usize, p: f64, what: &'static str) -> Error {
    Error::Fold(FoldError::Singular { iteration, p, what })
}

/// The norm of `v` with unknown i divided by `scales[i]`.
fn scaled_norm(v: &DVector<f64>, scales: &DVector<f64>) -> f64 {
    v.iter()
        .zip(scales.iter())
        .map(|(x, s)| (x / s).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// `v` divided by its Euclidean norm.
fn unit(v: &DVector<f64>) -> Vec<f64> {
    let s = v.norm();
    v.iter().map(|x| x / s).collect::<Vec<f64>>()
}

/// Whether the error left after the last update is within the tolerances. The error left
/// is the update itself times the contraction theta the last two updates showed
/// (Newton's error estimate; at most 1), and once theta is below 1 / QUADRATIC_SAFETY,
/// times QUADRATIC_SAFETY theta again: the quadratic model e_{k+1} = C e_k^2, with C from
/// the last two updates, leaves theta^2 of the update.
fn converged(history: &[FoldIteration], residual: f64, opts: &FoldOptions) -> bool {
    let Some(h) = history.last() else {
        return false;
    };
    let rate = match history {
        [.., g, _] => {
            let theta = (h.dp.max(h.du) / g.dp.max(g.du)).min(1.0);
            theta * (QUADRATIC_SAFETY * theta).min(1.0)
        }
        _ => 1.0,
    };
    let (dp, du) = (h.dp * rate, h.du * rate);
    dp <= opts.p_tol && du <= opts.u_tol && residual <= opts.residual_tol
}

/// The Newton update dy of (u, p) at `at` on the extended system [R; g], cut to
/// `opts.max_step` (scaled max-norm), and the branch's curvature p'' there. The gradient
/// of g is -w*^T d/de [R_u | R_p](u + e w, p), a forward difference from the iterate's
/// Jacobian whose step follows the error Newton is expected to leave (the last update
/// times the last contraction), so that the difference's O(step) error shrinks with the
/// updates and the convergence stays quadratic.
fn newton_update<P: ContinuationProblem>(
    problem: &mut P,
    at: &Iterate<'_>,
    history: &[FoldIteration],
    scales: &DVector<f64>,
    opts: &FoldOptions,
) -> Result<(DVector<f64>, f64)> {
    let n = at.u.len();
    let (w, w_left, jac) = (at.w, at.w_left, at.jac);
    let w_norm = scaled_norm(w, scales);
    let size = |h: &FoldIteration| h.dp.max(h.du);
    let expected = match history {
        [.., g, h] => size(h) * (size(h) / size(g)).min(1.0),
        _ => opts.fd_step,
    };
    let step = expected.clamp(opts.fd_step * 1e-2, opts.fd_step);
    let eps = step / w_norm;
    let mut rp = DVector::zeros(n);
    let mut jp = DMatrix::zeros(n, n + 1);
    problem.residual_jacobian(&(at.u + w * eps), at.p, &mut rp, &mut jp)?;
    let dj = (&jp - jac) / eps;
    let grad = -(dj.transpose() * w_left);
    // p'' = -w*^T R_uu[w, w] / (w*^T R_p) = (grad_u . w) / (w*^T R_p) for unit w.
    let rp_dot = w_left.dot(&jac.column(n));
    let curvature = grad.rows(0, n).dot(w) / (w_norm * w_norm * rp_dot);
    let mut ext = DMatrix::zeros(n + 1, n + 1);
    ext.view_mut((0, 0), (n, n + 1)).copy_from(jac);
    ext.row_mut(n).copy_from(&grad.transpose());
    let mut rhs = DVector::zeros(n + 1);
    rhs.rows_mut(0, n).copy_from(at.r);
    rhs[n] = at.g;
    let mut dy = ext
        .lu()
        .solve(&rhs)
        .ok_or_else(|| singular(at.iteration, at.p, "extended Newton matrix"))?;
    let size = dy
        .iter()
        .take(n)
        .zip(scales.iter())
        .map(|(d, s)| (d / s).abs())
        .fold((dy[n] / opts.param_scale).abs(), f64::max);
    if !size.is_finite() {
        return Err(singular(at.iteration, at.p, "extended Newton matrix"));
    }
    if size > opts.max_step {
        dy *= opts.max_step / size;
    }
    Ok((dy, curvature))
}

/// The fold that the step from `a` to `b` of a branch brackets (their tangents' p
/// components have opposite signs), located at the linear interpolation only: where the
/// interpolated p component vanishes, with (u, p) interpolated alike. It is not on the
/// branch (`LocateMethod::Bracket`, no spectrum; `p_uncertainty` is the step's width in
/// p); [`solve_fold_in_step`] solves for the fold from the same two points.
pub fn fold_bracket(a: &BranchPoint, b: &BranchPoint, after: usize) -> SpecialPoint {
    let (u, p, _) = interpolate(a, b);
    SpecialPoint {
        kind: SpecialKind::Fold,
        p,
        u,
        spectrum: None,
        period: None,
        after,
        test_value: 0.0,
        p_uncertainty: (b.p - a.p).abs(),
        located_by: LocateMethod::Bracket,
    }
}

/// (u, p, tangent) at the zero of the linearly interpolated p component of the
/// tangents of `a` and `b`.
fn interpolate(a: &BranchPoint, b: &BranchPoint) -> (Vec<f64>, f64, Vec<f64>) {
    let (ta, tb) = (a.tangent[a.u.len()], b.tangent[b.u.len()]);
    let theta = ta / (ta - tb);
    let mix = |x: &[f64], y: &[f64]| -> Vec<f64> {
        x.iter()
            .zip(y)
            .map(|(x, y)| x * (1.0 - theta) + y * theta)
            .collect()
    };
    (
        mix(&a.u, &b.u),
        a.p * (1.0 - theta) + b.p * theta,
        mix(&a.tangent, &b.tangent),
    )
}

/// The norm of the (u, p) vector whose components are `v(0..=n)`, in the scales of the
/// unknowns and `param_scale` for p (the continuation's scaled norm).
fn joined_norm(scales: &[f64], param_scale: f64, v: impl Fn(usize) -> f64) -> f64 {
    let n = scales.len();
    (0..=n)
        .map(|i| (v(i) / if i < n { scales[i] } else { param_scale }).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// (u, p, tangent) at the turn of the cubic Hermite interpolant of the step from `a` to
/// `b` (their points and unit tangents, parametrized by the chord's length in the scaled
/// norm of `scales` and `param_scale`): where its p component is extreme. The fold
/// solver starts there. Where p turns at the fold it lies below (or above) both ends of
/// the step, which the linear interpolation ([`interpolate`]) can never reach, so the
/// cubic's turn starts the solver closer (the test
/// `the_hermite_start_is_closer_than_the_linear_one`). The step's tangents bracket the
/// turn (opposite p components), so the derivative of the cubic's p component, a
/// quadratic, has exactly one zero in (0, 1); where rounding hides it, the linear
/// interpolation is the start.
fn hermite_turn(
    scales: &[f64],
    param_scale: f64,
    a: &BranchPoint,
    b: &BranchPoint,
) -> (Vec<f64>, f64, Vec<f64>) {
    let n = a.u.len();
    let (ya, yb) = (a.joined(), b.joined());
    let h = joined_norm(scales, param_scale, |i| yb[i] - ya[i]);
    let (ta, tb) = (&a.tangent, &b.tangent);
    // p'(s) = qa s^2 + qb s + qc for the Hermite basis on [0, 1].
    let qa = 6.0 * (a.p - b.p) + 3.0 * h * (ta[n] + tb[n]);
    let qb = 6.0 * (b.p - a.p) - h * (4.0 * ta[n] + 2.0 * tb[n]);
    let qc = h * ta[n];
    let inside = |s: f64| (0.0..=1.0).contains(&s).then_some(s);
    let sigma = if qa.abs() <= 1e-12 * (qb.abs() + qc.abs()) {
        inside(-qc / qb)
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        (disc >= 0.0)
            .then(|| {
                // The roots without cancellation: q = -(qb + sign(qb) sqrt(disc)) / 2.
                let q = -0.5 * (qb + qb.signum() * disc.sqrt());
                [q / qa, if q != 0.0 { qc / q } else { f64::NAN }]
            })
            .and_then(|r| inside(r[0]).or_else(|| inside(r[1])))
    };
    let (Some(s), true) = (sigma, h > 0.0 && h.is_finite()) else {
        return interpolate(a, b);
    };
    let (h00, h10, h01, h11) = (
        (1.0 + 2.0 * s) * (1.0 - s).powi(2),
        s * (1.0 - s).powi(2),
        s * s * (3.0 - 2.0 * s),
        s * s * (s - 1.0),
    );
    let (d00, d10, d11) = (
        6.0 * s * (s - 1.0),
        (1.0 - s) * (1.0 - 3.0 * s),
        s * (3.0 * s - 2.0),
    );
    let y: Vec<f64> = (0..=n)
        .map(|i| h00 * ya[i] + h10 * h * ta[i] + h01 * yb[i] + h11 * h * tb[i])
        .collect();
    // y'(s) / h; d01 = -d00.
    let dy: Vec<f64> = (0..=n)
        .map(|i| (d00 * (ya[i] - yb[i])) / h + d10 * ta[i] + d11 * tb[i])
        .collect();
    let norm = joined_norm(scales, param_scale, |i| dy[i]);
    let tangent = dy.iter().map(|x| x / norm).collect();
    (y[..n].to_vec(), y[n], tangent)
}

/// The fold that the step from `a` to `b` of a branch of `problem` brackets (accepted
/// neighbours whose tangents' p components have opposite signs), solved for directly
/// ([`solve_fold`]) from the turn of the step's cubic Hermite interpolant (the extreme
/// of p on the cubic through the two points with their tangents), with the borders dR/dp and the interpolant's tangent there. The problem's equations are
/// first set to those the branch had at `b` (`ContinuationProblem::accept`, e.g. the
/// phase reference of a periodic orbit), so that the result depends on the two points
/// and `opts` alone, whichever copy of the problem solves it and when.
///
/// The solution must be the turn the step brackets: within the chord's length of the
/// chord's midpoint (in the scaled norm, p scaled by `opts.param_scale`) and the extreme
/// of p on the step (below both ends where p turns from falling to rising, above both
/// where it turns from rising to falling); a solve that lands on another fold nearby
/// (a tight S of the branch next to the bracketed turn) is a [`FoldError::NotInStep`].
pub fn solve_fold_in_step<P: ContinuationProblem>(
    problem: &mut P,
    a: &BranchPoint,
    b: &BranchPoint,
    after: usize,
    opts: &FoldOptions,
) -> Result<SpecialPoint> {
    let n = problem.dim();
    if a.u.len() != n || b.u.len() != n || a.tangent.len() != n + 1 || b.tangent.len() != n + 1 {
        return Err(Error::InvalidArgument(format!(
            "solve_fold_in_step: points of {} and {} unknowns for a problem of {n}",
            a.u.len(),
            b.u.len()
        )));
    }
    problem.accept(&DVector::from_column_slice(&b.u), b.p)?;
    let (u0, p0, t0) = hermite_turn(problem.scales().as_slice(), opts.param_scale, a, b);
    let u0 = DVector::from_vec(u0);
    let borders = initial_borders(problem, &u0, p0, &t0)?;
    let fold = solve_fold(problem, &u0, p0, &borders, opts)?;
    fold_of_step(problem, a, b, after, fold, opts)
}

/// `fold`, solved for from the step from `a` to `b`, as that step's special point, once
/// it is checked to be the step's turn ([`in_step`]), with the spectrum there.
fn fold_of_step<P: ContinuationProblem>(
    problem: &mut P,
    a: &BranchPoint,
    b: &BranchPoint,
    after: usize,
    fold: FoldSolution,
    opts: &FoldOptions,
) -> Result<SpecialPoint> {
    in_step(problem.scales().as_slice(), a, b, &fold, opts)?;
    let spectrum = problem.spectrum(&DVector::from_column_slice(&fold.u), fold.p)?;
    Ok(SpecialPoint {
        kind: SpecialKind::Fold,
        p: fold.p,
        period: problem.period_of(&fold.u),
        u: fold.u,
        spectrum,
        after,
        test_value: fold.fold_function,
        p_uncertainty: fold.history.last().map_or(f64::NAN, |h| h.dp),
        located_by: LocateMethod::FoldSolver,
    })
}

/// Whether `fold` is the turn that the step from `a` to `b` brackets (see
/// [`solve_fold_in_step`]); `scales` are the problem's.
fn in_step(
    scales: &[f64],
    a: &BranchPoint,
    b: &BranchPoint,
    fold: &FoldSolution,
    opts: &FoldOptions,
) -> Result<()> {
    let n = a.u.len();
    let not_in_step = |why| {
        Error::Fold(FoldError::NotInStep {
            pa: a.p,
            pb: b.p,
            p: fold.p,
            why,
        })
    };
    let (ya, yb) = (a.joined(), b.joined());
    let yf = DVector::from_iterator(n + 1, fold.u.iter().copied().chain([fold.p]));
    let norm = |f: &dyn Fn(usize) -> f64| joined_norm(scales, opts.param_scale, f);
    let from_mid = norm(&|i| yf[i] - 0.5 * (ya[i] + yb[i]));
    let chord = norm(&|i| yb[i] - ya[i]);
    if from_mid > chord {
        return Err(not_in_step(
            "farther from the step's midpoint than its length",
        ));
    }
    let slack = opts.step_slack * a.p.abs().max(b.p.abs()).max(opts.param_scale);
    let extreme = if a.tangent[n] < 0.0 {
        fold.p <= a.p.min(b.p) + slack
    } else {
        fold.p >= a.p.max(b.p) - slack
    };
    if !extreme {
        return Err(not_in_step("not the extreme of p on the step"));
    }
    Ok(())
}

/// Borders at (u, p) from the singular vectors of the smallest singular value of dR/du
/// there: the best borders at a point close to the fold. One Jacobian evaluation.
pub fn singular_borders<P: ContinuationProblem>(
    problem: &mut P,
    u: &DVector<f64>,
    p: f64,
) -> Result<FoldBorders> {
    let n = problem.dim();
    let mut r = DVector::zeros(n);
    let mut jac = DMatrix::zeros(n, n + 1);
    problem.residual_jacobian(u, p, &mut r, &mut jac)?;
    let svd = jac.columns(0, n).into_owned().svd(true, true);
    let singular = || {
        Error::Fold(FoldError::Singular {
            iteration: 0,
            p,
            what: "SVD of dR/du",
        })
    };
    let (left, right) = (svd.u.ok_or_else(singular)?, svd.v_t.ok_or_else(singular)?);
    let k = svd.singular_values.imin();
    Ok(FoldBorders {
        b: left.column(k).iter().copied().collect(),
        c: right.row(k).iter().copied().collect(),
    })
}

/// The fold `near` (located on the step from `a` to `b` some other way, e.g. by Brent's
/// method on the tangent) solved for from there ([`solve_fold`], borders from the
/// singular vectors of dR/du at `near`) and checked to be the step's turn like
/// [`solve_fold_in_step`]. Brent's zero of the tangent's p component is only as accurate
/// as the corrector that puts its points on the branch, which may accept a residual
/// stalled at the integration noise, so the fold system is solved again from Brent's point.
pub fn polish_fold_in_step<P: ContinuationProblem>(
    problem: &mut P,
    a: &BranchPoint,
    b: &BranchPoint,
    near: &SpecialPoint,
    opts: &FoldOptions,
) -> Result<SpecialPoint> {
    let u0 = DVector::from_column_slice(&near.u);
    let borders = singular_borders(problem, &u0, near.p)?;
    let fold = solve_fold(problem, &u0, near.p, &borders, opts)?;
    fold_of_step(problem, a, b, near.after, fold, opts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equilibrium::EquilibriumProblem;
    use crate::system::VectorField;

    /// x' = p + x^2 - x^3 / 3 ... a cubic with two folds of equilibria, at x = 0 (p = 0)
    /// and x = 2 (p = -4/3): f_x = 2x - x^2 = 0.
    struct Cubic;
    impl VectorField for Cubic {
        fn dim(&self) -> usize {
            1
        }
        fn eval(&self, x: &[f64], p: f64, f: &mut [f64]) {
            f[0] = p + x[0] * x[0] - x[0].powi(3) / 3.0;
        }
        fn jacobian(&self, x: &[f64], _p: f64, j: &mut DMatrix<f64>) {
            j[(0, 0)] = 2.0 * x[0] - x[0] * x[0];
        }
        fn dfdp(&self, _x: &[f64], _p: f64, fp: &mut [f64]) {
            fp[0] = 1.0;
        }
    }

    /// The point and unit tangent of the cubic's branch p = x^3/3 - x^2 at x, oriented
    /// along increasing x.
    fn on_cubic(x: f64) -> BranchPoint {
        let (dx, dp) = (1.0, x * x - 2.0 * x);
        let norm = f64::hypot(dx, dp);
        BranchPoint {
            p: x.powi(3) / 3.0 - x * x,
            u: vec![x],
            tangent: vec![dx / norm, dp / norm],
            stable: None,
            spectrum: None,
            newton_iterations: 0,
            step_size: 0.0,
        }
    }

    /// A step across the fold at x = 0 (p = 0, a maximum): the linear interpolation's
    /// start lies between the ends' values of p, 0.075 below the fold; the Hermite start
    /// lies above both ends, 0.0099 below it, and the solve from there lands on it.
    #[test]
    fn the_hermite_start_is_closer_than_the_linear_one() {
        let (a, b) = (on_cubic(-0.3), on_cubic(0.25));
        let (ul, pl, _) = interpolate(&a, &b);
        let (uh, ph, th) = hermite_turn(&[1.0], 1.0, &a, &b);
        assert!(pl < a.p.max(b.p), "linear {pl}");
        assert!(ph > a.p.max(b.p), "Hermite {ph}");
        assert!(ph.abs() < 0.15 * pl.abs(), "{ph} against {pl}");
        assert!(
            uh[0].abs() < 0.05 && uh[0].abs() < ul[0].abs(),
            "{uh:?} {ul:?}"
        );
        // Its tangent is nearly the fold's null direction (1, 0).
        assert!(th[1].abs() < 0.05 && (f64::hypot(th[0], th[1]) - 1.0).abs() < 1e-12);
        let mut prob = EquilibriumProblem { field: Cubic };
        let sp = solve_fold_in_step(&mut prob, &a, &b, 0, &FoldOptions::default()).unwrap();
        assert!(sp.p.abs() < 1e-12 && sp.u[0].abs() < 1e-8, "{sp:?}");
        // Where the tangents do not bracket a turn the start is the linear one.
        let (c, d) = (on_cubic(0.5), on_cubic(1.0));
        assert_eq!(hermite_turn(&[1.0], 1.0, &c, &d), interpolate(&c, &d));
    }

    /// Both folds of equilibria of the cubic from rough guesses, with the curvature's
    /// sign: p = x^3/3 - x^2 has a local maximum at x = 0 and a minimum at x = 2.
    #[test]
    fn folds_of_equilibria_in_closed_form() {
        let mut prob = EquilibriumProblem { field: Cubic };
        for (x0, p0, x_fold, p_fold, sign) in [
            (0.3, 0.1, 0.0, 0.0, -1.0),
            (1.7, -1.0, 2.0, -4.0 / 3.0, 1.0),
        ] {
            let u = DVector::from_vec(vec![x0]);
            let borders = initial_borders(&mut prob, &u, p0, &[1.0]).unwrap();
            let s = solve_fold(&mut prob, &u, p0, &borders, &FoldOptions::default()).unwrap();
            assert!((s.u[0] - x_fold).abs() < 1e-9, "x {}", s.u[0]);
            // Within p_tol = 1e-10: the quadratic error model estimated 3.3e-11 after
            // the fourth update from (0.3, 0.1) and the error is 3.2e-12.
            assert!((s.p - p_fold).abs() < 1e-10, "p {}", s.p);
            // p(x) = x^3/3 - x^2 on the branch, so p'' = 2x - 2 at the fold
            let exact = 2.0 * x_fold - 2.0;
            assert_eq!(s.curvature.signum(), sign);
            // To the forward difference's O(fd_step) = 1e-4 relative (the module
            // documentation): 4.8e-5 from (0.3, 0.1), where the last difference step
            // was fd_step itself.
            assert!(
                (s.curvature - exact).abs() < 1e-4 * exact.abs(),
                "p'' {}",
                s.curvature
            );
        }
    }
}
