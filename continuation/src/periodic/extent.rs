//! The extent of an orbit, max |x_c| over it for each component c, from the step ends of
//! an integration of it ([`StateTrace`]).
//!
//! Between two step ends a component is bracketed by its cubic Hermite interpolant
//! (values and velocities at both ends, which the integration had anyway). Where the
//! component's velocity changes sign within a step, the interpolant's stationary point
//! gives the time of the extremum, and one short integration from the step's start to
//! that time gives its value at the integrator's accuracy: an error dt in the time moves
//! the value by only x'' dt^2 / 2. Only extrema whose interpolated value comes within
//! `CANDIDATE_MARGIN` of the largest are integrated to. This replaces sampling a second
//! integration of the orbit densely, which cost 9 % of `bifur critical`.

use crate::error::Result;
use crate::flow::{StateTrace, flow};
use crate::ode::Dop853;
use crate::system::VectorField;

/// An interior extremum whose interpolated |x_c| is within this fraction of the largest
/// interpolated value is integrated to (the cubic interpolant's error between step ends
/// is of order 1e-7 relative at the trace's tolerances, so the true maximum is among
/// them by a wide margin).
const CANDIDATE_MARGIN: f64 = 1e-3;

/// max |x_c| over the trajectories of `traces` (each from its own start at t = 0) for
/// each of the first `components` components, at parameter `p`.
pub fn extents<F: VectorField>(
    field: &F,
    p: f64,
    traces: &[StateTrace],
    components: usize,
    integrator: &mut Dop853,
) -> Result<Vec<f64>> {
    let n = field.dim();
    let m = components.min(n);
    let mut best = vec![0.0f64; m];
    // (trace, step, time within the step, interpolated |x_c|) of each interior extremum.
    let mut candidates: Vec<Vec<(usize, usize, f64, f64)>> = vec![Vec::new(); m];
    for (k, tr) in traces.iter().enumerate() {
        for (i, x) in tr.states.chunks_exact(n).enumerate() {
            for c in 0..m {
                best[c] = best[c].max(x[c].abs());
            }
            if i + 1 == tr.times.len() {
                break;
            }
            let h = tr.times[i + 1] - tr.times[i];
            let (x1, f0, f1) = (
                &tr.states[(i + 1) * n..(i + 2) * n],
                &tr.rates[i * n..(i + 1) * n],
                &tr.rates[(i + 1) * n..(i + 2) * n],
            );
            for c in 0..m {
                let (m0, m1) = (h * f0[c], h * f1[c]);
                if f0[c] * f1[c] < 0.0 {
                    let (s, value) = hermite_extremum(x[c], x1[c], m0, m1);
                    candidates[c].push((k, i, s * h, value.abs()));
                } else {
                    for (s, value) in hermite_extremum_pair(x[c], x1[c], m0, m1) {
                        candidates[c].push((k, i, s * h, value.abs()));
                    }
                }
            }
        }
    }
    for c in 0..m {
        let top = candidates[c].iter().map(|e| e.3).fold(best[c], f64::max);
        for &(k, i, dt, value) in &candidates[c] {
            if value < (1.0 - CANDIDATE_MARGIN) * top {
                continue;
            }
            let tr = &traces[k];
            let h = tr.times[i + 1] - tr.times[i];
            let value = stationary_value(
                field,
                p,
                &tr.states[i * n..(i + 1) * n],
                dt,
                c,
                h,
                integrator,
            )?;
            best[c] = best[c].max(value.abs());
        }
    }
    Ok(best)
}

/// The value of component c where it is stationary, from the step start `x` and the
/// interpolant's time `dt` of the extremum within a step of length `h`: integrate to
/// dt, then Newton steps in time, delta = -x_c' / x_c'' with x_c'' = (J f)_c, a short
/// one taken on the second-order Taylor polynomial: x_c - x_c'^2 / (2 x_c''). The
/// interpolant's time
/// is off by about (h / period)^3 of a period (6e-7 s at a hundred steps), so the
/// polynomial's error, delta^3 x_c''' / 6, is of order 1e-16 there, far below the
/// integrator's. Integrating the Newton steps instead, each from a new start of the
/// integrator, took 0.3 of the 0.45 ms that the extents of the trace's orbits cost
/// `bifur critical` on the trace's thread.
fn stationary_value<F: VectorField>(
    field: &F,
    p: f64,
    x: &[f64],
    dt: f64,
    c: usize,
    h: f64,
    integrator: &mut Dop853,
) -> Result<f64> {
    let n = field.dim();
    let mut x = if dt > 0.0 {
        flow(field, x, p, dt, integrator)?
    } else {
        x.to_vec()
    };
    let mut f = vec![0.0; n];
    let mut jac = nalgebra::DMatrix::zeros(n, n);
    for _ in 0..3 {
        field.eval(&x, p, &mut f);
        field.jacobian(&x, p, &mut jac);
        let acc: f64 = (0..n).map(|j| jac[(c, j)] * f[j]).sum();
        let delta = -f[c] / acc;
        if !delta.is_finite() || delta.abs() > h || delta.abs() <= 1e-12 * h {
            break;
        }
        if delta.abs() <= TAYLOR_STEP * h {
            return Ok(x[c] + delta * f[c] + 0.5 * delta * delta * acc);
        }
        x = flow(field, &x, p, delta, integrator)?;
    }
    Ok(x[c])
}

/// A Newton step in time of at most this fraction of the step is taken on the Taylor
/// polynomial ([`stationary_value`]): where the step resolves the solution, the time
/// error of its interpolant is about (h / period)^2 of the step, and the polynomial's
/// error about (h / period)^6 of the value. A longer Newton step is integrated.
const TAYLOR_STEP: f64 = 1e-3;

/// The stationary point s in (0, 1) of the cubic Hermite interpolant with values x0, x1
/// and end slopes m0, m1 (per unit s) of opposite signs, and its value there.
fn hermite_extremum(x0: f64, x1: f64, m0: f64, m1: f64) -> (f64, f64) {
    let d = x1 - x0;
    let (b, c) = (3.0 * d - 2.0 * m0 - m1, m0 + m1 - 2.0 * d);
    let value = |s: f64| x0 + s * (m0 + s * (b + s * c));
    // p'(s) = m0 + 2 b s + 3 c s^2 changes sign on (0, 1): bisect to 1e-14 (a
    // closed-form root loses digits where c is small).
    let dp = |s: f64| m0 + s * (2.0 * b + 3.0 * c * s);
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if (dp(mid) > 0.0) == (m0 > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-14 {
            break;
        }
    }
    let s = 0.5 * (lo + hi);
    (s, value(s))
}

/// The two stationary points in (0, 1) of the cubic Hermite interpolant whose end
/// slopes m0, m1 have the same sign (a maximum and a minimum within one step, which no
/// sign change at the step ends shows), with its values there; none where the
/// interpolant is monotone on the step.
fn hermite_extremum_pair(x0: f64, x1: f64, m0: f64, m1: f64) -> Vec<(f64, f64)> {
    let d = x1 - x0;
    let (b, c) = (3.0 * d - 2.0 * m0 - m1, m0 + m1 - 2.0 * d);
    let value = |s: f64| x0 + s * (m0 + s * (b + s * c));
    // p'(s) = 3 c s^2 + 2 b s + m0: two roots of the sign of m0 / c, both in (0, 1) or
    // not; the product of the roots m0 / (3 c) and the stable form of the quadratic
    // formula keep the digits.
    let disc = b * b - 3.0 * c * m0;
    if c == 0.0 || disc <= 0.0 {
        return Vec::new();
    }
    let q = -(b + b.signum() * disc.sqrt());
    let (r1, r2) = (q / (3.0 * c), m0 / q);
    [r1, r2]
        .into_iter()
        .filter(|s| *s > 0.0 && *s < 1.0)
        .map(|s| (s, value(s)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a cubic the interpolant is exact: x(s) = 3 s - 4 s^3 on [0, 1] has x(0) = 0,
    /// x(1) = -1, slopes 3 and -9, and its maximum 1 at s = 1/2.
    #[test]
    fn a_cubic_is_interpolated_exactly() {
        // x(s) = 3 s - 4 s^3 on [0, 1]: x' = 3 - 12 s^2, zero at s = 1/2, x(1/2) = 1.
        let (s, v) = hermite_extremum(0.0, -1.0, 3.0, -9.0);
        assert!((s - 0.5).abs() < 1e-13, "{s}");
        assert!((v - 1.0).abs() < 1e-13, "{v}");
    }

    /// A maximum and a minimum inside one step, with the velocity of the same sign at
    /// both step ends: x = sin t traced by a single step from 0 to 5.8 (x' = 1 and
    /// 0.886 at its ends, x = 0 and -0.465) has max |x| = 1 (at t = pi / 2 and 3 pi /
    /// 2), to 1e-10; the step ends alone would give 0.465.
    #[test]
    fn two_extrema_within_one_step_are_found() {
        use crate::ode::IntegratorOptions;
        use crate::test_problems::LinearSystem;
        use nalgebra::DMatrix;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        let sys = LinearSystem::new(a, DMatrix::zeros(2, 2));
        let mut integrator = Dop853::new(IntegratorOptions::with_tolerances(1e-12, 1e-14));
        let h = 5.8_f64;
        let trace = StateTrace {
            dim: 2,
            times: vec![0.0, h],
            states: vec![0.0, 1.0, h.sin(), h.cos()],
            rates: vec![1.0, 0.0, h.cos(), -h.sin()],
        };
        let e = extents(&sys, 0.0, &[trace], 2, &mut integrator).unwrap();
        assert!((e[0] - 1.0).abs() < 1e-10, "max |x| = {}", e[0]);
    }

    /// x'' = -w^2 x from (1, 0) over one period: max |x| = 1 and max |x'| = w (closed
    /// form), to 1e-10 at tolerances 1e-12, although no step end lies at an extremum
    /// of x' and the steps are long (about 20 per period).
    #[test]
    fn the_harmonic_oscillator_has_its_closed_form_extent() {
        use crate::flow::flow_traced;
        use crate::ode::IntegratorOptions;
        use crate::test_problems::LinearSystem;
        use nalgebra::DMatrix;
        let w = 2.7_f64;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, 0.0]);
        let sys = LinearSystem::new(a, DMatrix::zeros(2, 2));
        let mut integrator = Dop853::new(IntegratorOptions::with_tolerances(1e-12, 1e-14));
        let period = 2.0 * std::f64::consts::PI / w;
        // Start a little after t = 0 so that no extremum falls on the first step end.
        let x0 = [(0.3f64).cos(), -w * (0.3f64).sin()];
        let (_, trace) = flow_traced(&sys, &x0, 0.0, period, &mut integrator).unwrap();
        assert!(trace.times.len() > 5);
        let e = extents(&sys, 0.0, &[trace], 2, &mut integrator).unwrap();
        assert!((e[0] - 1.0).abs() < 1e-10, "max |x| = {}", e[0]);
        assert!((e[1] - w).abs() < 1e-10 * w, "max |x'| = {}", e[1]);
    }
}
