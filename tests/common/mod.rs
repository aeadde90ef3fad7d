//! Parameter sets shared by several test files.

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
