//! Parameter sets drawn out to 4 standard deviations: every result is either a verified
//! fold (v_NL at or below v_L, two multipliers at +1 at the fold, the trivial multiplier
//! at 1 along the branch), a supercritical Hopf point with v_NL = v_L, or an explicit
//! failure with a reason.

use bifur::critical::{
    BranchOptions, CriticalOptions, NonlinearCase, critical_speeds, linear_critical_speed,
};
use bifur::model::BogieParams;
use bifur::studies::inputs::{Preset, RandomInputs};
use continuation::periodic::HopfKind;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, ..ProptestConfig::default() })]

    #[test]
    fn results_are_verified_folds_or_explicit_failures(z6 in -4.0f64..4.0, z4 in -4.0f64..4.0, zd in -4.0f64..4.0) {
        let inputs = RandomInputs::preset(&["k6", "k4", "D2"], Preset::IndependentSides).unwrap();
        let p = inputs.params_at(&BogieParams::default(), &[z6, z4, zd]).unwrap();
        let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
        match critical_speeds(&p, &CriticalOptions::default(), &BranchOptions::fold_search()).map(|r| r.1) {
            Ok(nl) => {
                if nl.case == NonlinearCase::Fold {
                    prop_assert!(nl.v_nonlinear < lin.v_linear, "{} >= {}", nl.v_nonlinear, lin.v_linear);
                    let near_one = nl.fold_multipliers.iter().filter(|m| ((m[0] - 1.0).powi(2) + m[1].powi(2)).sqrt() < 1e-3).count();
                    prop_assert_eq!(near_one, 2, "{:?}", nl.fold_multipliers);
                } else {
                    prop_assert_eq!(nl.case, NonlinearCase::HopfPoint);
                    prop_assert_eq!(nl.hopf_kind, HopfKind::Supercritical);
                    prop_assert_eq!(nl.v_nonlinear, lin.v_linear);
                }
                prop_assert!(nl.trivial_multiplier_distance_to_v_nl < 1e-6);
                prop_assert!(nl.max_trivial_multiplier_distance < 1e-4);
            }
            Err(e) => {
                let reason = format!("{e:#}");
                prop_assert!(!reason.is_empty());
            }
        }
    }
}
