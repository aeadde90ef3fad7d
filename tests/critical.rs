//! The linear critical speed against an independent computation: the Routh-Hurwitz
//! condition on the characteristic polynomial of the bogie linearized by hand at x = 0.

use bifur::critical::{CriticalOptions, linear_critical_speed};
use bifur::model::BogieParams;

/// Hurwitz determinant Delta_3 = a1 a2 a3 - a1^2 a4 - a3^2 of the monic characteristic
/// quartic of the bogie linearized at x = 0. With linear creep Fx = (G pi a b / phi) xi_x,
/// Fy = (G pi a b / psi) xi_y and F_T(x) ~ kf x (kf = F_T'(0) from the dead-band law):
///
/// (m s^2 + c1 s + k1)(I s^2 + c2 s + k2) + 16 Cx Cy a (lambda / r0) = 0,
/// c1 = 2 D2 + 4 Cx / v, k1 = 2 k4 + 2 kf, c2 = 4 (ha^2 Cx + a^2 Cy) / v, k2 = k6 + 2 kf ha^2.
///
/// The trivial solution is stable while Delta_3 > 0; the Hopf point is its zero.
fn hurwitz_delta3(p: &BogieParams, v: f64) -> f64 {
    let (cx, cy) = (p.g_pi_ab / p.phi, p.g_pi_ab / p.psi);
    let ha = p.h * p.a;
    let kf = p.alpha / (p.x_f * p.x_f) * (p.alpha / p.x_f).exp() - p.kappa;
    let (c1, k1) = (2.0 * p.d2 + 4.0 * cx / v, 2.0 * p.k4 + 2.0 * kf);
    let (c2, k2) = (
        4.0 * (ha * ha * cx + p.a * p.a * cy) / v,
        p.k6 + 2.0 * kf * ha * ha,
    );
    let (m, i) = (p.m, p.inertia);
    let mi = m * i;
    let a1 = (m * c2 + i * c1) / mi;
    let a2 = (m * k2 + c1 * c2 + i * k1) / mi;
    let a3 = (c1 * k2 + c2 * k1) / mi;
    let a4 = (k1 * k2 + 16.0 * cx * cy * p.a * p.lambda / p.r0) / mi;
    a1 * a2 * a3 - a1 * a1 * a4 - a3 * a3
}

fn hurwitz_critical_speed(p: &BogieParams, mut lo: f64, mut hi: f64) -> f64 {
    assert!(hurwitz_delta3(p, lo) > 0.0 && hurwitz_delta3(p, hi) < 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if hurwitz_delta3(p, mid) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// v_L by eigenvalues + Brent agrees with v_L by Hurwitz + bisection to 1e-8 m/s (the
/// issue asks for 1e-6; both methods resolve v to about 1e-11 m/s). The printed model
/// gives 66.746 m/s, 0.2 % above the paper's 66.6107 m/s (docs/model.md, correction 4).
#[test]
fn linear_critical_speed_matches_hurwitz() {
    let p = BogieParams::default();
    let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
    let reference = hurwitz_critical_speed(&p, 60.0, 70.0);
    assert!(
        (lin.v_linear - reference).abs() < 1e-8,
        "{} vs Hurwitz {reference}",
        lin.v_linear
    );
    let rel_to_paper = (lin.v_linear - 66.6107) / 66.6107;
    assert!(
        rel_to_paper > 0.0015 && rel_to_paper < 0.0025,
        "{rel_to_paper}"
    );
    assert!((lin.hopf_period - 2.0 * std::f64::consts::PI / lin.hopf_omega).abs() < 1e-15);
}

/// The same agreement away from the defaults (k4, D2, k6 at +-3 standard deviations).
#[test]
fn linear_critical_speed_matches_hurwitz_for_other_parameters() {
    for (name, factor) in [("k6", 0.85), ("k6", 1.15), ("k4", 0.85), ("D2", 1.15)] {
        let mut p = BogieParams::default();
        p.set(name, p.get(name).unwrap() * factor).unwrap();
        let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
        let reference = hurwitz_critical_speed(&p, 30.0, 120.0);
        assert!(
            (lin.v_linear - reference).abs() < 1e-8,
            "{name} x {factor}: {} vs {reference}",
            lin.v_linear
        );
    }
}

/// The eigenvalues at v_L: one pair at +-i omega (real part ~ 0), the rest stable.
#[test]
fn spectrum_at_hopf_point() {
    use continuation::{NewtonOptions, solve_equilibrium};
    let p = BogieParams::default();
    let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
    let bogie = bifur::model::Bogie::new(p);
    let eq = solve_equilibrium(&bogie, &[0.0; 4], lin.v_linear, &NewtonOptions::default()).unwrap();
    let mut crit = 0;
    for l in &eq.eigenvalues {
        if (l.im.abs() - lin.hopf_omega).abs() < 1e-9 {
            assert!(l.re.abs() < 1e-9, "{l}");
            crit += 1;
        } else {
            assert!(l.re < -1.0, "{l}");
        }
    }
    assert_eq!(crit, 2);
}
