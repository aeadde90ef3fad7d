//! `studies::sensitivity`: the nine-parameter Sobol indices, their properties and the
//! sampling check, at sizes that keep it quick (the committed study is
//! `bifur sensitivity`, README).

use bifur::model::BogieParams;
use bifur::studies::inputs::{RandomInputs, SENSITIVITY_NAMES};
use bifur::studies::sensitivity::{SensitivityOptions, sensitivity};
use uq::adaptive::AdaptiveOptions;

/// Nine lognormal inputs with 5 % standard deviation. The first-order indices sum to at
/// most 1 and the total ones to at least as much, each total >= its first-order index;
/// v_L does not depend on muN at all (the linearized creep forces contain Gpiab only), so
/// its indices for muN vanish to round-off; the adaptive grid reaches a variance
/// accuracy of 1e-4 with fewer nodes than the isotropic grid; and the chaos indices lie
/// within 4 bootstrap standard errors of the pick-freeze estimates from 96 x 11 runs.
#[test]
fn nine_parameter_indices_are_consistent_and_checked() {
    let base = BogieParams::default();
    let inputs = RandomInputs::relative(&SENSITIVITY_NAMES, &base, 0.05).unwrap();
    let opts = SensitivityOptions {
        adaptive: AdaptiveOptions {
            tolerance: 3e-2,
            max_nodes: 2000,
        },
        isotropic_max_level: 2,
        check_samples: 96,
        bootstrap: 200,
        ..SensitivityOptions::default()
    };
    let r = sensitivity(&inputs, &base, &opts).unwrap();
    assert!(r.adaptive_converged);
    for out in [&r.v_linear, &r.v_nonlinear] {
        assert!(out.first_sum <= 1.0 + 1e-9, "{}", out.first_sum);
        assert!(out.total_sum >= out.first_sum);
        for n in SENSITIVITY_NAMES {
            assert!(out.total[n] >= out.first[n] - 1e-12, "{n}");
            assert!(out.first[n] >= -1e-12, "{n}");
        }
    }
    assert!(
        r.v_linear.total["muN"] < 1e-10,
        "{}",
        r.v_linear.total["muN"]
    );
    assert!(r.v_nonlinear.total["muN"] > 1e-3);
    // the conicity dominates both speeds
    for out in [&r.v_linear, &r.v_nonlinear] {
        let top = out.total.iter().max_by(|a, b| a.1.total_cmp(b.1)).unwrap();
        assert_eq!(top.0, "lambda");
    }
    let c = &r.node_counts;
    let (a, i) = (c.adaptive_nodes.unwrap(), c.isotropic_nodes.unwrap());
    assert!(a < i, "adaptive {a} against isotropic {i}");
    let s = r.sampled.as_ref().unwrap();
    for (k, out) in s.iter().enumerate() {
        assert!(
            out.max_deviation_in_std_errors < 4.0,
            "output {k}: {}",
            out.max_deviation_in_std_errors
        );
    }
    assert_eq!(r.check_samples, 96);
}
