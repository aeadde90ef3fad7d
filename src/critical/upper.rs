//! The upper stretch of a two-tier branch, traced down from the window's top on the
//! trace's helper thread while the trace climbs from the Hopf point, and joined to the
//! trace where both land on one speed.
//!
//! The trace of the printed bogie spends about half of its step attempts above v_L, on
//! a stretch that is smooth, strongly stable (nontrivial multipliers below 1e-2) and
//! only has to be shown to stay so up to the window's top. Its top end needs no branch
//! to reach it: a stable orbit attracts, so a short simulation at the top speed lands on
//! it and Newton's method finishes it. The helper traces from there down to the meeting
//! speed `v_meet` while the trace climbs to it; both steps land on v_meet exactly
//! (`Continuation::step_landing_at`), and the stretch is joined only when its orbit
//! there is the trace's orbit (the same period, and the trace's orbit passes through
//! the stretch's start point, [`same_orbit`]) and the stretch is plain: every orbit
//! stable, no special point. Otherwise the trace goes on alone, as without a helper.
//! Both computations are deterministic, so the joined branch is the same on every run.

use super::hunting::{HuntingOrbit, hunting_orbit};
use super::linear::LinearCritical;
use super::options::BranchOptions;
use super::options::TRACE_TRIVIAL_TOL;
use super::tiers::resolve_orbit;
use crate::model::Bogie;
use continuation::branch::{BranchPoint, Continuation, ContinuationParams, Event, FoldLocation};
use continuation::flow::FieldOde;
use continuation::periodic::{OrbitMatch, PeriodicOrbitProblem};
use continuation::{Dop853, IntegratorOptions, NewtonOptions, VectorField};
use nalgebra::DVector;
use std::sync::atomic::{AtomicBool, Ordering};

/// Where and how the upper stretch starts.
#[derive(Debug, Clone)]
pub(super) struct UpperStart {
    /// The speed the trace and the stretch meet at [m/s].
    pub v_meet: f64,
    /// The window's top, where the stretch starts [m/s].
    pub v_top: f64,
    /// The simulation's initial state: the Hopf mode at about the flange clearance's
    /// amplitude.
    pub x_start: Vec<f64>,
    /// The Hopf period [s], the simulation's time unit.
    pub hopf_period: f64,
    /// The Newton options of the first orbit (its residual tolerance: the trace's).
    pub newton: NewtonOptions,
    /// The accurate tier's integrator and Newton options: an orbit of the stretch whose
    /// trivial defect exceeds `TRACE_TRIVIAL_TOL` is solved again with them on the
    /// helper (`branch::resolve_orbit`), as the trace's own orbits are after the trace.
    pub refinement: Option<(IntegratorOptions, NewtonOptions)>,
}

impl UpperStart {
    /// The stretch of a branch from the Hopf point `lin` traced with `opts` (already
    /// for the bogie) and the trace's continuation parameters `cp` over a window that
    /// ends at `v_top`, or None where there is to be none: `opts.upper_split` is off, only
    /// one CPU is available (the stretch would only add its work to the trace's), or the
    /// stretch would be shorter than two of the longest steps (it would not pay for its
    /// simulation).
    pub(super) fn of(
        lin: &LinearCritical,
        opts: &BranchOptions,
        cp: &ContinuationParams,
        v_top: f64,
    ) -> Option<Self> {
        let two_cpus = std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2);
        let v_meet = opts
            .upper_split
            .filter(|share| two_cpus && *share > 0.0 && *share < 1.0)
            .map(|share| lin.v_linear + share * (v_top - lin.v_linear))
            .filter(|v_meet| v_top - v_meet >= 2.0 * cp.ds_max * cp.param_scale)?;
        // The simulation starts from the Hopf mode at about the flange clearance's
        // amplitude (8 mm for the printed bogie, whose orbits above v_L measure 8.9-10.1
        // mm; scaled with the start amplitude for other bogies).
        let e = &lin.hopf.eigenvector;
        let size = 400.0 * opts.start_amplitude_q1 / e[0].norm().max(f64::MIN_POSITIVE);
        Some(Self {
            v_meet,
            v_top,
            x_start: e.iter().map(|c| size * c.re).collect(),
            hopf_period: lin.hopf_period,
            newton: NewtonOptions {
                residual_tol: cp.newton_tol,
                ..opts.newton.clone()
            },
            refinement: opts
                .refinement
                .as_ref()
                .map(|r| (r.integrator.clone(), opts.newton.clone())),
        })
    }
}

/// A plain stretch of stable orbits from `v_meet` to the window's top.
#[derive(Debug, Clone)]
pub(super) struct UpperStretch {
    /// The orbits above v_meet, in increasing speed.
    pub orbits: Vec<HuntingOrbit>,
    /// The stretch's orbit at v_meet, which the trace's must be.
    pub meet: BranchPoint,
}

/// Continuation steps before the stretch gives up (the printed bogie's takes 5): a
/// stretch that needs more is not the easy one this is for, and the trace goes there
/// alone.
const MAX_STRETCH_STEPS: usize = 60;

/// Integrator steps of the simulation per four Hopf periods before it gives up.
const SIMULATION_STEPS: usize = 5000;

/// Simulated Hopf periods before the search for the top orbit gives up.
const MAX_SIMULATED_PERIODS: usize = 64;

/// Samples per Hopf period of the simulation (the crossing states are interpolated
/// linearly between them, to about 3e-4 of the amplitude: Newton's method does the rest).
const SAMPLES_PER_PERIOD: usize = 128;

/// Two crossings of the simulation agree (scaled max-norm of the states, relative
/// change of the period) to this when the trajectory has settled on the orbit.
const SETTLED: f64 = 1e-3;

/// The stretch's orbit at v_meet is the trace's when their periods agree to this
/// (relative) and the trace's orbit passes within [`SAME_POINT`] of the stretch's start
/// point (scaled max-norm: 1e-4 is 0.1 um of q1 at the printed bogie's scales). Measured
/// where the two met on the five wide boxes of 100 random bogies (seeds 12-16): one
/// orbit computed twice at the trace's tolerances agreed to 1.4e-7 in the period and to
/// 6.7e-5 in the point (most to 1e-6; the printed bogie to 4.6e-12 and 3.3e-9), while
/// the different orbits met there differed by 4 % or more in the period.
const SAME_PERIOD: f64 = 1e-6;
/// See [`SAME_PERIOD`].
const SAME_POINT: f64 = 1e-4;

/// The upper stretch of the branch of `problem` from `start.v_top` down to
/// `start.v_meet` with the trace's continuation parameters `cp`, or None when it cannot
/// be found or is not plain (see the module's documentation), or once `unwanted` is set
/// (the trace went on alone, or failed).
pub(super) fn trace_down(
    mut problem: PeriodicOrbitProblem<Bogie>,
    start: &UpperStart,
    cp: &ContinuationParams,
    unwanted: &AtomicBool,
) -> Option<UpperStretch> {
    let wanted = || !unwanted.load(Ordering::Relaxed);
    let (x0, period) = settled_orbit(&problem, start, &wanted)?;
    let v_top = start.v_top;
    let mut u = problem.initial_unknowns(&x0, period, v_top).ok()?;
    problem.solve(&mut u, v_top, &start.newton).ok()?;
    let n = u.len();
    let mut down = DVector::zeros(n + 1);
    down[n] = -1.0;
    let params = ContinuationParams {
        // The stretch is smooth: the steps start as long as they may be.
        ds: cp.ds_max,
        max_steps: MAX_STRETCH_STEPS.min(cp.max_steps),
        fold_location: FoldLocation::Bracket,
        ..cp.clone()
    };
    let mut cont = Continuation::new(&mut problem, params).ok()?;
    if cont.start(&u, v_top, Some(&down)).ok()?.stable != Some(true) {
        return None;
    }
    loop {
        if !wanted() {
            return None;
        }
        match cont.step_landing_at(start.v_meet) {
            Event::Accepted(i) => {
                let pt = &cont.points()[i];
                if pt.stable != Some(true) {
                    return None;
                }
                if pt.p == start.v_meet {
                    break;
                }
            }
            Event::Rejected { .. } => {}
            Event::Special(_) | Event::Finished(_) => return None,
        }
    }
    // Every special point and every end of the continuation returned above.
    let mut points = cont.into_branch().points;
    let meet = points.pop()?;
    // In increasing speed; the step that reaches an orbit from below is the one the
    // descent took from it to its lower neighbour.
    let mut orbits = Vec::with_capacity(points.len());
    for (k, pt) in points.iter().enumerate().rev() {
        let below = points.get(k + 1).unwrap_or(&meet);
        let orbit = hunting_orbit(
            &mut problem,
            &pt.u,
            pt.p,
            pt.spectrum.as_ref(),
            pt.newton_iterations,
            below.step_size,
        )
        .ok()?;
        orbits.push(orbit);
    }
    // On the printed bogie one orbit of the stretch (at 92.6 m/s, its flange
    // displacement grazing the clearance) has a trivial defect of 3.7e-6: solved again
    // here, not on the trace's thread after the join (0.8 ms).
    if let Some((integrator, newton)) = &start.refinement {
        problem.set_integrator_options(integrator.clone());
        for orbit in orbits
            .iter_mut()
            .filter(|o| o.trivial_defect > TRACE_TRIVIAL_TOL)
        {
            if let Some(better) = resolve_orbit(&mut problem, orbit, newton) {
                *orbit = better;
            }
        }
    }
    Some(UpperStretch { orbits, meet })
}

/// A point of the attracting orbit at `start.v_top` and its period, from a simulation
/// from `start.x_start` that has settled: two successive upward zero crossings of q1
/// agree to [`SETTLED`]. None when it does not settle within [`MAX_SIMULATED_PERIODS`]
/// Hopf periods (decays to the trivial solution, or wanders).
fn settled_orbit(
    problem: &PeriodicOrbitProblem<Bogie>,
    start: &UpperStart,
    wanted: &dyn Fn() -> bool,
) -> Option<(Vec<f64>, f64)> {
    let field = problem.field().clone();
    let scales = &problem.options().state_scales;
    let scale = |i: usize| scales.get(i).copied().unwrap_or(1.0);
    let mut ode = FieldOde::new(field, start.v_top);
    // The simulation only has to reach the orbit's neighbourhood: looser than the trace.
    // A stiff bogie that needs more than SIMULATION_STEPS per chunk of four Hopf periods
    // (the printed bogie: about 150) gets no stretch: the trace would wait for it.
    let mut integrator = Dop853::new(IntegratorOptions {
        max_steps: SIMULATION_STEPS,
        ..IntegratorOptions::with_tolerances(1e-6, 1e-9)
    });
    let chunk = 4;
    let dt = start.hopf_period / SAMPLES_PER_PERIOD as f64;
    let times: Vec<f64> = (1..=chunk * SAMPLES_PER_PERIOD)
        .map(|i| i as f64 * dt)
        .collect();
    let mut x = start.x_start.clone();
    let mut t0 = 0.0;
    // (time, interpolated state) of the last upward crossing.
    let mut last: Option<(f64, Vec<f64>)> = None;
    let mut last_period: Option<f64> = None;
    for _ in 0..MAX_SIMULATED_PERIODS / chunk {
        if !wanted() {
            return None;
        }
        let samples = integrator.sample(&mut ode, 0.0, &x, &times).ok()?;
        let mut prev = x.clone();
        for (i, s) in samples.iter().enumerate() {
            if prev[0] < 0.0 && s[0] >= 0.0 {
                let theta = -prev[0] / (s[0] - prev[0]);
                let t = t0 + (i as f64 + theta) * dt;
                let xc: Vec<f64> = prev
                    .iter()
                    .zip(s)
                    .map(|(a, b)| a + theta * (b - a))
                    .collect();
                if let Some((tl, xl)) = &last {
                    let period = t - tl;
                    let size = (0..xc.len())
                        .map(|c| xc[c].abs() / scale(c))
                        .fold(0.0, f64::max);
                    let moved = (0..xc.len())
                        .map(|c| (xc[c] - xl[c]).abs() / scale(c))
                        .fold(0.0, f64::max);
                    let settled = last_period
                        .is_some_and(|tp| (period - tp).abs() <= SETTLED * period)
                        && moved <= SETTLED * size.max(f64::MIN_POSITIVE);
                    if settled {
                        // A state of the trajectory itself (not an interpolation) starts
                        // Newton's method.
                        return Some((s.clone(), period));
                    }
                    last_period = Some(period);
                }
                last = Some((t, xc));
            }
            prev.clone_from(s);
        }
        x = samples.last()?.clone();
        if !x.iter().all(|v| v.is_finite()) {
            return None;
        }
        t0 += chunk as f64 * start.hopf_period;
    }
    None
}

/// Whether the orbit through `a` and the orbit through `b` (unknowns: state, period) at
/// speed `v` are one orbit to [`SAME_PERIOD`] and [`SAME_POINT`]
/// (`continuation::periodic::same_orbit`, at the trace's integrator and state scales).
pub(super) fn same_orbit(
    problem: &PeriodicOrbitProblem<Bogie>,
    a: &[f64],
    b: &[f64],
    v: f64,
) -> bool {
    let nx = problem.field().dim();
    let mut integrator = Dop853::new(problem.options().integrator.clone());
    let tol = OrbitMatch {
        period: SAME_PERIOD,
        point: SAME_POINT,
    };
    continuation::periodic::same_orbit(
        problem.field(),
        v,
        (&a[..nx], a[nx]),
        (&b[..nx], b[nx]),
        &problem.options().state_scales,
        &mut integrator,
        tol,
    )
    .unwrap_or(false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::critical::linear_critical_speed;
    use crate::critical::{BranchOptions, CriticalOptions, bogie_orbit_problem};
    use crate::model::BogieParams;
    use continuation::flow::flow;

    /// The printed bogie's stable orbit at 80 m/s, found as the stretch finds its first
    /// orbit (simulation, then Newton's method), as unknowns (x0, T).
    fn orbit_at_80() -> (PeriodicOrbitProblem<Bogie>, Vec<f64>) {
        let p = BogieParams::default();
        let opts = BranchOptions::default();
        let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
        let mut problem = bogie_orbit_problem(&p, &opts).unwrap();
        let e = &lin.hopf.eigenvector;
        let start = UpperStart {
            v_meet: 70.0,
            v_top: 80.0,
            x_start: e.iter().map(|c| 8e-3 * c.re / e[0].norm()).collect(),
            hopf_period: lin.hopf_period,
            newton: NewtonOptions {
                residual_tol: 1e-10,
                ..NewtonOptions::default()
            },
            refinement: None,
        };
        let (x0, period) =
            settled_orbit(&problem, &start, &|| true).expect("the simulation settles");
        let mut u = problem.initial_unknowns(&x0, period, 80.0).unwrap();
        problem.solve(&mut u, 80.0, &start.newton).unwrap();
        // Flange contact: the orbit is the large one, not the trivial solution.
        assert!(u[0].abs() > 1e-3 || u[1].abs() > 1e-4, "{u:?}");
        (problem, u.as_slice().to_vec())
    }

    /// The same orbit from another start point (0.3 and 0.8 periods on: the phase
    /// conditions of two computations differ) is recognised; a start point 1 um off the
    /// orbit, a period off by 1e-5 and the orbit at 80.5 m/s are not.
    #[test]
    fn one_orbit_is_recognised_in_any_phase_and_a_neighbour_is_not() {
        let (mut problem, a) = orbit_at_80();
        let period = a[4];
        let mut integrator = Dop853::new(problem.options().integrator.clone());
        for shift in [0.3, 0.8] {
            let x = flow(
                problem.field(),
                &a[..4],
                80.0,
                shift * period,
                &mut integrator,
            )
            .unwrap();
            let b: Vec<f64> = x.iter().copied().chain([period]).collect();
            assert!(same_orbit(&problem, &a, &b, 80.0), "shifted by {shift} T");
        }
        let mut off = a.clone();
        off[0] += 1e-6;
        off[2] += 1e-6 * 2.0 * std::f64::consts::PI / period;
        assert!(!same_orbit(&problem, &a, &off, 80.0), "1 um off the orbit");
        let mut slow = a.clone();
        slow[4] *= 1.0 + 1e-5;
        assert!(
            !same_orbit(&problem, &a, &slow, 80.0),
            "a period off by 1e-5"
        );
        let mut u = DVector::from_vec(a.clone());
        problem
            .solve(&mut u, 80.5, &NewtonOptions::default())
            .unwrap();
        assert!(
            !same_orbit(&problem, &a, u.as_slice(), 80.0),
            "the orbit at 80.5 m/s"
        );
    }
}
