//! Critical speeds. The linear critical speed v_L is the Hopf point of the trivial
//! solution x = 0: the speed where the hunting mode's complex pair of eigenvalues of the
//! Jacobian crosses the imaginary axis (the paper's section 2.1). The nonlinear critical
//! speed v_NL is the fold (limit point) of the branch of periodic orbits that leaves the
//! Hopf point: below it no hunting orbit exists.

use crate::model::{Bogie, BogieParams};
use anyhow::{Context, Result};
use continuation::branch::{
    Branch, BranchPoint, ContinuationParams, SpecialKind, Spectrum, StopReason, continuation,
};
use continuation::periodic::{
    HopfBranchStart, HopfKind, PeriodicOrbitProblem, ShootingOptions, orbit_near_hopf,
    trivial_multiplier,
};
use continuation::{HopfOptions, HopfPoint, IntegratorOptions, NewtonOptions, locate_hopf};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Where and how to look for the critical speeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CriticalOptions {
    /// Lowest speed scanned for the Hopf point [m/s].
    pub v_min: f64,
    /// Highest speed scanned for the Hopf point [m/s].
    pub v_max: f64,
    /// Options of the Hopf search (scan grid, tolerances).
    pub hopf: HopfOptions,
}

impl Default for CriticalOptions {
    fn default() -> Self {
        Self {
            v_min: 5.0,
            v_max: 300.0,
            hopf: HopfOptions {
                scan_intervals: 59,
                ..HopfOptions::default()
            },
        }
    }
}

/// The linear critical speed with the Hopf data behind it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearCritical {
    /// Linear critical speed v_L [m/s].
    pub v_linear: f64,
    /// Angular frequency of the hunting mode at v_L [rad/s].
    pub hopf_omega: f64,
    /// Period 2 pi / omega [s].
    pub hopf_period: f64,
    /// The full Hopf point (equilibrium, critical eigenvector).
    pub hopf: HopfPoint,
}

/// The linear critical speed of the bogie with parameters `params`.
pub fn linear_critical_speed(
    params: &BogieParams,
    opts: &CriticalOptions,
) -> Result<LinearCritical> {
    let bogie = Bogie::new(params.clone());
    let hopf =
        locate_hopf(&bogie, &[0.0; 4], opts.v_min, opts.v_max, &opts.hopf).with_context(|| {
            format!(
                "locating the Hopf point of the trivial solution between {} and {} m/s",
                opts.v_min, opts.v_max
            )
        })?;
    Ok(LinearCritical {
        v_linear: hopf.p,
        hopf_omega: hopf.omega,
        hopf_period: hopf.period,
        hopf,
    })
}

/// How the periodic (hunting) branch is computed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BranchOptions {
    /// Shooting discretization (segments, integrator tolerances, scales).
    pub shooting: ShootingOptions,
    /// Pseudo-arclength continuation parameters.
    pub continuation: ContinuationParams,
    /// Amplitude of q1 [m] of the first orbit, next to the Hopf point.
    pub start_amplitude_q1: f64,
    /// Newton options of the first orbits.
    pub newton: NewtonOptions,
}

impl Default for BranchOptions {
    fn default() -> Self {
        Self {
            shooting: ShootingOptions {
                segments: 1,
                // Millimetres, milliradians, centimetres per second: the orbit's natural
                // units, so that a unit step weighs state and speed alike.
                state_scales: vec![1e-3, 1e-3, 1e-2, 1e-2],
                period_scale: 1e-2,
                state_guard: 100.0,
                // The step size controls the state and the transition matrix, so the
                // monodromy matrix is as accurate as the orbit: the trivial multiplier
                // stays within 1e-6 of 1 on the whole branch, also in flange contact.
                integrator: IntegratorOptions::with_tolerances(1e-11, 1e-14),
                ..ShootingOptions::default()
            },
            continuation: ContinuationParams {
                ds: 0.02,
                ds_min: 1e-8,
                ds_max: 0.5,
                max_steps: 2000,
                param_scale: 1.0,
                ..ContinuationParams::default()
            },
            start_amplitude_q1: 2e-5,
            newton: NewtonOptions {
                residual_tol: 1e-12,
                ..NewtonOptions::default()
            },
        }
    }
}

impl BranchOptions {
    /// The options for many fold searches (UQ): the step sequence follows the state
    /// alone, half the cost of also controlling the transition matrix. Measured on the
    /// Hopf-to-fold branch: the same fold to 1e-10 m/s and the trivial multiplier within
    /// 1e-7 of 1 (in flange contact, beyond the fold, it drifts to 2e-6, which is why
    /// this is not the default).
    pub fn fold_search() -> Self {
        let mut o = Self::default();
        o.shooting.integrator.error_components = 4;
        o
    }
}

/// One periodic orbit of the hunting branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HuntingOrbit {
    /// Speed v [m/s].
    pub v: f64,
    /// Period [s].
    pub period: f64,
    /// max |q1| over the orbit [m].
    pub amplitude_q1: f64,
    /// max |q2| over the orbit [rad].
    pub amplitude_q2: f64,
    /// Whether the orbit is stable.
    pub stable: bool,
    /// Floquet multipliers (re, im), the trivial one included.
    pub multipliers: Vec<[f64; 2]>,
    /// |mu_trivial - 1|, an accuracy diagnostic.
    pub trivial_multiplier_distance: f64,
    /// Newton iterations of the corrector.
    pub newton_iterations: usize,
    /// Arclength step that reached the orbit.
    pub step_size: f64,
}

/// The periodic branch from the Hopf point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HuntingBranch {
    /// The Hopf point's kind.
    pub hopf_kind: HopfKind,
    /// Leading amplitude-equation coefficient / omega (see `continuation::periodic`).
    pub lyapunov_coefficient: f64,
    /// Measured order of that term (3 for smooth fields; 2 here, since the creep law is
    /// not twice differentiable at zero creepage).
    pub amplitude_order: f64,
    /// The orbits along the branch.
    pub orbits: Vec<HuntingOrbit>,
    /// Located folds (limit points of cycles), in order along the branch.
    pub folds: Vec<HuntingOrbit>,
    /// For each fold, the index of the orbit it follows in `orbits`.
    pub fold_after: Vec<usize>,
    /// Other special points (period doubling, Neimark-Sacker) as (kind, v).
    pub other_special_points: Vec<(SpecialKind, f64)>,
    /// Why the continuation stopped.
    pub stop_reason: StopReason,
}

/// The shooting problem of the bogie: half-period shooting with the symmetry S = -I
/// (the orbits satisfy x(t + T/2) = -x(t) because f is odd).
pub fn bogie_orbit_problem(
    params: &BogieParams,
    opts: &BranchOptions,
) -> Result<PeriodicOrbitProblem<Bogie>> {
    let s = -DMatrix::<f64>::identity(4, 4);
    Ok(PeriodicOrbitProblem::new(
        Bogie::new(params.clone()),
        opts.shooting.clone(),
        Some(s),
    )?)
}

/// The orbit data of a branch point or special point; `spectrum` (the multipliers the
/// continuation already computed there) avoids integrating the orbit's variational
/// equations again.
fn hunting_orbit(
    problem: &mut PeriodicOrbitProblem<Bogie>,
    u: &[f64],
    v: f64,
    spectrum: Option<&Spectrum>,
    newton_iterations: usize,
    step_size: f64,
) -> Result<HuntingOrbit> {
    let u = DVector::from_column_slice(u);
    let orbit = match spectrum {
        Some(s) => problem.orbit_with_multipliers(&u, v, s.values.clone())?,
        None => problem.orbit(&u, v)?,
    };
    Ok(HuntingOrbit {
        v,
        period: orbit.period,
        amplitude_q1: orbit.max_abs[0],
        amplitude_q2: orbit.max_abs[1],
        stable: orbit.stable,
        multipliers: orbit.multipliers.iter().map(|m| [m.re, m.im]).collect(),
        trivial_multiplier_distance: orbit.trivial_multiplier_distance,
        newton_iterations,
        step_size,
    })
}

/// The raw continuation from the Hopf point: the shooting problem (positioned on the last
/// orbit), the branch start with the Hopf classification, and the branch.
fn trace_branch(
    params: &BogieParams,
    lin: &LinearCritical,
    opts: &BranchOptions,
    v_min: f64,
    v_max: f64,
    observer: &mut dyn FnMut(usize, f64),
) -> Result<(PeriodicOrbitProblem<Bogie>, HopfBranchStart, Branch)> {
    let mut problem = bogie_orbit_problem(params, opts)?;
    let q1 = lin.hopf.eigenvector[0].norm();
    let rho = opts.start_amplitude_q1 / (2.0 * q1.max(1e-12));
    let start = orbit_near_hopf(&mut problem, &lin.hopf, rho, &opts.newton).with_context(|| {
        format!(
            "starting the periodic branch at the Hopf point v = {} m/s",
            lin.v_linear
        )
    })?;
    let mut cp = opts.continuation.clone();
    cp.p_min = v_min;
    cp.p_max = v_max;
    let mut step = 0;
    let branch = continuation(
        &mut problem,
        &start.u,
        start.p,
        Some(&start.direction),
        cp,
        &mut |pt| {
            observer(step, pt.p);
            step += 1;
        },
    )
    .with_context(|| {
        format!(
            "continuing the periodic branch from the Hopf point at {} m/s",
            lin.v_linear
        )
    })?;
    Ok((problem, start, branch))
}

/// |mu_trivial - 1| of a branch point (NaN without a spectrum).
fn trivial_distance(pt: &BranchPoint) -> f64 {
    pt.spectrum
        .as_ref()
        .and_then(|s| trivial_multiplier(&s.values))
        .map_or(f64::NAN, |(_, m)| (m - 1.0).norm())
}

/// Continues the periodic branch of the bogie from the Hopf point `lin` over
/// [v_min, v_max]. `observer` sees each accepted orbit's (step, v).
pub fn hunting_branch(
    params: &BogieParams,
    lin: &LinearCritical,
    opts: &BranchOptions,
    v_min: f64,
    v_max: f64,
    observer: &mut dyn FnMut(usize, f64),
) -> Result<HuntingBranch> {
    let (mut problem, start, branch) = trace_branch(params, lin, opts, v_min, v_max, observer)?;
    let mut orbits = Vec::with_capacity(branch.points.len());
    for pt in &branch.points {
        orbits.push(hunting_orbit(
            &mut problem,
            &pt.u,
            pt.p,
            pt.spectrum.as_ref(),
            pt.newton_iterations,
            pt.step_size,
        )?);
    }
    let mut folds = Vec::new();
    let mut fold_after = Vec::new();
    let mut other = Vec::new();
    for sp in &branch.special_points {
        if sp.kind == SpecialKind::Fold {
            folds.push(hunting_orbit(
                &mut problem,
                &sp.u,
                sp.p,
                sp.spectrum.as_ref(),
                0,
                0.0,
            )?);
            fold_after.push(sp.after);
        } else {
            other.push((sp.kind, sp.p));
        }
    }
    Ok(HuntingBranch {
        hopf_kind: start.kind,
        lyapunov_coefficient: start.lyapunov_coefficient,
        amplitude_order: start.amplitude_order,
        orbits,
        folds,
        fold_after,
        other_special_points: other,
        stop_reason: branch.stop_reason,
    })
}

/// The nonlinear critical speed: the lowest speed at which the hunting orbit exists.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NonlinearCritical {
    /// Nonlinear critical speed v_NL [m/s].
    pub v_nonlinear: f64,
    /// Period of the orbit at the fold [s] (the Hopf period when there is no fold).
    pub fold_period: f64,
    /// max |q1| of the orbit at the fold [m] (0 when there is no fold).
    pub fold_amplitude_q1: f64,
    /// Sub- or supercritical Hopf point.
    pub hopf_kind: HopfKind,
    /// Leading amplitude-equation coefficient / omega.
    pub lyapunov_coefficient: f64,
    /// Its measured order.
    pub amplitude_order: f64,
    /// The multipliers at the fold (re, im).
    pub fold_multipliers: Vec<[f64; 2]>,
    /// The largest |mu_trivial - 1| along the computed branch.
    pub max_trivial_multiplier_distance: f64,
    /// How v_NL was found.
    pub method: String,
    /// Orbits computed on the way.
    pub orbits_computed: usize,
}

/// v_NL = the fold of the periodic branch that leaves the Hopf point (continued down to
/// `v_floor`). For a supercritical Hopf point there is no fold below v_L: v_NL = v_L.
pub fn nonlinear_critical_speed(
    params: &BogieParams,
    lin: &LinearCritical,
    opts: &BranchOptions,
    v_floor: f64,
) -> Result<NonlinearCritical> {
    let mut o = opts.clone();
    o.continuation.stop_at_fold = true;
    let (mut problem, start, branch) = trace_branch(
        params,
        lin,
        &o,
        v_floor,
        lin.v_linear + 50.0,
        &mut |_, _| {},
    )?;
    let max_trivial = branch
        .points
        .iter()
        .map(trivial_distance)
        .fold(0.0, f64::max);
    if start.kind == HopfKind::Supercritical {
        return Ok(NonlinearCritical {
            v_nonlinear: lin.v_linear,
            fold_period: lin.hopf_period,
            fold_amplitude_q1: 0.0,
            hopf_kind: start.kind,
            lyapunov_coefficient: start.lyapunov_coefficient,
            amplitude_order: start.amplitude_order,
            fold_multipliers: Vec::new(),
            max_trivial_multiplier_distance: max_trivial,
            method: "supercritical Hopf point: the periodic branch grows from v_L toward higher speeds, there is no fold below v_L, so v_NL = v_L".into(),
            orbits_computed: branch.points.len(),
        });
    }
    let Some(sp) = branch
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::Fold)
    else {
        anyhow::bail!(
            "no fold on the periodic branch between {v_floor} m/s and v_L = {} m/s ({:?} after {} orbits, last at v = {} m/s)",
            lin.v_linear,
            branch.stop_reason,
            branch.points.len(),
            branch.points.last().map_or(f64::NAN, |o| o.p)
        );
    };
    let fold = hunting_orbit(&mut problem, &sp.u, sp.p, sp.spectrum.as_ref(), 0, 0.0)?;
    Ok(NonlinearCritical {
        v_nonlinear: fold.v,
        fold_period: fold.period,
        fold_amplitude_q1: fold.amplitude_q1,
        hopf_kind: start.kind,
        lyapunov_coefficient: start.lyapunov_coefficient,
        amplitude_order: start.amplitude_order,
        fold_multipliers: fold.multipliers.clone(),
        max_trivial_multiplier_distance: max_trivial,
        method: "pseudo-arclength continuation of the periodic orbits from the Hopf point (half-period shooting, \
                 variational equations), fold located by Brent's method on the speed component of the tangent"
            .into(),
        orbits_computed: branch.points.len(),
    })
}
