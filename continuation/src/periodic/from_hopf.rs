//! Branch switching at a Hopf point: the first small periodic orbits of the branch that
//! the Hopf point emits, whether that branch is sub- or supercritical, and the leading
//! coefficient of its amplitude equation.
//!
//! Near the Hopf point the orbit is x(t) ~ x_H + 2 rho Re(q e^{i omega t}), with q the
//! critical eigenvector (unit 2-norm) and w the adjoint one scaled so that w^T q = 1, so
//! that rho = |w^T (x - x_H)|. The first orbit is solved from this guess with the
//! parameter free and the amplitude fixed, Re w^T (x_0 - x_H) = rho: the side of the Hopf
//! point on which the orbit exists then comes out of the solve. Two amplitudes rho and
//! 2 rho give the amplitude equation's leading term,
//!
//! ```text
//! rho' = rho (mu' (p - p_H) + a rho^(k-1) + ...),   mu' = d Re(lambda)/dp,
//! ```
//!
//! from the branch itself: k from the ratio of the two parameter offsets, a from either.
//! For a smooth field k = 3 and a / omega is the first Lyapunov coefficient l1 in
//! Kuznetsov's normalization (<q, q> = 1, <p, q> = 1); fields whose nonlinearity is not
//! smooth at the equilibrium (e.g. |x| x terms, as in saturating friction laws) give
//! k = 2, where third derivatives and the classical l1 do not exist, but the sign of a
//! still decides: a > 0 is subcritical (small orbits unstable).

use super::shooting::PeriodicOrbitProblem;
use crate::branch::ContinuationProblem;
use crate::eigen::eigenpairs;
use crate::equilibrium::solve_equilibrium;
use crate::error::{Error, HopfError, Result};
use crate::hopf::HopfPoint;
use crate::newton::{NewtonOptions, newton};
use crate::system::VectorField;
use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Whether the periodic orbits born at a Hopf point are unstable and coexist with the
/// stable equilibrium (subcritical), or stable and surround the unstable one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HopfKind {
    /// Orbits on the side where the equilibrium is stable; they are unstable.
    Subcritical,
    /// Orbits on the side where the equilibrium is unstable; they are stable.
    Supercritical,
}

impl std::fmt::Display for HopfKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            HopfKind::Subcritical => "subcritical",
            HopfKind::Supercritical => "supercritical",
        })
    }
}

/// The start of a periodic branch at a Hopf point.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfBranchStart {
    /// Shooting unknowns of the first orbit (amplitude rho).
    pub u: DVector<f64>,
    /// Its parameter.
    pub p: f64,
    /// Direction of growing amplitude along the branch, (du, dp), for the continuation.
    pub direction: DVector<f64>,
    /// The amplitude rho of the first orbit.
    pub amplitude: f64,
    /// Sub- or supercritical.
    pub kind: HopfKind,
    /// d Re(lambda)/dp at the Hopf point.
    pub transversality: f64,
    /// Measured degree k of the leading nonlinear term of the amplitude equation.
    pub amplitude_order: f64,
    /// The coefficient a of that term divided by omega (for k = 3: the first Lyapunov
    /// coefficient).
    pub lyapunov_coefficient: f64,
    /// (p_1 - p_H) / max(|p_H|, 1): how far the first orbit sits from the Hopf point.
    pub relative_offset: f64,
    /// Amplitudes tried before this one was accepted, this one included (1 for
    /// [`orbit_near_hopf`]).
    pub attempts: usize,
    /// What the start changed in the problem: its phase reference now sits at this
    /// point of the first orbit (with the field there as velocity and the first orbit's
    /// period), where a continuation starts.
    pub phase_reference: Vec<f64>,
}

/// How [`start_at_hopf`] sizes the first orbits of a Hopf branch and checks that they
/// belong to the Hopf point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HopfStartOptions {
    /// The state component whose amplitude sizes the first orbit.
    pub component: usize,
    /// Amplitude max_t |x_c(t) - x_H,c| of that component for the first try, in the
    /// component's own units.
    pub amplitude: f64,
    /// The first orbit must sit within this relative distance of the Hopf point:
    /// |p_1 - p_H| <= max_relative_offset * max(|p_H|, 1).
    pub max_relative_offset: f64,
    /// The order k measured from the orbits of amplitude A and 2 A
    /// (p - p_H ~ A^(k-1)) must lie in [min_order, max_order]: 3 for smooth fields, 2 for
    /// |x| x nonlinearities; anything else means the orbits are not yet in the Hopf
    /// point's neighbourhood.
    pub min_order: f64,
    /// See `min_order`.
    pub max_order: f64,
    /// A rejected amplitude is multiplied by this factor for the next try.
    pub shrink: f64,
    /// Tries before giving up.
    pub max_attempts: usize,
    /// Newton options of the first orbits.
    pub newton: NewtonOptions,
}

impl Default for HopfStartOptions {
    fn default() -> Self {
        Self {
            component: 0,
            amplitude: 1e-3,
            max_relative_offset: 2e-3,
            min_order: 1.5,
            max_order: 3.5,
            shrink: 0.25,
            max_attempts: 10,
            newton: NewtonOptions::default(),
        }
    }
}

/// Starts the periodic branch at `hopf` with an amplitude chosen from the problem: the
/// first try has `opts.amplitude` in component `opts.component`; while the first orbits
/// sit further than `max_relative_offset` from the Hopf point, or their measured order
/// leaves [min_order, max_order], or Newton fails, the amplitude shrinks by `shrink`.
/// Far from the Hopf point (a nonlinearity that sets in at small amplitudes) the orbits
/// of a fixed amplitude can lie anywhere on the branch, and the sub/supercritical verdict
/// drawn from them would be meaningless; this refuses to give one.
pub fn start_at_hopf<F: VectorField>(
    problem: &mut PeriodicOrbitProblem<F>,
    hopf: &HopfPoint,
    opts: &HopfStartOptions,
) -> Result<HopfBranchStart> {
    let qc = eigenvector_component(problem, hopf, opts.component)?;
    if !(opts.shrink > 0.0 && opts.shrink < 1.0 && opts.max_attempts > 0) {
        return Err(Error::InvalidArgument(format!(
            "start shrink factor {} must lie in (0, 1) with at least one attempt",
            opts.shrink
        )));
    }
    let scale = hopf.p.abs().max(1.0);
    let mut amplitude = opts.amplitude;
    let mut last = String::new();
    for attempt in 1..=opts.max_attempts {
        let rho = amplitude / (2.0 * qc);
        match orbit_at_rho(problem, hopf, rho, &opts.newton) {
            Ok(mut start) => {
                let offset = (start.p - hopf.p).abs() / scale;
                let order = start.amplitude_order;
                if offset <= opts.max_relative_offset
                    && order >= opts.min_order
                    && order <= opts.max_order
                {
                    start.attempts = attempt;
                    return Ok(start);
                }
                last = format!(
                    "amplitude {amplitude:e}: first orbit at p = {} (relative offset {offset:.2e}, limit {:e}), measured order {order:.3} (limits {}..{})",
                    start.p, opts.max_relative_offset, opts.min_order, opts.max_order
                );
            }
            Err(e) => last = format!("amplitude {amplitude:e}: {e}"),
        }
        if attempt < opts.max_attempts {
            amplitude *= opts.shrink;
        }
    }
    Err(HopfError::StartNotLocal {
        p_hopf: hopf.p,
        attempts: opts.max_attempts,
        smallest_amplitude: amplitude,
        last,
    }
    .into())
}

/// The adjoint eigenvector w of A for eigenvalue i omega with w^T q = 1.
fn adjoint_vector(a: &DMatrix<f64>, omega: f64, q: &[Complex<f64>]) -> Result<Vec<Complex<f64>>> {
    let target = Complex::new(0.0, omega);
    let pair = eigenpairs(&a.transpose())?
        .into_iter()
        .min_by(|x, y| {
            (x.value - target)
                .norm()
                .total_cmp(&(y.value - target).norm())
        })
        .ok_or(Error::EigenFailed { n: a.nrows() })?;
    let s: Complex<f64> = pair.vector.iter().zip(q).map(|(w, q)| w * q).sum();
    if s.norm() < 1e-12 {
        return Err(HopfError::Degenerate {
            p: f64::NAN,
            what: "adjoint and critical eigenvectors are orthogonal".into(),
        }
        .into());
    }
    Ok(pair.vector.into_iter().map(|w| w / s).collect())
}

/// d Re(lambda)/dp of the critical eigenvalue, by central differences of the spectrum of
/// the equilibrium (re-solved at p +- h).
fn transversality<F: VectorField>(
    field: &F,
    hopf: &HopfPoint,
    newton: &NewtonOptions,
) -> Result<f64> {
    let h = 1e-6 * hopf.p.abs().max(1.0);
    let re_at = |p: f64| -> Result<f64> {
        let eq = solve_equilibrium(field, &hopf.x, p, newton)?;
        let target = Complex::new(0.0, hopf.omega);
        eq.eigenvalues
            .iter()
            .min_by(|a, b| (*a - target).norm().total_cmp(&(*b - target).norm()))
            .map(|l| l.re)
            .ok_or(Error::EigenFailed { n: field.dim() })
    };
    Ok((re_at(hopf.p + h)? - re_at(hopf.p - h)?) / (2.0 * h))
}

/// Solves the orbit of amplitude `rho` near the Hopf point from the guess (u, p).
fn solve_at_amplitude<F: VectorField>(
    problem: &mut PeriodicOrbitProblem<F>,
    w_re: &[f64],
    x_h: &[f64],
    rho: f64,
    u: &DVector<f64>,
    p: f64,
    opts: &NewtonOptions,
) -> Result<(DVector<f64>, f64)> {
    let nu = u.len();
    let n = x_h.len();
    let mut y = DVector::zeros(nu + 1);
    y.rows_mut(0, nu).copy_from(u);
    y[nu] = p;
    let mut r = DVector::zeros(nu);
    let mut jac = DMatrix::zeros(nu, nu + 1);
    newton(
        |y, res, big| {
            let u = y.rows(0, nu).into_owned();
            problem.residual_jacobian(&u, y[nu], &mut r, &mut jac)?;
            big.fill(0.0);
            big.view_mut((0, 0), (nu, nu + 1)).copy_from(&jac);
            res.rows_mut(0, nu).copy_from(&r);
            let mut amp = -rho;
            for c in 0..n {
                amp += w_re[c] * (y[c] - x_h[c]);
                big[(nu, c)] = w_re[c];
            }
            res[nu] = amp;
            Ok(())
        },
        &mut y,
        opts,
    )?;
    Ok((y.rows(0, nu).into_owned(), y[nu]))
}

/// The magnitude |q_c| of component `component` of the Hopf point's critical eigenvector
/// (the first orbit's component c has amplitude 2 rho |q_c|).
fn eigenvector_component<F: VectorField>(
    problem: &PeriodicOrbitProblem<F>,
    hopf: &HopfPoint,
    component: usize,
) -> Result<f64> {
    let n = problem.field().dim();
    if component >= n {
        return Err(Error::InvalidArgument(format!(
            "start component {component} of a {n}-dimensional field"
        )));
    }
    let qc = hopf.eigenvector[component].norm();
    if qc.is_nan() || qc <= 1e-12 {
        return Err(Error::InvalidArgument(format!(
            "component {component} does not take part in the Hopf mode (|q_c| = {qc:e})"
        )));
    }
    Ok(qc)
}

/// Starts the periodic branch at `hopf` with a first orbit whose component `component`
/// has amplitude `amplitude` (max_t |x_c(t) - x_H,c|, in that component's units), and
/// classifies the Hopf point from the orbits of that amplitude and twice it. It changes
/// `problem` in one way, which the result reports: the phase reference is moved to the
/// first orbit ([`HopfBranchStart::phase_reference`]), where a continuation starts.
/// [`start_at_hopf`] also checks that the orbits belong to the Hopf point.
pub fn orbit_near_hopf<F: VectorField>(
    problem: &mut PeriodicOrbitProblem<F>,
    hopf: &HopfPoint,
    component: usize,
    amplitude: f64,
    opts: &NewtonOptions,
) -> Result<HopfBranchStart> {
    let qc = eigenvector_component(problem, hopf, component)?;
    orbit_at_rho(problem, hopf, amplitude / (2.0 * qc), opts)
}

/// [`orbit_near_hopf`] with the amplitude rho in units of the unit-norm critical
/// eigenvector: the orbit is about x_H + 2 rho Re(q e^{i omega t}).
fn orbit_at_rho<F: VectorField>(
    problem: &mut PeriodicOrbitProblem<F>,
    hopf: &HopfPoint,
    rho: f64,
    opts: &NewtonOptions,
) -> Result<HopfBranchStart> {
    if !(rho > 0.0 && rho.is_finite()) {
        return Err(Error::InvalidArgument(format!(
            "start amplitude {rho} must be positive"
        )));
    }
    let field = problem.field();
    let n = field.dim();
    let a = field.jacobian_mat(&hopf.x, hopf.p);
    let q = &hopf.eigenvector;
    let w = adjoint_vector(&a, hopf.omega, q)?;
    let w_re: Vec<f64> = w.iter().map(|c| c.re).collect();
    let mu_p = transversality(field, hopf, opts)?;
    let period = hopf.period;
    let m = problem.segment_count();
    let tau = period / (m as f64 * problem.shots_per_period());
    let linear = |rho: f64, t: f64| -> Vec<f64> {
        let e = Complex::new(0.0, hopf.omega * t).exp();
        (0..n)
            .map(|c| hopf.x[c] + 2.0 * rho * (q[c] * e).re)
            .collect()
    };
    let starts: Vec<Vec<f64>> = (0..m).map(|i| linear(rho, i as f64 * tau)).collect();
    let x_ref = linear(rho, 0.0);
    let velocity: Vec<f64> = (0..n).map(|c| -2.0 * rho * hopf.omega * q[c].im).collect();
    problem.set_phase_reference(&x_ref, &velocity, period);
    let u0 = problem.unknowns_from_starts(&starts, period);
    let (u1, p1) = solve_at_amplitude(problem, &w_re, &hopf.x, rho, &u0, hopf.p, opts)?;
    // The orbit of twice the amplitude, from the first one scaled about x_H.
    let mut u_guess = u1.clone();
    for i in 0..m {
        for c in 0..n {
            u_guess[i * n + c] = hopf.x[c] + 2.0 * (u1[i * n + c] - hopf.x[c]);
        }
    }
    let x0: Vec<f64> = u_guess.rows(0, n).iter().copied().collect();
    let f0 = problem.field().eval_vec(&x0, p1);
    problem.set_phase_reference(&x0, &f0, problem.period(&u1));
    let p_guess = hopf.p + 2.0 * (p1 - hopf.p);
    let (u2, p2) = solve_at_amplitude(problem, &w_re, &hopf.x, 2.0 * rho, &u_guess, p_guess, opts)?;
    let (d1, d2) = (p1 - hopf.p, p2 - hopf.p);
    if d1 == 0.0 || d1.signum() != d2.signum() {
        return Err(HopfError::Degenerate {
            p: hopf.p,
            what: format!(
                "the orbits of amplitude {rho} and {} sit at p - p_H = {d1:e} and {d2:e}",
                2.0 * rho
            ),
        }
        .into());
    }
    let order = 1.0 + (d2 / d1).log2();
    let k = order.round();
    let coefficient = -mu_p * d1 / rho.powf(k - 1.0);
    let unstable_side_positive = mu_p > 0.0;
    let kind = if (d1 > 0.0) == unstable_side_positive {
        HopfKind::Supercritical
    } else {
        HopfKind::Subcritical
    };
    // Leave the phase reference on the first orbit, where the continuation starts.
    problem.accept(&u1, p1)?;
    let mut direction = DVector::zeros(u1.len() + 1);
    direction.rows_mut(0, u1.len()).copy_from(&(&u2 - &u1));
    direction[u1.len()] = p2 - p1;
    let phase_reference = u1.rows(0, n).iter().copied().collect();
    Ok(HopfBranchStart {
        u: u1,
        p: p1,
        direction,
        amplitude: rho,
        kind,
        transversality: mu_p,
        amplitude_order: order,
        lyapunov_coefficient: coefficient / hopf.omega,
        relative_offset: (p1 - hopf.p) / hopf.p.abs().max(1.0),
        attempts: 1,
        phase_reference,
    })
}
