//! Parameter sets drawn out to 4 standard deviations: every result is either a verified
//! fold (v_NL at or below v_L, two multipliers at +1 at the fold, the trivial eigenpair
//! accurate along the branch), a supercritical Hopf point with v_NL = v_L, or an explicit
//! failure with a reason.

use bifur::critical::{
    BranchOptions, CriticalError, CriticalOptions, NonlinearCase, critical_speeds,
    linear_critical_speed,
};
use bifur::model::BogieParams;
use bifur::studies::inputs::{Preset, RandomInputs};
use continuation::periodic::HopfKind;
use proptest::prelude::*;

proptest! {
    // A fixed seed: ten draws that every run repeats, so that CI is reproducible. A
    // random draw found the case below (`a_branch_point_on_a_fold`).
    #![proptest_config(ProptestConfig {
        cases: 10,
        rng_seed: proptest::test_runner::RngSeed::Fixed(2026),
        ..ProptestConfig::default()
    })]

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
                prop_assert!(nl.trivial_defect_to_v_nl < 1e-6, "{}", nl.trivial_defect_to_v_nl);
                prop_assert!(nl.max_trivial_defect < 1e-4, "{}", nl.max_trivial_defect);
            }
            Err(e) => {
                // Only the documented failures of a branch at the UQ options: a branch
                // that fails, runs out of budget, cannot be certified or is inaccurate,
                // each naming the speed where it happened.
                prop_assert!(
                    matches!(
                        e,
                        CriticalError::Branch { .. }
                            | CriticalError::Budget { .. }
                            | CriticalError::Uncertified(_)
                            | CriticalError::Inaccurate { .. }
                            | CriticalError::Retried { .. }
                    ),
                    "an undocumented kind of failure: {e:?}"
                );
                prop_assert!(e.to_string().contains("m/s"), "no speed in: {e}");
            }
        }
    }
}

/// At this UQ point (k6, k4, D2 at z = -2.268, -2.539, -0.249) a branch point lands on
/// the fold (v = 59.797646375296 m/s, the fold's speed to 13 digits), where the double
/// multiplier at +1 splits into 0.9999989 +- 5.6e-6 i: the multiplier closest to 1 reads
/// 5.8e-6 from it, the square root of an error of about 3e-11, and failed the 1e-6 the
/// UQ gate asked of it (found by this file's random draws; the code of 2a6dfae gave the
/// same). The gate now reads the trivial eigenpair's backward error |M f - f| / |f|,
/// which is well conditioned there: this test checks that it is small while the split
/// pair still shows the fold, and that the point passes the UQ gate.
#[test]
fn a_branch_point_on_a_fold() {
    let inputs = RandomInputs::preset(&["k6", "k4", "D2"], Preset::IndependentSides).unwrap();
    let z = [
        -2.267807586648282,
        -2.5386309031712653,
        -0.24861403423165396,
    ];
    let p = inputs.params_at(&BogieParams::default(), &z).unwrap();
    let (_, nl) = critical_speeds(
        &p,
        &CriticalOptions::default(),
        &BranchOptions::fold_search(),
    )
    .unwrap();
    eprintln!(
        "defect {:e}, closest multiplier {:e} from 1",
        nl.trivial_defect_to_v_nl, nl.trivial_multiplier_distance_to_v_nl
    );
    assert!(
        nl.trivial_defect_to_v_nl < 1e-7,
        "defect {}",
        nl.trivial_defect_to_v_nl
    );
    // the split pair: both within the fold tolerance of +1, the closer one farther from
    // 1 than the defect (so it was the multiplier, not the orbit, that was off)
    let near_one = nl
        .fold_multipliers
        .iter()
        .filter(|m| ((m[0] - 1.0).powi(2) + m[1].powi(2)).sqrt() < 1e-3)
        .count();
    assert_eq!(near_one, 2, "{:?}", nl.fold_multipliers);
    assert!(
        (nl.v_nonlinear - 59.797646375296).abs() < 1e-8,
        "{}",
        nl.v_nonlinear
    );
    let q = bifur::studies::quantity::critical_speeds(
        &p,
        &CriticalOptions::default(),
        &BranchOptions::fold_search(),
        &bifur::studies::quantity::RetryPolicy {
            enabled: false,
            ..Default::default()
        },
    )
    .expect("passes the UQ accuracy gate without a retry");
    assert!((q.v_nonlinear - nl.v_nonlinear).abs() < 1e-9);
}
