//! Time-dependent UQ at constant speed (the paper's Fig. 3): Galerkin gPC against
//! collocation and Monte Carlo at the default speed, 50 m/s, where every realization
//! decays (v < v_NL for the whole distribution) and q1(t, Z) is smooth in Z.

use bifur::model::BogieParams;
use bifur::studies::inputs::{Preset, RandomInputs};
use bifur::studies::transient::{
    MomentSeries, TransientOptions, collocation, galerkin, monte_carlo_series, output_grid,
};
use uq::cubature::tensor_rule;

fn setup() -> (RandomInputs, BogieParams, TransientOptions, Vec<f64>) {
    let inputs = RandomInputs::preset(&["k6", "k4", "D2"], Preset::IndependentSides).unwrap();
    let opts = TransientOptions {
        t_end: 2.0,
        dt: 0.01,
        ..TransientOptions::default()
    };
    let t = output_grid(opts.t_end, opts.dt);
    (inputs, BogieParams::default(), opts, t)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(*x))
}

/// At order 4 (140 equations) the gPC mean and variance agree with collocation on 216
/// nodes to 1e-3 of the peak standard deviation and of the peak variance (the issue's
/// criterion; we observe about 1e-6), and the difference shrinks with the order.
#[test]
fn gpc_agrees_with_collocation_and_converges_with_the_order() {
    let (inputs, base, mut opts, t) = setup();
    let scm = collocation(&inputs, &base, &tensor_rule(3, 6), &opts, &t).unwrap();
    let (pv, ps) = (peak(&scm.var_q1), peak(&scm.var_q1).sqrt());
    let mut errors = Vec::new();
    for order in 1..=4 {
        opts.order = order;
        let (g, equations) = galerkin(&inputs, &base, &opts, &t).unwrap();
        if order == 4 {
            assert_eq!(equations, 140);
        }
        errors.push((
            max_diff(&g.mean_q1, &scm.mean_q1) / ps,
            max_diff(&g.var_q1, &scm.var_q1) / pv,
        ));
    }
    let (em, ev) = errors[3];
    assert!(em < 1e-3 && ev < 1e-3, "order 4: {errors:?}");
    for w in errors.windows(2) {
        assert!(w[1].1 < w[0].1, "variance error did not shrink: {errors:?}");
    }
}

/// The projection of the non-polynomial forces is converged: 9 and 13 quadrature points
/// per dimension (order 4) give moments that differ by far less than the truncation
/// error between orders 3 and 4.
#[test]
fn projection_quadrature_is_sufficient() {
    let (inputs, base, mut opts, _) = setup();
    opts.t_end = 1.0;
    let t = output_grid(opts.t_end, opts.dt);
    opts.order = 4;
    let (g9, _) = galerkin(
        &inputs,
        &base,
        &TransientOptions {
            quad_points: Some(9),
            ..opts.clone()
        },
        &t,
    )
    .unwrap();
    let (g13, _) = galerkin(
        &inputs,
        &base,
        &TransientOptions {
            quad_points: Some(13),
            ..opts.clone()
        },
        &t,
    )
    .unwrap();
    let (g3, _) = galerkin(
        &inputs,
        &base,
        &TransientOptions {
            order: 3,
            ..opts.clone()
        },
        &t,
    )
    .unwrap();
    let pv = peak(&g13.var_q1);
    let quad = max_diff(&g9.var_q1, &g13.var_q1) / pv;
    let trunc = max_diff(&g3.var_q1, &g13.var_q1) / pv;
    assert!(
        quad < 0.1 * trunc.max(1e-9) || quad < 1e-8,
        "quadrature {quad:e} vs truncation {trunc:e}"
    );
}

/// Monte Carlo converges toward gPC at the rate 1/sqrt(M): the RMS over 12 seeds of the
/// largest variance error shrinks by sqrt(16) = 4 from M = 25 to M = 400 (accepted
/// between 2 and 8: the spread of an RMS over 12 seeds is about 20 %).
#[test]
fn monte_carlo_converges_at_the_square_root_rate() {
    let (inputs, base, mut opts, _) = setup();
    opts.t_end = 1.0;
    let t = output_grid(opts.t_end, opts.dt);
    let (g, _) = galerkin(&inputs, &base, &opts, &t).unwrap();
    let pv = peak(&g.var_q1);
    let rms = |m: usize| -> f64 {
        let errs: Vec<f64> = (1..=12u64)
            .map(|seed| {
                let mc: MomentSeries = monte_carlo_series(
                    &inputs,
                    &base,
                    m,
                    &TransientOptions {
                        seed,
                        ..opts.clone()
                    },
                    &t,
                )
                .unwrap();
                max_diff(&mc.var_q1, &g.var_q1) / pv
            })
            .collect();
        (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt()
    };
    let ratio = rms(25) / rms(400);
    assert!(
        ratio > 2.0 && ratio < 8.0,
        "error ratio {ratio} (expected about 4)"
    );
}
