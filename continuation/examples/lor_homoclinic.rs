//! The Lorenz system (sigma = 10, beta = 8/3; AUTO-07p's demo `lor`): the subcritical
//! Hopf point of C+, and the unstable cycles born there, continued down in rho until they
//! approach the homoclinic orbit of the origin, where the branch ends with the period
//! growing without bound; the rho of given periods checked against AUTO-07p.
//! `cargo run -p continuation --example lor_homoclinic` (also run by `cargo test`).
use continuation::branch::{Continuation, ContinuationParams, Event, SpecialKind, StopReason};
use continuation::periodic::{
    HopfKind, HopfStartOptions, PeriodicOrbitProblem, ShootingOptions, start_at_hopf,
};
use continuation::test_problems::Lorenz;
use continuation::{Error, HopfOptions, locate_hopf};

fn main() -> Result<(), Error> {
    let field = Lorenz {
        sigma: 10.0,
        beta: 8.0 / 3.0,
    };
    let hopf = locate_hopf(
        &field,
        &field.c_plus(20.0),
        20.0,
        30.0,
        &HopfOptions::default(),
    )?;
    println!(
        "Hopf point: rho = {:.12}, period {:.12}",
        hopf.p, hopf.period
    );
    assert!((hopf.p - field.hopf_rho()).abs() < 1e-10, "{}", hopf.p);
    // Orbits that pass close to the saddle at the origin (its unstable eigenvalue 11.8)
    // stretch perturbations by e^(11.8 t): eight shooting segments keep each one's
    // sensitivity, and so its Newton residual's floor, small.
    let segments = 8;
    let opts = ShootingOptions {
        segments,
        ..Default::default()
    };
    let mut orbits = PeriodicOrbitProblem::new(&field, opts, None)?;
    let start = start_at_hopf(&mut orbits, &hopf, &HopfStartOptions::default())?;
    assert_eq!(start.kind, HopfKind::Subcritical);
    let params = ContinuationParams {
        p_min: 10.0,
        p_max: 30.0,
        ds_max: 1.0,
        max_steps: 500,
        ..Default::default()
    };
    let n = 3 * segments; // the unknowns: the segments' starts, then the period
    let mut cont = Continuation::new(&mut orbits, params)?;
    // User points: where the period is 1, 2 and 5 (AUTO-07p's UZR on PAR(11)).
    let periods = [1.0, 2.0, 5.0];
    for t in periods {
        cont.add_test(move |y: &[f64], _: &[f64], _: Option<&_>| y[n] - t);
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
            "{:?} at rho = {:.10}, period {:.10}",
            sp.kind,
            sp.p,
            sp.period.unwrap()
        );
    }
    println!("{} orbits, stop {stop:?}", branch.points.len());
    // AUTO-07p (NTST 200 and 400, EPSL = EPSU = 1e-10): rho = 18.382095934 at period 1,
    // 14.25866019 at 2, 13.926668415 at 5; it goes on to periods of 6e7 at rho =
    // 13.92656 (13.926557408 at period 10), where the homoclinic orbit lies.
    let auto = [18.382095934, 14.25866019, 13.926668415];
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [0, 1, 2].map(SpecialKind::User));
    for (sp, rho) in branch.special_points.iter().zip(auto) {
        assert!((sp.p / rho - 1.0).abs() < 1e-9, "{} {rho}", sp.p);
    }
    let StopReason::Homoclinic { p, period } = stop else {
        panic!("{stop:?}");
    };
    assert!(
        period > 5.0 && (p / 13.926557408 - 1.0).abs() < 1e-6,
        "{p} {period}"
    );
    assert!(branch.unconfirmed.is_empty(), "{:?}", branch.unconfirmed);
    // The last orbit's multipliers spread over 70 orders of magnitude; their product is
    // Liouville's exp(-(sigma + 1 + beta) T) (the divergence is constant).
    let last = branch.points.last().expect("points");
    let m = &last.spectrum.as_ref().expect("multipliers").values;
    let log_product: f64 = m.iter().map(|z| z.norm().ln()).sum();
    let liouville = -(field.sigma + 1.0 + field.beta) * period;
    let moduli: Vec<String> = m.iter().map(|z| format!("{:.3e}", z.norm())).collect();
    println!(
        "|multipliers| {}, log of their product {log_product:.9}, Liouville {liouville:.9}",
        moduli.join(" ")
    );
    assert!((log_product / liouville - 1.0).abs() < 1e-6);
    Ok(())
}
