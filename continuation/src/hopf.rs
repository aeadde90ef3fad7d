//! Hopf points of equilibria: the parameter where a complex pair of eigenvalues of the
//! Jacobian crosses the imaginary axis, with the crossing frequency and the critical
//! eigenvector (the start of the periodic branch).
//!
//! Method: continue the equilibrium over a grid of the interval (Newton, warm-started),
//! track g(p) = the largest real part among the non-real eigenvalues, take the first
//! sign change and refine it with Brent's method. g is continuous (a maximum of
//! continuous functions), and its zero is where the first complex pair crosses. Brent
//! converges to the floating-point resolution of g: with eigenvalues accurate to
//! eps |J| the parameter is accurate to eps |J| / |dg/dp|, far inside 1e-10 relative
//! for well-scaled problems.

use crate::eigen::eigenpairs;
use crate::equilibrium::{Equilibrium, solve_equilibrium};
use crate::error::{Error, HopfError, Result};
use crate::newton::NewtonOptions;
use crate::roots::brent;
use crate::system::VectorField;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// Options of the Hopf search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HopfOptions {
    /// Number of grid intervals over [p_lo, p_hi] scanned for a sign change.
    pub scan_intervals: usize,
    /// Relative tolerance on p for Brent's refinement.
    pub p_rel_tol: f64,
    /// An eigenvalue counts as non-real when |Im| > `imag_tol` (1 + |lambda|).
    pub imag_tol: f64,
    /// Newton options of the equilibrium solves.
    pub newton: NewtonOptions,
}

impl Default for HopfOptions {
    fn default() -> Self {
        Self {
            scan_intervals: 40,
            p_rel_tol: 1e-14,
            imag_tol: crate::eigen::REAL_TOL,
            newton: NewtonOptions::default(),
        }
    }
}

/// A located Hopf point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HopfPoint {
    /// Parameter value.
    pub p: f64,
    /// The equilibrium there.
    pub x: Vec<f64>,
    /// Crossing frequency omega > 0 (the imaginary part of the critical eigenvalue).
    pub omega: f64,
    /// Period 2 pi / omega of the emerging oscillation.
    pub period: f64,
    /// Real part of the critical eigenvalue at the returned p (zero up to round-off).
    pub real_part: f64,
    /// Right eigenvector of i omega (unit 2-norm, largest component real).
    pub eigenvector: Vec<Complex<f64>>,
    /// Whether the pair crosses from left to right as p increases.
    pub destabilizing_with_increasing_p: bool,
}

fn leading_complex_real_part(eq: &Equilibrium, imag_tol: f64) -> f64 {
    eq.eigenvalues
        .iter()
        .filter(|l| l.im.abs() > imag_tol * (1.0 + l.norm()))
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Every Hopf point the equilibrium branch through (`x_guess`, `p_start`) meets, in
/// order, with where the search ended.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfSearch {
    /// The Hopf points in the order the branch meets them.
    pub hopf_points: Vec<HopfPoint>,
    /// The folds of the branch met on the way (their parameter values), in order.
    pub folds: Vec<f64>,
    /// Why the branch ended: `ParameterBound` where it left the interval, else a budget
    /// or a failure (then the branch beyond was not seen).
    pub stop_reason: crate::branch::StopReason,
    /// The parameter of the branch's last point.
    pub last_p: f64,
}

/// Every Hopf point of the equilibrium branch through `x_guess` at `p_start`, followed
/// by pseudo-arclength continuation (through its folds, which a scan in the parameter
/// cannot pass) from `p_start` toward `p_end` until it leaves the interval between them
/// or `params.max_steps` are used: each located on the branch (Brent's method on the
/// critical pair's real part) and completed as a [`HopfPoint`] (omega, eigenvector,
/// crossing direction). `params.p_min` and `p_max` are set from the interval. The stop
/// reason says whether the whole branch in the interval was seen.
pub fn hopf_points<F: VectorField>(
    field: &F,
    x_guess: &[f64],
    p_start: f64,
    p_end: f64,
    params: &crate::branch::ContinuationParams,
    opts: &HopfOptions,
) -> Result<HopfSearch> {
    use crate::branch::{ContinuationParams, SpecialKind, continuation};
    let eq = solve_equilibrium(field, x_guess, p_start, &opts.newton)?;
    let n = field.dim();
    let mut direction = nalgebra::DVector::zeros(n + 1);
    direction[n] = if p_end >= p_start { 1.0 } else { -1.0 };
    let params = ContinuationParams {
        p_min: p_start.min(p_end),
        p_max: p_start.max(p_end),
        ..params.clone()
    };
    let mut problem = crate::equilibrium::EquilibriumProblem { field };
    let u0 = nalgebra::DVector::from_column_slice(&eq.x);
    let branch = continuation(
        &mut problem,
        &u0,
        p_start,
        Some(&direction),
        params,
        &mut |_| {},
    )?;
    let mut hopf_points = Vec::new();
    for sp in branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Hopf)
    {
        hopf_points.push(HopfPoint::from_special_point(field, sp, opts)?);
    }
    Ok(HopfSearch {
        hopf_points,
        folds: branch.folds().map(|f| f.p).collect(),
        last_p: branch.points.last().map_or(p_start, |p| p.p),
        stop_reason: branch.stop_reason,
    })
}

/// Locates the first Hopf point of the equilibrium branch through `x_guess` in the
/// interval from `p_lo` to `p_hi` (scanned in that order). The scan solves for the
/// equilibrium at each grid value, so it follows one sheet of the branch and cannot pass
/// a fold of it: where a real eigenvalue crosses zero between two grid values (the
/// Jacobian's determinant changes sign) it fails with [`HopfError::FoldInScan`] rather
/// than return a Hopf point beyond the fold, which need not be the branch's first.
/// [`hopf_points`] continues the branch through its folds and finds every Hopf point on
/// it.
pub fn locate_hopf<F: VectorField>(
    field: &F,
    x_guess: &[f64],
    p_lo: f64,
    p_hi: f64,
    opts: &HopfOptions,
) -> Result<HopfPoint> {
    if !(p_lo.is_finite() && p_hi.is_finite()) || p_lo == p_hi || opts.scan_intervals == 0 {
        return Err(Error::InvalidArgument(format!(
            "Hopf search interval [{p_lo}, {p_hi}] with {} scan intervals",
            opts.scan_intervals
        )));
    }
    let g_of = |eq: &Equilibrium| leading_complex_real_part(eq, opts.imag_tol);
    let first_eq = solve_equilibrium(field, x_guess, p_lo, &opts.newton)?;
    let (bracket, g_last) = scan(field, &first_eq, p_hi, opts.scan_intervals, 0, opts)?;
    let Some((eq_a, ga, eq_b, gb)) = bracket else {
        return Err(Error::Hopf(HopfError::NoHopfInInterval {
            p_lo,
            p_hi,
            re_lo: g_of(&first_eq),
            re_hi: g_last,
        }));
    };
    let mut x_warm = eq_a.x.clone();
    let xtol = opts.p_rel_tol * eq_a.p.abs().max(eq_b.p.abs()).max(f64::MIN_POSITIVE);
    let p_star = brent(
        |p| {
            let e = solve_equilibrium(field, &x_warm, p, &opts.newton)?;
            x_warm.clone_from(&e.x);
            Ok(g_of(&e))
        },
        eq_a.p,
        eq_b.p,
        ga,
        gb,
        xtol,
    )?;
    // The crossing direction comes from the bracket: no extra solves.
    HopfPoint::with_direction(field, &x_warm, p_star, opts, (gb > ga) == (eq_b.p > eq_a.p))
}

/// A Hopf point's bracket: the equilibria on either side with their test values.
type Bracket = (Equilibrium, f64, Equilibrium, f64);

/// How many times a scan interval where a complex pair appears or disappears (the test
/// function is finite at one end only) is scanned again on a finer grid: a pair born
/// from two real eigenvalues just before its Hopf point (near a Bogdanov-Takens point,
/// AUTO-07p's `ab` with B = 16) has its crossing inside such an interval.
const SCAN_REFINEMENTS: usize = 3;

/// Subintervals of a refined scan interval.
const SCAN_REFINED_INTERVALS: usize = 16;

/// The first sign change of the leading complex pair's real part on the grid of
/// `intervals` from `from` (a solved equilibrium) to `p_to`, with the test value at the
/// grid's last point; an interval where the pair appears or disappears is scanned again
/// finer (`SCAN_REFINEMENTS` deep). A sign change of the Jacobian's determinant is an
/// error ([`HopfError::FoldInScan`]).
fn scan<F: VectorField>(
    field: &F,
    from: &Equilibrium,
    p_to: f64,
    intervals: usize,
    depth: usize,
    opts: &HopfOptions,
) -> Result<(Option<Bracket>, f64)> {
    let g_of = |eq: &Equilibrium| leading_complex_real_part(eq, opts.imag_tol);
    // The determinant is the product of the eigenvalues.
    let det_sign = |eq: &Equilibrium| {
        let det = eq
            .eigenvalues
            .iter()
            .fold(nalgebra::Complex::new(1.0, 0.0), |a, l| a * l);
        det.re.signum()
    };
    let p_from = from.p;
    let mut eq = from.clone();
    let mut g_prev = g_of(&eq);
    for i in 1..=intervals {
        let p = p_from + (p_to - p_from) * i as f64 / intervals as f64;
        let next = solve_equilibrium(field, &eq.x, p, &opts.newton)?;
        if det_sign(&next) != det_sign(&eq) {
            return Err(Error::Hopf(HopfError::FoldInScan { p_a: eq.p, p_b: p }));
        }
        let g = g_of(&next);
        if g_prev.is_finite() && g.is_finite() && g_prev.signum() != g.signum() {
            return Ok((Some((eq, g_prev, next, g)), g));
        }
        if g_prev.is_finite() != g.is_finite() && depth < SCAN_REFINEMENTS {
            if let (Some(bracket), _) =
                scan(field, &eq, p, SCAN_REFINED_INTERVALS, depth + 1, opts)?
            {
                return Ok((Some(bracket), g));
            }
        }
        eq = next;
        g_prev = g;
    }
    Ok((None, g_prev))
}

impl HopfPoint {
    /// The Hopf point at parameter `p` (already located, by [`locate_hopf`] or as a
    /// special point of an equilibrium branch): the equilibrium near `x_guess`, the
    /// critical pair (the complex pair with largest real part), its eigenvector, and the
    /// crossing direction from the real part at p +- 1e-6 max(|p|, 1).
    pub fn at<F: VectorField>(
        field: &F,
        x_guess: &[f64],
        p: f64,
        opts: &HopfOptions,
    ) -> Result<HopfPoint> {
        let eq = solve_equilibrium(field, x_guess, p, &opts.newton)?;
        let h = 1e-6 * p.abs().max(1.0);
        let re = |q: f64| -> Result<f64> {
            let e = solve_equilibrium(field, &eq.x, q, &opts.newton)?;
            Ok(leading_complex_real_part(&e, opts.imag_tol))
        };
        let destabilizing = re(p + h)? > re(p - h)?;
        Self::with_direction(field, &eq.x, p, opts, destabilizing)
    }

    /// The Hopf point at `p` with a known crossing direction.
    fn with_direction<F: VectorField>(
        field: &F,
        x_guess: &[f64],
        p: f64,
        opts: &HopfOptions,
        destabilizing: bool,
    ) -> Result<HopfPoint> {
        let eq = solve_equilibrium(field, x_guess, p, &opts.newton)?;
        let jac = field.jacobian_mat(&eq.x, p);
        let critical = eigenpairs(&jac)?
            .into_iter()
            .filter(|e| e.value.im > opts.imag_tol * (1.0 + e.value.norm()))
            .max_by(|a, b| a.value.re.total_cmp(&b.value.re))
            .ok_or(Error::EigenFailed { n: field.dim() })?;
        let omega = critical.value.im;
        Ok(HopfPoint {
            p,
            x: eq.x,
            omega,
            period: 2.0 * std::f64::consts::PI / omega,
            real_part: critical.value.re,
            eigenvector: normalize_phase(critical.vector),
            destabilizing_with_increasing_p: destabilizing,
        })
    }

    /// The Hopf point of a special point of kind `Hopf` found by continuing an
    /// equilibrium ([`crate::EquilibriumProblem`]): the same type, whichever locator found it.
    pub fn from_special_point<F: VectorField>(
        field: &F,
        sp: &crate::branch::SpecialPoint,
        opts: &HopfOptions,
    ) -> Result<HopfPoint> {
        if sp.kind != crate::branch::SpecialKind::Hopf {
            return Err(Error::InvalidArgument(format!(
                "a {:?} point is not a Hopf point",
                sp.kind
            )));
        }
        HopfPoint::at(field, &sp.u, sp.p, opts)
    }
}

/// Rotates a complex vector so that its largest component is real and positive.
fn normalize_phase(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    if let Some(big) = v
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
    {
        if big.norm() > 0.0 {
            let rot = big.conj() / big.norm();
            v.iter_mut().for_each(|c| *c *= rot);
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_problems::{Brusselator, HopfNormalForm};

    /// A real eigenvalue crossing zero on the scanned branch (x' = p x - x^2, y' = -y at
    /// the origin: a transcritical point at p = 0, beyond which the scan could follow
    /// either branch) stops the scan with the interval it lies in, instead of a verdict
    /// about Hopf points beyond it.
    #[test]
    fn the_scan_stops_where_a_real_eigenvalue_crosses_zero() {
        let field = crate::FiniteDifferences::new(2, |x: &[f64], p: f64, f: &mut [f64]| {
            f[0] = p * x[0] - x[0] * x[0];
            f[1] = -x[1];
        });
        let e = locate_hopf(&field, &[0.0, 0.0], -1.0, 1.0, &HopfOptions::default()).unwrap_err();
        let Error::Hopf(HopfError::FoldInScan { p_a, p_b }) = e else {
            panic!("{e}");
        };
        assert!(p_a < 0.0 && p_b >= 0.0 && p_b - p_a < 0.1, "{p_a} {p_b}");
    }

    /// Brusselator: Hopf at b = 1 + a^2 with omega = a (closed form).
    #[test]
    fn brusselator_hopf_in_closed_form() {
        for a in [1.0, 2.0, 0.7] {
            let sys = Brusselator { a };
            let h = locate_hopf(&sys, &[a, 1.0], 0.5, 8.0, &HopfOptions::default()).unwrap();
            let b_exact = 1.0 + a * a;
            assert!(
                (h.p - b_exact).abs() <= 1e-10 * b_exact,
                "a = {a}: b = {} vs {b_exact}",
                h.p
            );
            assert!((h.omega - a).abs() <= 1e-10 * a, "omega {} vs {a}", h.omega);
            assert!(h.destabilizing_with_increasing_p);
            assert!(h.real_part.abs() < 1e-12);
        }
    }

    /// Shifted Hopf normal form: eigenvalues (p - p0) +- i omega at the origin. The
    /// eigenvector of i omega is (1, -i)/sqrt 2 in these coordinates.
    #[test]
    fn normal_form_hopf_and_eigenvector() {
        let sys = HopfNormalForm {
            p0: 1.7,
            omega: 3.0,
            c3: 1.0,
            c5: -1.0,
        };
        let h = locate_hopf(&sys, &[0.0, 0.0], 0.3, 5.0, &HopfOptions::default()).unwrap();
        assert!((h.p - 1.7).abs() < 1e-10 * 1.7);
        assert!((h.omega - 3.0).abs() < 1e-10 * 3.0);
        let v = &h.eigenvector;
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let ok = |c: Complex<f64>, e: Complex<f64>| (c - e).norm() < 1e-12;
        assert!(
            (ok(v[0], Complex::new(s, 0.0)) && ok(v[1], Complex::new(0.0, -s)))
                || (ok(v[1], Complex::new(s, 0.0)) && ok(v[0], Complex::new(0.0, s))),
            "{v:?}"
        );
    }

    #[test]
    fn no_hopf_is_an_error_with_the_numbers() {
        let sys = Brusselator { a: 1.0 };
        let e = locate_hopf(&sys, &[1.0, 1.0], 0.5, 1.5, &HopfOptions::default()).unwrap_err();
        assert!(
            matches!(e, Error::Hopf(HopfError::NoHopfInInterval { .. })),
            "{e}"
        );
    }
}
