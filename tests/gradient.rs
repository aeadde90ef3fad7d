//! The sensitivities of v_L and v_NL (`bifur critical --gradient`) against central
//! differences of the whole analysis, Richardson-extrapolated (D(h) and D(h/2), error
//! O(h^4)), on the printed bogie, on case 0 of the wide box (v_NL its third fold) and on
//! a supercritical bogie whose branch folds back below v_L.
#[allow(dead_code)] // the helpers this file does not use
mod common;

use bifur::critical::gradient::sensitivities;
use bifur::critical::{BranchOptions, CriticalAnalysis, CriticalOptions, analyze};
use bifur::model::BogieParams;

fn speeds(
    p: &BogieParams,
) -> (
    f64,
    f64,
    bifur::critical::LinearCritical,
    bifur::critical::NonlinearCritical,
) {
    let a = analyze(
        p,
        &CriticalOptions::default(),
        &BranchOptions::default(),
        None,
        &mut |_, _| {},
    );
    match a.unwrap() {
        CriticalAnalysis::Found {
            linear, nonlinear, ..
        } => (linear.v_linear, nonlinear.v_nonlinear, linear, nonlinear),
        CriticalAnalysis::NoHopf(n) => panic!("no Hopf point: {}", n.reason),
    }
}

fn moved(p: &BogieParams, name: &str, delta: f64) -> BogieParams {
    let mut q = p.clone();
    q.set(name, p.get(name).unwrap() + delta).unwrap();
    q
}

/// Richardson-extrapolated central differences of (v_L, v_NL) in `name` at relative step
/// `rel`.
fn finite_differences(p: &BogieParams, name: &str, rel: f64) -> (f64, f64) {
    let h = rel * p.get(name).unwrap().abs();
    let central = |h: f64| {
        let (lp, np, _, _) = speeds(&moved(p, name, h));
        let (lm, nm, _, _) = speeds(&moved(p, name, -h));
        ((lp - lm) / (2.0 * h), (np - nm) / (2.0 * h))
    };
    let (l1, n1) = central(h);
    let (l2, n2) = central(h / 2.0);
    ((4.0 * l2 - l1) / 3.0, (4.0 * n2 - n1) / 3.0)
}

fn check(p: &BogieParams, names: &[&str]) {
    let (v_l, v_nl, lin, nl) = speeds(p);
    let s = sensitivities(p, &lin, &nl, &BranchOptions::default()).unwrap();
    let g_nl = s.v_nonlinear.as_ref().expect("a fold's gradient");
    for name in names {
        let (fd_l, fd_nl) = finite_differences(p, name, 1e-3);
        let theta = p.get(name).unwrap();
        // Relative 1e-6, in the elasticity (theta / v) dv/dtheta of at least 0.01: a
        // parameter that barely moves the speed (D2 of the supercritical bogie, 0.0046)
        // is held to 1e-8 in its elasticity.
        let close = |ours: f64, fd: f64, v: f64| {
            let elasticity = |d: f64| d * theta / v;
            (elasticity(ours) - elasticity(fd)).abs() <= 1e-6 * elasticity(fd).abs().max(0.01)
        };
        let (ours_l, ours_nl) = (s.v_linear[*name], g_nl[*name]);
        println!("{name}: v_L {ours_l:e} vs {fd_l:e}; v_NL {ours_nl:e} vs {fd_nl:e}");
        assert!(
            close(ours_l, fd_l, v_l),
            "{name}: dv_L {ours_l:e} against {fd_l:e}"
        );
        assert!(
            close(ours_nl, fd_nl, v_nl),
            "{name}: dv_NL {ours_nl:e} against {fd_nl:e}"
        );
    }
}

#[test]
fn the_printed_bogie_s_gradients_match_finite_differences() {
    check(
        &BogieParams::default(),
        &["k4", "k6", "D2", "lambda", "m", "a"],
    );
}

/// Case 0 of the wide box: v_NL is the third fold of the branch, in flange contact.
#[test]
fn the_third_fold_s_gradients_match_finite_differences() {
    let mut p = BogieParams::default();
    for (n, v) in common::CASE_ZERO {
        p.set(n, v).unwrap();
    }
    check(&p, &["k4", "lambda", "muN"]);
}

/// A supercritical Hopf point whose branch folds back below v_L (v_NL its lower fold).
#[test]
fn a_supercritical_bogie_s_gradients_match_finite_differences() {
    let mut p = BogieParams::default();
    for (n, v) in common::CASE_ONE {
        p.set(n, v).unwrap();
    }
    check(&p, &["k6", "D2", "lambda"]);
}

/// A damper at the bound of its domain (D2 = 0): the differences in D2 are one-sided
/// there (forward, Richardson-extrapolated, at a step of 1e-3 of the printed D2, where a
/// step relative to D2 = 0 would vanish), where a central one would need D2 < 0; the
/// gradient matches forward differences of the whole analysis to 1e-6 (measured 3e-7).
#[test]
fn a_parameter_at_its_domain_bound_gets_a_one_sided_gradient() {
    let mut p = BogieParams::default();
    p.set("D2", 0.0).unwrap();
    let (_, _, lin, nl) = speeds(&p);
    let s = sensitivities(&p, &lin, &nl, &BranchOptions::default()).unwrap();
    // A step of 1e-3 of the printed D2 (1.46e4 N s/m), as the stencil's at 0.
    let h = 1e-3 * BogieParams::default().d2;
    let forward = |h: f64| {
        let (l1, n1, _, _) = speeds(&moved(&p, "D2", h));
        ((l1 - lin.v_linear) / h, (n1 - nl.v_nonlinear) / h)
    };
    let ((l1, n1), (l2, n2)) = (forward(h), forward(h / 2.0));
    let (fd_l, fd_nl) = (2.0 * l2 - l1, 2.0 * n2 - n1);
    let (ours_l, ours_nl) = (s.v_linear["D2"], s.v_nonlinear.unwrap()["D2"]);
    println!("D2 = 0: v_L {ours_l:e} vs {fd_l:e}; v_NL {ours_nl:e} vs {fd_nl:e}");
    assert!(
        (ours_l - fd_l).abs() <= 1e-6 * fd_l.abs(),
        "{ours_l:e} {fd_l:e}"
    );
    assert!(
        (ours_nl - fd_nl).abs() <= 1e-6 * fd_nl.abs(),
        "{ours_nl:e} {fd_nl:e}"
    );
}
