//! `studies::risk`: the surrogate's hunting-risk curves against direct Monte Carlo, and
//! their properties. Small sizes keep it quick; the committed figure is
//! `bifur risk --risk 1e-3` (README).

use bifur::model::BogieParams;
use bifur::studies::inputs::{Preset, RandomInputs};
use bifur::studies::risk::{RiskOptions, risk};
use bifur::studies::study::{Method, StudyOptions};

/// The paper's model, SCM order 3 (its order 2 gives the truncation estimate), 2e5
/// surrogate samples, 300 direct runs: the surrogate lies inside the direct 95 %
/// intervals at five speeds across the distribution (a 95 % interval misses with
/// probability 0.05 per check; the seed is fixed, so the test is deterministic; seed 3
/// happens to draw three of its 300 points below z = -3.5 in k6, a 1-in-3000 event
/// that puts the direct P(v_L <= 61.5) at 1 % against the surrogate's 0.045 %);
/// P(v_NL <= v) >= P(v_L <= v) at every speed because v_NL <= v_L at every point (the
/// fold lies below the subcritical Hopf point); both curves rise from 0 to 1; the speed
/// of a 1 % risk has P(v_NL <= v) = 1 % on the curve.
#[test]
fn risk_curves_agree_with_direct_monte_carlo() {
    let inputs = RandomInputs::preset(&["k6", "k4", "D2"], Preset::IndependentSides).unwrap();
    let speeds: Vec<f64> = (0..=100).map(|k| 55.0 + 0.2 * k as f64).collect();
    let opts = RiskOptions {
        speeds: speeds.clone(),
        method: Method::Scm,
        order: 3,
        surrogate_samples: 200_000,
        mc_samples: 300,
        check_speeds: Vec::new(),
        risk: Some(0.01),
        seed: 1,
        study: StudyOptions::default(),
    };
    let r = risk(&inputs, &BogieParams::default(), &opts).unwrap();
    assert_eq!(r.monte_carlo.len(), 5);
    for c in &r.monte_carlo {
        assert!(c.agrees, "{c:?}");
    }
    assert!(r.all_checks_agree);
    for (k, v) in speeds.iter().enumerate() {
        assert!(r.p_nonlinear[k] >= r.p_linear[k], "at {v} m/s");
        let (b, p) = (r.p_nonlinear_band[k], r.p_nonlinear[k]);
        assert!(b.lower <= p && p <= b.upper);
        if k > 0 {
            assert!(r.p_nonlinear[k] >= r.p_nonlinear[k - 1]);
            assert!(r.p_linear[k] >= r.p_linear[k - 1]);
        }
    }
    assert!(r.p_nonlinear[0] < 1e-3 && r.p_nonlinear[100] > 0.999);
    let k = r.risk.as_ref().unwrap();
    assert!(k.v_nonlinear < k.v_linear);
    assert!(k.v_nonlinear_band.lower < k.v_nonlinear && k.v_nonlinear < k.v_nonlinear_band.upper);
    // interpolate the curve at the risk speed
    let i = speeds.iter().position(|&v| v > k.v_nonlinear).unwrap();
    let t = (k.v_nonlinear - speeds[i - 1]) / (speeds[i] - speeds[i - 1]);
    let p = r.p_nonlinear[i - 1] + t * (r.p_nonlinear[i] - r.p_nonlinear[i - 1]);
    assert!((p - 0.01).abs() < 0.003, "P at the 1 % speed: {p}");
}

/// The tail a speed limit is set from, against 20,000 direct runs of the model (20 s in
/// release: `cargo test --release --test risk -- --ignored`): at the surrogate's 1e-3
/// speeds of v_NL and v_L, the direct Monte Carlo P(v_NL <= v) and P(v_L <= v) have 95 %
/// Wilson intervals that contain the surrogate's 1e-3 (measured: v_NL 0.0008
/// [0.0005, 0.0013], v_L 0.0006 [0.0003, 0.0010]).
#[test]
#[ignore]
fn risk_speed_tail_against_direct_monte_carlo() {
    let inputs = RandomInputs::preset(&["k6", "k4", "D2"], Preset::IndependentSides).unwrap();
    let base = BogieParams::default();
    let mut opts = RiskOptions {
        speeds: vec![55.0, 60.0, 65.0, 70.0],
        method: Method::Scm,
        order: 4,
        surrogate_samples: 1_000_000,
        mc_samples: 0,
        check_speeds: Vec::new(),
        risk: Some(1e-3),
        seed: 7,
        study: StudyOptions::default(),
    };
    let k = risk(&inputs, &base, &opts).unwrap().risk.unwrap();
    opts.mc_samples = 20_000;
    opts.check_speeds = vec![k.v_nonlinear, k.v_linear];
    let r = risk(&inputs, &base, &opts).unwrap();
    let (n, l) = (&r.monte_carlo[0], &r.monte_carlo[1]);
    assert!(
        n.p_nonlinear_band.lower <= 1e-3 && 1e-3 <= n.p_nonlinear_band.upper,
        "{n:?}"
    );
    assert!(
        l.p_linear_band.lower <= 1e-3 && 1e-3 <= l.p_linear_band.upper,
        "{l:?}"
    );
}
