//! The nonlinear critical speed and the periodic branch of the printed model: a true fold
//! (the branch turns, a second multiplier reaches +1), an accurate branch (trivial
//! multiplier at 1), discretization independence, and the ramping cross-check.

use bifur::critical::{
    BranchOptions, CriticalOptions, HuntingBranch, critical_speeds, hunting_branch,
    linear_critical_speed, lowest_stable_speed,
};
use bifur::model::BogieParams;
use bifur::ramp::{RampOptions, ramp};
use bifur::simulate::simulate;
use continuation::branch::{LocateMethod, SpecialKind};
use continuation::periodic::HopfKind;

fn v_nl(segments: usize) -> bifur::critical::NonlinearCritical {
    let p = BogieParams::default();
    let o = BranchOptions::default().with_segments(segments);
    critical_speeds(&p, &CriticalOptions::default(), &o)
        .map(|r| r.1)
        .unwrap()
}

/// The printed bogie's branch over 60-70 m/s at the default options.
fn printed_branch_60_70() -> HuntingBranch {
    let p = BogieParams::default();
    let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
    hunting_branch(
        &p,
        &lin,
        &BranchOptions::default(),
        60.0,
        70.0,
        &mut |_, _| {},
    )
    .unwrap()
}

/// The Hopf point is subcritical and the fold lies below v_L. At the fold the two
/// multipliers nearest 1 (the trivial one and the one that crosses) both sit at 1: we
/// allow 1e-4, the size of sqrt(located tangent error) for a double multiplier.
#[test]
fn fold_is_a_true_fold_below_the_hopf_point() {
    let nl = v_nl(1);
    assert_eq!(nl.hopf_kind, HopfKind::Subcritical);
    assert!(nl.lyapunov_coefficient > 0.0);
    assert!(
        (nl.amplitude_order - 2.0).abs() < 0.05,
        "order {}",
        nl.amplitude_order
    );
    assert!(
        nl.v_nonlinear > 60.0 && nl.v_nonlinear < 66.0,
        "{}",
        nl.v_nonlinear
    );
    let near_one = nl
        .fold_multipliers
        .iter()
        .filter(|m| ((m[0] - 1.0).powi(2) + m[1].powi(2)).sqrt() < 1e-4)
        .count();
    assert_eq!(near_one, 2, "{:?}", nl.fold_multipliers);
    assert!(nl.max_trivial_multiplier_distance < 1e-6);
    assert!(nl.max_trivial_defect < 1e-6, "{}", nl.max_trivial_defect);
    assert!(nl.fold_amplitude_q1 > 0.008 && nl.fold_amplitude_q1 < BogieParams::default().b);
}

/// The fold is the same with 1, 2 and 4 shooting segments (to 1e-7 m/s: the integration
/// tolerance 1e-11 limits the fold's speed to about 1e-9 relative), and so are the
/// stability verdicts along each branch: unstable from the Hopf point to the fold,
/// stable beyond.
#[test]
fn fold_and_verdicts_do_not_depend_on_the_segments() {
    let p = BogieParams::default();
    let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
    let mut folds = Vec::new();
    for m in [1, 2, 4] {
        let o = BranchOptions::default().with_segments(m);
        let b = hunting_branch(&p, &lin, &o, 55.0, 75.0, &mut |_, _| {}).unwrap();
        assert_eq!(b.folds.len(), 1, "M = {m}");
        let after = b.fold_after[0];
        for (i, orbit) in b.orbits.iter().enumerate() {
            assert_eq!(
                orbit.stable,
                i > after,
                "M = {m}: orbit {i} at v = {}",
                orbit.v
            );
            assert!(
                orbit.trivial_multiplier_distance < 1e-6,
                "M = {m}: {}",
                orbit.trivial_multiplier_distance
            );
            assert!(
                orbit.v >= b.folds[0].v - 1e-9,
                "the branch turns at the fold"
            );
        }
        assert!(b.orbits.last().unwrap().v >= 75.0);
        folds.push(b.folds[0].v);
    }
    assert!(
        (folds[1] - folds[0]).abs() < 1e-7 && (folds[2] - folds[0]).abs() < 1e-7,
        "{folds:?}"
    );
}

/// A second method: direct simulation from the fold orbit. 0.05 m/s above v_NL the
/// hunting persists; 0.05 m/s below it dies out (both within 300 s of model time).
#[test]
fn simulation_brackets_the_fold() {
    let p = BogieParams::default();
    let b = printed_branch_60_70();
    let fold = &b.folds[0];
    // a point on the stable orbit just beyond the fold, from the branch data
    let stable = b.orbits.iter().find(|o| o.stable).unwrap();
    // (A, 0, 0, 0) is near, not on, the hunting orbit: settle onto it a little above.
    let x0 = {
        let ts = simulate(
            &p,
            stable.v + 0.5,
            [stable.amplitude_q1, 0.0, 0.0, 0.0],
            60.0,
            0.01,
        )
        .unwrap();
        *ts.x.last().unwrap()
    };
    let late = |v: f64| {
        let ts = simulate(&p, v, x0, 300.0, 0.01).unwrap();
        ts.x[ts.x.len() - 100..]
            .iter()
            .map(|x| x[0].abs())
            .fold(0.0, f64::max)
    };
    let above = late(fold.v + 0.05);
    let below = late(fold.v - 0.05);
    assert!(above > 0.008, "above the fold: amplitude {above}");
    assert!(below < 1e-3, "below the fold: amplitude {below}");
}

/// The ramping method lands below the fold, and the lag shrinks as the rate decreases.
#[test]
fn ramping_lags_the_fold_and_converges_from_below() {
    let p = BogieParams::default();
    let fold = v_nl(1).v_nonlinear;
    let mut lags = Vec::new();
    for rate in [0.1, 0.03, 0.01] {
        let r = ramp(
            &p,
            &RampOptions {
                rate,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(
            r.v_drop < fold,
            "rate {rate}: {} not below the fold {fold}",
            r.v_drop
        );
        lags.push(fold - r.v_drop);
    }
    assert!(lags[0] > lags[1] && lags[1] > lags[2], "lags {lags:?}");
    assert!(lags[2] < 0.6, "{lags:?}");
}

/// The fold against an independent continuation: AUTO-07p (orthogonal collocation) on an
/// independent Fortran implementation of the printed model, crosscheck/auto07p. AUTO
/// prints 11 significant digits: 63.880662435 m/s, period 0.46146583210 s. The issue asks
/// for agreement to 1e-5 m/s; we assert that, and observe about 3e-9.
#[test]
fn fold_agrees_with_auto07p() {
    const AUTO_V_NL: f64 = 63.880662435;
    const AUTO_PERIOD: f64 = 0.46146583210;
    let nl = v_nl(1);
    assert!(
        (nl.v_nonlinear - AUTO_V_NL).abs() < 1e-5,
        "{} vs AUTO {AUTO_V_NL}",
        nl.v_nonlinear
    );
    assert!(
        (nl.fold_period - AUTO_PERIOD).abs() < 1e-7,
        "{} vs AUTO {AUTO_PERIOD}",
        nl.fold_period
    );
}

/// The cheaper settings used for UQ (looser tolerances) give the same v_NL to 1e-8 m/s,
/// with the trivial multiplier within 1e-6 of 1 on the whole branch.
#[test]
fn fold_search_settings_agree_with_the_default() {
    let p = BogieParams::default();
    let fast = critical_speeds(
        &p,
        &CriticalOptions::default(),
        &BranchOptions::fold_search(),
    )
    .map(|r| r.1)
    .unwrap();
    let full = v_nl(1);
    assert!(
        (fast.v_nonlinear - full.v_nonlinear).abs() < 1e-8,
        "{} vs {}",
        fast.v_nonlinear,
        full.v_nonlinear
    );
    assert!(fast.max_trivial_multiplier_distance < 1e-6);
}

/// The two tiers of the default options (the branch traced at rtol 1e-9, which only
/// brackets its folds; each fold located at 1e-11 on a second thread while the trace goes
/// on) give the fold of one tier at 1e-11 throughout to 1e-10 m/s (the refinement's own
/// tolerance; measured 4e-13), every fold solved for by the fold system, the same
/// branch bit for bit in every run, and the branch says which tolerances it was traced
/// and refined at.
#[test]
fn two_tiers_give_the_fold_of_one_accurate_tier() {
    let p = BogieParams::default();
    let copts = CriticalOptions::default();
    let two = BranchOptions::default();
    let one = two.retrace().expect("the default has two tiers");
    assert!(one.refinement.is_none());
    let lin = linear_critical_speed(&p, &copts).unwrap();
    let top = copts.branch_top(lin.v_linear);
    let branch = hunting_branch(&p, &lin, &two, copts.v_min, top, &mut |_, _| {}).unwrap();
    assert_eq!(branch.trace_rtol, 1e-9);
    assert_eq!(branch.refinement_rtol, Some(1e-11));
    let folds: Vec<_> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Fold)
        .collect();
    assert!(!folds.is_empty());
    assert!(
        folds
            .iter()
            .all(|s| s.located_by == LocateMethod::FoldSolver),
        "{folds:?}"
    );
    let again = hunting_branch(&p, &lin, &two, copts.v_min, top, &mut |_, _| {}).unwrap();
    assert_eq!(branch, again, "the same branch in every run");
    let (_, fast) = critical_speeds(&p, &copts, &two).unwrap();
    let (_, slow) = critical_speeds(&p, &copts, &one).unwrap();
    assert!(
        (fast.v_nonlinear - slow.v_nonlinear).abs() < 1e-10,
        "{} vs {}",
        fast.v_nonlinear,
        slow.v_nonlinear
    );
    assert!((fast.fold_period - slow.fold_period).abs() < 1e-10);
    assert!(fast.method.contains("rtol 1e-9") && fast.method.contains("at rtol 1e-11"));
}

/// The stretch above v_meet, traced down from the window's top on the helper thread
/// (`BranchOptions::upper_split`), is the branch the trace alone traces there: every
/// orbit of it, solved for again at its speed from the trace-alone branch's nearest
/// orbit, has its period and its amplitude to 1e-8 (the trace's accuracy); it is
/// stable, it ends on the window's top, and the folds and v_NL below are those of the
/// trace alone.
#[test]
fn the_stretch_from_the_top_is_the_trace_s_own_branch() {
    let p = BogieParams::default();
    let copts = CriticalOptions::default();
    let split = BranchOptions::default();
    let alone = BranchOptions {
        upper_split: None,
        ..split.clone()
    };
    let lin = linear_critical_speed(&p, &copts).unwrap();
    let top = copts.branch_top(lin.v_linear);
    let joined = hunting_branch(&p, &lin, &split, copts.v_min, top, &mut |_, _| {}).unwrap();
    let solo = hunting_branch(&p, &lin, &alone, copts.v_min, top, &mut |_, _| {}).unwrap();
    let share = split.upper_split.expect("the default splits");
    let v_meet = lin.v_linear + share * (top - lin.v_linear);
    if std::thread::available_parallelism().map_or(1, |n| n.get()) < 2 {
        // One CPU: no stretch from the top, the trace alone.
        assert_eq!(joined, solo);
        return;
    }
    assert_eq!(joined.joined_at, Some(v_meet));
    assert_eq!(solo.joined_at, None);
    assert_eq!(joined.orbits.last().unwrap().v, top);
    let fold_speeds = |b: &HuntingBranch| b.folds.iter().map(|f| f.v).collect::<Vec<_>>();
    assert_eq!(fold_speeds(&joined), fold_speeds(&solo));
    assert_eq!(
        lowest_stable_speed(&lin, &joined).unwrap().v_nonlinear,
        lowest_stable_speed(&lin, &solo).unwrap().v_nonlinear
    );
    let stretch: Vec<_> = joined.orbits.iter().filter(|o| o.v > v_meet).collect();
    assert!(stretch.len() >= 3, "{} orbits above v_meet", stretch.len());
    assert!(stretch.windows(2).all(|w| w[0].v < w[1].v));
    let mut problem = bifur::critical::bogie_orbit_problem(&p, &split).unwrap();
    for o in stretch {
        assert!(o.stable, "at {} m/s", o.v);
        let near = solo
            .orbits
            .iter()
            .min_by(|a, b| (a.v - o.v).abs().total_cmp(&(b.v - o.v).abs()))
            .unwrap();
        let mut u = problem
            .initial_unknowns(&near.x0, near.period, o.v)
            .unwrap();
        let newton = continuation::NewtonOptions {
            residual_tol: 1e-10,
            ..Default::default()
        };
        problem.solve(&mut u, o.v, &newton).unwrap();
        let again = problem.orbit(&u, o.v).unwrap();
        assert!(
            (again.period - o.period).abs() < 1e-8 * o.period,
            "at {} m/s: period {} vs {}",
            o.v,
            again.period,
            o.period
        );
        assert!(
            (again.max_abs[0] - o.amplitude_q1).abs() < 1e-8 * o.amplitude_q1,
            "at {} m/s: max |q1| {} vs {}",
            o.v,
            again.max_abs[0],
            o.amplitude_q1
        );
    }
}

/// A trace too coarse to trust (rtol 1e-5: it fails, or its trivial eigenpair defect
/// strays past TRACE_TRIVIAL_TOL; at rtol 1e-6 the defect still stays below it, 9.7e-7 on
/// this bogie, because an explicit Runge-Kutta flow keeps M f = f to high order: the
/// defect measures the closure and the flow direction of the transition matrix, and the
/// multiplier closest to 1, which read 1.5e-5 there, only its ill-conditioning at the fold) is done again at the refinement's tolerances, and that
/// branch is the one reported, with the same v_NL as the default.
#[test]
fn a_trace_too_coarse_is_done_again_accurately() {
    let p = BogieParams::default();
    let copts = CriticalOptions::default();
    let mut coarse = BranchOptions::default();
    coarse.shooting.integrator.rtol = 1e-5;
    coarse.shooting.integrator.atol = 1e-8;
    let lin = linear_critical_speed(&p, &copts).unwrap();
    let top = copts.branch_top(lin.v_linear);
    let first = hunting_branch(&p, &lin, &coarse, copts.v_min, top, &mut |_, _| {});
    assert!(
        first.is_err() || first.unwrap().max_trivial_defect() > bifur::critical::TRACE_TRIVIAL_TOL,
        "the coarse trace should not pass the gate"
    );
    match bifur::critical::analyze(&p, &copts, &coarse, None, &mut |_, _| {}).unwrap() {
        bifur::critical::CriticalAnalysis::Found {
            nonlinear, branch, ..
        } => {
            assert_eq!(branch.trace_rtol, 1e-11);
            assert!(nonlinear.max_trivial_multiplier_distance < 1e-6);
            assert!(nonlinear.max_trivial_defect < 1e-6);
            let (_, reference) = critical_speeds(&p, &copts, &BranchOptions::default()).unwrap();
            assert!((nonlinear.v_nonlinear - reference.v_nonlinear).abs() < 1e-10);
        }
        other => panic!("{other:?}"),
    }
}

/// The extent of an orbit (max |q1|, max |q2|), found from the step ends of the integration
/// that solved for it, agrees with a second method: dense samples of a separate
/// simulation of the orbit over half a period (the other half is its mirror image), the
/// largest refined by the parabola through it and its neighbours. With samples 2e-5 s
/// apart the parabola's error is of order (w dt)^4 for the fastest motion near the peak
/// (w < 500 rad/s in flange contact): below 1e-8 relative, and so is the simulation's; we
/// allow 1e-8. Checked at the fold and the last orbit of the printed bogie's branch, and
/// on a bogie far from it (twice the mass, a quarter of the suspension stiffnesses) at
/// its first fold and its last orbit.
#[test]
fn the_extent_agrees_with_dense_samples_of_the_orbit() {
    let printed = BogieParams::default();
    let mut heavy_soft = BogieParams::default();
    for (name, factor) in [("m", 2.0), ("I", 2.0), ("k4", 0.25), ("k6", 0.25)] {
        heavy_soft
            .set(name, heavy_soft.get(name).unwrap() * factor)
            .unwrap();
    }
    let copts = CriticalOptions::default();
    let lin = linear_critical_speed(&heavy_soft, &copts).unwrap();
    let far = hunting_branch(
        &heavy_soft,
        &lin,
        &BranchOptions::default(),
        copts.v_min,
        copts.branch_top(lin.v_linear),
        &mut |_, _| {},
    )
    .unwrap();
    let near = printed_branch_60_70();
    for (p, b) in [(&printed, &near), (&heavy_soft, &far)] {
        assert!(!b.folds.is_empty(), "no fold to check");
        for orbit in [&b.folds[0], b.orbits.last().unwrap()] {
            let x0 = [orbit.x0[0], orbit.x0[1], orbit.x0[2], orbit.x0[3]];
            let dt = 2e-5;
            let ts = simulate(p, orbit.v, x0, 0.5 * orbit.period + 4.0 * dt, dt).unwrap();
            for (c, extent) in [(0, orbit.amplitude_q1), (1, orbit.amplitude_q2)] {
                let v: Vec<f64> = ts.x.iter().map(|x| x[c].abs()).collect();
                let j = (1..v.len() - 1)
                    .max_by(|&a, &b| v[a].total_cmp(&v[b]))
                    .unwrap();
                let (a, m, z) = (v[j - 1], v[j], v[j + 1]);
                let peak = m - 0.125 * (a - z).powi(2) / (a - 2.0 * m + z);
                assert!(
                    (peak - extent).abs() < 1e-8 * extent,
                    "v = {}: component {c}: extent {extent:e}, samples {peak:e}",
                    orbit.v
                );
            }
        }
    }
}

/// Two special points between the same two orbits leave the branch's stability between
/// them unseen, and v_NL can rest on it (`tests/wide_box.rs`,
/// `a_fold_and_a_torus_point_in_one_step_are_told_apart`): a branch that still has such a
/// step is refused with the reason, not answered. The printed bogie's branch with a
/// Neimark-Sacker point put next to its fold, in the fold's step.
#[test]
fn two_special_points_in_one_step_are_refused() {
    let p = BogieParams::default();
    let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
    let mut b = printed_branch_60_70();
    assert!(lowest_stable_speed(&lin, &b).is_ok());
    let fold = b.special_points[0].clone();
    let mut torus = fold.clone();
    torus.kind = SpecialKind::NeimarkSacker;
    torus.orbit.v += 1e-3;
    b.special_points.insert(1, torus);
    let err = lowest_stable_speed(&lin, &b).unwrap_err().to_string();
    assert!(
        err.contains("lie between the same two orbits") && err.contains("NeimarkSacker"),
        "{err}"
    );
}

/// A step between two unstable orbits whose stability change its special points do not
/// account for may hide a stable stretch (`tests/wide_box.rs`,
/// `a_stable_stretch_inside_one_step_is_found`); one that is left after the fine trace
/// is refused with the reason where it reaches below the v_NL found, and ignored where it
/// lies above. The printed bogie's branch with such a step marked below its fold (the
/// first step of the branch, 66.7 m/s, stands for one above it).
#[test]
fn a_hidden_stable_stretch_below_v_nl_is_refused() {
    let p = BogieParams::default();
    let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
    let mut b = printed_branch_60_70();
    let v_nl = lowest_stable_speed(&lin, &b).unwrap().v_nonlinear;
    // Orbits below the fold's speed: none on the printed branch, so one is moved there.
    let j = b.fold_after[0] - 1;
    b.orbits[j].v = v_nl - 0.5;
    b.hidden_stretches = vec![j];
    let err = lowest_stable_speed(&lin, &b).unwrap_err().to_string();
    assert!(err.contains("a stable stretch may lie inside"), "{err}");
    b.orbits[j].v = v_nl + 0.5;
    let above = lowest_stable_speed(&lin, &b).unwrap().v_nonlinear;
    assert_eq!(above, v_nl);
}

/// A fold is verified by the two multipliers closest to +1 as a pair: their mean at +1
/// (well conditioned) and neither far from it. The printed bogie's fold with its pair
/// replaced by one split symmetrically by 5e-3 (as integration error splits a Jordan
/// block) is still v_NL; with the second multiplier moved to 0.99 (a turn of the branch
/// that is no fold of cycles) it is refused with the reason.
#[test]
fn a_fold_is_verified_by_its_pair_of_multipliers() {
    let p = BogieParams::default();
    let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
    let b = printed_branch_60_70();
    let v_nl = lowest_stable_speed(&lin, &b).unwrap().v_nonlinear;
    let with_pair = |pair: [[f64; 2]; 2]| {
        let mut b = b.clone();
        let orbit = &mut b.special_points[0].orbit;
        let mut m = orbit.multipliers.clone();
        m.sort_by(|a, c| {
            let d = |x: &[f64; 2]| (x[0] - 1.0).hypot(x[1]);
            d(a).total_cmp(&d(c))
        });
        m[0] = pair[0];
        m[1] = pair[1];
        orbit.multipliers = m;
        lowest_stable_speed(&lin, &b)
    };
    let split = with_pair([[1.005, 0.0], [0.995, 0.0]]).unwrap();
    assert_eq!(split.v_nonlinear, v_nl);
    let err = with_pair([[1.0, 0.0], [0.99, 0.0]])
        .unwrap_err()
        .to_string();
    assert!(err.contains("not a verified fold of cycles"), "{err}");
}

/// The flange passages of an orbit in flange contact (78.7 m/s, from the branch) are
/// stepped onto, not shrunk onto: the half-period flow with its transition matrix and
/// d/dv, at the trace's tolerances, lands on the clearance four times (each wheelset
/// comes into and out of contact) and agrees with the flow at rtol 1e-13 integrated
/// without pieces (the kinks left to the step size control) to 1e-7 relative, the trace
/// tolerance's 1e-9 times the matrix's factor of 10 and a margin of 10; the orbit closes
/// under the half-period symmetry x(T/2) = -x(0) to 1e-9 relative. Without the pieces the
/// same flow costs 40 % more right-hand-side evaluations (measured: 2,000 against 1,430).
#[test]
fn flange_passages_are_landed_on_not_shrunk_onto() {
    use continuation::flow::VariationalOde;
    use continuation::{Dop853, IntegratorOptions};
    let bogie = bifur::model::Bogie::new(BogieParams::default());
    let (v, period) = (78.69631196774328, 0.3864196499276932);
    let x0 = [
        0.0010953477412402111,
        0.002172099571266786,
        0.15215702221224373,
        -0.005532839472729892,
    ];
    let mut ode = VariationalOde::new(&bogie, v);
    let y0 = ode.initial_value(&x0);
    let flow = |piecewise: bool, rtol: f64, ode: &mut VariationalOde<_>| {
        let mut integrator = Dop853::new(IntegratorOptions {
            error_components: 4,
            tail_tolerance_factor: Some(10.0),
            piecewise,
            ..IntegratorOptions::with_tolerances(rtol, rtol * 1e-3)
        });
        let y = integrator.integrate(ode, 0.0, &y0, 0.5 * period).unwrap();
        (y, integrator.stats())
    };
    let (y, stats) = flow(true, 1e-9, &mut ode);
    let (reference, _) = flow(false, 1e-13, &mut ode);
    let (_, smooth_stats) = flow(false, 1e-9, &mut ode);
    assert_eq!(stats.landings, 4, "{stats:?}");
    let size = reference.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    for (i, (a, b)) in y.iter().zip(&reference).enumerate() {
        assert!(
            (a - b).abs() < 1e-7 * size,
            "component {i}: {a} against {b}"
        );
    }
    for i in 0..4 {
        let scale = x0[i].abs().max(1e-3);
        assert!(
            (y[i] + x0[i]).abs() < 1e-9 * scale,
            "x{i}: {} against {}",
            y[i],
            -x0[i]
        );
    }
    assert!(
        stats.evaluations * 5 < smooth_stats.evaluations * 4,
        "pieces {stats:?} against smooth {smooth_stats:?}"
    );
}
