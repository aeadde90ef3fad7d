//! UQ of the critical speeds: SCM converges with the order, agrees with Monte Carlo within
//! its standard error, and reproduces the paper's findings (k6 dominates, then k4, then D2;
//! the variances nearly add up). Small orders and sample counts keep this quick; the
//! full Table 1 is `bifur table1` (README).

use bifur::model::BogieParams;
use bifur::studies::inputs::{Preset, RandomInputs};
use bifur::studies::study::{Method, StudyOptions, StudyResult, run_study};

fn study(names: &[&str], method: Method, order: usize, samples: usize) -> StudyResult {
    let inputs = RandomInputs::preset(names, Preset::IndependentSides).unwrap();
    let opts = StudyOptions {
        method,
        order,
        samples,
        ..StudyOptions::default()
    };
    run_study(&inputs, &BogieParams::default(), &opts).unwrap()
}

/// The 1-D cases: the change of the variance of v_NL from order N to N + 1 falls below
/// 1e-4 of the variance by order 4 (the convergence criterion).
#[test]
fn scm_converges_with_the_order_in_one_dimension() {
    for name in ["k6", "k4", "D2"] {
        let vars: Vec<f64> = (2..=4)
            .map(|n| study(&[name], Method::Scm, n, 0).v_nonlinear.variance)
            .collect();
        let change = (vars[2] - vars[1]).abs() / vars[2];
        assert!(change < 1e-4, "{name}: variances {vars:?}");
    }
}

/// SCM and Monte Carlo (150 samples) agree within 3 standard errors of the MC estimates.
#[test]
fn scm_agrees_with_monte_carlo_within_its_standard_error() {
    let scm = study(&["k6"], Method::Scm, 4, 0);
    let mc = study(&["k6"], Method::Mc, 0, 150);
    let (s, m) = (&scm.v_nonlinear, &mc.v_nonlinear);
    assert!(
        (s.mean - m.mean).abs() < 3.0 * m.std_error_mean.unwrap(),
        "means {} vs {}",
        s.mean,
        m.mean
    );
    assert!(
        (s.variance - m.variance).abs() < 3.0 * m.std_error_variance.unwrap(),
        "variances {} vs {}",
        s.variance,
        m.variance
    );
    assert_eq!(mc.evaluations, 150);
    assert_eq!(scm.evaluations, 5);
}

/// k6 dominates, then k4, then D2; the 3-D variance is the sum of the 1-D ones within
/// 5 % (interactions are weak), and the Sobol indices say the same. The 1-D variances
/// agree with docs/model.md's independent computation (k4: 0.140, D2: 0.028) to 2 %.
#[test]
fn ranking_and_near_additivity_of_the_variances() {
    let one: Vec<f64> = ["k6", "k4", "D2"]
        .iter()
        .map(|n| study(&[n], Method::Scm, 3, 0).v_nonlinear.variance)
        .collect();
    assert!(one[0] > one[1] && one[1] > one[2], "{one:?}");
    assert!((one[1] - 0.140).abs() < 0.02 * 0.140, "k4: {}", one[1]);
    assert!((one[2] - 0.028).abs() < 0.02 * 0.028, "D2: {}", one[2]);
    let all = study(&["k6", "k4", "D2"], Method::Scm, 2, 0);
    let sum: f64 = one.iter().sum();
    let v = all.v_nonlinear.variance;
    assert!((v - sum).abs() < 0.05 * v, "3-D {v} vs sum {sum}");
    let first = all.v_nonlinear.sobol_first.as_ref().unwrap();
    let total = all.v_nonlinear.sobol_total.as_ref().unwrap();
    assert!(first["k6"] > first["k4"] && first["k4"] > first["D2"]);
    let s: f64 = first.values().sum();
    assert!(
        s > 0.95 && s <= 1.0 + 1e-12,
        "sum of first-order indices {s}"
    );
    for k in ["k6", "k4", "D2"] {
        assert!(total[k] >= first[k] - 1e-12);
    }
}

/// The nested sparse grid (level 2, 37 nodes) and the tensor rule (order 4, 125 nodes)
/// agree on the 3-D moments to 1e-4 relative: two different cubatures of one smooth
/// function (SCM's order 4 is converged to 1e-6, Table 1).
#[test]
fn sparse_grid_agrees_with_tensor_collocation() {
    let tensor = study(&["k6", "k4", "D2"], Method::Scm, 4, 0);
    let sparse = study(&["k6", "k4", "D2"], Method::Sparse, 2, 0);
    assert_eq!(sparse.evaluations, 37);
    let (a, b) = (&tensor.v_nonlinear, &sparse.v_nonlinear);
    assert!((a.mean - b.mean).abs() < 1e-4 * a.std);
    assert!(
        (a.variance - b.variance).abs() < 1e-4 * a.variance,
        "{} vs {}",
        a.variance,
        b.variance
    );
}

/// The adaptive nested grid (tolerance 1e-3) and SCM of order 4 (125 nodes) agree on the
/// 3-D moments of both speeds to 1e-6 relative, the adaptive one with fewer nodes; its
/// records carry the final grid's weights, which sum to 1.
#[test]
fn adaptive_grid_agrees_with_tensor_collocation() {
    let inputs = RandomInputs::preset(&["k6", "k4", "D2"], Preset::IndependentSides).unwrap();
    let mut opts = StudyOptions {
        method: Method::Adaptive,
        ..StudyOptions::default()
    };
    opts.adaptive.tolerance = 1e-3;
    let a = run_study(&inputs, &BogieParams::default(), &opts).unwrap();
    let t = study(&["k6", "k4", "D2"], Method::Scm, 4, 0);
    assert!(a.adaptive.as_ref().unwrap().converged);
    assert!(a.evaluations < t.evaluations, "{}", a.evaluations);
    for (x, y) in [(&a.v_linear, &t.v_linear), (&a.v_nonlinear, &t.v_nonlinear)] {
        assert!(
            (x.variance / y.variance - 1.0).abs() < 1e-6,
            "{} vs {}",
            x.variance,
            y.variance
        );
        assert!((x.mean - y.mean).abs() < 1e-6 * y.std);
    }
    let w: f64 = a.nodes.iter().map(|n| n.weight).sum();
    assert!((w - 1.0).abs() < 1e-12, "{w}");
}
