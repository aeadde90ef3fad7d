//! AUTO-07p's demo `fhn`, the FitzHugh-Nagumo equations with b = 0.8, c = 3 and
//! parameter a,
//!   x' = c (x - x^3/3 + y),   y' = -(x - a + b y) / c.
//! The Hopf point (closed form), and the periodic branch from it through the canard
//! explosion (the orbits grow from small cycles to relaxation oscillations within 1e-5
//! of a, at a fold of cycles) down to a = 0, checked against AUTO-07p.
//! `cargo run -p continuation --example fhn` (also run by `cargo test`).
use continuation::branch::{Continuation, ContinuationParams, Event, SpecialKind};
use continuation::periodic::{
    HopfStartOptions, PeriodicOrbitProblem, ShootingOptions, start_at_hopf,
};
use continuation::{Error, HopfOptions, VectorField, locate_hopf};
use nalgebra::DMatrix;

const B: f64 = 0.8;
const C: f64 = 3.0;

struct FitzHughNagumo;

impl VectorField for FitzHughNagumo {
    fn dim(&self) -> usize {
        2
    }
    fn eval(&self, u: &[f64], a: f64, f: &mut [f64]) {
        f[0] = C * (u[0] - u[0].powi(3) / 3.0 + u[1]);
        f[1] = -(u[0] - a + B * u[1]) / C;
    }
    fn jacobian(&self, u: &[f64], _a: f64, j: &mut DMatrix<f64>) {
        j.copy_from_slice(&[C * (1.0 - u[0] * u[0]), -1.0 / C, C, -B / C]);
    }
    fn dfdp(&self, _u: &[f64], _a: f64, fp: &mut [f64]) {
        fp[0] = 0.0;
        fp[1] = 1.0 / C;
    }
}

fn main() -> Result<(), Error> {
    // The trace c (1 - x^2) - b / c vanishes at x = sqrt(1 - b / c^2); on the
    // equilibrium branch y = x^3 / 3 - x and a = x + b y.
    let x = (1.0 - B / (C * C)).sqrt();
    let a_hopf = x + B * (x.powi(3) / 3.0 - x);
    let hopf = locate_hopf(
        &FitzHughNagumo,
        &[0.0, 0.0],
        0.0,
        0.5,
        &HopfOptions::default(),
    )?;
    println!(
        "Hopf point: a = {:.12} (closed form {a_hopf:.12}), period {:.10}",
        hopf.p, hopf.period
    );
    assert!((hopf.p - a_hopf).abs() < 1e-12);
    // The canard orbits follow the repelling slow branch, where perturbations grow by
    // e^(c (x^2 - 1) t): four segments keep each one's sensitivity small.
    let opts = ShootingOptions {
        segments: 4,
        ..Default::default()
    };
    let mut orbits = PeriodicOrbitProblem::new(&FitzHughNagumo, opts, None)?;
    let start = start_at_hopf(&mut orbits, &hopf, &HopfStartOptions::default())?;
    let params = ContinuationParams {
        p_min: -0.1,
        p_max: 1.0,
        ds_max: 0.5,
        max_steps: 400,
        ..Default::default()
    };
    let mut cont = Continuation::new(&mut orbits, params)?;
    // A user point at a = 0 (AUTO-07p's UZSTOP there).
    cont.add_test(|y: &[f64], _: &[f64], _: Option<&_>| y[y.len() - 1]);
    cont.start(&start.u, start.p, Some(&start.direction))?;
    let stop = loop {
        if let Event::Finished(reason) = cont.step() {
            break reason;
        }
    };
    let branch = cont.into_branch();
    for sp in &branch.special_points {
        println!(
            "{:?} at a = {:.11}, period {:.9}",
            sp.kind,
            sp.p,
            sp.period.unwrap()
        );
    }
    println!("{} orbits, stop {stop:?}", branch.points.len());
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::Fold, SpecialKind::User(0)]);
    assert!(branch.unconfirmed.is_empty(), "{:?}", branch.unconfirmed);
    // AUTO-07p (EPSL = EPSU = 1e-10): the fold at a = 0.43051824495, period 16.626757365
    // (NTST 800; at NTST 400 0.43051823672 and 16.626742746, at NTST 200 it is not
    // found), and the period 9.5383312149 at a = 0 (NTST 400 and 800).
    let (fold, end) = (&branch.special_points[0], &branch.special_points[1]);
    assert!((fold.p / 0.43051824495 - 1.0).abs() < 1e-7, "{}", fold.p);
    assert!((fold.period.unwrap() / 16.626757365 - 1.0).abs() < 1e-6);
    assert!((end.period.unwrap() / 9.5383312149 - 1.0).abs() < 1e-9);
    Ok(())
}
