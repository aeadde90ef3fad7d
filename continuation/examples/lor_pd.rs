//! AUTO-07p's demo `lor`, first run: the Lorenz system (sigma = 10, beta = 8/3) from the
//! demo's periodic orbit at rho = 280 (its data file `lor.dat`: one point and the
//! period) down in rho to 200, through a period doubling, checked against AUTO-07p.
//! `cargo run -p continuation --example lor_pd` (also run by `cargo test`).
use continuation::branch::{ContinuationParams, SpecialKind, StopReason, continuation};
use continuation::periodic::{PeriodicOrbitProblem, ShootingOptions};
use continuation::test_problems::Lorenz;
use continuation::{Error, NewtonOptions};
use nalgebra::DVector;

fn main() -> Result<(), Error> {
    let field = Lorenz {
        sigma: 10.0,
        beta: 8.0 / 3.0,
    };
    // The orbit's size: z reaches 360, x 42.
    let opts = ShootingOptions {
        state_scales: vec![10.0, 10.0, 100.0],
        ..Default::default()
    };
    let mut orbits = PeriodicOrbitProblem::new(&field, opts, None)?;
    let mut u = orbits.initial_unknowns(&[-4.0674614, -24.183805, 219.00338], 0.4332, 280.0)?;
    orbits.solve(&mut u, 280.0, &NewtonOptions::default())?;
    let params = ContinuationParams {
        p_min: 200.0,
        p_max: 281.0,
        ds: 1.0,
        ds_max: 5.0,
        param_scale: 10.0,
        ..Default::default()
    };
    let down = DVector::from_fn(u.len() + 1, |i, _| if i == u.len() { -1.0 } else { 0.0 });
    let branch = continuation(&mut orbits, &u, 280.0, Some(&down), params, &mut |_| {})?;
    for sp in &branch.special_points {
        let m = &sp.spectrum.as_ref().expect("multipliers").values;
        println!(
            "{:?} at rho = {:.10}, period {:.10}, multipliers {m:.4?}",
            sp.kind,
            sp.p,
            sp.period.unwrap()
        );
    }
    println!(
        "{} orbits, stop {:?}",
        branch.points.len(),
        branch.stop_reason
    );
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::PeriodDoubling]);
    assert!(branch.unconfirmed.is_empty(), "{:?}", branch.unconfirmed);
    assert_eq!(branch.stop_reason, StopReason::ParameterBound);
    // AUTO-07p (NTST 200 and 400, EPSL = EPSU = 1e-10): PD at rho = 229.40670855,
    // period 0.48086682032.
    let pd = &branch.special_points[0];
    assert!((pd.p / 229.40670855 - 1.0).abs() < 1e-9, "{}", pd.p);
    assert!((pd.period.unwrap() / 0.48086682032 - 1.0).abs() < 1e-9);
    Ok(())
}
