//! `bifur curve`: the speeds at the --at values equal `bifur critical --set q=value` (the
//! cold definition at the default tolerances) to 1e-8 m/s; the fold curve is continued
//! warm between them; the curves are monotone in k6 over +-4 standard deviations, as the
//! UQ study's Sobol indices (v_NL rising with k6) say.

use bifur::critical::warm::SpeedPath;
use bifur::critical::{BranchOptions, CriticalOptions, critical_speeds};
use bifur::curve::{CurveOptions, critical_curve};
use bifur::model::BogieParams;

#[test]
fn at_values_equal_the_critical_command() {
    let base = BogieParams::default();
    let at = [2.5e6, 2.9e6];
    let opts = CurveOptions {
        points: 9,
        ..CurveOptions::default()
    };
    let c = critical_curve(&base, "k6", 2.2e6, 3.2e6, &at, &opts, &mut |_, _| {}).unwrap();
    assert_eq!(c.hopf.len(), 11);
    assert_eq!(c.fold.len(), 11);
    assert!(
        c.codim2.is_empty() && c.gaps.is_empty(),
        "{:?} {:?}",
        c.codim2,
        c.gaps
    );
    assert!(c.fold.iter().filter(|f| f.path == SpeedPath::Warm).count() >= 9);
    for a in &c.at {
        let mut p = base.clone();
        p.set("k6", a.value).unwrap();
        let (lin, nl) =
            critical_speeds(&p, &CriticalOptions::default(), &BranchOptions::default()).unwrap();
        let (vl, vn) = (a.v_linear.unwrap(), a.v_nonlinear.unwrap());
        assert!(
            (vl - lin.v_linear).abs() < 1e-8,
            "v_L {vl} vs {}",
            lin.v_linear
        );
        assert!(
            (vn - nl.v_nonlinear).abs() < 1e-8,
            "v_NL {vn} vs {}",
            nl.v_nonlinear
        );
    }
    for w in c.fold.windows(2) {
        assert!(w[1].v_nonlinear > w[0].v_nonlinear);
    }
    for (h, f) in c.hopf.iter().zip(&c.fold) {
        assert!(f.v_nonlinear < h.v_linear, "bistable band at {}", h.value);
    }
}

/// A generalized Hopf point in the conicity: the Hopf point of the printed bogie is
/// subcritical, and it turns supercritical as lambda grows (near 0.147). The curve reports
/// it, and the kinds on either side agree with the branch start's verdict at those values.
#[test]
fn a_generalized_hopf_point_in_the_conicity() {
    use bifur::critical::{LinearOutcome, hopf_kind, linear_outcome};
    use continuation::periodic::HopfKind;
    let base = BogieParams::default();
    let opts = CurveOptions {
        points: 4,
        ..CurveOptions::default()
    };
    let c = critical_curve(&base, "lambda", 0.12, 0.18, &[], &opts, &mut |_, _| {}).unwrap();
    assert_eq!(c.codim2.len(), 1, "{:?}", c.codim2);
    let g = &c.codim2[0];
    assert_eq!(g.kind, "generalized_hopf");
    assert!(g.value > 0.13 && g.value < 0.16, "{}", g.value);
    // The uncertainty covers the kind test's noise: from another bracket the bisection
    // lands elsewhere, but within the two uncertainties.
    let other = critical_curve(&base, "lambda", 0.13, 0.17, &[], &opts, &mut |_, _| {}).unwrap();
    let h = &other.codim2[0];
    assert!(g.uncertainty >= 1e-7, "{}", g.uncertainty);
    assert!(
        (g.value - h.value).abs() <= g.uncertainty + h.uncertainty,
        "{} +- {} against {} +- {}",
        g.value,
        g.uncertainty,
        h.value,
        h.uncertainty
    );
    for (q, kind) in [
        (g.value - 1e-3, HopfKind::Subcritical),
        (g.value + 1e-3, HopfKind::Supercritical),
    ] {
        let mut p = base.clone();
        p.set("lambda", q).unwrap();
        let LinearOutcome::Hopf(lin) = linear_outcome(&p, &CriticalOptions::default()).unwrap()
        else {
            panic!("no Hopf point at lambda = {q}");
        };
        assert_eq!(
            hopf_kind(&p, &lin, &BranchOptions::fold_search()).unwrap(),
            kind,
            "lambda {q}"
        );
    }
}
