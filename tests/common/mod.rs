//! Parameter sets and helpers shared by several test files.

use bifur::critical::{
    BranchOptions, CriticalAnalysis, CriticalOptions, HuntingBranch, LinearCritical,
    NonlinearCritical, analyze,
};
use bifur::model::BogieParams;

/// v_L, v_NL and the branch of `p` at the UQ options (`BranchOptions::fold_search`, one
/// tier) and the default window; panics when the window holds no Hopf point.
pub fn found_at_uq_options(p: &BogieParams) -> (LinearCritical, NonlinearCritical, HuntingBranch) {
    let a = analyze(
        p,
        &CriticalOptions::default(),
        &BranchOptions::fold_search(),
        None,
        &mut |_, _| {},
    );
    match a.unwrap() {
        CriticalAnalysis::Found {
            linear,
            nonlinear,
            branch,
        } => (linear, nonlinear, *branch),
        CriticalAnalysis::NoHopf(n) => panic!("no Hopf point: {}", n.reason),
    }
}

/// Case 0 of the wide box: a subcritical Hopf point at 69.390 m/s whose branch folds at
/// 67.303 (stable side), 78.637 and 61.188 m/s; v_NL is the third fold (AUTO-07p: 61.188).
pub const CASE_ZERO: [(&str, f64); 9] = [
    ("m", 4490.73),
    ("I", 6898.42),
    ("k4", 471097.0),
    ("k6", 2.85757e6),
    ("D2", 43083.5),
    ("muN", 9993.71),
    ("Gpiab", 1.0297e7),
    ("lambda", 0.0444212),
    ("a", 0.387237),
];

/// Case 1 of the wide box: a supercritical Hopf point at 17.3197 m/s whose branch folds
/// back below v_L; v_NL is its lower fold, 17.2306 m/s (AUTO-07p).
pub const CASE_ONE: [(&str, f64); 9] = [
    ("m", 4129.0),
    ("I", 19522.0),
    ("k4", 553500.0),
    ("k6", 2539000.0),
    ("D2", 17590.0),
    ("muN", 4251.0),
    ("Gpiab", 9100000.0),
    ("lambda", 0.1626),
    ("a", 0.2564),
];
