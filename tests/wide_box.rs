//! No silent wrong critical speed in the physical parameter box: the cases that fooled the
//! first-fold rule (reproduced against independent AUTO-07p continuations), the muN
//! scaling law, and seeded random bogies with m, I, k4, k6, D2, muN, Gpiab, lambda and a
//! each scaled by a log-uniform factor in [1/4, 4]. Every random result must be a
//! verified fold (the branch turns there, two multipliers at +1, the simulation confirms
//! it), a verified supercritical Hopf point, no Hopf point in the window (a physical
//! outcome, with its reason), or an explicit failure with a reason.
//!
//! The normal suite runs a few random bogies; the larger count is
//! `cargo test --release --test wide_box -- --ignored --nocapture`, which prints the counts
//! of each outcome (the README's table).

mod common;

use bifur::critical::verify::verify;
use bifur::critical::{
    BranchOptions, CriticalAnalysis, CriticalOptions, FOLD_PAIR_SPLIT_TOL, NonlinearCase,
    NonlinearCritical, analyze, is_fold_pair,
};
use bifur::model::BogieParams;
use bifur::studies::wide_box::random_bogies;
use continuation::periodic::HopfKind;

/// v_NL and its data at `opts`, for a bogie with a Hopf point.
fn nonlinear_at(p: &BogieParams, opts: &BranchOptions) -> NonlinearCritical {
    match analyze(p, &CriticalOptions::default(), opts, None, &mut |_, _| {}).unwrap() {
        CriticalAnalysis::Found { nonlinear, .. } => nonlinear,
        other => panic!("{other:?}"),
    }
}

fn with(sets: &[(&str, f64)]) -> BogieParams {
    let mut p = BogieParams::default();
    for (n, v) in sets {
        p.set(n, *v).unwrap();
    }
    p.validate().unwrap();
    p
}

/// Case 0 of the issue: a subcritical Hopf point at 69.390 m/s whose branch folds at
/// 67.303 (stable), 78.637 (unstable) and 61.188 m/s (stable, flange contact). v_NL is the
/// third fold, 61.188 m/s (AUTO-07p followed through three folds; a ramp keeps hunting
/// down to 60.86 m/s). The first fold as v_NL would be 6.1 m/s too high, and the
/// simulation check tells the two apart: below the first fold the fold orbit dies out,
/// but from the stable stretch beyond the third fold the motion keeps hunting.
#[test]
fn the_lowest_fold_not_the_first() {
    let p = with(&common::CASE_ZERO);
    let (lin, nl, branch) = common::found_at_uq_options(&p);
    assert_eq!(nl.hopf_kind, HopfKind::Subcritical);
    assert_eq!(nl.case, NonlinearCase::Fold);
    // AUTO-07p's value is given to 1e-3 m/s.
    assert!((nl.v_nonlinear - 61.188).abs() < 1e-3, "{}", nl.v_nonlinear);
    let v: Vec<f64> = nl.folds.iter().map(|f| f.v).collect();
    assert_eq!(v.len(), 3, "{v:?}");
    assert!(
        (v[0] - 67.303).abs() < 1e-3 && (v[1] - 78.637).abs() < 1e-3,
        "{v:?}"
    );
    assert!(nl.folds[0].stable_after && !nl.folds[1].stable_after && nl.folds[2].stable_after);
    let truth = verify(&p, &lin, &nl, &branch, 300.0).unwrap();
    assert!(truth.verified, "{truth:?}");
    // The first fold dressed up as v_NL: below it the motion keeps hunting.
    let first = &branch.special_points[0].orbit;
    let wrong = NonlinearCritical {
        v_nonlinear: first.v,
        fold_amplitude_q1: first.amplitude_q1,
        fold_x0: first.x0.clone(),
        ..nl.clone()
    };
    let check = verify(&p, &lin, &wrong, &branch, 300.0).unwrap();
    assert!(!check.verified, "{check:?}");
    assert!(
        check.below.as_expected,
        "the fold orbit itself dies: {check:?}"
    );
    assert!(
        check.below_other.iter().any(|r| !r.as_expected),
        "{check:?}"
    );
}

/// Case 1: a supercritical Hopf point (17.3197 m/s) whose branch grows to a fold at
/// 18.4075 m/s, comes back unstable below v_L and turns stable at 17.2306 m/s. AUTO-07p:
/// 18.4072 and 17.2306 m/s (its Hopf point is 1e-3 m/s off from finite differences of the
/// creep law, hence the 5e-4 on the first fold).
#[test]
fn a_supercritical_branch_that_folds_back_below_v_l() {
    let p = with(&common::CASE_ONE);
    let (lin, nl, branch) = common::found_at_uq_options(&p);
    assert_eq!(nl.hopf_kind, HopfKind::Supercritical);
    assert_eq!(nl.case, NonlinearCase::Fold);
    assert!(
        (nl.v_nonlinear - 17.2306).abs() < 1e-4,
        "{}",
        nl.v_nonlinear
    );
    assert!(nl.v_nonlinear < lin.v_linear);
    assert_eq!(nl.folds.len(), 2);
    assert!((nl.folds[0].v - 18.4072).abs() < 5e-4, "{}", nl.folds[0].v);
    let check = verify(&p, &lin, &nl, &branch, 300.0).unwrap();
    assert!(check.verified, "{check:?}");
}

/// Case 2 and the muN scaling law: for muN from 1 to 100 the orbits stay clear of the
/// flange, the creep forces scale with muN, so the orbits' amplitudes scale with muN and
/// v_NL stays the same (AUTO-07p at muN = 10: 57.443 m/s). The amplitude-equation
/// coefficient a / omega scales like 1 / muN. Measured spread of v_NL: 4e-6 m/s (the
/// dead band's quadratic start, F_T ~ x |x|, breaks the scaling at that level); 1e-4
/// allowed. muN = 1e5 (creep far from saturation) is subcritical too.
#[test]
fn mu_n_scaling_keeps_v_nl_and_the_verdict() {
    let mut v = Vec::new();
    for mu in [1.0, 10.0, 100.0] {
        let (_, nl, _) = common::found_at_uq_options(&with(&[("muN", mu)]));
        assert_eq!(nl.hopf_kind, HopfKind::Subcritical, "muN = {mu}");
        assert_eq!(nl.case, NonlinearCase::Fold, "muN = {mu}");
        v.push((mu, nl));
    }
    let v10 = v[1].1.v_nonlinear;
    assert!((v10 - 57.4427).abs() < 1e-3, "{v10}");
    for (mu, nl) in &v {
        assert!(
            (nl.v_nonlinear - v10).abs() < 1e-4,
            "muN = {mu}: {}",
            nl.v_nonlinear
        );
        let a = nl.fold_amplitude_q1 / mu;
        let a10 = v[1].1.fold_amplitude_q1 / 10.0;
        assert!(
            (a / a10 - 1.0).abs() < 0.01,
            "muN = {mu}: amplitude / muN {a}"
        );
        let c = nl.lyapunov_coefficient * mu;
        let c10 = v[1].1.lyapunov_coefficient * 10.0;
        assert!(
            (c / c10 - 1.0).abs() < 0.01,
            "muN = {mu}: coefficient * muN {c}"
        );
    }
    let (_, big, _) = common::found_at_uq_options(&with(&[("muN", 1e5)]));
    assert_eq!(big.hopf_kind, HopfKind::Subcritical);
    assert!(big.lyapunov_coefficient > 0.0);
}

/// A stiff lateral suspension keeps the trivial solution stable over 5-300 m/s: a result
/// with its reason, not an error.
#[test]
fn no_hopf_point_is_a_result() {
    for set in [("k4", 1e8), ("Gpiab", 1.0)] {
        let out = analyze(
            &with(&[set]),
            &CriticalOptions::default(),
            &BranchOptions::fold_search(),
            None,
            &mut |_, _| {},
        )
        .unwrap();
        match out {
            CriticalAnalysis::NoHopf(n) => {
                assert!(
                    n.reason.contains("stable over the whole range"),
                    "{}",
                    n.reason
                );
                assert!(n.max_real_part.iter().all(|r| *r < 0.0));
            }
            other => panic!("{set:?}: {other:?}"),
        }
    }
}

/// The outcome of one random bogie.
#[derive(Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Clone, Copy)]
enum Outcome {
    Fold,
    Supercritical,
    NoHopf,
    Failure,
}

/// How many branches of two-tier options were traced again at the accurate tier.
static RETRACED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// One random bogie: checks whatever it reports and says which outcome it was.
fn check_random(p: &BogieParams, label: &str, opts: &BranchOptions) -> Outcome {
    let out = analyze(p, &CriticalOptions::default(), opts, None, &mut |_, _| {});
    let (lin, nl, branch) = match out {
        Err(e) => {
            let reason = format!("{e:#}");
            assert!(!reason.trim().is_empty(), "{label}: empty reason");
            eprintln!("{label}: failure: {reason}");
            return Outcome::Failure;
        }
        Ok(CriticalAnalysis::NoHopf(n)) => {
            assert!(!n.reason.is_empty());
            return Outcome::NoHopf;
        }
        Ok(CriticalAnalysis::Found {
            linear,
            nonlinear,
            branch,
        }) => (linear, nonlinear, *branch),
    };
    if opts.refinement.is_some() && branch.trace_rtol != opts.shooting.integrator.rtol {
        RETRACED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
    // No stable orbit of the branch lies below v_NL (but for the integration noise of an
    // orbit at the fold itself, AT_SPECIAL_POINT).
    for o in branch.orbits.iter().filter(|o| o.stable) {
        assert!(
            o.v >= nl.v_nonlinear * (1.0 - bifur::critical::nonlinear::AT_SPECIAL_POINT) - 1e-9,
            "{label}: stable orbit at {} < v_NL {}",
            o.v,
            nl.v_nonlinear
        );
    }
    assert!(nl.v_nonlinear <= lin.v_linear + 1e-9, "{label}");
    let check = verify(p, &lin, &nl, &branch, 300.0).unwrap();
    assert!(
        check.verified,
        "{label}: v_NL {} not confirmed by simulation: {check:?}",
        nl.v_nonlinear
    );
    match nl.case {
        NonlinearCase::Fold => {
            let sp = branch
                .special_points
                .iter()
                .find(|s| s.orbit.v == nl.v_nonlinear)
                .unwrap();
            // The branch turns there: both neighbours lie above it, up to the accuracy
            // of a speed at a fold, where v depends on the orbit only quadratically (1e-7
            // relative: bogie 38 of seed 12, in hard flange contact, has a neighbour
            // 7.8e-9 m/s below its fold at the UQ tolerances, whose v_NL differs from
            // the default tolerances' by 3.7e-6 m/s) ...
            let (a, b) = (&branch.orbits[sp.after], &branch.orbits[sp.after + 1]);
            let tol = 1e-7 * sp.orbit.v;
            assert!(
                a.v >= sp.orbit.v - tol && b.v >= sp.orbit.v - tol,
                "{label}: neighbours at {} and {} m/s, fold at {} m/s",
                a.v,
                b.v,
                sp.orbit.v
            );
            // ... and two multipliers sit at +1.
            let pair = sp.orbit.unit_pair_distances();
            assert!(
                is_fold_pair(pair),
                "{label}: the two multipliers closest to 1 at {pair:?} (mean, second) from it"
            );
            Outcome::Fold
        }
        NonlinearCase::HopfPoint => {
            assert_eq!(nl.hopf_kind, HopfKind::Supercritical, "{label}");
            assert!(
                branch.orbits[0].stable && branch.orbits[0].v > lin.v_linear,
                "{label}"
            );
            Outcome::Supercritical
        }
        other => panic!("{label}: unexpected case {other:?}"),
    }
}

/// Each bogie's outcome, in order.
fn run_box(seed: u64, count: usize, opts: &BranchOptions) -> Vec<Outcome> {
    random_bogies(seed, count)
        .iter()
        .map(|(label, p)| check_random(p, label, opts))
        .collect()
}

/// How many bogies had each outcome.
fn counts(outcomes: &[Outcome]) -> std::collections::BTreeMap<Outcome, usize> {
    let mut counts = std::collections::BTreeMap::new();
    for &o in outcomes {
        *counts.entry(o).or_insert(0) += 1;
    }
    counts
}

/// Four bogies of the box (seed 2026) at the UQ options, each with the outcome it has
/// (three verified folds and one verified supercritical Hopf point), none a failure:
/// a bogie that starts failing, or whose verdict changes, fails this test.
#[test]
fn random_bogies_in_the_wide_box() {
    let outcomes = run_box(2026, 4, &BranchOptions::fold_search());
    eprintln!("{outcomes:?}");
    assert_eq!(outcomes, QUICK_BOX_OUTCOMES);
}

/// The outcomes of the four bogies of `random_bogies_in_the_wide_box`.
const QUICK_BOX_OUTCOMES: [Outcome; 4] = [
    Outcome::Fold,
    Outcome::Supercritical,
    Outcome::Fold,
    Outcome::Fold,
];

/// The same box at the options of `bifur critical` (the branch traced at looser
/// tolerances, the folds refined) and at those of the UQ studies.
#[test]
#[ignore = "about two minutes in release: cargo test --release --test wide_box -- --ignored --nocapture"]
fn many_random_bogies_in_the_wide_box() {
    for (name, opts) in [
        ("bifur critical", BranchOptions::default()),
        ("UQ studies", BranchOptions::fold_search()),
    ] {
        RETRACED.store(0, std::sync::atomic::Ordering::Relaxed);
        let started = std::time::Instant::now();
        let counts = counts(&run_box(12, 100, &opts));
        eprintln!(
            "outcomes of 100 random bogies at the options of {name}: {counts:?} ({:.1} s, {} branches traced again at the accurate tier)",
            started.elapsed().as_secs_f64(),
            RETRACED.load(std::sync::atomic::Ordering::Relaxed)
        );
        // The counts docs/validation.md and the README state.
        let expected = [
            (Outcome::Fold, 53),
            (Outcome::Supercritical, 44),
            (Outcome::NoHopf, 3),
        ];
        assert_eq!(
            counts,
            expected.into_iter().collect(),
            "at the options of {name}"
        );
    }
}

/// Bogie 58 of the seed-14 box: its branch turns at 32.523 m/s (the fold that is v_NL)
/// with another fold 0.1 m/s above it in a tight S. Traced with larger steps (max_turn
/// 0.6, param_scale 3, ds_max 6) the turn is bracketed by orbits at 32.609 and 33.230
/// m/s, and the fold solver started there converged to the neighbouring fold at 32.631
/// m/s, above the bracket's lower end: a wrong v_NL by 0.108 m/s with no error. A fold
/// between two orbits where the speed turns from falling to rising lies below both, so
/// such a solve is now refused and Brent's method on the tangent, which stays on the
/// bracket, locates the turn: the same v_NL as with the default steps. (Since the lowest
/// fold's neighbourhood is traced again at short steps, that trace alone also gets it
/// right; this test failed without the check before the fine trace existed, commit
/// 1b93483, and now guards both.)
#[test]
fn a_fold_solve_that_lands_on_a_neighbouring_fold_is_refused() {
    let p = with(&[
        ("m", 1.881444261311446e3),
        ("I", 2.0346592321588378e4),
        ("k4", 1.3525413244346972e5),
        ("k6", 2.386728277149672e6),
        ("D2", 2.8952285528284032e4),
        ("muN", 1.181962717458261e4),
        ("Gpiab", 5.441422174008142e6),
        ("lambda", 2.610288487291056e-2),
        ("a", 2.159615827972348e-1),
    ]);
    let v_nl = |opts: &BranchOptions| nonlinear_at(&p, opts).v_nonlinear;
    let mut coarse = BranchOptions::default();
    coarse.continuation.max_turn = 0.6;
    coarse.continuation.param_scale = 3.0;
    coarse.continuation.ds_max = 6.0;
    let (fine, coarse) = (v_nl(&BranchOptions::default()), v_nl(&coarse));
    assert!((fine - 32.522987788).abs() < 1e-8, "{fine}");
    assert!((coarse - fine).abs() < 1e-8, "{coarse} vs {fine}");
}

/// Bogie 35 of the seed-15 box: below the branch's fold at 27.2215 m/s (stable after it)
/// the branch turns twice more within 2e-3 m/s and 0.06 mm of amplitude, at 27.2228
/// (unstable after) and 27.2208 m/s (stable after): the true v_NL is 27.2208, and the
/// coarse steps, which stepped over that S in one step of 0.42, reported 27.2215. The
/// fold's neighbourhood is now traced again at short steps (`FOLD_NEIGHBOURHOOD_DS`); a
/// trace at a third of the turn and a twentieth of the steps throughout (max_turn 0.1,
/// ds_max 0.2) gives the same five folds and v_NL to 1e-11.
#[test]
fn a_tight_s_next_to_the_lowest_fold_is_resolved() {
    let p = with(&[
        ("m", 5.198678876896281e3),
        ("I", 8.397674667220745e3),
        ("k4", 4.2896617410966125e5),
        ("k6", 2.957600443821089e6),
        ("D2", 1.490374634591559e4),
        ("muN", 1.7633032443950073e4),
        ("Gpiab", 8.848813598997764e6),
        ("lambda", 8.299145831057765e-2),
        ("a", 2.4159929479367545e-1),
    ]);
    let nl = nonlinear_at(&p, &BranchOptions::default());
    let v: Vec<f64> = nl.folds.iter().map(|f| f.v).collect();
    assert_eq!(v.len(), 5, "{v:?}");
    assert!(
        (v[2] - 27.2215).abs() < 1e-4 && (v[3] - 27.2228).abs() < 1e-4,
        "{v:?}"
    );
    assert!(
        (nl.v_nonlinear - 27.2208084926).abs() < 1e-8,
        "{}",
        nl.v_nonlinear
    );
}

/// Bogie 90 of the seed-12 box at the UQ options: the fine trace next to its fold
/// (`FOLD_NEIGHBOURHOOD_DS`) puts a stable orbit 3e-9 m/s below the fold's located speed
/// (the trace's integration noise), which the definition took for a stable orbit below
/// every bifurcation and refused to certify. An orbit next to a special point and within
/// `AT_SPECIAL_POINT` of its speed now counts as that point: v_NL is the fold, as the
/// coarse trace found it (43.042685053975 m/s) to 1e-9.
#[test]
fn an_orbit_at_the_fold_within_the_noise_is_the_fold() {
    let p = with(&[
        ("m", 1.317234244390172e4),
        ("I", 2.180707110103398e3),
        ("k4", 2.355334145803797e5),
        ("k6", 1.51766501947891e6),
        ("D2", 7.085106632026895e4),
        ("muN", 3.2323775039353983e4),
        ("Gpiab", 8.585537181540085e6),
        ("lambda", 6.36835034448012e-2),
        ("a", 3.4567398931730475e-1),
    ]);
    let (_, nl, _) = common::found_at_uq_options(&p);
    assert_eq!(nl.case, NonlinearCase::Fold);
    assert!(
        (nl.v_nonlinear - 43.042685053975).abs() < 1e-9,
        "{}",
        nl.v_nonlinear
    );
}

/// Bogie 94 of the seed-12 box traced with the corrector's tolerance at 2e-9: its fold at
/// 51.7937 m/s (stable after it) and a Neimark-Sacker point at 53.0843 m/s (unstable
/// after it) fall into one step, whose two orbits are both unstable. The stable stretch
/// between the two points, where v_NL lies, was seen by no orbit, and v_NL came out as
/// the supercritical Hopf point's 51.9850 m/s: 0.19 m/s on the unsafe side, with no
/// error. A step holding two special points is now traced again finely
/// (`retrace_unresolved_steps`), and v_NL is the fold, as the default tolerance gives it
/// (where a stalled corrector makes `critical` trace the whole branch at the accurate
/// tier, whose orbits happen to land between the two points), to 1e-8 m/s.
#[test]
fn a_fold_and_a_torus_point_in_one_step_are_told_apart() {
    let p = with(&[
        ("m", 1.307856049997446e4),
        ("I", 1.705369549125237e4),
        ("k4", 6.62136361991072e5),
        ("k6", 1.6997451216510537e6),
        ("D2", 1.6876736947892765e4),
        ("muN", 2.404059949462555e4),
        ("Gpiab", 5.357675795361621e6),
        ("lambda", 2.397407401995065e-2),
        ("a", 4.456249725275748e-1),
    ]);
    let mut loose = BranchOptions::default();
    loose.continuation.newton_tol = 2e-9;
    assert_the_fold_of_the_defaults(&p, &loose, 51.7937);
}

/// v_NL of `p` at `opts` is a fold, the one the default options give to 1e-8 m/s, at
/// `approx` to 1e-4 m/s.
fn assert_the_fold_of_the_defaults(p: &BogieParams, opts: &BranchOptions, approx: f64) {
    let (nl, reference) = (
        nonlinear_at(p, opts),
        nonlinear_at(p, &BranchOptions::default()),
    );
    assert_eq!(nl.case, NonlinearCase::Fold, "{nl:?}");
    assert!(
        (nl.v_nonlinear - reference.v_nonlinear).abs() < 1e-8
            && (nl.v_nonlinear - approx).abs() < 1e-4,
        "{} against {}",
        nl.v_nonlinear,
        reference.v_nonlinear
    );
}

/// Bogie 96 of the seed-16 box traced with steps of up to 8 (twice the default's): past
/// its fold at 40.4111 m/s the branch is stable only until a symmetry-breaking loss of
/// stability at 42.8823 m/s (a multiplier of the full period crossing +1 without a
/// fold). With the long steps the fold and that loss shared one step between two
/// unstable orbits (40.88 and 43.76 m/s), the stable stretch was seen by no orbit, and
/// v_NL came out as 42.8028 m/s (the stable start next to the supercritical Hopf point),
/// 2.4 m/s on the unsafe side, with no error. Such a step is now traced again finely
/// (`retrace_unresolved_steps`): first because its stability change was unexplained
/// (`hidden_stretches`), now because symmetry breaking is located and the step holds
/// two special points. v_NL is the fold, as the default steps give it, to 1e-8 m/s.
#[test]
fn a_stable_stretch_inside_one_step_is_found() {
    let p = with(&[
        ("m", 2.784464933571887e3),
        ("I", 1.3321570284551966e4),
        ("k4", 8.155774432385847e4),
        ("k6", 7.76116843979002e6),
        ("D2", 4.706714762450575e4),
        ("muN", 4.765607373834249e3),
        ("Gpiab", 1.044761901481491e7),
        ("lambda", 8.462408774464605e-2),
        ("a", 1.8536562074871551e-1),
    ]);
    let mut long = BranchOptions::default();
    long.continuation.ds_max = 8.0;
    assert_the_fold_of_the_defaults(&p, &long, 40.4111);
}

/// Bogie 40 of the seed-15 box at the UQ options, a fold once refused for its pair of
/// multipliers at +1: with the fold solver of that time they were split by the
/// integration error into a pair 1.3e-3 from +1 (their mean 2.2e-6 from it), and the
/// earlier gate of 1e-3 on the second multiplier alone refused the fold (`critical` then
/// retried at finer steps and found the same fold to 3e-12 m/s). How far the pair is
/// split depends on where the solver's last iterate lands in the noise: with today's
/// (forward-difference) solver the second multiplier reads 9e-6 from +1, and no fold of
/// the five wide boxes reads more than 3.6e-4, so this test no longer sees a split pair;
/// it checks that this fold is accepted, on a pair mean within 1e-5 of +1, at the speed
/// the finer steps give to 1e-8 m/s. The gate's own test with a pair split by 5e-3 is
/// `tests/nonlinear.rs::a_fold_is_verified_by_its_pair_of_multipliers`.
#[test]
fn the_fold_once_refused_for_its_split_pair_is_accepted() {
    let p = with(&[
        ("m", 8.847761110750522e3),
        ("I", 1.969862121668947e4),
        ("k4", 2.701751963736215e5),
        ("k6", 1.5858893650627509e6),
        ("D2", 3.8631627296169354e4),
        ("muN", 3.3955268372962714e3),
        ("Gpiab", 4.349473047984458e6),
        ("lambda", 1.166634852180222e-1),
        ("a", 2.528370344788964e-1),
    ]);
    let (_, nl, branch) = common::found_at_uq_options(&p);
    assert_eq!(nl.case, NonlinearCase::Fold, "{nl:?}");
    let fold = branch
        .special_points
        .iter()
        .find(|sp| sp.orbit.v == nl.v_nonlinear)
        .expect("v_NL's fold");
    let [mean, second] = fold.orbit.unit_pair_distances();
    eprintln!(
        "v_NL {} m/s, pair mean {mean:e}, second {second:e}",
        nl.v_nonlinear
    );
    assert!(
        mean < 1e-5 && second < FOLD_PAIR_SPLIT_TOL,
        "{mean:e} {second:e}"
    );
    let mut fine = bifur::critical::BranchOptions::fold_search();
    fine.continuation.ds /= 4.0;
    fine.continuation.ds_max /= 4.0;
    let reference = nonlinear_at(&p, &fine);
    assert!(
        (nl.v_nonlinear - reference.v_nonlinear).abs() < 1e-8,
        "{} against {}",
        nl.v_nonlinear,
        reference.v_nonlinear
    );
}

/// Bogie 80 of the seed-13 box: its v_NL fold is bracketed by a long step from which the
/// fold system lands on the branch's other fold (78.61 m/s), so Brent's method on the
/// tangent locates it. Brent's point read 77.786311208887 m/s, 1.5e-8 from the fold the
/// fold system gives at rtol 1e-11, 1e-12 and 1e-13 alike (77.78631119365 +- 1e-11): its
/// corrector accepts a residual stalled at the noise. Solved again from Brent's point by
/// the fold system (`polish_fold_in_step`), v_NL agrees with a one-tier trace at rtol
/// 1e-12 to 1e-10 m/s, at the default options and at the UQ options.
#[test]
fn a_fold_located_by_brent_gets_the_fold_systems_digits() {
    let p = with(&[
        ("m", 3.382164299619508e3),
        ("I", 2.056897553061536e3),
        ("k4", 7.686312992238451e4),
        ("k6", 1.795849508392232e6),
        ("D2", 7.812761488371644e4),
        ("muN", 3.069315577767193e3),
        ("Gpiab", 2.127423813584344e7),
        ("lambda", 4.3110326204465955e-2),
        ("a", 2.5198626853972432e0),
    ]);
    let mut reference = BranchOptions::default().retrace().expect("two tiers");
    reference.shooting.integrator.rtol = 1e-12;
    reference.shooting.integrator.atol = 1e-15;
    reference.continuation.newton_tol = 1e-11;
    let reference = nonlinear_at(&p, &reference);
    for opts in [BranchOptions::default(), BranchOptions::fold_search()] {
        let nl = nonlinear_at(&p, &opts);
        assert_eq!(nl.case, NonlinearCase::Fold, "{nl:?}");
        assert!(
            (nl.v_nonlinear - reference.v_nonlinear).abs() < 1e-10,
            "{} against {}",
            nl.v_nonlinear,
            reference.v_nonlinear
        );
    }
}

/// The stretch above v_meet traced down from the window's top (`BranchOptions::
/// upper_split`, the default of `bifur critical`) changes no result: on the seed-12 box
/// every bogie's outcome and v_NL are those of the trace alone (to 1e-8 m/s; measured
/// equal to that on the seeds 12-16, 500 bogies), and both paths are taken: the stretch
/// joins on 43 of the 100 and is not there or refused on the others (mostly a v_L below
/// 57 m/s, where the stretch would be shorter than two of the longest steps; else a fold
/// or a stability change above v_meet, a different orbit at the top, no settled orbit).
#[test]
#[ignore = "about ten seconds in release: cargo test --release --test wide_box -- --ignored"]
fn the_stretch_from_the_top_changes_no_critical_speed() {
    let split = BranchOptions::default();
    let alone = BranchOptions {
        upper_split: None,
        ..split.clone()
    };
    let (mut joined, mut not_joined) = (0, 0);
    for (label, p) in random_bogies(12, 100) {
        let copts = CriticalOptions::default();
        let a = analyze(&p, &copts, &split, None, &mut |_, _| {});
        let b = analyze(&p, &copts, &alone, None, &mut |_, _| {});
        match (a, b) {
            (
                Ok(CriticalAnalysis::Found {
                    nonlinear: x,
                    branch,
                    ..
                }),
                Ok(CriticalAnalysis::Found { nonlinear: y, .. }),
            ) => {
                assert_eq!(x.case, y.case, "{label}");
                assert!(
                    (x.v_nonlinear - y.v_nonlinear).abs() < 1e-8,
                    "{label}: {} with the stretch, {} without",
                    x.v_nonlinear,
                    y.v_nonlinear
                );
                match branch.joined_at {
                    Some(_) => joined += 1,
                    None => not_joined += 1,
                }
            }
            (Ok(CriticalAnalysis::NoHopf(_)), Ok(CriticalAnalysis::NoHopf(_))) => {}
            (Err(x), Err(y)) => assert_eq!(x.to_string(), y.to_string(), "{label}"),
            (x, y) => panic!("{label}: {x:?} with the stretch, {y:?} without"),
        }
    }
    eprintln!("the stretch joined on {joined} bogies, not on {not_joined}");
    assert!(
        joined >= 20 && not_joined >= 20,
        "{joined} joined, {not_joined} not"
    );
}
