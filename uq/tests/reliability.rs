//! FORM, SORM and importance sampling against closed forms: a linear limit state (FORM
//! exact), a paraboloid (the curvatures exactly, Breitung's and Hohenbichler-Rackwitz's
//! formulas, and the exact probability by quadrature), a series system of two planes
//! (two design points; importance sampling from their mixture against the exact value),
//! and a limit state with a kink at the FORM iteration's start.

use statrs::distribution::{ContinuousCDF, Normal};
use uq::reliability::{
    FormOptions, ImportanceOptions, LimitState, ModelError, design_points, form,
    importance_sampling, sorm,
};

fn tail(x: f64) -> f64 {
    Normal::standard().cdf(-x)
}

/// g(u) = b - a . u.
struct Plane {
    a: Vec<f64>,
    b: f64,
}

impl LimitState for Plane {
    fn dim(&self) -> usize {
        self.a.len()
    }
    fn value(&self, u: &[f64]) -> Result<f64, ModelError> {
        Ok(self.b - self.a.iter().zip(u).map(|(a, u)| a * u).sum::<f64>())
    }
    fn value_gradient(&self, u: &[f64]) -> Result<(f64, Vec<f64>), ModelError> {
        Ok((self.value(u)?, self.a.iter().map(|a| -a).collect()))
    }
}

#[test]
fn form_is_exact_on_a_linear_limit_state() {
    let g = Plane {
        a: vec![1.0, -2.0, 2.0],
        b: 7.5,
    };
    let dp = form(&g, None, &FormOptions::default()).unwrap();
    // beta = b / |a| = 2.5, u* = beta a / |a|, alpha = a / |a|.
    assert!((dp.beta - 2.5).abs() < 1e-12, "{}", dp.beta);
    for (i, a) in [1.0, -2.0, 2.0].iter().enumerate() {
        assert!((dp.u[i] - 2.5 * a / 3.0).abs() < 1e-12);
        assert!((dp.importance[i] - a * a / 9.0).abs() < 1e-12);
    }
    assert!((dp.p_form / tail(2.5) - 1.0).abs() < 1e-12);
    let second = sorm(&g, &dp, 1e-3).unwrap();
    assert!(
        second.curvatures.iter().all(|k| k.abs() < 1e-9),
        "{:?}",
        second.curvatures
    );
    assert!((second.p_breitung / dp.p_form - 1.0).abs() < 1e-9);
    // The origin in the failure domain: beta negative.
    let inside = Plane {
        a: vec![1.0, 0.0],
        b: -1.0,
    };
    let dp = form(&inside, None, &FormOptions::default()).unwrap();
    assert!((dp.beta + 1.0).abs() < 1e-12 && (dp.p_form - tail(-1.0)).abs() < 1e-12);
}

/// g(u) = beta - u_n + kappa |u'|^2 / 2 (u' the first n - 1 components).
struct Paraboloid {
    n: usize,
    beta: f64,
    kappa: f64,
}

impl LimitState for Paraboloid {
    fn dim(&self) -> usize {
        self.n
    }
    fn value(&self, u: &[f64]) -> Result<f64, ModelError> {
        let r2: f64 = u[..self.n - 1].iter().map(|x| x * x).sum();
        Ok(self.beta - u[self.n - 1] + 0.5 * self.kappa * r2)
    }
    fn value_gradient(&self, u: &[f64]) -> Result<(f64, Vec<f64>), ModelError> {
        let mut grad: Vec<f64> = u[..self.n - 1].iter().map(|x| self.kappa * x).collect();
        grad.push(-1.0);
        Ok((self.value(u)?, grad))
    }
}

/// The paraboloid's exact failure probability for n = 3: E over r = |u'|^2 (chi-square
/// with 2 degrees of freedom, density e^(-r/2) / 2) of Phi(-(beta + kappa r / 2)), by the
/// trapezoidal rule on [0, 80] (the integrand decays like e^(-r/2)).
fn paraboloid_exact(beta: f64, kappa: f64) -> f64 {
    let (m, top) = (200_000, 80.0);
    let h = top / m as f64;
    (0..=m)
        .map(|i| {
            let r = i as f64 * h;
            let w = if i == 0 || i == m { 0.5 } else { 1.0 };
            w * h * 0.5 * (-0.5 * r).exp() * tail(beta + 0.5 * kappa * r)
        })
        .sum()
}

#[test]
fn sorm_reads_the_curvatures_of_a_paraboloid() {
    for (beta, kappa) in [(3.0, 0.2), (4.0, -0.1), (2.0, 0.5)] {
        let g = Paraboloid { n: 3, beta, kappa };
        let dp = form(&g, None, &FormOptions::default()).unwrap();
        assert!((dp.beta - beta).abs() < 1e-9, "{}", dp.beta);
        let second = sorm(&g, &dp, 1e-3).unwrap();
        assert_eq!(second.curvatures.len(), 2);
        assert!(
            second.curvatures.iter().all(|k| (k - kappa).abs() < 1e-8),
            "{:?}",
            second.curvatures
        );
        // The two formulas in closed form (two equal curvatures).
        let breitung = tail(beta) / (1.0 + beta * kappa);
        let psi = (-0.5 * beta * beta).exp() / (2.0 * std::f64::consts::PI).sqrt() / tail(beta);
        let hohenbichler = tail(beta) / (1.0 + psi * kappa);
        assert!((second.p_breitung / breitung - 1.0).abs() < 1e-7);
        assert!((second.p_hohenbichler / hohenbichler - 1.0).abs() < 1e-7);
        // Against the exact probability: Hohenbichler-Rackwitz within 5 %, Breitung
        // within 20 % at these moderate beta (it is asymptotic), and closer than FORM.
        let exact = paraboloid_exact(beta, kappa);
        let err = |p: f64| (p / exact - 1.0).abs();
        assert!(
            err(second.p_hohenbichler) < 0.05,
            "{} {exact}",
            second.p_hohenbichler
        );
        assert!(
            err(second.p_breitung) < 0.2,
            "{} {exact}",
            second.p_breitung
        );
        assert!(err(second.p_hohenbichler) < err(dp.p_form));
        // Importance sampling at the design point: its interval holds the exact value.
        let opts = ImportanceOptions::default();
        let is = importance_sampling(&g, std::slice::from_ref(&dp.u), &opts).unwrap();
        assert!(is.converged && is.cov <= 0.05, "{is:?}");
        assert!(is.lower <= exact && exact <= is.upper, "{is:?} {exact}");
    }
}

/// A series system: failure where either plane fails, g = min(b1 - u1, b2 - u2): a kink
/// where the planes meet, and two design points.
struct Series {
    b: [f64; 2],
}

impl LimitState for Series {
    fn dim(&self) -> usize {
        2
    }
    fn value(&self, u: &[f64]) -> Result<f64, ModelError> {
        Ok((self.b[0] - u[0]).min(self.b[1] - u[1]))
    }
    fn value_gradient(&self, u: &[f64]) -> Result<(f64, Vec<f64>), ModelError> {
        let (g1, g2) = (self.b[0] - u[0], self.b[1] - u[1]);
        Ok(if g1 <= g2 {
            (g1, vec![-1.0, 0.0])
        } else {
            (g2, vec![0.0, -1.0])
        })
    }
}

#[test]
fn a_series_system_has_two_design_points_and_importance_sampling_sees_both() {
    let g = Series { b: [3.0, 3.2] };
    let starts = vec![vec![0.0, 4.0], vec![4.0, 0.0], vec![3.0, 3.0]];
    let points = design_points(&g, &starts, &FormOptions::default(), 1e-3).unwrap();
    let betas: Vec<f64> = points.iter().map(|d| d.beta).collect();
    assert_eq!(points.len(), 2, "{betas:?}");
    assert!(
        (betas[0] - 3.0).abs() < 1e-9 && (betas[1] - 3.2).abs() < 1e-9,
        "{betas:?}"
    );
    let exact = 1.0 - (1.0 - tail(3.0)) * (1.0 - tail(3.2));
    // FORM at the first design point misses the second plane's share (a third).
    assert!(points[0].p_form < 0.7 * exact);
    let centres: Vec<Vec<f64>> = points.iter().map(|d| d.u.clone()).collect();
    let is = importance_sampling(&g, &centres, &ImportanceOptions::default()).unwrap();
    assert!(is.converged, "{is:?}");
    assert!(is.lower <= exact && exact <= is.upper, "{is:?} {exact}");
    // Centred at the first design point only, the estimate converges on the first
    // plane's share alone: the reason to sample from every design point.
    let one = importance_sampling(&g, &centres[..1], &ImportanceOptions::default()).unwrap();
    assert!(one.upper < exact, "{one:?} {exact}");
}

/// g = 3 - |u1| - 0.1 u2^2: a kink along u1 = 0, through the origin where FORM starts
/// (the gradient's sign chosen there), and two symmetric design points (+-3, 0).
struct Kinked;

impl LimitState for Kinked {
    fn dim(&self) -> usize {
        2
    }
    fn value(&self, u: &[f64]) -> Result<f64, ModelError> {
        Ok(3.0 - u[0].abs() - 0.1 * u[1] * u[1])
    }
    fn value_gradient(&self, u: &[f64]) -> Result<(f64, Vec<f64>), ModelError> {
        let s = if u[0] < 0.0 { -1.0 } else { 1.0 };
        Ok((self.value(u)?, vec![-s, -0.2 * u[1]]))
    }
}

#[test]
fn form_passes_a_kink_at_its_start() {
    let opts = FormOptions::default();
    let points = design_points(&Kinked, &[vec![-1.0, 0.0]], &opts, 1e-3).unwrap();
    assert_eq!(points.len(), 2);
    for dp in &points {
        assert!(
            (dp.beta - 3.0).abs() < 1e-9 && dp.u[1].abs() < 1e-6,
            "{dp:?}"
        );
    }
    // The exact probability: P(|u1| >= 3 - 0.1 u2^2) by quadrature over u2.
    let m = 8000;
    let exact: f64 = (0..=m)
        .map(|i| {
            let u2 = -8.0 + 16.0 * i as f64 / m as f64;
            let w = if i == 0 || i == m { 0.5 } else { 1.0 };
            let density = (-0.5 * u2 * u2).exp() / (2.0 * std::f64::consts::PI).sqrt();
            let edge = (3.0 - 0.1 * u2 * u2).max(0.0);
            w * 16.0 / m as f64 * density * 2.0 * tail(edge)
        })
        .sum();
    let centres: Vec<Vec<f64>> = points.iter().map(|d| d.u.clone()).collect();
    let is = importance_sampling(&Kinked, &centres, &ImportanceOptions::default()).unwrap();
    assert!(is.lower <= exact && exact <= is.upper, "{is:?} {exact}");
}
