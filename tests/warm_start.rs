//! Warm-started v_NL: the folds of a neighbour's branch solved for directly at new
//! parameters agree with the cold trace from the Hopf point to 1e-8 m/s, and a warm start
//! is refused (so the caller traces the branch) where it cannot be certified.

#[allow(dead_code)] // the helpers this file does not use
mod common;

use bifur::critical::BranchOptions;
use bifur::critical::warm::{WarmOptions, seed_from_branch, warm_nonlinear};
use bifur::model::BogieParams;
use bifur::studies::inputs::{Preset, RandomInputs};
use bifur::studies::quantity::SpeedPath;
use bifur::studies::study::{Method, StudyOptions, run_study};

fn scaled(base: &BogieParams, name: &str, factor: f64) -> BogieParams {
    let mut p = base.clone();
    p.set(name, base.get(name).unwrap() * factor).unwrap();
    p
}

/// k6 5 % up (and 20 % down) from the printed bogie: warm equals cold to 1e-8 m/s, from
/// a direct solve (one path step) 5 % away.
#[test]
fn warm_equals_cold_away_in_k6() {
    let base = BogieParams::default();
    let opts = BranchOptions::fold_search();
    let (_, nl0, br0) = common::found_at_uq_options(&base);
    let seed = seed_from_branch(&base, &opts, &br0, &nl0).expect("a fold seed");
    assert_eq!(seed.folds.len(), 1);
    assert!(
        seed.folds[0].curvature > 0.0,
        "a minimum of v on the branch"
    );
    for factor in [1.05, 0.8] {
        let target = scaled(&base, "k6", factor);
        let (lin1, nl1, _) = common::found_at_uq_options(&target);
        let path = |s: f64| {
            Ok::<_, bifur::model::ParamError>(scaled(&base, "k6", 1.0 + (factor - 1.0) * s))
        };
        let (v, next, report) =
            warm_nonlinear(&seed, &path, &lin1, &opts, &WarmOptions::default()).unwrap();
        eprintln!(
            "k6 x {factor}: cold {:.12}, warm {v:.12}, {report:?}",
            nl1.v_nonlinear
        );
        assert!(
            (v - nl1.v_nonlinear).abs() < 1e-8,
            "warm {v} cold {}",
            nl1.v_nonlinear
        );
        // the certified fold: two multipliers at +1 (the pair's mean at +1 to 1e-6), the
        // trivial eigenpair accurate to 1e-6
        let [mean, second] = next.folds[0].unit_distances;
        let defect = next.folds[0].trivial_defect;
        assert!(
            mean < 1e-6 && second < 1e-3 && defect < 1e-6,
            "{mean:e} {second:e} {defect:e}"
        );
        if factor == 1.05 {
            assert_eq!(report.path_steps, 1);
        }
    }
}

/// Case 0 of the wide box (folds at 67.303, 78.637 and 61.188 m/s; v_NL the third): a
/// seed that names the first fold as v_NL is refused, because the warm solve finds the
/// third fold lower; the right seed is accepted with the cold v_NL. This is the check
/// that catches a fold crossing below the neighbour's along the path.
#[test]
fn a_lower_fold_than_the_neighbours_is_caught() {
    let mut p = BogieParams::default();
    for (n, v) in common::CASE_ZERO {
        p.set(n, v).unwrap();
    }
    let opts = BranchOptions::fold_search();
    let (_, nl, br) = common::found_at_uq_options(&p);
    let seed = seed_from_branch(&p, &opts, &br, &nl).expect("a fold seed");
    assert_eq!(seed.folds.len(), 3);
    assert_eq!(seed.v_nl_fold, 2);
    let near = scaled(&p, "k6", 1.01);
    let (lin_near, nl_near, _) = common::found_at_uq_options(&near);
    let path = |s: f64| Ok::<_, bifur::model::ParamError>(scaled(&p, "k6", 1.0 + 0.01 * s));
    let (v, _, _) =
        warm_nonlinear(&seed, &path, &lin_near, &opts, &WarmOptions::default()).unwrap();
    assert!(
        (v - nl_near.v_nonlinear).abs() < 1e-8,
        "{v} vs {}",
        nl_near.v_nonlinear
    );
    let mut wrong = seed.clone();
    wrong.v_nl_fold = 0;
    let err = warm_nonlinear(&wrong, &path, &lin_near, &opts, &WarmOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("lowest stable fold"), "{err}");
}

/// Every node of an SCM order-4 study in k6, k4, D2 (125 nodes): warm and cold agree to
/// 1e-8 m/s in v_NL and exactly in v_L, and most nodes took the warm path.
#[test]
fn scm_order_4_warm_and_cold_agree_at_every_node() {
    let inputs = RandomInputs::preset(&["k6", "k4", "D2"], Preset::IndependentSides).unwrap();
    let base = BogieParams::default();
    let run = |warm_start| {
        let opts = StudyOptions {
            method: Method::Scm,
            order: 4,
            warm_start,
            ..StudyOptions::default()
        };
        run_study(&inputs, &base, &opts).unwrap()
    };
    let (warm, cold) = (run(true), run(false));
    let mut worst: f64 = 0.0;
    for (w, c) in warm.nodes.iter().zip(&cold.nodes) {
        assert_eq!(w.z, c.z);
        assert_eq!(w.v_linear, c.v_linear);
        worst = worst.max((w.v_nonlinear.unwrap() - c.v_nonlinear.unwrap()).abs());
        assert_eq!(c.path, Some(SpeedPath::Cold));
    }
    let warm_nodes = warm
        .nodes
        .iter()
        .filter(|n| n.path == Some(SpeedPath::Warm))
        .count();
    eprintln!("{warm_nodes} of 125 warm, largest |warm - cold| = {worst:e} m/s");
    assert!(worst < 1e-8, "{worst:e}");
    assert!(warm_nodes >= 100, "{warm_nodes}");
}

/// After a supercritical neighbour the point is traced first at the two-tier options:
/// the same numbers, bit for bit, as the study's own cold trace, both where it stays
/// supercritical (lambda 0.30 -> 0.31) and where it has a fold again (0.19 -> 0.18, past
/// the kink at 0.188, where the study's options trace it again).
#[test]
fn after_a_supercritical_neighbour_the_same_numbers() {
    use bifur::studies::quantity::chained_speeds;
    let o = StudyOptions::default();
    let inputs = RandomInputs::from_toml(
        "[lambda]\ndistribution = \"uniform\"\nlower = 0.03\nupper = 0.40\n",
    )
    .unwrap();
    let base = BogieParams::default();
    let params_at = |z: &[f64]| inputs.params_at(&base, z);
    // the standard normal coordinate of a lambda
    let z_of = |lambda: f64| {
        use statrs::distribution::{ContinuousCDF, Normal};
        vec![Normal::standard().inverse_cdf((lambda - 0.03) / 0.37)]
    };
    for (from, to) in [(0.30, 0.31), (0.19, 0.18)] {
        let chain =
            |z: &[f64], prev| chained_speeds(z, prev, &params_at, &o.critical, &o.branch, &o.retry);
        let (_, first) = chain(&z_of(from), None);
        let first = first.unwrap();
        assert!(first.supercritical, "lambda {from} is supercritical");
        let (after, state) = chain(&z_of(to), Some(&first));
        let (cold, _) = chain(&z_of(to), None);
        let (after, cold) = (after.unwrap(), cold.unwrap());
        assert_eq!(after.v_linear, cold.v_linear);
        assert_eq!(after.v_nonlinear, cold.v_nonlinear, "lambda {to}");
        assert_eq!(state.unwrap().supercritical, to > 0.188);
    }
}
