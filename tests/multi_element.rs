//! The multi-element study of v_NL under a wide conicity, lambda ~ U(0.03, 0.40): its
//! boundaries are the generalized Hopf point (the one `bifur curve` locates) and the
//! kink where the fold hands over to the Hopf point (checked by the analysis on both
//! sides); its moments agree with 20,000 Monte Carlo samples within their standard
//! errors, and its own error estimates meet the 1e-4 target within 200 analyses.

#[allow(dead_code)] // the helpers this file does not use
mod common;

use bifur::critical::{BranchOptions, CriticalAnalysis, CriticalOptions, NonlinearCase, analyze};
use bifur::model::BogieParams;
use bifur::studies::inputs::RandomInputs;
use bifur::studies::multi_element::{MultiElementOptions, run_multi_element};

fn conicity() -> RandomInputs {
    RandomInputs::from_toml("[lambda]\ndistribution = \"uniform\"\nlower = 0.03\nupper = 0.40\n")
        .unwrap()
}

fn case_at(lambda: f64) -> (NonlinearCase, f64, f64) {
    let mut p = BogieParams::default();
    p.set("lambda", lambda).unwrap();
    match analyze(
        &p,
        &CriticalOptions::default(),
        &BranchOptions::default(),
        None,
        &mut |_, _| {},
    )
    .unwrap()
    {
        CriticalAnalysis::Found {
            linear, nonlinear, ..
        } => (nonlinear.case, linear.v_linear, nonlinear.v_nonlinear),
        CriticalAnalysis::NoHopf(n) => panic!("no Hopf point at lambda {lambda}: {}", n.reason),
    }
}

/// 20,000 samples of `bifur uq --method mc --samples 20000 --uncertain lambda --inputs
/// lambda.toml` (seed 1; docs/method.md, "Wide inputs", 174 s on two cores): mean
/// 35.3491 m/s with standard error 0.0910, variance 165.79 with standard error 2.42.
const MC_MEAN: (f64, f64) = (35.3491, 0.0910);
const MC_VARIANCE: (f64, f64) = (165.79, 2.42);

#[test]
fn conicity_from_new_to_worn_wheels() {
    let mut opts = MultiElementOptions {
        tolerance: 1e-4,
        ..MultiElementOptions::default()
    };
    opts.line.tolerance = 1e-5;
    opts.line.location_tolerance = 1e-6;
    let r = run_multi_element(&conicity(), &BogieParams::default(), &opts).unwrap();
    let m = &r.v_nonlinear;
    assert!(r.evaluations <= 200, "{} analyses", r.evaluations);
    assert!(m.error_mean <= 1e-4 * m.mean && m.error_variance <= 1e-4 * m.variance);
    assert_eq!(m.defined_probability, 1.0);
    // Against Monte Carlo: within 3 standard errors.
    assert!((m.mean - MC_MEAN.0).abs() < 3.0 * MC_MEAN.1, "{}", m.mean);
    assert!(
        (m.variance - MC_VARIANCE.0).abs() < 3.0 * MC_VARIANCE.1,
        "{}",
        m.variance
    );

    // The boundaries: the generalized Hopf point, where the Hopf point turns
    // supercritical (bifur curve: lambda = 0.147118372 +- 2.2e-7), and the kink where
    // the fold rises to v_L and v_NL becomes v_L.
    let labels: Vec<(&str, &str)> = r
        .boundaries
        .iter()
        .map(|b| (b.below.as_str(), b.above.as_str()))
        .collect();
    assert_eq!(
        labels,
        [
            ("fold/subcritical/0", "fold/supercritical/0"),
            ("fold/supercritical/0", "hopf_point/supercritical")
        ]
    );
    let gh = &r.boundaries[0];
    assert!(
        (gh.location - 0.147118372).abs() < gh.uncertainty + 3e-7,
        "{gh:?}"
    );
    // The kink is located only as far as the moments need (the values meet there, so
    // a bracket of width w moves the mean by about w^2 times the change of slope).
    let kink = &r.boundaries[1];
    assert!(kink.uncertainty < 1e-3);
    let (below, v_l, v_nl) = case_at(kink.location - kink.uncertainty);
    assert_eq!(below, NonlinearCase::Fold);
    assert!(v_nl < v_l);
    let (above, v_l, v_nl) = case_at(kink.location + kink.uncertainty);
    assert_eq!(above, NonlinearCase::HopfPoint);
    assert_eq!(v_nl, v_l);
    // v_NL is continuous at the kink (a kink, not a jump): the two elements'
    // interpolants, evaluated at the bracket's middle, differ by at most the slopes
    // (below 200 m/s per unit of lambda on either side, `bifur curve`) times the
    // bracket's half-width; a jump would be metres per second.
    let e = &r.elements;
    assert_eq!(e.len(), 3);
    assert!(e.iter().all(|e| e.converged));
    let at = |e: &bifur::studies::multi_element::Element, x: f64| {
        let v: Vec<f64> = e.values.iter().map(|v| v.unwrap()).collect();
        uq::legendre::interpolate(&e.nodes, &v, x)
    };
    let (below, above) = (at(&e[1], kink.location), at(&e[2], kink.location));
    let slack = 200.0 * kink.uncertainty;
    assert!((below - above).abs() < slack, "{below} {above}");
    // ... and above it, v_NL is v_L.
    assert!((above - case_at(kink.location).1).abs() < 1e-3);
}

#[test]
fn bad_options_are_refused_with_the_value() {
    use bifur::studies::multi_element::check_multi_element;
    let opts = MultiElementOptions {
        split: Some("k6".into()),
        ..MultiElementOptions::default()
    };
    let e = check_multi_element(&conicity(), &opts).unwrap_err();
    assert!(e.contains("--split k6 is not an uncertain input"), "{e}");
}

/// Case 0 of the wide box (three folds) under lambda ~ U(0.036, 0.065): the lowest fold
/// switches from the branch's third fold to its first (the one where the stable orbits
/// begin first) near lambda = 0.055, a kink of v_NL = min of two folds. 20,000 Monte
/// Carlo samples (seed 1): mean 59.7426 +- 0.0147 m/s, variance 4.3081 +- 0.0390.
#[test]
fn the_lowest_fold_switches() {
    let mut base = BogieParams::default();
    for (name, value) in common::CASE_ZERO.iter().filter(|(n, _)| *n != "lambda") {
        base.set(name, *value).unwrap();
    }
    let inputs = RandomInputs::from_toml(
        "[lambda]\ndistribution = \"uniform\"\nlower = 0.036\nupper = 0.065\n",
    )
    .unwrap();
    let mut opts = MultiElementOptions {
        tolerance: 1e-4,
        ..MultiElementOptions::default()
    };
    opts.line.tolerance = 1e-5;
    opts.line.location_tolerance = 1e-6;
    let r = run_multi_element(&inputs, &base, &opts).unwrap();
    let m = &r.v_nonlinear;
    assert!(r.evaluations <= 200, "{}", r.evaluations);
    assert!(m.error_mean <= 1e-4 * m.mean && m.error_variance <= 1e-4 * m.variance);
    assert!((m.mean - 59.7426).abs() < 3.0 * 0.0147, "{}", m.mean);
    assert!((m.variance - 4.3081).abs() < 3.0 * 0.0390, "{}", m.variance);
    assert_eq!(r.boundaries.len(), 1);
    let b = &r.boundaries[0];
    assert_eq!(
        (b.below.as_str(), b.above.as_str()),
        ("fold/subcritical/1", "fold/subcritical/0")
    );
    assert!((b.location - 0.055).abs() < 0.001, "{b:?}");
}
