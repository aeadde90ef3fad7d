//! Pseudo-arclength continuation and special-point location on problems whose branches
//! and special points are known in closed form.

use continuation::Result;
use continuation::branch::{
    Continuation, ContinuationParams, ContinuationProblem, Event, LocateMethod, SpecialKind,
    Spectrum, SpectrumKind, StopReason, continuation,
};
use nalgebra::{Complex, DMatrix, DVector};

/// R(u, p) = p - g(u) (u in R): the branch is the graph p = g(u), which turns where
/// g'(u) = 0.
struct Graph {
    g: fn(f64) -> f64,
    dg: fn(f64) -> f64,
}
impl ContinuationProblem for Graph {
    fn dim(&self) -> usize {
        1
    }
    fn residual_jacobian(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        r: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<()> {
        r[0] = p - (self.g)(u[0]);
        j[(0, 0)] = -(self.dg)(u[0]);
        j[(0, 1)] = 1.0;
        Ok(())
    }
}

/// p = 1 - u^2: a parabola with its fold at p = 1, u = 0.
fn parabola() -> Graph {
    Graph {
        g: |u| 1.0 - u * u,
        dg: |u| -2.0 * u,
    }
}

#[test]
fn fold_of_a_parabola_is_located_to_tolerance() {
    let u0 = DVector::from_vec(vec![-0.8]);
    let p0 = 1.0 - 0.64;
    let params = ContinuationParams {
        ds: 0.1,
        max_steps: 60,
        p_min: 0.0,
        ..Default::default()
    };
    let branch = continuation(&mut parabola(), &u0, p0, None, params, &mut |_| {}).unwrap();
    let folds: Vec<_> = branch.folds().collect();
    assert_eq!(folds.len(), 1, "{:?}", branch.special_points);
    assert!((folds[0].p - 1.0).abs() < 1e-10, "fold at {}", folds[0].p);
    assert!(folds[0].u[0].abs() < 1e-5);
    // the branch went round the fold and came back down to p_min
    assert_eq!(branch.stop_reason, StopReason::ParameterBound);
    assert!(branch.points.last().unwrap().u[0] > 0.9);
    // every point is on the parabola
    for pt in &branch.points {
        assert!((pt.p - 1.0 + pt.u[0] * pt.u[0]).abs() < 1e-10);
    }
}

/// u = p on a line; the spectrum is a prescribed function of p with a Hopf pair
/// (p - 2.5) +- i (eigenvalues) or, for multipliers, a real multiplier -(0.5 + 0.3 p)
/// (period doubling at p = 5/3) and a pair (0.8 + 0.1 p) e^{+-i} (Neimark-Sacker at p = 2).
struct Prescribed(SpectrumKind);
impl ContinuationProblem for Prescribed {
    fn dim(&self) -> usize {
        1
    }
    fn residual_jacobian(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        r: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<()> {
        r[0] = u[0] - p;
        j[(0, 0)] = 1.0;
        j[(0, 1)] = -1.0;
        Ok(())
    }
    fn spectrum(&mut self, _u: &DVector<f64>, p: f64) -> Result<Option<Spectrum>> {
        let values = match self.0 {
            SpectrumKind::Eigenvalues => vec![
                Complex::new(p - 2.5, 1.0),
                Complex::new(p - 2.5, -1.0),
                Complex::new(-3.0, 0.0),
            ],
            SpectrumKind::Multipliers => {
                let r = 0.8 + 0.1 * p;
                vec![
                    Complex::new(1.0, 0.0),
                    Complex::new(-(0.5 + 0.3 * p), 0.0),
                    Complex::from_polar(r, 1.0),
                    Complex::from_polar(r, -1.0),
                ]
            }
        };
        Ok(Some(Spectrum {
            kind: self.0,
            values,
            trivial_defect: None,
            half_period: None,
        }))
    }
}

fn special(kind: SpectrumKind) -> Vec<(SpecialKind, f64)> {
    let params = ContinuationParams {
        ds: 0.13,
        ds_max: 0.13,
        p_max: 3.0,
        ..Default::default()
    };
    let u0 = DVector::from_vec(vec![0.0]);
    let b = continuation(&mut Prescribed(kind), &u0, 0.0, None, params, &mut |_| {}).unwrap();
    b.special_points.iter().map(|s| (s.kind, s.p)).collect()
}

#[test]
fn hopf_of_equilibria_is_detected_and_located() {
    let found = special(SpectrumKind::Eigenvalues);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].0, SpecialKind::Hopf);
    assert!((found[0].1 - 2.5).abs() < 1e-10);
}

#[test]
fn period_doubling_and_neimark_sacker_are_detected_and_located() {
    let found = special(SpectrumKind::Multipliers);
    assert_eq!(found.len(), 2, "{found:?}");
    assert_eq!(found[0].0, SpecialKind::PeriodDoubling);
    assert!((found[0].1 - 5.0 / 3.0).abs() < 1e-10, "{}", found[0].1);
    assert_eq!(found[1].0, SpecialKind::NeimarkSacker);
    assert!((found[1].1 - 2.0).abs() < 1e-10, "{}", found[1].1);
}

/// An observer that returns `ControlFlow::Break` stops the run after the point it saw.
#[test]
fn an_observer_can_stop_the_run() {
    let u0 = DVector::from_vec(vec![-0.8]);
    let mut seen = 0;
    let branch = continuation(
        &mut parabola(),
        &u0,
        0.36,
        None,
        ContinuationParams::default(),
        &mut |_| {
            seen += 1;
            if seen == 3 {
                std::ops::ControlFlow::Break(())
            } else {
                std::ops::ControlFlow::Continue(())
            }
        },
    )
    .unwrap();
    assert_eq!(seen, 3);
    assert_eq!(branch.points.len(), 3);
    assert_eq!(branch.stop_reason, StopReason::Stopped);
}

/// A first step beyond ds_max starts at ds_max; steps with ds_min above ds_max, or not
/// positive, are refused with the values in the message.
#[test]
fn a_first_step_beyond_ds_max_is_clamped_and_bad_bounds_are_refused() {
    let u0 = DVector::from_vec(vec![0.0]);
    let params = ContinuationParams {
        ds: 1.0,
        ds_max: 0.5,
        ..Default::default()
    };
    let mut problem = parabola();
    let mut c = Continuation::new(&mut problem, params).unwrap();
    assert_eq!(c.step_size(), 0.5);
    c.start(&DVector::from_vec(vec![-0.8]), 0.36, None).unwrap();
    assert!(matches!(c.step(), Event::Accepted(1)));
    let bad = ContinuationParams {
        ds_min: 0.6,
        ds_max: 0.5,
        ..Default::default()
    };
    let e = continuation(&mut parabola(), &u0, 1.0, None, bad, &mut |_| {}).unwrap_err();
    assert!(matches!(e, continuation::Error::InvalidArgument(_)), "{e}");
    assert!(
        e.to_string().contains("ds_min 0.6") && e.to_string().contains("ds_max 0.5"),
        "{e}"
    );
}

/// The stepper: every event in order, a caller's test function located in closed form,
/// and a stop by the caller. On the parabola p = 1 - u^2 the test g = u - 0.5 vanishes at
/// u = 0.5, p = 0.75 (after the fold).
#[test]
fn stepper_events_user_test_and_stop() {
    use continuation::branch::{Continuation, Event};
    let u0 = DVector::from_vec(vec![-0.8]);
    let params = ContinuationParams {
        ds: 0.1,
        max_steps: 60,
        p_min: 0.0,
        ..Default::default()
    };
    let mut problem = parabola();
    let mut c = Continuation::new(&mut problem, params).unwrap();
    c.start(&u0, 1.0 - 0.64, None).unwrap();
    let k = c.add_test(|y: &[f64], _t: &[f64], _s: Option<&Spectrum>| y[0] - 0.5);
    assert_eq!(k, 0);
    let mut kinds = Vec::new();
    let mut accepted = 0;
    loop {
        match c.step() {
            Event::Accepted(i) => {
                accepted += 1;
                assert_eq!(i, accepted);
            }
            Event::Special(j) => kinds.push(c.special_points()[j].kind),
            Event::Rejected { .. } => {}
            Event::Finished(r) => {
                assert_eq!(r, StopReason::Stopped);
                break;
            }
        }
        if kinds.contains(&SpecialKind::User(0)) {
            c.stop();
        }
    }
    assert_eq!(kinds, vec![SpecialKind::Fold, SpecialKind::User(0)]);
    let user = c.special_points()[1].clone();
    assert!(
        (user.u[0] - 0.5).abs() < 1e-9 && (user.p - 0.75).abs() < 1e-9,
        "{user:?}"
    );
    // Stopped right after the point that followed the user point.
    assert_eq!(c.points().len(), accepted + 1);
    assert_eq!(c.step(), Event::Finished(StopReason::Stopped));
    let branch = c.into_branch();
    assert_eq!(branch.stop_reason, StopReason::Stopped);
}

/// The parabola, with a residual that cannot be evaluated beyond p = 0.9.
struct Cliff;
impl ContinuationProblem for Cliff {
    fn dim(&self) -> usize {
        1
    }
    fn residual_jacobian(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        r: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<()> {
        if p > 0.9 {
            return Err(continuation::Error::InvalidArgument(format!(
                "no model beyond p = 0.9 (p = {p})"
            )));
        }
        parabola().residual_jacobian(u, p, r, j)
    }
}

/// A failure mid-branch keeps the branch computed so far, says why it stopped, and the
/// events show each rejected step with its reason.
#[test]
fn a_failure_mid_branch_keeps_the_points() {
    let u0 = DVector::from_vec(vec![-0.8]);
    let params = ContinuationParams {
        ds: 0.1,
        max_steps: 60,
        ..Default::default()
    };
    let branch = continuation(&mut Cliff, &u0, 0.36, None, params, &mut |_| {}).unwrap();
    assert!(branch.points.len() > 3);
    assert!(branch.points.iter().all(|p| p.p <= 0.9));
    let StopReason::Failed(e) = branch.stop_reason else {
        panic!("{:?}", branch.stop_reason)
    };
    assert!(
        matches!(
            *e,
            continuation::Error::Continuation(
                continuation::error::ContinuationError::StepBelowMinimum { .. }
            )
        ),
        "{e}"
    );
    assert!(e.to_string().contains("no model beyond p = 0.9"), "{e}");
}

/// p = u^4 - u^2 turns at u = -1/sqrt(2) (p = -1/4, falling to rising), u = 0 (p = 0,
/// rising to falling) and u = 1/sqrt(2) (p = -1/4).
fn quartic() -> Graph {
    Graph {
        g: |u| u.powi(4) - u * u,
        dg: |u| 4.0 * u.powi(3) - 2.0 * u,
    }
}

/// A fold solve that lands on the neighbouring fold is refused. At constant steps of 0.9
/// the branch's step from u = -0.40 to u = 0.65 brackets the turn at u = 0, but the fold
/// system solved from the bracket's interpolated point converges to the turn at
/// u = -1/sqrt(2), within the bracket's chord of its midpoint: it lies below both ends
/// where p turns from rising to falling, so it is not the bracket's turn, and Brent's
/// method on the tangent locates the right one (which the fold system, solved again from
/// Brent's point, then polishes: every fold is the fold solver's). Without the check the
/// branch would report the fold at p = -1/4 twice and none at p = 0.
#[test]
fn a_fold_solve_that_lands_on_the_neighbouring_fold_is_refused() {
    let x0 = -1.6f64;
    let params = ContinuationParams {
        ds: 0.9,
        ds_max: 0.9,
        max_turn: 3.0,
        max_steps: 40,
        p_min: -1.0,
        p_max: 10.0,
        ..Default::default()
    };
    let u0 = DVector::from_vec(vec![x0]);
    let up = DVector::from_vec(vec![1.0, 0.0]);
    let branch = continuation(
        &mut quartic(),
        &u0,
        x0.powi(4) - x0 * x0,
        Some(&up),
        params,
        &mut |_| {},
    )
    .unwrap();
    let folds: Vec<_> = branch.folds().collect();
    let r = 0.5f64.sqrt();
    let expected = [(-r, -0.25), (0.0, 0.0), (r, -0.25)];
    assert_eq!(folds.len(), 3, "{folds:?}");
    for (f, (u, p)) in folds.iter().zip(expected) {
        assert!(
            (f.p - p).abs() < 1e-10 && (f.u[0] - u).abs() < 1e-5,
            "fold at u = {}, p = {}; expected u = {u}, p = {p}",
            f.u[0],
            f.p
        );
    }
    assert!(
        folds
            .iter()
            .all(|f| f.located_by == LocateMethod::FoldSolver)
    );
}

/// Steps up to `p_end` with `step_landing_at` until one lands on it, and returns that
/// point; no accepted point before it may lie above p_end, and `rejected` sees the
/// reason of every rejected step. Panics where the branch ends first.
fn land_on<P: ContinuationProblem>(
    cont: &mut continuation::branch::Continuation<'_, P>,
    p_end: f64,
    mut rejected: impl FnMut(&continuation::Error),
) -> continuation::branch::BranchPoint {
    use continuation::branch::Event;
    loop {
        match cont.step_landing_at(p_end) {
            Event::Accepted(i) => {
                let pt = &cont.points()[i];
                assert!(pt.p <= p_end, "passed {p_end} at {}", pt.p);
                if pt.p == p_end {
                    return pt.clone();
                }
            }
            Event::Rejected { reason, .. } => rejected(&reason),
            Event::Finished(r) => panic!("finished ({r:?}) before landing"),
            _ => {}
        }
    }
}

/// Up the parabola p = u^2 from u = 0.3 with steps of 0.5: dp/ds grows along the step,
/// so the tangent puts p = 0.4 at 0.60 of arclength, beyond the step, while the step
/// reaches p = 0.447. That step is cut, and a later one lands on p = 0.4, at u =
/// sqrt(0.4).
#[test]
fn a_step_that_passes_the_landing_value_is_cut_until_one_lands() {
    use continuation::branch::Continuation;
    use continuation::error::ContinuationError;
    let params = ContinuationParams {
        ds: 0.5,
        ds_max: 0.5,
        max_turn: 1.0,
        max_steps: 20,
        ..Default::default()
    };
    let mut problem = Graph {
        g: |u| u * u,
        dg: |u| 2.0 * u,
    };
    let mut cont = Continuation::new(&mut problem, params).unwrap();
    cont.start(&DVector::from_vec(vec![0.3]), 0.09, None)
        .unwrap();
    let mut passed = Vec::new();
    let landed = land_on(&mut cont, 0.4, |reason| {
        if let continuation::Error::Continuation(ContinuationError::PassedLanding {
            reached, ..
        }) = reason
        {
            passed.push(*reached);
        }
    });
    assert_eq!(passed.len(), 1, "{passed:?}");
    assert!((passed[0] - 0.447).abs() < 2e-3, "{passed:?}");
    assert!(
        (landed.u[0] - 0.4f64.sqrt()).abs() < 1e-10,
        "u = {}",
        landed.u[0]
    );
}

#[test]
fn a_step_that_would_pass_a_parameter_value_lands_on_it() {
    use continuation::branch::{Continuation, Event};
    // Up the parabola's left half p = 1 - u^2 from u = -0.8: the step that would pass
    // p = 0.6 ends on it, at u = -sqrt(0.4) (the closed form), and the steps before it
    // are the regular ones.
    let params = ContinuationParams {
        ds: 0.1,
        max_steps: 60,
        ..Default::default()
    };
    let (u0, p0) = (DVector::from_vec(vec![-0.8]), 1.0 - 0.64);
    let mut problem = parabola();
    let mut cont = Continuation::new(&mut problem, params.clone()).unwrap();
    cont.start(&u0, p0, None).unwrap();
    let landed = land_on(&mut cont, 0.6, |_| {});
    assert!(
        (landed.u[0] + 0.4f64.sqrt()).abs() < 1e-10,
        "u = {}",
        landed.u[0]
    );
    assert!(landed.step_size < params.ds_max && landed.step_size > 0.0);
    // Beyond the landing the steps are regular again: the branch goes on over the fold.
    let mut passed = false;
    for _ in 0..40 {
        if let Event::Accepted(i) = cont.step_landing_at(0.6) {
            passed |= cont.points()[i].u[0] > 0.0;
        }
    }
    assert!(passed, "the branch did not go on past the landing point");
}

/// `hopf_points` follows the equilibrium branch through its folds and finds every Hopf
/// point on it in order: on AUTO-07p's `ab` with B = 20 the branch folds at D = 0.0959 and
/// 0.0703 (an S), with one Hopf point on the lower sheet just before the first fold and
/// one on the upper sheet; both match the closed form (trace zero) to 1e-12. The scan of
/// `locate_hopf` over the same interval fails at the fold instead. With B = 14 (no fold)
/// it finds both Hopf points of the demo.
#[test]
fn hopf_points_follow_the_equilibrium_branch_through_its_folds() {
    use continuation::test_problems::AbReaction;
    use continuation::{HopfOptions, hopf_points, locate_hopf};
    let params = ContinuationParams {
        ds_max: 0.05,
        max_steps: 2000,
        ..Default::default()
    };
    for (b, folds) in [(20.0, 2), (14.0, 0)] {
        let field = AbReaction { b, beta: 3.0 };
        let opts = HopfOptions::default();
        let found = hopf_points(&field, &[0.0, 0.0], 0.0, 0.4, &params, &opts).unwrap();
        assert_eq!(found.stop_reason, StopReason::ParameterBound);
        assert_eq!(found.folds.len(), folds, "B = {b}: {:?}", found.folds);
        let expected = field.hopf_u1().map(|u1| field.d_at(u1));
        let at: Vec<f64> = found.hopf_points.iter().map(|h| h.p).collect();
        assert_eq!(at.len(), 2, "B = {b}: {at:?}");
        for (p, e) in at.iter().zip(expected) {
            assert!((p - e).abs() < 1e-12, "B = {b}: {p} against {e}");
        }
        for h in &found.hopf_points {
            assert!(h.real_part.abs() < 1e-9 && h.omega > 0.0, "{h:?}");
        }
        if folds > 0 {
            // The scan's equilibrium solve diverges at the fold.
            let scan = locate_hopf(&field, &[0.0, 0.0], 0.0, 0.4, &opts);
            assert!(
                matches!(scan, Err(continuation::Error::Newton(_))),
                "{scan:?}"
            );
        }
    }
}

/// The scan of `locate_hopf` on AUTO-07p's `ab` for B from 14 to 17: where the critical
/// pair is born from two real eigenvalues just before its Hopf point (B = 16, near a
/// Bogdanov-Takens point), the grid interval where the pair appears is scanned again
/// finer, so the Hopf point is found (it once reported none); with B = 17 the first
/// Hopf point lies before the branch's fold and is found; with B = 20 the scan meets the
/// fold first and says so, or fails at it, never returning a Hopf point beyond it. Each
/// found one is the closed form's first (to 1e-11).
#[test]
fn the_hopf_scan_finds_the_first_hopf_point_or_says_why_not() {
    use continuation::error::HopfError;
    use continuation::test_problems::AbReaction;
    use continuation::{Error, HopfOptions, locate_hopf};
    for b in [14.0, 15.0, 16.0, 17.0] {
        let field = AbReaction { b, beta: 3.0 };
        let first = field.d_at(field.hopf_u1()[0]);
        let hopf = locate_hopf(&field, &[0.0, 0.0], 0.0, 0.2, &HopfOptions::default()).unwrap();
        assert!(
            (hopf.p - first).abs() < 1e-11,
            "B = {b}: {} {first}",
            hopf.p
        );
    }
    let field = AbReaction { b: 20.0, beta: 3.0 };
    let scan = locate_hopf(&field, &[0.0, 0.0], 0.0, 0.2, &HopfOptions::default());
    assert!(
        matches!(
            scan,
            Err(Error::Newton(_)) | Err(Error::Hopf(HopfError::FoldInScan { .. }))
        ),
        "{scan:?}"
    );
}
