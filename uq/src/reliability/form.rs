//! FORM: the design point by the improved HL-RF iteration (Zhang and Der Kiureghian,
//! 1995). From u with g and its gradient a = dg/du, the HL-RF direction
//!
//! ```text
//! d = ((a . u - g) / |a|^2) a - u
//! ```
//!
//! points at the closest point of the linearized limit state; the step length along it
//! is chosen by Armijo backtracking on the merit function m(u) = |u|^2 / 2 + c |g(u)| with
//! c = 2 |u| / |a| + 10 / |a| (above |u| / |a|, so that d is a descent direction of m).
//! The iteration stops when the step is below `step_tol` (times max(1, |u|)) and |g| below
//! `g_tol` times |g(0)|.

use super::{LimitState, ReliabilityError, dot, norm, standard_normal_cdf, value_gradient};
use serde::{Deserialize, Serialize};

/// Options of the FORM iteration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FormOptions {
    /// Largest number of iterations.
    pub max_iterations: usize,
    /// Converged when the step in u is at most this times max(1, |u|) ...
    pub step_tol: f64,
    /// ... and |g| at most this times |g(0)| (or absolute, where g(0) = 0).
    pub g_tol: f64,
    /// Armijo's sufficient-decrease factor.
    pub armijo: f64,
    /// The step's reduction factor in the backtracking.
    pub backtrack: f64,
    /// Largest number of backtracking halvings per iteration.
    pub max_backtracks: usize,
}

impl Default for FormOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            step_tol: 1e-6,
            g_tol: 1e-6,
            armijo: 0.1,
            backtrack: 0.5,
            max_backtracks: 20,
        }
    }
}

/// A design point and its first-order results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignPoint {
    /// The design point u* in the standard normal space.
    pub u: Vec<f64>,
    /// The reliability index: |u*|, negative where the origin lies in the failure domain.
    pub beta: f64,
    /// The first-order failure probability Phi(-beta).
    pub p_form: f64,
    /// The unit normal alpha = -a / |a| at u* (pointing into the failure domain): u* =
    /// beta alpha.
    pub alpha: Vec<f64>,
    /// The importance factors alpha_i^2 (summing to 1).
    pub importance: Vec<f64>,
    /// g and its gradient at u*.
    pub g: f64,
    /// dg/du at u*.
    pub gradient: Vec<f64>,
    /// The sign of g at the origin (+1: the origin is safe).
    pub origin_sign: f64,
    /// Iterations taken.
    pub iterations: usize,
    /// Evaluations of g with its gradient.
    pub evaluations: usize,
}

/// The design point of `g` from the start `u0` (the origin where None).
pub fn form(
    g: &dyn LimitState,
    u0: Option<&[f64]>,
    opts: &FormOptions,
) -> Result<DesignPoint, ReliabilityError> {
    let at_origin = value_gradient(g, &vec![0.0; g.dim()])?;
    form_from(g, &at_origin, u0, opts)
}

/// [`form`] with g and its gradient at the origin already evaluated (g(0) gives the
/// sign of beta and the scale of the tolerance on g; from the origin it is also the
/// first iterate). `evaluations` counts the origin's.
fn form_from(
    g: &dyn LimitState,
    at_origin: &(f64, Vec<f64>),
    u0: Option<&[f64]>,
    opts: &FormOptions,
) -> Result<DesignPoint, ReliabilityError> {
    let n = g.dim();
    let g_origin = at_origin.0;
    let mut evaluations = 1;
    let mut u = u0.map_or_else(|| vec![0.0; n], <[f64]>::to_vec);
    if u.len() != n {
        return Err(ReliabilityError::InvalidArgument(format!(
            "a FORM start of {} components for a limit state of {n}",
            u.len()
        )));
    }
    let (mut gu, mut a) = match u0 {
        Some(_) => {
            evaluations += 1;
            value_gradient(g, &u)?
        }
        None => at_origin.clone(),
    };
    let g_scale = if g_origin != 0.0 { g_origin.abs() } else { 1.0 };
    let mut step = f64::INFINITY;
    for iteration in 1..=opts.max_iterations {
        let an = norm(&a);
        if !(an > 0.0 && an.is_finite()) {
            return Err(ReliabilityError::BadGradient { u, norm: an });
        }
        let scale = (dot(&a, &u) - gu) / (an * an);
        let d: Vec<f64> = a.iter().zip(&u).map(|(ai, ui)| scale * ai - ui).collect();
        let c = 2.0 * norm(&u) / an + 10.0 / an;
        let merit = |u: &[f64], gu: f64| 0.5 * dot(u, u) + c * gu.abs();
        // The merit's directional derivative along d (|g| differentiated on g's side).
        let slope = dot(&u, &d) + c * gu.signum() * dot(&a, &d);
        let m0 = merit(&u, gu);
        let mut lambda = 1.0;
        let mut accepted = None;
        for _ in 0..=opts.max_backtracks {
            let trial: Vec<f64> = u.iter().zip(&d).map(|(ui, di)| ui + lambda * di).collect();
            let (gt, at) = value_gradient(g, &trial)?;
            evaluations += 1;
            if merit(&trial, gt) <= m0 + opts.armijo * lambda * slope.min(0.0) {
                accepted = Some((trial, gt, at));
                break;
            }
            lambda *= opts.backtrack;
        }
        let Some((next, g_next, a_next)) = accepted else {
            return Err(ReliabilityError::NotConverged {
                iterations: iteration,
                step,
                g: gu,
                step_tol: opts.step_tol,
                g_tol: opts.g_tol,
            });
        };
        step = norm(&next.iter().zip(&u).map(|(x, y)| x - y).collect::<Vec<_>>());
        u = next;
        gu = g_next;
        a = a_next;
        if step <= opts.step_tol * norm(&u).max(1.0) && gu.abs() <= opts.g_tol * g_scale {
            return Ok(design_point(u, gu, a, g_origin, iteration, evaluations));
        }
    }
    Err(ReliabilityError::NotConverged {
        iterations: opts.max_iterations,
        step,
        g: gu,
        step_tol: opts.step_tol,
        g_tol: opts.g_tol,
    })
}

fn design_point(
    u: Vec<f64>,
    g: f64,
    gradient: Vec<f64>,
    g_origin: f64,
    iterations: usize,
    evaluations: usize,
) -> DesignPoint {
    let an = norm(&gradient);
    let alpha: Vec<f64> = gradient.iter().map(|x| -x / an).collect();
    let origin_sign = if g_origin < 0.0 { -1.0 } else { 1.0 };
    let beta = origin_sign * norm(&u);
    DesignPoint {
        importance: alpha.iter().map(|x| x * x).collect(),
        p_form: standard_normal_cdf(-beta),
        beta,
        alpha,
        u,
        g,
        gradient,
        origin_sign,
        iterations,
        evaluations,
    }
}

/// The distinct design points FORM finds from the origin and from each of `starts` (g
/// at the origin evaluated once for all), by increasing |beta|: two are one where they lie within `same` (relative to
/// max(1, |u*|)) of each other. A start from which FORM fails is skipped; all failing is
/// the last failure.
pub fn design_points(
    g: &dyn LimitState,
    starts: &[Vec<f64>],
    opts: &FormOptions,
    same: f64,
) -> Result<Vec<DesignPoint>, ReliabilityError> {
    let at_origin = value_gradient(g, &vec![0.0; g.dim()])?;
    let mut found: Vec<DesignPoint> = Vec::new();
    let mut last_error = None;
    let origin = std::iter::once(None);
    for start in origin.chain(starts.iter().map(|s| Some(s.as_slice()))) {
        match form_from(g, &at_origin, start, opts) {
            Ok(dp) => {
                let close = |other: &DesignPoint| {
                    let d: Vec<f64> = dp.u.iter().zip(&other.u).map(|(a, b)| a - b).collect();
                    norm(&d) <= same * norm(&dp.u).max(1.0)
                };
                if !found.iter().any(close) {
                    found.push(dp);
                }
            }
            Err(e) => last_error = Some(e),
        }
    }
    if found.is_empty() {
        return Err(last_error.expect("the origin was tried"));
    }
    found.sort_by(|a, b| a.beta.abs().total_cmp(&b.beta.abs()));
    Ok(found)
}
