//! Branch switching at a symmetry breaking: from a symmetric orbit of half-period
//! shooting where a real eigenvalue of the half-period map crosses -1
//! ([`SpecialKind::SymmetryBreaking`]) onto the branch of asymmetric orbits that
//! bifurcates there (a pitchfork of the full-period problem).
//!
//! The asymmetric branch leaves the symmetric one along the critical mode w, the
//! antisymmetric perturbation ([`PeriodicOrbitProblem::symmetry_breaking_mode`]). Its
//! first orbit solves the full-period shooting equations on the hyperplane orthogonal to
//! w at a distance `step` from the symmetric orbit: one pseudo-arclength corrector step
//! along w, which cannot fall back onto the symmetric branch (that branch is orthogonal
//! to w at the bifurcation). Its direction is the secant from the symmetric orbit.

use super::shooting::PeriodicOrbitProblem;
use crate::branch::{ContinuationProblem, SpecialKind, SpecialPoint};
use crate::error::{Error, Result};
use crate::newton::{NewtonOptions, newton};
use crate::system::VectorField;
use nalgebra::{DMatrix, DVector};

/// The first orbit of the asymmetric branch, for [`crate::branch::continuation`] of the
/// full-period problem.
#[derive(Debug, Clone, PartialEq)]
pub struct SwitchedStart {
    /// The full-period unknowns of the first asymmetric orbit.
    pub u: DVector<f64>,
    /// Its parameter.
    pub p: f64,
    /// The unit secant (du, dp) from the symmetric orbit: the continuation's direction.
    pub direction: DVector<f64>,
}

/// The first orbit of the asymmetric branch at the symmetry breaking `sb` of the branch
/// of `symmetric` (half-period shooting), as unknowns of `full` (the same field without
/// the symmetry; its segment count must divide 2 M, M that of `symmetric`), a distance
/// `step` (in the full problem's unknowns, unscaled) along the critical mode. The full
/// problem's phase reference is set to the symmetric orbit's start.
pub fn switch_at_symmetry_breaking<F: VectorField, G: VectorField>(
    symmetric: &mut PeriodicOrbitProblem<F>,
    sb: &SpecialPoint,
    full: &mut PeriodicOrbitProblem<G>,
    step: f64,
    opts: &NewtonOptions,
) -> Result<SwitchedStart> {
    if sb.kind != SpecialKind::SymmetryBreaking {
        return Err(Error::InvalidArgument(format!(
            "branch switching needs a symmetry-breaking point, not a {:?}",
            sb.kind
        )));
    }
    let (m_half, m_full) = (symmetric.segment_count(), full.segment_count());
    if full.symmetry().is_some() || (2 * m_half) % m_full != 0 {
        return Err(Error::InvalidArgument(format!(
            "the full-period problem must have no symmetry and a segment count dividing {} (it has {m_full})",
            2 * m_half
        )));
    }
    let u_sym = DVector::from_column_slice(&sb.u);
    let period = symmetric.period(&u_sym);
    let (starts, modes) = symmetric.symmetry_breaking_mode(&u_sym, sb.p)?;
    let every = 2 * m_half / m_full;
    let mut u0 = full.unknowns_from_starts(
        &starts.iter().step_by(every).cloned().collect::<Vec<_>>(),
        period,
    );
    let n = starts[0].len();
    let mut w = DVector::zeros(u0.len() + 1);
    for (j, mode) in modes.iter().step_by(every).enumerate() {
        w.rows_mut(j * n, n).copy_from(mode);
    }
    let f0 = full.field().eval_vec(&starts[0], sb.p);
    full.set_phase_reference(&starts[0], &f0, period);
    // The mode's component along the flow is a phase shift (dt f(x_j) at every start),
    // which the phase condition forbids: it is removed, so that w is orthogonal to
    // f(x_0) in its first block.
    let f0 = DVector::from_column_slice(&f0);
    let along = w.rows(0, n).dot(&f0) / f0.norm_squared();
    for j in 0..m_full {
        let fj = DVector::from_column_slice(&full.field().eval_vec(&starts[j * every], sb.p));
        let mut block = w.rows_mut(j * n, n);
        block -= fj * along;
    }
    let norm = w.norm();
    if !(norm > 0.0 && norm.is_finite()) {
        return Err(Error::InvalidArgument(
            "the symmetry-breaking mode vanishes along the phase condition".into(),
        ));
    }
    w /= norm;
    let nu = u0.len();
    let mut y0 = DVector::zeros(nu + 1);
    y0.rows_mut(0, nu).copy_from(&u0);
    y0[nu] = sb.p;
    let mut y = &y0 + &w * step;
    let mut r = DVector::zeros(nu);
    let mut jac = DMatrix::zeros(nu, nu + 1);
    newton(
        |y, res, big| {
            let u = y.rows(0, nu).into_owned();
            full.residual_jacobian(&u, y[nu], &mut r, &mut jac)?;
            big.view_mut((0, 0), (nu, nu + 1)).copy_from(&jac);
            res.rows_mut(0, nu).copy_from(&r);
            res[nu] = (y - &y0).dot(&w) - step;
            big.row_mut(nu).copy_from(&w.transpose());
            Ok(())
        },
        &mut y,
        opts,
    )?;
    u0.copy_from(&y.rows(0, nu));
    let secant = &y - &y0;
    Ok(SwitchedStart {
        direction: &secant / secant.norm(),
        p: y[nu],
        u: u0,
    })
}
