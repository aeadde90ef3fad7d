//! `bifur reliability` on the paper's stochastic model (k6, k4, D2): at 62 m/s, where
//! direct Monte Carlo resolves P(v_NL <= v) (about 0.09), FORM, SORM and importance
//! sampling agree with a Monte Carlo interval of 1000 runs; in the tail (57 m/s, P about
//! 8e-7) the importance-sampling interval holds the SORM value. Slow (10 s on two cores):
//! `cargo test --release --test reliability -- --ignored`.

use bifur::critical::{BranchOptions, CriticalAnalysis, CriticalOptions, analyze};
use bifur::model::BogieParams;
use bifur::studies::inputs::{Preset, RandomInputs};
use bifur::studies::reliability::{ReliabilityOptions, reliability};
use rayon::prelude::*;

fn paper_inputs() -> RandomInputs {
    RandomInputs::preset(&["k6", "k4", "D2"], Preset::IndependentSides).unwrap()
}

#[test]
#[ignore]
fn form_sorm_and_importance_sampling_agree_with_monte_carlo_and_each_other() {
    let inputs = paper_inputs();
    let base = BogieParams::default();
    let opts = ReliabilityOptions {
        speeds: vec![57.0, 62.0],
        ..ReliabilityOptions::default()
    };
    let r = reliability(&inputs, &base, &opts).unwrap();
    let (tail, body) = (&r.speeds[0], &r.speeds[1]);
    // Direct Monte Carlo at 62 m/s.
    let n = 1000;
    let z = uq::sampling::monte_carlo(3, n, 7);
    let failures = z
        .par_iter()
        .filter(|z| {
            let p = inputs.params_at(&base, z).unwrap();
            let a = analyze(
                &p,
                &CriticalOptions::default(),
                &BranchOptions::fold_search(),
                None,
                &mut |_, _| {},
            );
            match a.unwrap() {
                CriticalAnalysis::Found { nonlinear, .. } => nonlinear.v_nonlinear <= 62.0,
                CriticalAnalysis::NoHopf(_) => false,
            }
        })
        .count();
    let (lo, hi) = uq::estimators::wilson_interval(failures, n, 1.96);
    println!(
        "MC {failures}/{n}: [{lo}, {hi}]; FORM {} SORM {:?} IS {:?}",
        body.p_form, body.p_sorm, body.p_is
    );
    for p in [body.p_form, body.p_sorm.unwrap(), body.p_is.value] {
        assert!(lo <= p && p <= hi, "{p} outside [{lo}, {hi}]");
    }
    // The tail: importance sampling's interval holds SORM's value.
    let sorm = tail.p_sorm.unwrap();
    assert!(
        tail.p_is.lower <= sorm && sorm <= tail.p_is.upper,
        "{sorm} {:?}",
        tail.p_is
    );
    assert!(tail.beta > 4.0 && tail.p_is.converged);
    // k6 dominates the design point (the paper's Table 1 ranks it first).
    assert!(tail.importance["k6"] > 0.8, "{:?}", tail.importance);
}
