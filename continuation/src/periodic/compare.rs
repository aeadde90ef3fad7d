//! Whether two computations give one periodic orbit. Their start points differ where
//! their phase conditions do (two continuations that meet, a simulation and a Newton
//! solve), so the points are not compared directly: the first orbit is integrated over
//! its period and must pass through the second's start point.

use crate::Result;
use crate::flow::{StateTrace, flow, flow_traced};
use crate::ode::Dop853;
use crate::system::VectorField;

/// How closely two computations of one orbit agree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitMatch {
    /// Largest relative difference of the periods.
    pub period: f64,
    /// Largest distance (max-norm, each component divided by its scale) of the second
    /// start point from the first orbit, measured on the hyperplane through that point
    /// normal to the flow there.
    pub point: f64,
}

/// Whether the orbit through `a` = (x_a, T_a) and the orbit through `b` = (x_b, T_b) of
/// `field` at `p` are one orbit to `tol`: the periods agree, and the orbit through x_a,
/// integrated over T_a with `integrator`, crosses the hyperplane through x_b normal to
/// f(x_b) (in the direction of f(x_b)) within `tol.point` of x_b. The crossing is found
/// on the cubic Hermite interpolant of each step and put on the hyperplane by Newton's
/// method in time on the flow from the step's start, so the distance has the
/// integration's accuracy (one orbit from two start points: about 1e-14).
/// `scales` has one entry per state component (empty: all 1).
pub fn same_orbit<F: VectorField>(
    field: &F,
    p: f64,
    a: (&[f64], f64),
    b: (&[f64], f64),
    scales: &[f64],
    integrator: &mut Dop853,
    tol: OrbitMatch,
) -> Result<bool> {
    let n = field.dim();
    let ((xa, ta), (xb, tb)) = (a, b);
    // (A NaN period is no match either.)
    let periods_agree = (ta - tb).abs() <= tol.period * ta.abs();
    if !periods_agree {
        return Ok(false);
    }
    let (_, trace) = flow_traced(field, xa, p, ta, integrator)?;
    let fb = field.eval_vec(xb, p);
    let scale = |c: usize| scales.get(c).copied().unwrap_or(1.0);
    let g = |x: &[f64]| -> f64 {
        x.iter()
            .zip(xb)
            .zip(&fb)
            .map(|((x, y), f)| (x - y) * f)
            .sum()
    };
    let mut closest = f64::INFINITY;
    for (k, theta) in crossings(&trace, &g) {
        let start = &trace.states[k * n..(k + 1) * n];
        let mut dt = theta * (trace.times[k + 1] - trace.times[k]);
        let mut x = start.to_vec();
        for _ in 0..4 {
            x = flow(field, start, p, dt, integrator)?;
            let rate: f64 = field
                .eval_vec(&x, p)
                .iter()
                .zip(&fb)
                .map(|(f, g)| f * g)
                .sum();
            // The flow must cross the hyperplane (a NaN rate does not).
            if rate.is_nan() || rate <= 0.0 {
                break;
            }
            dt -= g(&x) / rate;
        }
        let distance = (0..n)
            .map(|c| (x[c] - xb[c]).abs() / scale(c))
            .fold(0.0, f64::max);
        closest = closest.min(distance);
    }
    Ok(closest <= tol.point)
}

/// The steps k of the traced trajectory where g (affine in the state) changes sign from
/// negative to non-negative, with the fraction theta of the step where the step's cubic
/// Hermite interpolant crosses (bisection).
fn crossings(trace: &StateTrace, g: &dyn Fn(&[f64]) -> f64) -> Vec<(usize, f64)> {
    let n = trace.dim;
    let mut out = Vec::new();
    for k in 0..trace.times.len().saturating_sub(1) {
        let h = trace.times[k + 1] - trace.times[k];
        let (x0, x1) = (
            &trace.states[k * n..(k + 1) * n],
            &trace.states[(k + 1) * n..(k + 2) * n],
        );
        if !(g(x0) < 0.0 && g(x1) >= 0.0) {
            continue;
        }
        let (m0, m1) = (
            &trace.rates[k * n..(k + 1) * n],
            &trace.rates[(k + 1) * n..(k + 2) * n],
        );
        let at = |s: f64| -> Vec<f64> {
            let (s2, s3) = (s * s, s * s * s);
            let (h00, h10, h01, h11) = (
                2.0 * s3 - 3.0 * s2 + 1.0,
                s3 - 2.0 * s2 + s,
                -2.0 * s3 + 3.0 * s2,
                s3 - s2,
            );
            (0..n)
                .map(|c| h00 * x0[c] + h10 * h * m0[c] + h01 * x1[c] + h11 * h * m1[c])
                .collect()
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if g(&at(mid)) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        out.push((k, 0.5 * (lo + hi)));
    }
    out
}
