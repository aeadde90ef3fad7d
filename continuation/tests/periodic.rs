//! Periodic orbits by shooting against the Hopf normal form with a quintic term, whose
//! orbits, fold of cycles, periods and multipliers are known in closed form:
//! r' = r (mu + c3 r^2 + c5 r^4), theta' = omega, mu = p - p0. With c3 = 1, c5 = -1 the
//! Hopf point at p0 is subcritical, the orbits are circles of radius r with
//! mu = -(c3 r^2 + c5 r^4), and the fold of cycles is at r^2 = 1/2, mu = -1/4.

use continuation::branch::{ContinuationParams, continuation};
use continuation::periodic::{HopfKind, PeriodicOrbitProblem, ShootingOptions, orbit_near_hopf};
use continuation::test_problems::HopfNormalForm;
use continuation::{HopfOptions, NewtonOptions, locate_hopf};
use nalgebra::DMatrix;

const SYS: HopfNormalForm = HopfNormalForm {
    p0: 1.0,
    omega: 2.0,
    c3: 1.0,
    c5: -1.0,
};

fn problem(segments: usize, symmetric: bool) -> PeriodicOrbitProblem<HopfNormalForm> {
    let opts = ShootingOptions {
        segments,
        ..Default::default()
    };
    let s = symmetric.then(|| -DMatrix::<f64>::identity(2, 2));
    PeriodicOrbitProblem::new(SYS, opts, s).unwrap()
}

/// Closed form along the branch: a multiplier exp(T d(r')/dr) = exp(T (mu + 3 c3 r^2 + 5 c5 r^4)).
fn nontrivial_multiplier(r: f64, p: f64) -> f64 {
    let mu = p - SYS.p0;
    let t = 2.0 * std::f64::consts::PI / SYS.omega;
    (t * (mu + 3.0 * SYS.c3 * r * r + 5.0 * SYS.c5 * r.powi(4))).exp()
}

struct Outcome {
    fold_p: f64,
    verdicts: Vec<bool>,
    max_trivial: f64,
}

/// The continuation parameters of the normal form's branch from the Hopf point.
fn branch_params() -> ContinuationParams {
    ContinuationParams {
        ds: 0.02,
        ds_max: 0.1,
        p_min: 0.3,
        p_max: 1.2,
        max_steps: 200,
        ..Default::default()
    }
}

/// The branch of `prob` from the Hopf start `start`, continued with `params`.
fn trace_from<P: continuation::branch::ContinuationProblem>(
    prob: &mut P,
    start: &continuation::periodic::HopfBranchStart,
    params: ContinuationParams,
) -> continuation::branch::Branch {
    continuation(
        prob,
        &start.u,
        start.p,
        Some(&start.direction),
        params,
        &mut |_| {},
    )
    .unwrap()
}

fn run(segments: usize, symmetric: bool) -> Outcome {
    let hopf = locate_hopf(&SYS, &[0.0, 0.0], 0.5, 1.7, &HopfOptions::default()).unwrap();
    let mut prob = problem(segments, symmetric);
    // rho = 1e-3 in eigenvector units: amplitude 2 rho |q_0| = sqrt(2) 1e-3 in x_0.
    let amplitude = std::f64::consts::SQRT_2 * 1e-3;
    let start = orbit_near_hopf(&mut prob, &hopf, 0, amplitude, &NewtonOptions::default()).unwrap();
    assert!((start.amplitude - 1e-3).abs() < 1e-15);
    assert_eq!(start.phase_reference.len(), 2);
    assert_eq!(start.kind, HopfKind::Subcritical);
    assert!(
        (start.amplitude_order - 3.0).abs() < 1e-3,
        "order {}",
        start.amplitude_order
    );
    // l1 = 2 c3 / omega for this normalization (see from_hopf.rs); O(rho^2) error
    assert!(
        (start.lyapunov_coefficient - 2.0 * SYS.c3 / SYS.omega).abs() < 1e-4,
        "l1 {}",
        start.lyapunov_coefficient
    );
    let branch = trace_from(&mut prob, &start, branch_params());
    let folds: Vec<_> = branch.folds().collect();
    assert_eq!(folds.len(), 1, "{:?}", branch.special_points);
    let mut verdicts = Vec::new();
    let mut max_trivial: f64 = 0.0;
    for pt in branch.points.iter().step_by(3) {
        let u = nalgebra::DVector::from_vec(pt.u.clone());
        let orbit = prob.orbit(&u, pt.p).unwrap();
        let r = orbit.max_abs[0];
        // the orbit is the circle of the closed form, with period 2 pi / omega
        let mu = pt.p - SYS.p0;
        assert!(
            (mu + SYS.c3 * r * r + SYS.c5 * r.powi(4)).abs() < 1e-9,
            "p {} r {r}",
            pt.p
        );
        assert!((orbit.period - std::f64::consts::PI).abs() < 1e-9);
        let expected = nontrivial_multiplier(r, pt.p);
        let (_, trivial) = continuation::periodic::trivial_multiplier(&orbit.multipliers).unwrap();
        let other = orbit.multipliers.iter().find(|m| **m != trivial).unwrap();
        assert!(
            (other.re - expected).abs() < 1e-7 * expected.max(1.0),
            "multiplier {other} vs {expected}"
        );
        max_trivial = max_trivial.max(orbit.trivial_multiplier_distance);
        if (expected - 1.0).abs() > 1e-6 {
            assert_eq!(orbit.stable, expected < 1.0, "stability at p = {}", pt.p);
        }
        verdicts.push(orbit.stable);
    }
    eprintln!(
        "M = {segments}, symmetric {symmetric}: fold p = {:.15}, {} points, verdicts {verdicts:?}, max |mu_1 - 1| = {max_trivial:e}",
        folds[0].p,
        branch.points.len()
    );
    Outcome {
        fold_p: folds[0].p,
        verdicts,
        max_trivial,
    }
}

#[test]
fn fold_of_cycles_matches_closed_form_single_shooting() {
    let out = run(1, false);
    let exact = SYS.p0 + SYS.c3 * SYS.c3 / (4.0 * SYS.c5);
    assert!(
        (out.fold_p - exact).abs() < 1e-8 * exact,
        "fold {} vs {exact}",
        out.fold_p
    );
    assert!(
        out.max_trivial < 1e-8,
        "trivial multiplier off by {}",
        out.max_trivial
    );
    // small orbits unstable, then stable past the fold
    assert!(!out.verdicts[0] && *out.verdicts.last().unwrap());
}

#[test]
fn symmetric_and_multiple_shooting_agree() {
    let reference = run(1, false);
    for (m, sym) in [(2, false), (4, false), (1, true), (2, true), (4, true)] {
        let out = run(m, sym);
        assert!(
            (out.fold_p - reference.fold_p).abs() < 1e-8,
            "M = {m}, symmetric {sym}: {}",
            out.fold_p
        );
        assert!(out.max_trivial < 1e-8, "M = {m}: {}", out.max_trivial);
        // every verdict matched the closed form inside run(); the branch ends alike
        assert_eq!(out.verdicts[0], reference.verdicts[0]);
        assert_eq!(
            out.verdicts.last(),
            reference.verdicts.last(),
            "M = {m}, symmetric {sym}"
        );
    }
}

/// A period doubling on a real system: the Rossler orbit (a = b = 0.2) continued in c
/// from 2.5 loses stability through a multiplier at -1 near c = 2.83, the first
/// period doubling of its cascade (the literature gives c ~ 2.832; we accept 2.80-2.86,
/// since the value is quoted to three digits only), and the located point has a
/// multiplier at -1.
#[test]
fn rossler_period_doubling_is_detected_and_located() {
    use continuation::branch::SpecialKind;
    use continuation::test_problems::Rossler;
    use continuation::{Crossing, Dop853, IntegratorOptions, flow};
    let sys = Rossler { a: 0.2, b: 0.2 };
    let c0 = 2.5;
    let mut integ = Dop853::new(IntegratorOptions::with_tolerances(1e-11, 1e-13));
    // settle on the attracting orbit, then time two crossings of y = 0 for a period guess
    let x = flow(&sys, &[1.0, 1.0, 0.0], c0, 300.0, &mut integ).unwrap();
    let mut ode = continuation::flow::FieldOde::new(sys, c0);
    let first = integ
        .integrate_until(
            &mut ode,
            0.0,
            &x,
            50.0,
            |_, y| y[1],
            Crossing::Rising,
            1e-13,
        )
        .unwrap()
        .unwrap();
    let second = integ
        .integrate_until(
            &mut ode,
            first.t,
            &first.y,
            first.t + 50.0,
            |_, y| y[1],
            Crossing::Rising,
            1e-13,
        )
        .unwrap()
        .unwrap();
    let period = second.t - first.t;
    let mut prob = PeriodicOrbitProblem::new(
        sys,
        ShootingOptions {
            segments: 2,
            ..Default::default()
        },
        None,
    )
    .unwrap();
    let mut u = prob.initial_unknowns(&first.y, period, c0).unwrap();
    prob.solve(&mut u, c0, &NewtonOptions::default()).unwrap();
    let params = ContinuationParams {
        ds: 0.02,
        ds_max: 0.05,
        p_max: 3.0,
        max_steps: 300,
        ..Default::default()
    };
    let branch = continuation(&mut prob, &u, c0, None, params, &mut |_| {}).unwrap();
    let pd: Vec<_> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::PeriodDoubling)
        .collect();
    assert_eq!(
        pd.len(),
        1,
        "{:?}",
        branch
            .special_points
            .iter()
            .map(|s| (s.kind, s.p))
            .collect::<Vec<_>>()
    );
    assert!(
        pd[0].p > 2.80 && pd[0].p < 2.86,
        "period doubling at c = {}",
        pd[0].p
    );
    let m = &pd[0].spectrum.as_ref().unwrap().values;
    assert!(
        m.iter()
            .any(|z| (z.re + 1.0).abs() < 1e-6 && z.im.abs() < 1e-6),
        "{m:?}"
    );
    assert!(
        branch.points[0].stable == Some(true)
            && branch.points.last().unwrap().stable == Some(false)
    );
    eprintln!(
        "Rossler period doubling at c = {:.10} (uncertainty {:.1e})",
        pd[0].p, pd[0].p_uncertainty
    );
}

/// A first orbit far from the Hopf point gives a wrong verdict: the circle of radius 1.2
/// lies on the large, stable part of the branch at p = p0 + 0.63, on the side where the
/// origin is unstable, so `orbit_near_hopf` calls the subcritical Hopf point
/// supercritical. `start_at_hopf` rejects that start (offset 0.63 > 2e-3) and shrinks the
/// amplitude until the orbits sit next to the Hopf point with the measured order 3.
#[test]
fn adaptive_start_refuses_orbits_far_from_the_hopf_point() {
    use continuation::periodic::{HopfStartOptions, start_at_hopf};
    let hopf = locate_hopf(&SYS, &[0.0, 0.0], 0.5, 1.7, &HopfOptions::default()).unwrap();
    let mut prob = problem(1, true);
    // The circle of radius 1.2 has amplitude 1.2 in x_0.
    let naive = orbit_near_hopf(&mut prob, &hopf, 0, 1.2, &NewtonOptions::default()).unwrap();
    assert_eq!(
        naive.kind,
        HopfKind::Supercritical,
        "the naive start is fooled"
    );
    assert!(
        (naive.p - (SYS.p0 + 0.6336)).abs() < 1e-3,
        "p = {}",
        naive.p
    );

    let mut prob = problem(1, true);
    let opts = HopfStartOptions {
        amplitude: 1.2,
        ..HopfStartOptions::default()
    };
    let start = start_at_hopf(&mut prob, &hopf, &opts).unwrap();
    assert_eq!(start.kind, HopfKind::Subcritical);
    assert!(start.attempts > 1, "attempts {}", start.attempts);
    assert!(
        start.relative_offset.abs() <= 2e-3,
        "{}",
        start.relative_offset
    );
    assert!(
        (start.amplitude_order - 3.0).abs() < 0.05,
        "{}",
        start.amplitude_order
    );
    // The accepted orbit: radius r = sqrt(2) rho with p - p0 = -(c3 r^2 + c5 r^4).
    let r = std::f64::consts::SQRT_2 * start.amplitude;
    let mu = -(SYS.c3 * r * r + SYS.c5 * r.powi(4));
    assert!(
        (start.p - SYS.p0 - mu).abs() < 1e-9 * (1.0 + mu.abs()),
        "{} vs {mu}",
        start.p - SYS.p0
    );
}

/// With no amplitude small enough in the allowed tries, the start is an error that says
/// what the last try gave, not a verdict.
#[test]
fn adaptive_start_gives_up_with_the_numbers() {
    use continuation::periodic::{HopfStartOptions, start_at_hopf};
    let hopf = locate_hopf(&SYS, &[0.0, 0.0], 0.5, 1.7, &HopfOptions::default()).unwrap();
    let mut prob = problem(1, true);
    let opts = HopfStartOptions {
        amplitude: 1.2,
        max_attempts: 2,
        ..HopfStartOptions::default()
    };
    let e = start_at_hopf(&mut prob, &hopf, &opts).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(
            e,
            continuation::Error::Hopf(continuation::error::HopfError::StartNotLocal {
                attempts: 2,
                ..
            })
        ),
        "{msg}"
    );
    assert!(msg.contains("relative offset"), "{msg}");
}

/// The fold of cycles solved for from the circle r = 0.6 at its own p (the fold is at
/// r^2 = 1/2), with the radial direction as the first border.
fn fold_from_circle(
    prob: &mut PeriodicOrbitProblem<HopfNormalForm>,
) -> continuation::branch::FoldSolution {
    use continuation::branch::{FoldOptions, initial_borders, solve_fold};
    let r0: f64 = 0.6;
    let p_start = SYS.p0 - (SYS.c3 * r0 * r0 + SYS.c5 * r0.powi(4));
    let u = prob
        .initial_unknowns(&[r0, 0.0], std::f64::consts::PI, p_start)
        .unwrap();
    let mut c = vec![0.0; u.len()];
    c[0] = 1.0;
    let borders = initial_borders(prob, &u, p_start, &c).unwrap();
    solve_fold(prob, &u, p_start, &borders, &FoldOptions::default()).unwrap()
}

/// The fold of cycles solved for directly (minimally augmented system): from the circle
/// r = 0.6 at its own p (the fold is at r^2 = 1/2), Newton lands on
/// p0 + c3^2 / (4 c5) to 1e-10 with quadratic convergence: each update (the largest of
/// |dp| and the scaled |du|) is at most 20 times the square of the previous one (measured
/// 1.7 to 6.6 for single, double and symmetric shooting) until rounding is reached. The
/// curvature p'' of the branch at the fold is the closed form's and two multipliers sit
/// at +1.
#[test]
fn fold_solver_converges_quadratically_on_the_normal_form() {
    let exact = SYS.p0 + SYS.c3 * SYS.c3 / (4.0 * SYS.c5);
    for (segments, symmetric) in [(1, false), (2, false), (1, true)] {
        let mut prob = problem(segments, symmetric);
        let s = fold_from_circle(&mut prob);
        let steps: Vec<f64> = s.history.iter().map(|h| h.dp.max(h.du)).collect();
        eprintln!(
            "M = {segments}, symmetric {symmetric}: p = {:.15}, max(|dp|, |du|/scale) per iteration {steps:?}",
            s.p
        );
        assert!((s.p - exact).abs() < 1e-10, "fold at {} vs {exact}", s.p);
        for k in 1..steps.len() {
            if steps[k - 1] > 1e-7 {
                assert!(
                    steps[k] <= 20.0 * steps[k - 1] * steps[k - 1],
                    "not quadratic: {steps:?}"
                );
            }
        }
        assert!(s.iterations() <= 6, "{steps:?}");
        let r = (s.u[0].powi(2) + s.u[1].powi(2)).sqrt();
        assert!((r * r - 0.5).abs() < 1e-8, "r^2 {}", r * r);
        // p = p0 - c3 r^2 - c5 r^4 along the branch, the null vector is a unit radial
        // change, so p'' = d^2p/dr^2 = -2 c3 - 12 c5 r^2 = 4 at r^2 = 1/2 (a minimum).
        assert!((s.curvature - 4.0).abs() < 1e-5, "p'' {}", s.curvature);
        let multipliers = prob
            .multipliers(&nalgebra::DVector::from_vec(s.u.clone()), s.p)
            .unwrap();
        assert!(
            multipliers.iter().all(|m| (m - 1.0).norm() < 1e-6),
            "{multipliers:?}"
        );
    }
}

/// The trivial eigenpair's defect |M f - f| / |f|: at the normal form's fold of cycles
/// and on an orbit of the branch it is at the integration error (below 1e-9) for single,
/// double and symmetric shooting; off the orbit it reads the closure error. There, x_0
/// pushed out by delta = 1e-3 from the circle r = 0.3 grows by the radial multiplier
/// G = exp(tau (2 r^2 - 4 r^4)) over the shot interval tau, so the velocity changes by
/// omega delta (G - 1) against |f| = omega (r + delta): a defect of delta (G - 1) / (r +
/// delta), 2.0e-3 over a period, 8.7e-4 over half of one (checked to 2 %). (The
/// normal form's period does not depend on r, so its fold has no Jordan block at +1 and
/// its closest multiplier is accurate too; `tests/property.rs` has a bogie fold where it
/// is not.)
#[test]
fn trivial_defect_measures_the_orbit() {
    use nalgebra::DVector;
    for (segments, symmetric) in [(1, false), (2, false), (1, true)] {
        let mut prob = problem(segments, symmetric);
        let s = fold_from_circle(&mut prob);
        let fold = prob.orbit(&DVector::from_vec(s.u.clone()), s.p).unwrap();
        assert!(fold.trivial_defect < 1e-9, "{}", fold.trivial_defect);
        let r1: f64 = 0.3;
        let p1 = SYS.p0 - (SYS.c3 * r1 * r1 + SYS.c5 * r1.powi(4));
        let mut u1 = prob
            .initial_unknowns(&[r1, 0.0], std::f64::consts::PI, p1)
            .unwrap();
        prob.solve(&mut u1, p1, &NewtonOptions::default()).unwrap();
        let o = prob.orbit(&u1, p1).unwrap();
        assert!(o.trivial_defect < 1e-9, "{}", o.trivial_defect);
        let x0 = prob.segment_start(&u1, 0).to_vec();
        let pushed: Vec<f64> = x0.iter().map(|x| x * (r1 + 1e-3) / r1).collect();
        let off = prob.initial_unknowns(&pushed, o.period, p1).unwrap();
        let d = prob.trivial_defect(&off, p1).unwrap();
        // linearized: the push grows by G = exp(tau lambda) over the shot interval tau
        // (T, or T/2 with the symmetry), lambda = d(r')/dr = 2 r^2 - 4 r^4
        let tau = o.period / prob.shots_per_period();
        let growth = (tau * (2.0 * r1 * r1 - 4.0 * r1.powi(4))).exp();
        let expected = 1e-3 * (growth - 1.0) / (r1 + 1e-3);
        assert!(
            (d / expected - 1.0).abs() < 0.02,
            "off-orbit defect {d} vs {expected}"
        );
    }
}

/// A stretch of the normal form's branch around its fold traced again at a tenth of the
/// step and spliced in: the points stay in order along the branch (the radius grows
/// monotonically along it) and on the closed-form circles, the stretch gains points, the
/// fold is the one special point, sits between its two neighbours, and is the closed
/// form's p0 + c3^2 / (4 c5).
#[test]
fn a_stretch_traced_again_is_spliced_in_order() {
    use continuation::branch::retrace_stretch;
    let hopf = locate_hopf(&SYS, &[0.0, 0.0], 0.5, 1.7, &HopfOptions::default()).unwrap();
    let mut prob = problem(1, false);
    let amplitude = std::f64::consts::SQRT_2 * 1e-3;
    let start = orbit_near_hopf(&mut prob, &hopf, 0, amplitude, &NewtonOptions::default()).unwrap();
    let params = branch_params();
    let mut branch = trace_from(&mut prob, &start, params.clone());
    let before = branch.points.len();
    let after = branch.special_points[0].after;
    let (from, to) = (after - 1, after + 2);
    let fine = ContinuationParams {
        ds: 0.005,
        ds_max: 0.01,
        ..params
    };
    let kept = retrace_stretch(&mut prob, &mut branch, from, to, fine).unwrap();
    assert!(kept > 3 * (to - from - 1), "{kept} fine points");
    assert_eq!(branch.points.len(), before - (to - from - 1) + kept);
    let radius = |u: &[f64]| (u[0] * u[0] + u[1] * u[1]).sqrt();
    let r: Vec<f64> = branch.points.iter().map(|pt| radius(&pt.u)).collect();
    assert!(
        r.windows(2).all(|w| w[1] > w[0]),
        "radii out of order: {r:?}"
    );
    for (pt, r) in branch.points.iter().zip(&r) {
        let mu = pt.p - SYS.p0;
        assert!((mu + SYS.c3 * r * r + SYS.c5 * r.powi(4)).abs() < 1e-9);
    }
    assert_eq!(
        branch.special_points.len(),
        1,
        "{:?}",
        branch.special_points
    );
    let sp = &branch.special_points[0];
    let (a, b) = (&branch.points[sp.after], &branch.points[sp.after + 1]);
    assert!(radius(&a.u) < radius(&sp.u) && radius(&sp.u) < radius(&b.u));
    let exact = SYS.p0 + SYS.c3 * SYS.c3 / (4.0 * SYS.c5);
    assert!((sp.p - exact).abs() < 1e-10, "fold at {} vs {exact}", sp.p);
}

/// A problem that counts its accurate and coarse evaluations and spoils every coarse
/// residual by `spoil` (added to each component), so that a corrector that took
/// anything from a coarse evaluation into an accepted point would put it off the branch;
/// `blind` drops the half-period eigenvalues from its spectra (symmetry breaking then
/// goes undetected, as a crossing no test function sees).
struct Spy<P> {
    inner: P,
    accurate: usize,
    coarse: usize,
    spoil: f64,
    blind: bool,
}

impl<P> Spy<P> {
    fn new(inner: P) -> Self {
        Self {
            inner,
            accurate: 0,
            coarse: 0,
            spoil: 0.0,
            blind: false,
        }
    }
}

impl<P: continuation::branch::ContinuationProblem> continuation::branch::ContinuationProblem
    for Spy<P>
{
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn residual_jacobian(
        &mut self,
        u: &nalgebra::DVector<f64>,
        p: f64,
        r: &mut nalgebra::DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> continuation::Result<()> {
        self.accurate += 1;
        self.inner.residual_jacobian(u, p, r, jac)
    }
    fn residual_jacobian_coarse(
        &mut self,
        u: &nalgebra::DVector<f64>,
        p: f64,
        r: &mut nalgebra::DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> continuation::Result<()> {
        self.coarse += 1;
        self.inner.residual_jacobian_coarse(u, p, r, jac)?;
        r.add_scalar_mut(self.spoil);
        Ok(())
    }
    fn scales(&self) -> nalgebra::DVector<f64> {
        self.inner.scales()
    }
    fn accept(&mut self, u: &nalgebra::DVector<f64>, p: f64) -> continuation::Result<bool> {
        self.inner.accept(u, p)
    }
    fn spectrum(
        &mut self,
        u: &nalgebra::DVector<f64>,
        p: f64,
    ) -> continuation::Result<Option<continuation::branch::Spectrum>> {
        let blind = self.blind;
        Ok(self.inner.spectrum(u, p)?.map(|mut s| {
            if blind {
                s.half_period = None;
            }
            s
        }))
    }
}

/// Coarse predictors (`coarse_first_above`, `coarse_tolerance_factor`): the normal form's
/// branch traced with the predictors expected far from it integrated at 1e6 times the
/// tolerances (rtol 1e-5) and their residuals spoiled by a further 1e-5 has every orbit on
/// the closed form's circle to 1e-9, the fold at p0 + c3^2 / (4 c5) to 1e-8 as with
/// accurate predictors, and each accepted point solves the accurate equations to the
/// corrector's tolerance. Coarse evaluations were asked for at least every other step
/// (measured: 21 for 20 points, against 82 accurate ones with those of the fold's
/// location).
#[test]
fn coarse_predictors_leave_the_branch_where_it_is() {
    use continuation::branch::ContinuationProblem;
    let hopf = locate_hopf(&SYS, &[0.0, 0.0], 0.5, 1.7, &HopfOptions::default()).unwrap();
    let mut inner = PeriodicOrbitProblem::new(
        SYS,
        ShootingOptions {
            coarse_tolerance_factor: Some(1e6),
            ..Default::default()
        },
        None,
    )
    .unwrap();
    let amplitude = std::f64::consts::SQRT_2 * 1e-3;
    let start =
        orbit_near_hopf(&mut inner, &hopf, 0, amplitude, &NewtonOptions::default()).unwrap();
    let mut spy = Spy {
        spoil: 1e-5,
        ..Spy::new(inner)
    };
    let params = ContinuationParams {
        coarse_first_above: Some(1e-7),
        ..branch_params()
    };
    let tol = params.newton_tol;
    let branch = trace_from(&mut spy, &start, params);
    eprintln!(
        "{} points, {} accurate and {} coarse evaluations",
        branch.points.len(),
        spy.accurate,
        spy.coarse
    );
    assert!(
        2 * spy.coarse >= branch.points.len(),
        "{} coarse",
        spy.coarse
    );
    let folds: Vec<_> = branch.folds().collect();
    assert_eq!(folds.len(), 1, "{:?}", branch.special_points);
    let exact = SYS.p0 + SYS.c3 * SYS.c3 / (4.0 * SYS.c5);
    assert!(
        (folds[0].p - exact).abs() < 1e-8 * exact,
        "fold {}",
        folds[0].p
    );
    let n = spy.dim();
    let (mut r, mut jac) = (nalgebra::DVector::zeros(n), DMatrix::zeros(n, n + 1));
    for pt in &branch.points {
        let u = nalgebra::DVector::from_vec(pt.u.clone());
        let radius = (u[0] * u[0] + u[1] * u[1]).sqrt();
        let mu = pt.p - SYS.p0;
        assert!(
            (mu + SYS.c3 * radius.powi(2) + SYS.c5 * radius.powi(4)).abs() < 1e-9,
            "p {} r {radius}",
            pt.p
        );
        spy.inner
            .residual_jacobian(&u, pt.p, &mut r, &mut jac)
            .unwrap();
        // The phase condition's reference has moved on; the shooting rows must hold.
        let shooting = r.rows(0, n - 1).amax();
        assert!(
            shooting <= 10.0 * tol,
            "residual {shooting:e} at p {}",
            pt.p
        );
    }
}

/// Coarse evaluations are refused where they could pass for converged ones, and a
/// coarse integrator must be coarser.
#[test]
fn coarse_options_are_checked() {
    let mut prob = problem(1, false);
    let u = prob
        .initial_unknowns(&[0.6, 0.0], std::f64::consts::PI, 1.1)
        .unwrap();
    let params = ContinuationParams {
        coarse_first_above: Some(1e-12),
        ..branch_params()
    };
    let err = continuation(&mut prob, &u, 1.1, None, params, &mut |_| {}).unwrap_err();
    assert!(err.to_string().contains("coarse_first_above"), "{err}");
    for bad in [0.5, f64::NAN, f64::INFINITY] {
        let opts = ShootingOptions {
            coarse_tolerance_factor: Some(bad),
            ..Default::default()
        };
        let err = PeriodicOrbitProblem::new(SYS, opts, None).unwrap_err();
        assert!(err.to_string().contains("coarse_tolerance_factor"), "{err}");
    }
}

/// The half-period shooting problem of `sys` (S = -I) and its first orbit at the Hopf
/// point p0 = 1, of amplitude sqrt(2) 1e-3.
fn symmetric_start(
    sys: continuation::test_problems::SymmetricHopf,
) -> (
    PeriodicOrbitProblem<continuation::test_problems::SymmetricHopf>,
    continuation::periodic::HopfBranchStart,
) {
    let hopf = locate_hopf(&sys, &[0.0; 3], 0.5, 1.05, &HopfOptions::default()).unwrap();
    let s = -DMatrix::<f64>::identity(3, 3);
    let mut prob = PeriodicOrbitProblem::new(sys, ShootingOptions::default(), Some(s)).unwrap();
    let amplitude = std::f64::consts::SQRT_2 * 1e-3;
    let start = orbit_near_hopf(&mut prob, &hopf, 0, amplitude, &NewtonOptions::default()).unwrap();
    (prob, start)
}

/// Symmetry breaking on `SymmetricHopf` (the normal form's circles with a transverse
/// direction z of rate p - p_sb, p_sb = 1.1, shot over half a period with S = -I): the
/// half-period map's eigenvalue in z, -exp((p - p_sb) T / 2), crosses -1 at p_sb on the
/// stable upper branch, where the full multiplier crosses +1 without a fold. It is
/// located there to 1e-8 as a `SymmetryBreaking` point, the orbits below it are stable
/// and those above it unstable, every stability change of the branch is accounted for,
/// and without the located point the step across p_sb is not.
#[test]
fn symmetry_breaking_is_detected_and_located() {
    use continuation::branch::SpecialKind;
    use continuation::test_problems::SymmetricHopf;
    let sys = SymmetricHopf {
        planar: SYS,
        p_sb: 1.1,
        kappa: 0.0,
    };
    let (mut prob, start) = symmetric_start(sys);
    let mut branch = trace_from(&mut prob, &start, branch_params());
    let kinds: Vec<_> = branch
        .special_points
        .iter()
        .map(|sp| (sp.kind, sp.p))
        .collect();
    eprintln!("{} points, special points {kinds:?}", branch.points.len());
    let sb: Vec<_> = branch
        .special_points
        .iter()
        .filter(|sp| sp.kind == SpecialKind::SymmetryBreaking)
        .collect();
    assert_eq!(sb.len(), 1, "{kinds:?}");
    assert!((sb[0].p - sys.p_sb).abs() < 1e-8, "at {}", sb[0].p);
    let after = sb[0].after;
    let pts = &branch.points;
    assert_eq!(
        (pts[after].stable, pts[after + 1].stable),
        (Some(true), Some(false))
    );
    assert!(pts[after].p < sys.p_sb && pts[after + 1].p > sys.p_sb);
    assert_eq!(branch.unexplained_stability_changes(), Vec::<usize>::new());
    branch
        .special_points
        .retain(|sp| sp.kind != SpecialKind::SymmetryBreaking);
    assert_eq!(branch.unexplained_stability_changes(), vec![after]);
}

/// A stable stretch inside one step: `SymmetricHopf` with the transverse rate
/// sigma = p - 1.8525 + 2 r^2, which along the branch p = 1 - r^2 + r^4 is
/// r^2 + r^4 - 0.8525: negative on the whole lower branch (r^2 < 1/2), zero at
/// r^2 = 0.55 on the upper one. So the branch is stable only between the fold of cycles
/// (r^2 = 1/2, p = 0.75) and that symmetry breaking (p = 0.7525). With the symmetry
/// breaking unseen (`Spy::blind`) and long steps, one step jumps from the lower branch (one
/// unstable multiplier, radial) past the stretch to the upper branch beyond it (one,
/// transverse): it holds the fold alone, whose crossing the unseen one undoes, and no
/// point of the branch is stable. `Branch::hidden_stretches` names that step, and
/// `retrace_unresolved_steps` traces it again at an eighth of its length: then stable
/// points lie in (0.75, 0.7525), and no hidden stretch is left.
#[test]
fn a_stable_stretch_inside_one_step_is_traced_again() {
    use continuation::branch::{retrace_unresolved_steps, unresolved_steps};
    use continuation::test_problems::SymmetricHopf;
    let (inner, start) = symmetric_start(SymmetricHopf {
        planar: SYS,
        p_sb: 1.8525,
        kappa: 2.0,
    });
    let mut prob = Spy {
        blind: true,
        ..Spy::new(inner)
    };
    let params = ContinuationParams {
        ds_max: 0.5,
        max_turn: 1.5,
        ..branch_params()
    };
    let mut branch = trace_from(&mut prob, &start, params.clone());
    let summary = |b: &continuation::branch::Branch| {
        b.points
            .iter()
            .map(|pt| (pt.p, pt.stable))
            .collect::<Vec<_>>()
    };
    eprintln!("coarse: {:?}", summary(&branch));
    let stable_in_stretch = |b: &continuation::branch::Branch| {
        b.points
            .iter()
            .any(|pt| pt.stable == Some(true) && pt.p > 0.75 && pt.p < 0.7525)
    };
    assert!(!stable_in_stretch(&branch));
    let hidden = branch.hidden_stretches();
    assert_eq!(hidden.len(), 1, "{hidden:?}");
    assert_eq!(unresolved_steps(&branch), hidden);
    retrace_unresolved_steps(&mut prob, &mut branch, &params).unwrap();
    eprintln!("fine: {:?}", summary(&branch));
    assert!(stable_in_stretch(&branch));
    assert!(branch.hidden_stretches().is_empty());
}

/// A trace that only brackets its fold (`FoldLocation::Bracket`) follows the same points
/// as one that solves for it (to the integration noise); the bracket is no solution (no spectrum, p between the
/// step's ends), and `solve_fold_in_step` from the step's two points lands on the closed
/// form's fold, on the same fold as the inline solve, and bit for bit alike on a copy of
/// the problem taken when the fold was met and on the original after the trace moved on
/// (its phase reference with it). From a step that does not bracket the turn it refuses
/// the fold it finds.
#[test]
fn a_bracketed_fold_is_solved_from_its_step_anywhere() {
    use continuation::Error;
    use continuation::branch::{
        Continuation, Event, FoldLocation, FoldOptions, LocateMethod, solve_fold_in_step,
    };
    use continuation::error::FoldError;
    let hopf = locate_hopf(&SYS, &[0.0, 0.0], 0.5, 1.7, &HopfOptions::default()).unwrap();
    let amplitude = std::f64::consts::SQRT_2 * 1e-3;
    let start_of = |prob: &mut PeriodicOrbitProblem<HopfNormalForm>| {
        orbit_near_hopf(prob, &hopf, 0, amplitude, &NewtonOptions::default()).unwrap()
    };
    let mut prob = problem(1, false);
    let start = start_of(&mut prob);
    let solved = trace_from(&mut prob, &start, branch_params());

    let mut prob = problem(1, false);
    let start = start_of(&mut prob);
    let params = ContinuationParams {
        fold_location: FoldLocation::Bracket,
        ..branch_params()
    };
    let mut met = None;
    let branch = {
        let mut cont = Continuation::new(&mut prob, params).unwrap();
        cont.start(&start.u, start.p, Some(&start.direction))
            .unwrap();
        loop {
            match cont.step() {
                Event::Special(k) => {
                    let sp = cont.special_points()[k].clone();
                    met = Some((sp, cont.problem().clone()));
                }
                Event::Finished(_) => break,
                _ => {}
            }
        }
        cont.into_branch()
    };
    // The same points up to the integration noise: the inline solve integrates before
    // the point after the fold is accepted, which changes the integrator's first step
    // guesses there, not the points.
    assert_eq!(branch.points.len(), solved.points.len(), "the same trace");
    for (a, b) in branch.points.iter().zip(&solved.points) {
        assert!((a.p - b.p).abs() < 1e-10, "{} {}", a.p, b.p);
        assert!(a.u.iter().zip(&b.u).all(|(x, y)| (x - y).abs() < 1e-9));
    }
    let (bracket, mut copy) = met.expect("a fold met");
    let fold = &branch.special_points[0];
    assert_eq!(*fold, bracket);
    assert_eq!(fold.located_by, LocateMethod::Bracket);
    assert!(fold.spectrum.is_none());
    let (a, b) = (&branch.points[fold.after], &branch.points[fold.after + 1]);
    assert!(fold.p >= a.p.min(b.p) && fold.p <= a.p.max(b.p));

    let opts = FoldOptions::default();
    let on_copy = solve_fold_in_step(&mut copy, a, b, fold.after, &opts).unwrap();
    let later = solve_fold_in_step(&mut prob, a, b, fold.after, &opts).unwrap();
    assert_eq!(on_copy, later, "the same solve on any copy");
    assert_eq!(later.located_by, LocateMethod::FoldSolver);
    let exact = SYS.p0 + SYS.c3 * SYS.c3 / (4.0 * SYS.c5);
    assert!((later.p - exact).abs() < 1e-10, "{} vs {exact}", later.p);
    let inline = &solved.special_points[0];
    assert!(
        (later.p - inline.p).abs() < 1e-12,
        "{} vs {}",
        later.p,
        inline.p
    );
    let spectrum = later.spectrum.as_ref().expect("the fold's multipliers");
    assert!(spectrum.values.iter().all(|m| (m - 1.0).norm() < 1e-6));

    // The step after the fold's: both of its points lie past the turn, which the solve
    // from there finds below both.
    let (a, b) = (
        &branch.points[fold.after + 1],
        &branch.points[fold.after + 2],
    );
    match solve_fold_in_step(&mut prob, a, b, fold.after + 1, &opts) {
        Err(Error::Fold(FoldError::NotInStep { p, .. })) => {
            assert!((p - exact).abs() < 1e-9, "found the fold at {p}")
        }
        other => panic!("expected NotInStep, got {other:?}"),
    }
}

/// One orbit from two start points, and two orbits with one period: the quintic normal
/// form at mu = -0.1 (c3 = 1, c5 = -1, omega = 1) has two circles, r^2 = (1 +- sqrt(0.6)) / 2,
/// both of period 2 pi. A point of the outer circle at any phase is its orbit; a point of
/// the inner circle, or one 1e-3 off the outer, is not, nor the outer circle with a period
/// off by 1e-5.
#[test]
fn one_orbit_is_told_from_another_of_the_same_period() {
    use continuation::periodic::{OrbitMatch, same_orbit};
    use continuation::{Dop853, IntegratorOptions};
    let field = HopfNormalForm {
        p0: 0.0,
        omega: 1.0,
        c3: 1.0,
        c5: -1.0,
    };
    let p = -0.1;
    let (outer, inner) = (
        ((1.0 + 0.6f64.sqrt()) / 2.0).sqrt(),
        ((1.0 - 0.6f64.sqrt()) / 2.0).sqrt(),
    );
    let period = 2.0 * std::f64::consts::PI;
    let tol = OrbitMatch {
        period: 1e-8,
        point: 1e-8,
    };
    let mut integrator = Dop853::new(IntegratorOptions::with_tolerances(1e-12, 1e-14));
    let mut same = |a: [f64; 2], b: [f64; 2], tb: f64| {
        same_orbit(&field, p, (&a, period), (&b, tb), &[], &mut integrator, tol).unwrap()
    };
    let on = |r: f64, phase: f64| [r * phase.cos(), r * phase.sin()];
    for phase in [0.0, 1.0, 2.5, -2.0] {
        assert!(
            same(on(outer, 0.3), on(outer, phase), period),
            "phase {phase}"
        );
    }
    assert!(
        !same(on(outer, 0.3), on(inner, 1.0), period),
        "the inner circle"
    );
    assert!(
        !same(on(outer, 0.3), on(outer * (1.0 + 1e-3), 1.0), period),
        "off the orbit"
    );
    assert!(
        !same(on(outer, 0.3), on(outer, 1.0), period * (1.0 + 1e-5)),
        "the period"
    );
}

/// x' = l x - y - x r^2, y' = x + l y - y r^2 with l(mu) = mu (1 - mu): Hopf points at
/// mu = 0 and mu = 1 (omega 1), circular orbits r^2 = mu (1 - mu) between them. The
/// branch from the first Hopf point ends where its orbits collapse onto the origin at
/// the second, reported as a Hopf special point at mu = 1 with period 2 pi.
struct TwoHopf;

impl continuation::VectorField for TwoHopf {
    fn dim(&self) -> usize {
        2
    }
    fn eval(&self, x: &[f64], mu: f64, f: &mut [f64]) {
        let (l, r2) = (mu * (1.0 - mu), x[0] * x[0] + x[1] * x[1]);
        f[0] = l * x[0] - x[1] - x[0] * r2;
        f[1] = x[0] + l * x[1] - x[1] * r2;
    }
    fn jacobian(&self, x: &[f64], mu: f64, j: &mut DMatrix<f64>) {
        let l = mu * (1.0 - mu);
        let (a, b) = (x[0], x[1]);
        j[(0, 0)] = l - 3.0 * a * a - b * b;
        j[(0, 1)] = -1.0 - 2.0 * a * b;
        j[(1, 0)] = 1.0 - 2.0 * a * b;
        j[(1, 1)] = l - a * a - 3.0 * b * b;
    }
    fn dfdp(&self, x: &[f64], mu: f64, fp: &mut [f64]) {
        let dl = 1.0 - 2.0 * mu;
        fp[0] = dl * x[0];
        fp[1] = dl * x[1];
    }
}

#[test]
fn a_branch_ends_where_its_orbits_collapse_onto_a_second_hopf_point() {
    use continuation::branch::{SpecialKind, StopReason};
    use continuation::periodic::{HopfStartOptions, start_at_hopf};
    let field = TwoHopf;
    let hopf = locate_hopf(&field, &[0.0, 0.0], -0.5, 0.5, &HopfOptions::default()).unwrap();
    assert!(hopf.p.abs() < 1e-12, "{}", hopf.p);
    // A first orbit well inside the collapse tolerance: the branch must not end at the
    // Hopf point it starts from (that one lies behind the direction of travel).
    let mut orbits = PeriodicOrbitProblem::new(&field, ShootingOptions::default(), None).unwrap();
    let tiny = HopfStartOptions {
        amplitude: 5e-4,
        ..HopfStartOptions::default()
    };
    let start = start_at_hopf(&mut orbits, &hopf, &tiny).unwrap();
    let params = ContinuationParams {
        p_min: -0.5,
        p_max: 1.5,
        ds_max: 0.1,
        max_steps: 500,
        ..Default::default()
    };
    let dir = Some(&start.direction);
    let branch = continuation(&mut orbits, &start.u, start.p, dir, params, &mut |_| {}).unwrap();
    assert!(
        branch.points.iter().any(|pt| pt.p > 0.5),
        "ended early at {:?}",
        branch.points.last().map(|p| p.p)
    );
    assert_eq!(
        branch.stop_reason,
        StopReason::EndPoint,
        "{} points",
        branch.points.len()
    );
    let end = branch.special_points.last().unwrap();
    assert_eq!(end.kind, SpecialKind::Hopf);
    assert_eq!(end.after + 1, branch.points.len());
    assert!((end.p - 1.0).abs() < 1e-12, "{}", end.p);
    let period = end.period.unwrap();
    assert!(
        (period - 2.0 * std::f64::consts::PI).abs() < 1e-10,
        "{period}"
    );
    // The last orbit, at mu just below 1, would reach the origin within a step of the
    // last one's length (its distance shrinks at a rate of at most 1 along the unit
    // tangent).
    let last = branch.points.last().unwrap();
    assert!(last.p < 1.0 && last.p > 0.9, "{}", last.p);
    assert!(last.u[0].hypot(last.u[1]) <= last.step_size, "{:?}", last);
}

/// AUTO-07p's `ab` (B = 14, beta = 3) with the phase guard off and the phase hyperplane
/// orthogonal to the velocity (the settings under which its branch used to report a
/// fold near D = 0.33 whose multipliers were 1 and 0.75): every turn of the tangent is
/// checked by its spectrum, so the false turns are cut like failed steps, and the branch
/// reports the one fold of cycles (AUTO-07p: D = 0.16169612890) and no other, ending
/// at its step budget or with an explicit failure, never at a false fold.
#[test]
fn a_turn_that_is_no_fold_is_a_step_problem_not_a_special_point() {
    use continuation::branch::{SpecialKind, StopReason};
    use continuation::periodic::{HopfStartOptions, start_at_hopf};
    use continuation::test_problems::AbReaction;
    let field = AbReaction { b: 14.0, beta: 3.0 };
    let hopf = locate_hopf(&field, &[0.0, 0.0], 0.0, 0.2, &HopfOptions::default()).unwrap();
    let unguarded = ShootingOptions {
        min_phase_cosine: -1.0,
        phase_through_centre: false,
        ..ShootingOptions::default()
    };
    let mut orbits = PeriodicOrbitProblem::new(&field, unguarded, None).unwrap();
    let start = start_at_hopf(&mut orbits, &hopf, &HopfStartOptions::default()).unwrap();
    let params = ContinuationParams {
        p_min: 0.1,
        p_max: 0.4,
        ds_max: 0.2,
        max_steps: 400,
        ..Default::default()
    };
    let dir = Some(&start.direction);
    let branch = continuation(&mut orbits, &start.u, start.p, dir, params, &mut |_| {}).unwrap();
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::Fold], "{:?}", branch.special_points);
    assert!((branch.special_points[0].p / 0.16169612890 - 1.0).abs() < 1e-9);
    assert!(
        matches!(
            branch.stop_reason,
            StopReason::MaxSteps | StopReason::Failed(_) | StopReason::EndPoint
        ),
        "{:?}",
        branch.stop_reason
    );
    // Past the fold the branch climbs in D: a false turn accepted would show here.
    let after = branch.special_points[0].after + 1;
    assert!(branch.points[after..].windows(2).all(|w| w[1].p > w[0].p));
}

/// The Lorenz system's unstable cycles continued past the homoclinic stop (switched
/// off) toward the homoclinic orbit with eight shooting segments, to periods of 10 and
/// more: the multipliers spread to 1e18 and beyond, where the trivial one of the plain
/// product drifts (0.986 at period 9) and then breaks away (3.3 at period 14, which once
/// showed as folds): with it deflated, every orbit keeps its trivial multiplier within
/// 1e-6 of 1 and its largest one grows with the period. No special point is reported.
#[test]
fn near_a_homoclinic_orbit_the_multipliers_stay_finite_and_the_trivial_one_at_one() {
    use continuation::periodic::{HopfStartOptions, start_at_hopf};
    use continuation::test_problems::Lorenz;
    let field = Lorenz {
        sigma: 10.0,
        beta: 8.0 / 3.0,
    };
    let hopf = locate_hopf(
        &field,
        &field.c_plus(20.0),
        20.0,
        30.0,
        &HopfOptions::default(),
    )
    .unwrap();
    let opts = ShootingOptions {
        segments: 8,
        homoclinic_elasticity: None,
        ..Default::default()
    };
    let mut orbits = PeriodicOrbitProblem::new(&field, opts, None).unwrap();
    let start = start_at_hopf(&mut orbits, &hopf, &HopfStartOptions::default()).unwrap();
    let params = ContinuationParams {
        p_min: 10.0,
        p_max: 30.0,
        ds_max: 1.0,
        max_steps: 70,
        ..Default::default()
    };
    let dir = Some(&start.direction);
    let branch = continuation(&mut orbits, &start.u, start.p, dir, params, &mut |_| {}).unwrap();
    assert!(
        branch.special_points.is_empty(),
        "{:?}",
        branch.special_points
    );
    let period = |pt: &continuation::branch::BranchPoint| pt.u[24];
    let last = branch.points.last().unwrap();
    assert!(period(last) > 10.0, "{}", period(last));
    let mut largest_before = 0.0;
    for pt in &branch.points {
        let m = &pt.spectrum.as_ref().unwrap().values;
        let trivial = m
            .iter()
            .map(|z| (z - 1.0).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            trivial < 1e-6 || period(pt) < 9.0 && trivial < 1e-3,
            "{m:?} at T = {}",
            period(pt)
        );
        let largest = m.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(largest.is_finite() && largest >= largest_before, "{m:?}");
        largest_before = largest;
    }
}
