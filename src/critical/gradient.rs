//! Parameter sensitivities of the critical speeds, from the systems that define them
//! (no re-run of the analysis per parameter).
//!
//! - **v_L**, the Hopf point of the trivial solution: the critical pair's real part
//!   g(v, theta) vanishes there, so dv_L/dtheta = -g_theta / g_v. g is the real part of
//!   the eigenvalue of the 4 x 4 Jacobian at x = 0 nearest to i omega_H; its derivatives
//!   are central differences at steps of 1e-3 and 5e-4 of the speed and of each
//!   parameter (relative), Richardson-extrapolated: truncation O(h^4), rounding 2e-9
//!   relative (measured against differences of the whole analysis: 3e-7 at most).
//! - **v_NL at a fold of cycles**: the shooting residual R(u, v; theta) = 0 (with its phase
//!   condition) has a singular dR/du there, with left null vector w* (from the fold
//!   solver, normalized to w*^T dR/dv = 1), so dv_NL/dtheta = -w*^T dR/dtheta. The fold is
//!   solved again from the reported orbit at the refinement's tolerances, and dR/dtheta
//!   comes from the variational equation of the flow in theta, s' = J s + df/dtheta,
//!   integrated with the state on one step sequence at the refinement's tolerances (the
//!   phase condition does not depend on theta). df/dtheta is a central difference of the
//!   field on the piece being integrated (step 1e-6 relative, error 1e-10); the flange
//!   force is continuous across the switching surfaces, so their motion with b adds no
//!   jump. Central differences of the flow itself were noisy at the 1e-5 level in flange
//!   contact (the step sequence changes with theta).
//! - v_NL at a supercritical Hopf point (v_NL = v_L) has v_L's gradient; at a period
//!   doubling, torus or symmetry-breaking point the gradient is not available (it needs
//!   that bifurcation's own defining system), and says so.

use super::error::{CriticalError, CriticalResult, numerical};
use super::hunting::bogie_orbit_problem;
use super::linear::LinearCritical;
use super::nonlinear::{NonlinearCase, NonlinearCritical};
use super::options::{BranchOptions, amplitude_scale};
use crate::model::{Bogie, BogieParams};
use continuation::branch::{FoldOptions, singular_borders, solve_fold};
use continuation::eigen::eigenvalues;
use continuation::{Dop853, IntegratorOptions, Piece, VectorField, flow_with_derivatives};
use nalgebra::DMatrix;
use nalgebra::DVector;
use serde::Serialize;
use std::collections::BTreeMap;

/// Relative step of the central differences of the critical real part in the speed and
/// in a parameter for v_L, extrapolated from h and h / 2: the eigenvalues of the bogie's
/// Jacobian carry rounding errors of 1e-11 (eps times its norm), which a step of 1e-5
/// turns into 6e-7 of the derivative; at 1e-3 that is 2e-9, and the extrapolation takes
/// the truncation error to O(h^4).
const LINEAR_STEP: f64 = 1e-3;

/// Relative step of the central differences of the vector field (not the flow) in a
/// parameter, for the flow's sensitivity: f is smooth in every parameter, so the
/// truncation error is 1e-12 and the rounding 1e-10 relative.
const FIELD_STEP: f64 = 1e-6;

/// The fold solved again for its left null vector must lie within this (relative) of the
/// reported v_NL: both are solutions of the same system at tolerances of 1e-10.
const FOLD_IDENTITY_TOL: f64 = 1e-7;

/// The gradients of v_L and v_NL over every settable parameter, in m/s per SI unit, and
/// the elasticities (theta / v) dv/dtheta.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensitivities {
    /// dv_L / dtheta by parameter name.
    pub v_linear: BTreeMap<String, f64>,
    /// dv_NL / dtheta by parameter name, where available.
    pub v_nonlinear: Option<BTreeMap<String, f64>>,
    /// Why dv_NL / dtheta is not available, where it is not.
    pub v_nonlinear_unavailable: Option<String>,
    /// (theta / v_L) dv_L / dtheta.
    pub elasticity_linear: BTreeMap<String, f64>,
    /// (theta / v_NL) dv_NL / dtheta, where available.
    pub elasticity_nonlinear: Option<BTreeMap<String, f64>>,
}

/// The parameters a gradient is taken over: every settable one (beta and kappa follow
/// alpha and x_f).
pub fn gradient_parameters() -> Vec<&'static str> {
    BogieParams::names()
        .into_iter()
        .filter(|n| !BogieParams::is_derived(n))
        .collect()
}

/// `params` with `name` moved by `delta` (through `BogieParams::set`, as `--set` does).
fn moved(params: &BogieParams, name: &str, delta: f64) -> CriticalResult<BogieParams> {
    let mut p = params.clone();
    let value = p.get(name).expect("a parameter of the list") + delta;
    p.set(name, value).map_err(|e| {
        CriticalError::Uncertified(format!(
            "the sensitivity to {name}: its difference step to {value} is refused: {e}"
        ))
    })?;
    Ok(p)
}

/// The two points of a difference quotient in parameter `name` at step h: theta + h and
/// theta - h (central), or theta + h and theta itself (forward) where theta - h would
/// leave the parameter's domain (a spring or damper set to 0).
#[derive(Debug, Clone, Copy)]
struct Stencil {
    h: f64,
    central: bool,
}

impl Stencil {
    /// The stencil of relative step `rel`: of theta, or where theta = 0 of the
    /// parameter's printed value (the scale of its effect; 1e-3 where that is 0 too).
    fn new(params: &BogieParams, name: &str, rel: f64) -> Self {
        let value = params.get(name).expect("a parameter of the list");
        let printed = BogieParams::default()
            .get(name)
            .expect("a parameter of the list");
        let scale = [value, printed, 1e-3]
            .into_iter()
            .find(|x| *x != 0.0)
            .expect("1e-3 is not zero");
        let h = rel * scale.abs();
        let central = BogieParams::lower_bound(name).is_none_or(|lo| value - h >= lo);
        Self { h, central }
    }

    /// The parameters at the stencil's two points, at `scale` times its step, and the
    /// distance between them.
    fn points(
        self,
        params: &BogieParams,
        name: &str,
        scale: f64,
    ) -> CriticalResult<(BogieParams, BogieParams, f64)> {
        let h = scale * self.h;
        let plus = moved(params, name, h)?;
        Ok(if self.central {
            (plus, moved(params, name, -h)?, 2.0 * h)
        } else {
            (plus, params.clone(), h)
        })
    }

    /// The derivative of f in the parameter from the quotients at the step and at half of
    /// it, Richardson-extrapolated (error O(h^4) central, O(h^2) forward).
    fn derivative(
        self,
        params: &BogieParams,
        name: &str,
        mut f: impl FnMut(&BogieParams) -> CriticalResult<f64>,
    ) -> CriticalResult<f64> {
        let mut quotient = |scale: f64| -> CriticalResult<f64> {
            let (a, b, width) = self.points(params, name, scale)?;
            Ok((f(&a)? - f(&b)?) / width)
        };
        let (coarse, fine) = (quotient(1.0)?, quotient(0.5)?);
        let k = if self.central { 4.0 } else { 2.0 };
        Ok((k * fine - coarse) / (k - 1.0))
    }
}

/// The sensitivities of `lin` and `nl` (computed for `params` with `opts`) to every
/// settable parameter.
pub fn sensitivities(
    params: &BogieParams,
    lin: &LinearCritical,
    nl: &NonlinearCritical,
    opts: &BranchOptions,
) -> CriticalResult<Sensitivities> {
    sensitivities_over(params, lin, nl, opts, &gradient_parameters())
}

/// [`sensitivities`] to the parameters `names` alone (each must be one of
/// [`gradient_parameters`]): the cost grows with their number.
pub fn sensitivities_over(
    params: &BogieParams,
    lin: &LinearCritical,
    nl: &NonlinearCritical,
    opts: &BranchOptions,
    names: &[&str],
) -> CriticalResult<Sensitivities> {
    let names = names.to_vec();
    let v_linear = linear_gradient(params, lin, &names)?;
    let (v_nonlinear, unavailable) = match nl.case {
        NonlinearCase::Fold => (Some(fold_gradient(params, nl, opts, &names)?), None),
        NonlinearCase::HopfPoint => (Some(v_linear.clone()), None),
        other => (
            None,
            Some(format!(
                "v_NL is a {other:?} point, whose sensitivity needs that bifurcation's defining system (not implemented); only the fold and the supercritical Hopf point have one"
            )),
        ),
    };
    let elasticity = |g: &BTreeMap<String, f64>, v: f64| -> BTreeMap<String, f64> {
        g.iter()
            .map(|(n, d)| (n.clone(), params.get(n).unwrap_or(f64::NAN) / v * d + 0.0))
            .collect()
    };
    Ok(Sensitivities {
        elasticity_linear: elasticity(&v_linear, lin.v_linear),
        elasticity_nonlinear: v_nonlinear.as_ref().map(|g| elasticity(g, nl.v_nonlinear)),
        v_linear,
        v_nonlinear,
        v_nonlinear_unavailable: unavailable,
    })
}

/// Re of the eigenvalue of the Jacobian at x = 0 nearest to i omega.
fn critical_real_part(params: &BogieParams, v: f64, omega: f64) -> CriticalResult<f64> {
    let bogie = Bogie::new(params.clone());
    let jac = bogie.jacobian_mat(&[0.0; 4], v);
    let values = eigenvalues(&jac).map_err(numerical(format!(
        "the eigenvalues of the trivial solution at v = {v} m/s"
    )))?;
    let target = nalgebra::Complex::new(0.0, omega);
    Ok(values
        .iter()
        .min_by(|a, b| (*a - target).norm().total_cmp(&(*b - target).norm()))
        .map_or(f64::NAN, |l| l.re))
}

/// dv_L / dtheta over every settable parameter, from the Hopf condition alone (no
/// periodic branch).
pub fn linear_sensitivities(
    params: &BogieParams,
    lin: &LinearCritical,
) -> CriticalResult<BTreeMap<String, f64>> {
    linear_gradient(params, lin, &gradient_parameters())
}

fn linear_gradient(
    params: &BogieParams,
    lin: &LinearCritical,
    names: &[&str],
) -> CriticalResult<BTreeMap<String, f64>> {
    let (v, omega) = (lin.v_linear, lin.hopf_omega);
    let at = |h: f64| {
        Ok(
            (critical_real_part(params, v + h, omega)? - critical_real_part(params, v - h, omega)?)
                / (2.0 * h),
        )
    };
    let hv = LINEAR_STEP * v;
    let g_v = (4.0 * at(0.5 * hv)? - at(hv)?) / 3.0;
    let mut out = BTreeMap::new();
    for name in names {
        let g_theta = Stencil::new(params, name, LINEAR_STEP)
            .derivative(params, name, |p| critical_real_part(p, v, omega))?;
        // A parameter that does not enter the Jacobian at x = 0 (the flange's, the dead
        // band's) gives an exact zero (not -0).
        out.insert(name.to_string(), -g_theta / g_v + 0.0);
    }
    Ok(out)
}

fn fold_gradient(
    params: &BogieParams,
    nl: &NonlinearCritical,
    opts: &BranchOptions,
    names: &[&str],
) -> CriticalResult<BTreeMap<String, f64>> {
    let mut problem = bogie_orbit_problem(params, opts)?;
    let (integrator, newton_tol) = match &opts.refinement {
        Some(r) => (r.integrator.clone(), r.newton_tol),
        None => (
            opts.shooting.integrator.clone(),
            opts.continuation.newton_tol,
        ),
    };
    problem.set_integrator_options(integrator.clone());
    let context = || {
        format!(
            "solving the fold at v_NL = {} m/s again for its sensitivity",
            nl.v_nonlinear
        )
    };
    let u0 = problem
        .initial_unknowns(&nl.fold_x0, nl.fold_period, nl.v_nonlinear)
        .map_err(numerical(context()))?;
    let borders =
        singular_borders(&mut problem, &u0, nl.v_nonlinear).map_err(numerical(context()))?;
    let fold_opts = FoldOptions {
        residual_tol: newton_tol * amplitude_scale(params),
        param_scale: opts.continuation.param_scale,
        ..FoldOptions::default()
    };
    let fold = solve_fold(&mut problem, &u0, nl.v_nonlinear, &borders, &fold_opts)
        .map_err(numerical(context()))?;
    // The fold solved again must be v_NL's own, not a neighbour the solver slid to.
    if (fold.p - nl.v_nonlinear).abs() > FOLD_IDENTITY_TOL * nl.v_nonlinear.abs().max(1.0) {
        return Err(CriticalError::Uncertified(format!(
            "the fold solved again for the sensitivity lies at {} m/s, not at v_NL = {} m/s",
            fold.p, nl.v_nonlinear
        )));
    }
    let u = DVector::from_column_slice(&fold.u);
    let (n, m) = (4, problem.segment_count());
    let tau = problem.period(&u) / (2.0 * m as f64);
    let w = &fold.left_null_vector;
    // The state chooses the steps; the sensitivity rides on them without error control
    // of its own: df/dtheta of the dead band's parameters is steep next to q1 = 0, where
    // controlling it stalled the steps (and it is smooth on every piece).
    let mut dop = Dop853::new(IntegratorOptions {
        error_components: 4,
        tail_tolerance_factor: None,
        ..integrator
    });
    let mut out = BTreeMap::new();
    for name in names {
        let field = ParameterField::new(params, name, fold.p)?;
        let theta = params.get(name).expect("a parameter of the list");
        let mut w_r_theta = 0.0;
        for i in 0..m {
            let x = problem.segment_start(&u, i);
            let d = flow_with_derivatives(&field, x, theta, tau, &mut dop).map_err(numerical(
                format!("the flow's sensitivity to {name} at v_NL = {} m/s", fold.p),
            ))?;
            for c in 0..n {
                w_r_theta += w[i * n + c] * d.dxdp[c];
            }
        }
        out.insert(name.to_string(), -w_r_theta + 0.0);
    }
    Ok(out)
}

/// The bogie at a fixed speed as a field of one of its parameters: f(x; theta) = the
/// bogie's f at (x, v) with the parameter `name` = theta, whose df/dtheta is a central
/// difference of the field on the same piece. Only theta = the parameter's value in
/// `params` is evaluated (the flow's sensitivity there).
struct ParameterField {
    base: Bogie,
    plus: Bogie,
    minus: Bogie,
    width: f64,
    v: f64,
}

impl ParameterField {
    fn new(params: &BogieParams, name: &str, v: f64) -> CriticalResult<Self> {
        let (plus, minus, width) =
            Stencil::new(params, name, FIELD_STEP).points(params, name, 1.0)?;
        Ok(Self {
            base: Bogie::new(params.clone()),
            plus: Bogie::new(plus),
            minus: Bogie::new(minus),
            width,
            v,
        })
    }

    fn dfdtheta_on(&self, piece: Option<Piece>, x: &[f64], fp: &mut [f64]) {
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        match piece {
            Some(piece) => {
                self.plus.eval_on(piece, x, self.v, &mut a);
                self.minus.eval_on(piece, x, self.v, &mut b);
            }
            None => {
                self.plus.eval(x, self.v, &mut a);
                self.minus.eval(x, self.v, &mut b);
            }
        }
        for c in 0..4 {
            fp[c] = (a[c] - b[c]) / self.width;
        }
    }
}

impl VectorField for ParameterField {
    fn dim(&self) -> usize {
        4
    }
    fn eval(&self, x: &[f64], _theta: f64, f: &mut [f64]) {
        self.base.eval(x, self.v, f);
    }
    fn jacobian(&self, x: &[f64], _theta: f64, jac: &mut DMatrix<f64>) {
        self.base.jacobian(x, self.v, jac);
    }
    fn dfdp(&self, x: &[f64], _theta: f64, fp: &mut [f64]) {
        self.dfdtheta_on(None, x, fp);
    }
    fn switching_count(&self) -> usize {
        self.base.switching_count()
    }
    fn switching(&self, x: &[f64], _theta: f64, s: &mut [f64]) {
        self.base.switching(x, self.v, s);
    }
    fn eval_on(&self, piece: Piece, x: &[f64], _theta: f64, f: &mut [f64]) {
        self.base.eval_on(piece, x, self.v, f);
    }
    fn eval_with_derivatives_on(
        &self,
        piece: Piece,
        x: &[f64],
        _theta: f64,
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
        fp: &mut [f64],
    ) {
        let mut fv = [0.0; 4];
        self.base
            .eval_with_derivatives_on(piece, x, self.v, f, jac, &mut fv);
        self.dfdtheta_on(Some(piece), x, fp);
    }
}
