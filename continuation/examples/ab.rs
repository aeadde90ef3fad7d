//! AUTO-07p's demo `ab` (the A -> B reaction of Uppal, Ray and Poore) with B = 14,
//! beta = 3, parameter D: the Hopf point, the periodic branch through its fold of cycles
//! to the second Hopf point where it ends, checked against AUTO-07p and the closed forms.
//! `cargo run -p continuation --example ab` (also run by `cargo test`).
use continuation::branch::{ContinuationParams, SpecialKind, StopReason, continuation};
use continuation::periodic::{
    HopfStartOptions, PeriodicOrbitProblem, is_fold_pair, start_at_hopf, unit_pair_distances,
};
use continuation::test_problems::AbReaction;
use continuation::{Error, HopfOptions, locate_hopf};

fn main() -> Result<(), Error> {
    let field = AbReaction { b: 14.0, beta: 3.0 };
    let hopf = locate_hopf(&field, &[0.0, 0.0], 0.0, 0.2, &HopfOptions::default())?;
    println!("Hopf point: D = {:.14}, omega = {:.12}", hopf.p, hopf.omega);
    // The closed form's Hopf point (trace zero, determinant positive).
    assert!((hopf.p - 0.16504204532356).abs() < 1e-12, "{}", hopf.p);
    let mut orbits = PeriodicOrbitProblem::new(&field, Default::default(), None)?;
    let start = start_at_hopf(&mut orbits, &hopf, &HopfStartOptions::default())?;
    let params = ContinuationParams {
        p_min: 0.1,
        p_max: 0.4,
        ds_max: 0.05,
        max_steps: 400,
        ..Default::default()
    };
    let dir = Some(&start.direction);
    let branch = continuation(&mut orbits, &start.u, start.p, dir, params, &mut |_| {})?;
    for sp in &branch.special_points {
        let period = sp
            .period
            .expect("a special point of periodic orbits has a period");
        println!("{:?} at D = {:.12}, period {:.10}", sp.kind, sp.p, period);
    }
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(
        kinds,
        [SpecialKind::Fold, SpecialKind::Hopf],
        "no false turn"
    );
    assert!(branch.unconfirmed.is_empty(), "{:?}", branch.unconfirmed);
    // AUTO-07p (NTST 100 and 200): the fold of cycles at 0.16169612890, period
    // 7.1137549299; its two multipliers at +1.
    let fold = &branch.special_points[0];
    let m = &fold.spectrum.as_ref().expect("multipliers").values;
    let [mean, second] = unit_pair_distances(m);
    println!(
        "  the fold's two multipliers closest to +1: mean {mean:.1e}, second {second:.1e} from it"
    );
    assert!(is_fold_pair([mean, second]), "{m:?}");
    assert!((fold.p / 0.16169612890 - 1.0).abs() < 1e-9, "{}", fold.p);
    assert!((fold.period.unwrap() / 7.1137549299 - 1.0).abs() < 1e-9);
    // Past the fold the branch climbs to the second Hopf point, where its orbits
    // collapse onto the equilibrium: it ends there (closed form 0.336550498888, with
    // the period 2 pi / omega of the equilibrium's critical pair).
    let after = fold.after + 1;
    assert!(branch.points[after..].windows(2).all(|w| w[1].p > w[0].p));
    assert_eq!(branch.stop_reason, StopReason::EndPoint);
    let end = &branch.special_points[1];
    let second_hopf = field.d_at(field.hopf_u1()[1]);
    assert!(
        (end.p - second_hopf).abs() < 1e-10,
        "{} {second_hopf}",
        end.p
    );
    let last = branch.points.last().expect("points");
    println!(
        "{} orbits, stop {:?}, the last at D = {:.6}",
        branch.points.len(),
        branch.stop_reason,
        last.p
    );
    Ok(())
}
