//! A user's ODE, x'' + x = (mu + x^2 - x^4) x', from f alone to its (subcritical) Hopf point,
//! periodic branch, fold of cycles and multipliers: cargo run -p continuation --example user_ode
use continuation::branch::{ContinuationParams, SpecialKind, continuation};
use continuation::periodic::{HopfStartOptions, PeriodicOrbitProblem, start_at_hopf};
use continuation::{Error, FiniteDifferences, HopfOptions, locate_hopf};
fn main() -> Result<(), Error> {
    let field = FiniteDifferences::new(2, |x: &[f64], mu: f64, f: &mut [f64]| {
        f[0] = x[1];
        f[1] = -x[0] + (mu + x[0] * x[0] - x[0].powi(4)) * x[1];
    });
    let hopf = locate_hopf(&field, &[0.0, 0.0], -0.7, 0.5, &HopfOptions::default())?;
    let mut orbits = PeriodicOrbitProblem::new(&field, Default::default(), None)?;
    let amplitude = 1e-2; // of x(t) on the first orbit
    let start_opts = HopfStartOptions {
        amplitude,
        ..Default::default()
    };
    let start = start_at_hopf(&mut orbits, &hopf, &start_opts)?;
    let (mu, w, kind) = (hopf.p, hopf.omega, start.kind);
    println!("Hopf point: mu = {mu:+.10}, omega = {w:.10}, {kind}");
    let (p_min, p_max, ds_max) = (-0.7, 0.5, 0.2);
    let params = ContinuationParams {
        p_min,
        p_max,
        ds_max,
        ..Default::default()
    };
    let dir = Some(&start.direction);
    let branch = continuation(&mut orbits, &start.u, start.p, dir, params, &mut |_| {})?;
    for pt in branch.points.iter().step_by(3) {
        let o = orbits.orbit_at(pt)?;
        let (mu, t, a, s) = (pt.p, o.period, o.max_abs[0], o.stable);
        println!("mu {mu:+.5}  period {t:.6}  max|x| {a:.6}  stable {s}");
    }
    for fold in &branch.special_points {
        if fold.kind != SpecialKind::Fold {
            continue;
        }
        let m = &fold.spectrum.as_ref().expect("multipliers").values;
        let d: Vec<f64> = m.iter().map(|m| (m - 1.0).norm()).collect();
        let (mu, d0, d1) = (fold.p, d[0], d[1]);
        println!("fold of cycles: mu = {mu:+.10}; multipliers {d0:.1e} {d1:.1e} from +1");
        assert!(d.iter().all(|d| *d < 1e-4), "two multipliers at +1");
    }
    Ok(())
}
