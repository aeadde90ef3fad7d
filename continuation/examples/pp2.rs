//! AUTO-07p's demo `pp2`, a predator-prey model with harvesting: fish u1, sharks u2 and
//! the quota q,
//!   u1' = 3 u1 (1 - u1) - u1 u2 - q (1 - e^(-5 u1)),   u2' = -u2 + 3 u1 u2.
//! The Hopf point on the coexistence branch (u1 = 1/3), and the periodic branch from it
//! up to the period bound 36 (AUTO's UZSTOP on the period), the quota at given periods
//! checked against AUTO-07p. `cargo run -p continuation --example pp2` (also a test).
use continuation::branch::{Continuation, ContinuationParams, Event, SpecialKind, StopReason};
use continuation::periodic::{
    HopfStartOptions, PeriodicOrbitProblem, ShootingOptions, start_at_hopf,
};
use continuation::{Error, HopfOptions, VectorField, locate_hopf};
use nalgebra::DMatrix;

struct PredatorPrey;

impl VectorField for PredatorPrey {
    fn dim(&self) -> usize {
        2
    }
    fn eval(&self, u: &[f64], q: f64, f: &mut [f64]) {
        f[0] = 3.0 * u[0] * (1.0 - u[0]) - u[0] * u[1] - q * (1.0 - (-5.0 * u[0]).exp());
        f[1] = -u[1] + 3.0 * u[0] * u[1];
    }
    fn jacobian(&self, u: &[f64], q: f64, j: &mut DMatrix<f64>) {
        j[(0, 0)] = 3.0 - 6.0 * u[0] - u[1] - 5.0 * q * (-5.0 * u[0]).exp();
        j[(0, 1)] = -u[0];
        j[(1, 0)] = 3.0 * u[1];
        j[(1, 1)] = -1.0 + 3.0 * u[0];
    }
    fn dfdp(&self, u: &[f64], _q: f64, fp: &mut [f64]) {
        fp[0] = -(1.0 - (-5.0 * u[0]).exp());
        fp[1] = 0.0;
    }
}

fn main() -> Result<(), Error> {
    // On the coexistence branch u1 = 1/3; the trace vanishes where q (1 - e) / u1 -
    // 5 q e = 3 u1 with e = e^(-5 u1): the Hopf point's closed form.
    let (u1, e) = (1.0 / 3.0, (-5.0f64 / 3.0).exp());
    let q_hopf = 3.0 * u1 / ((1.0 - e) / u1 - 5.0 * e);
    let coexistence = |q: f64| [u1, 3.0 * (1.0 - u1) - q * (1.0 - e) / u1];
    let hopf = locate_hopf(
        &PredatorPrey,
        &coexistence(0.5),
        0.5,
        0.8,
        &HopfOptions::default(),
    )?;
    println!(
        "Hopf point: q = {:.12} (closed form {q_hopf:.12}), period {:.10}",
        hopf.p, hopf.period
    );
    assert!((hopf.p - q_hopf).abs() < 1e-12);
    let opts = ShootingOptions {
        period_max: Some(36.0),
        ..Default::default()
    };
    let mut orbits = PeriodicOrbitProblem::new(&PredatorPrey, opts, None)?;
    let start = start_at_hopf(&mut orbits, &hopf, &HopfStartOptions::default())?;
    let params = ContinuationParams {
        p_min: 0.0,
        p_max: 1.0,
        max_steps: 300,
        ..Default::default()
    };
    let mut cont = Continuation::new(&mut orbits, params)?;
    // User points at the periods where AUTO-07p's UZR and UZSTOP were set.
    let periods = [12.0, 15.0, 20.0, 36.0];
    for t in periods {
        cont.add_test(move |y: &[f64], _: &[f64], _: Option<&_>| y[2] - t);
    }
    cont.start(&start.u, start.p, Some(&start.direction))?;
    let stop = loop {
        if let Event::Finished(reason) = cont.step() {
            break reason;
        }
    };
    let branch = cont.into_branch();
    for sp in &branch.special_points {
        println!(
            "{:?} at q = {:.11}, period {:.9}",
            sp.kind,
            sp.p,
            sp.period.unwrap()
        );
    }
    println!("{} orbits, stop {stop:?}", branch.points.len());
    // AUTO-07p (NTST 200 and 400, EPSL = EPSU = 1e-10): the quota at periods 12, 15,
    // 20 and 36; no fold, and the stop at period 36.
    let auto = [0.68306706353, 0.69526091117, 0.70372202338, 0.70794090166];
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [0, 1, 2, 3].map(SpecialKind::User));
    for (sp, q) in branch.special_points.iter().zip(auto) {
        assert!((sp.p / q - 1.0).abs() < 1e-9, "{} {q}", sp.p);
    }
    assert!(
        matches!(stop, StopReason::PeriodBound { period, bound } if period > 36.0 && bound == 36.0)
    );
    assert!(branch.unconfirmed.is_empty(), "{:?}", branch.unconfirmed);
    Ok(())
}
