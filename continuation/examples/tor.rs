//! AUTO-07p's demo `tor` (Freire, Rodriguez-Luis, Gamero and Ponce's electronic circuit),
//! parameter rn, the others at the demo's values:
//!   x' = (-(be + rn) x + be y - a3 x^3 + b3 (y - x)^3) / r,
//!   y' = be x - (be + ga) y - z - b3 (y - x)^3,   z' = y.
//! The field is odd, so the periodic orbits born at the Hopf point of the origin are
//! symmetric (x(t + T/2) = -x(t)) and shot over half a period. Their branch snakes
//! through folds and symmetry breakings toward a homoclinic orbit; the asymmetric branch
//! born at the first symmetry breaking has a torus (Neimark-Sacker) bifurcation and a
//! period doubling. All checked against AUTO-07p.
//! `cargo run -p continuation --example tor` (also run by `cargo test`).
use continuation::branch::{ContinuationParams, SpecialKind, StopReason, continuation};
use continuation::periodic::{
    HopfStartOptions, PeriodicOrbitProblem, ShootingOptions, start_at_hopf,
    switch_at_symmetry_breaking,
};
use continuation::{Error, HopfOptions, NewtonOptions, VectorField, locate_hopf};
use nalgebra::DMatrix;

const BE: f64 = 0.5;
const GA: f64 = -0.6;
const R: f64 = 0.6;
const A3: f64 = 0.328578;
const B3: f64 = 0.933578;

struct Circuit;

impl VectorField for Circuit {
    fn dim(&self) -> usize {
        3
    }
    fn eval(&self, u: &[f64], rn: f64, f: &mut [f64]) {
        let (x, y, z) = (u[0], u[1], u[2]);
        let c = B3 * (y - x).powi(3);
        f[0] = (-(BE + rn) * x + BE * y - A3 * x.powi(3) + c) / R;
        f[1] = BE * x - (BE + GA) * y - z - c;
        f[2] = y;
    }
    fn jacobian(&self, u: &[f64], rn: f64, j: &mut DMatrix<f64>) {
        let (x, y) = (u[0], u[1]);
        let d = 3.0 * B3 * (y - x).powi(2);
        j.copy_from_slice(&[
            (-(BE + rn) - 3.0 * A3 * x * x - d) / R,
            BE + d,
            0.0,
            (BE + d) / R,
            -(BE + GA) - d,
            1.0,
            0.0,
            -1.0,
            0.0,
        ]);
    }
    fn dfdp(&self, u: &[f64], _rn: f64, fp: &mut [f64]) {
        fp.copy_from_slice(&[-u[0] / R, 0.0, 0.0]);
    }
}

fn main() -> Result<(), Error> {
    let hopf = locate_hopf(&Circuit, &[0.0; 3], -0.9, -0.4, &HopfOptions::default())?;
    println!(
        "Hopf point: rn = {:.11}, period {:.10}",
        hopf.p, hopf.period
    );
    // The closed form: at the origin the Jacobian [[a, b, 0], [c, d, -1], [0, 1, 0]]
    // (a = -(be + rn) / r) has trace t = a + d, principal minors m = a d - b c + 1 and
    // determinant a; a pair crosses the imaginary axis where t m = a, the smaller root of
    // d a^2 + (d^2 - b c) a + d (1 - b c) = 0. AUTO-07p's HB: rn = -0.58933647376.
    let (b, c, d) = (BE / R, BE, -(BE + GA));
    let q = d * d - b * c;
    let a = (-q - (q * q - 4.0 * d * d * (1.0 - b * c)).sqrt()) / (2.0 * d);
    let rn_hopf = -a * R - BE;
    assert!((hopf.p - rn_hopf).abs() < 1e-12, "{} {rn_hopf}", hopf.p);
    assert!((hopf.p / -0.58933647376 - 1.0).abs() < 1e-8, "{}", hopf.p);
    // The symmetric branch snakes toward a homoclinic orbit, its period growing by 10 from
    // fold to fold; it is followed up to the period 45 (AUTO-07p's own run ends at its
    // step budget there, with period 107).
    let odd = -DMatrix::<f64>::identity(3, 3);
    let opts = ShootingOptions {
        period_max: Some(45.0),
        ..Default::default()
    };
    let mut symmetric = PeriodicOrbitProblem::new(&Circuit, opts, Some(odd))?;
    let start = start_at_hopf(&mut symmetric, &hopf, &HopfStartOptions::default())?;
    let params = ContinuationParams {
        p_min: -0.9,
        p_max: -0.4,
        ds_max: 0.5,
        max_steps: 200,
        ..Default::default()
    };
    let dir = Some(&start.direction);
    let branch = continuation(
        &mut symmetric,
        &start.u,
        start.p,
        dir,
        params.clone(),
        &mut |_| {},
    )?;
    report("symmetric orbits", &branch.special_points);
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    let pair = [SpecialKind::Fold, SpecialKind::SymmetryBreaking];
    assert_eq!(kinds, pair.repeat(4));
    assert!(matches!(branch.stop_reason, StopReason::PeriodBound { .. }));
    assert!(branch.unconfirmed.is_empty(), "{:?}", branch.unconfirmed);
    // AUTO-07p's later LPs at NTST 100 and 200 (EPSL = EPSU = 1e-10): rn the same to 11
    // digits, the periods 19.415681413 and 19.415681454, 29.372974469 and 29.37297508,
    // 39.366380076 (NTST 100): AUTO's own periods differ by 2e-8 there.
    let later_folds = [
        (-0.83251414538, 19.415681413),
        (-0.78759031103, 29.372974469),
        (-0.79989917416, 39.366380076),
    ];
    for (k, (rn, period)) in later_folds.into_iter().enumerate() {
        let fold = &branch.special_points[2 * k + 2];
        assert!((fold.p / rn - 1.0).abs() < 1e-9, "{} {rn}", fold.p);
        assert!((fold.period.unwrap() / period - 1.0).abs() < 1e-7);
    }
    // AUTO-07p (NTST 50 to 200, EPSL = EPSU = 1e-10): LP at rn = -0.58433477187, period
    // 8.4264729202. Its BP is located only to its EPSS: -0.58702918929, period
    // 8.6896809448 at NTST 50 and 100 with EPSL = EPSU = 1e-9 and the default EPSS
    // 1e-5 (-0.58702900346 at NTST 25 and EPSL = 1e-7; with EPSS = 1e-9 AUTO finds no
    // BP). The symmetry breaking is checked against it to 1e-6 in rn, to 1e-5 in the
    // period (which changes 53 times as fast as rn there: AUTO's 3.7e-7 in rn are 1.3e-6
    // in the period), and by its own definition: a real eigenvalue of the half-period
    // map at -1.
    let (fold, sb) = (&branch.special_points[0], &branch.special_points[1]);
    assert!((fold.p / -0.58433477187 - 1.0).abs() < 1e-9, "{}", fold.p);
    assert!((fold.period.unwrap() / 8.4264729202 - 1.0).abs() < 1e-9);
    assert!((sb.p / -0.58702918929 - 1.0).abs() < 1e-6, "{}", sb.p);
    assert!((sb.period.unwrap() / 8.6896809448 - 1.0).abs() < 1e-5);
    let half = sb
        .spectrum
        .as_ref()
        .and_then(|s| s.half_period.clone())
        .expect("half-period map");
    assert!(half.iter().any(|l| (l + 1.0).norm() < 1e-7), "{half:?}");

    // The asymmetric branch, shot over the whole period.
    let mut full = PeriodicOrbitProblem::new(&Circuit, Default::default(), None)?;
    let switched = switch_at_symmetry_breaking(
        &mut symmetric,
        sb,
        &mut full,
        0.05,
        &NewtonOptions::default(),
    )?;
    let params = ContinuationParams {
        p_min: -0.7,
        ds_max: 0.05,
        max_steps: 60,
        ..params
    };
    let dir = Some(&switched.direction);
    let asymmetric = continuation(&mut full, &switched.u, switched.p, dir, params, &mut |_| {})?;
    report("asymmetric orbits", &asymmetric.special_points);
    let kinds: Vec<SpecialKind> = asymmetric.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(
        kinds,
        [SpecialKind::NeimarkSacker, SpecialKind::PeriodDoubling]
    );
    // AUTO-07p (NTST 100 and 200, EPSL = EPSU = 1e-11, EPSS = 1e-10): TR at rn =
    // -0.59165019503, period 8.7941517463; PD at -0.61495522114, period 9.2663033205.
    let (tr, pd) = (&asymmetric.special_points[0], &asymmetric.special_points[1]);
    assert!((tr.p / -0.59165019503 - 1.0).abs() < 1e-9, "{}", tr.p);
    assert!((tr.period.unwrap() / 8.7941517463 - 1.0).abs() < 1e-9);
    assert!((pd.p / -0.61495522114 - 1.0).abs() < 1e-9, "{}", pd.p);
    assert!((pd.period.unwrap() / 9.2663033205 - 1.0).abs() < 1e-9);
    assert!(
        asymmetric.unconfirmed.is_empty(),
        "{:?}",
        asymmetric.unconfirmed
    );
    Ok(())
}

fn report(what: &str, special: &[continuation::branch::SpecialPoint]) {
    println!("{what}:");
    for sp in special {
        println!(
            "  {:?} at rn = {:.11}, period {:.10}",
            sp.kind,
            sp.p,
            sp.period.unwrap()
        );
    }
}
