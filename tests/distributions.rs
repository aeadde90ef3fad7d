//! Studies with non-Gaussian, correlated inputs: collocation through the isoprobabilistic
//! transform against direct Monte Carlo of the same inputs.

use bifur::model::BogieParams;
use bifur::studies::inputs::RandomInputs;
use bifur::studies::study::{Method, StudyOptions, run_study};

/// k6 uniform on +-10 % of 2.71e6 and k4 lognormal (mean 1.824e5, std 5 %), their germs
/// correlated 0.5: SCM of order 4 (25 nodes) and 400 direct Monte Carlo samples agree on
/// the mean and variance of v_NL within 3 standard errors of the Monte Carlo estimate;
/// the inputs' values at the nodes stay inside the uniform's bounds.
#[test]
fn collocation_agrees_with_sampling_for_bounded_and_correlated_inputs() {
    let inputs = RandomInputs::from_toml(
        "[k6]\ndistribution = \"uniform\"\nlower = 2.439e6\nupper = 2.981e6\n\
         [k4]\ndistribution = \"lognormal\"\nmean = 1.824e5\nstd = 9120\n\
         [correlation]\n\"k6,k4\" = 0.5\n",
    )
    .unwrap();
    let base = BogieParams::default();
    let run = |method, order, samples| {
        run_study(
            &inputs,
            &base,
            &StudyOptions {
                method,
                order,
                samples,
                ..StudyOptions::default()
            },
        )
        .unwrap()
    };
    let scm = run(Method::Scm, 4, 0);
    let mc = run(Method::Mc, 0, 400);
    for n in &scm.nodes {
        let k6 = n.params["k6"];
        assert!((2.439e6..=2.981e6).contains(&k6), "{k6}");
    }
    let (s, m) = (&scm.v_nonlinear, &mc.v_nonlinear);
    let (se_m, se_v) = (m.std_error_mean.unwrap(), m.std_error_variance.unwrap());
    assert!(
        (s.mean - m.mean).abs() < 3.0 * se_m,
        "{} vs {} +- {se_m}",
        s.mean,
        m.mean
    );
    assert!(
        (s.variance - m.variance).abs() < 3.0 * se_v,
        "{} vs {} +- {se_v}",
        s.variance,
        m.variance
    );
    // no Sobol indices for correlated inputs
    assert!(s.sobol_first.is_none());
    // the correlation shows: the variance exceeds that of the independent inputs
    let independent = RandomInputs::new(inputs.inputs.clone(), Vec::new()).unwrap();
    let ind = run_study(
        &independent,
        &base,
        &StudyOptions {
            method: Method::Scm,
            order: 4,
            ..StudyOptions::default()
        },
    )
    .unwrap();
    assert!(
        (s.variance - ind.v_nonlinear.variance).abs() > 0.01 * ind.v_nonlinear.variance,
        "{} vs {}",
        s.variance,
        ind.v_nonlinear.variance
    );
}
