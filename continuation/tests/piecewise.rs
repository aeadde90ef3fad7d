//! The integrator on a piecewise-smooth field: steps on one piece at a time, landing on
//! the switching surfaces, against a closed-form solution and transition matrix.

use continuation::flow::{FieldOde, VariationalOde};
use continuation::{Dop853, IntegratorOptions, Ode, Piece, VectorField};
use nalgebra::DMatrix;

/// A particle in free flight that meets a wall spring at x = 1:
/// x'' = 0 for x < 1, x'' = -k (x - 1) for x >= 1, with the stiffness k as parameter.
/// The force is continuous at the wall and its derivative jumps from 0 to -k: the kind of
/// kink the bogie's flange law has at the clearance.
struct Wall;

impl Wall {
    fn eval_in(contact: bool, x: &[f64], k: f64, f: &mut [f64]) {
        f[0] = x[1];
        f[1] = if contact { -k * (x[0] - 1.0) } else { 0.0 };
    }
    fn derivatives_in(contact: bool, x: &[f64], k: f64, jac: &mut DMatrix<f64>, fp: &mut [f64]) {
        jac.fill(0.0);
        jac[(0, 1)] = 1.0;
        if contact {
            jac[(1, 0)] = -k;
        }
        fp[0] = 0.0;
        fp[1] = if contact { -(x[0] - 1.0) } else { 0.0 };
    }
}

impl VectorField for Wall {
    fn dim(&self) -> usize {
        2
    }
    fn eval(&self, x: &[f64], k: f64, f: &mut [f64]) {
        Self::eval_in(x[0] >= 1.0, x, k, f)
    }
    fn jacobian(&self, x: &[f64], k: f64, jac: &mut DMatrix<f64>) {
        Self::derivatives_in(x[0] >= 1.0, x, k, jac, &mut [0.0; 2])
    }
    fn dfdp(&self, x: &[f64], k: f64, fp: &mut [f64]) {
        let mut jac = DMatrix::zeros(2, 2);
        Self::derivatives_in(x[0] >= 1.0, x, k, &mut jac, fp)
    }
    fn switching_count(&self) -> usize {
        1
    }
    fn switching(&self, x: &[f64], _k: f64, s: &mut [f64]) {
        s[0] = x[0] - 1.0;
    }
    fn eval_on(&self, piece: Piece, x: &[f64], k: f64, f: &mut [f64]) {
        Self::eval_in(piece.side(0), x, k, f)
    }
    fn eval_with_derivatives_on(
        &self,
        piece: Piece,
        x: &[f64],
        k: f64,
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
        fp: &mut [f64],
    ) {
        Self::eval_in(piece.side(0), x, k, f);
        Self::derivatives_in(piece.side(0), x, k, jac, fp);
    }
}

const K: f64 = 400.0;

/// From x = 0 at speed 1: the wall at t = 1, half a period pi / omega in the spring
/// (omega = sqrt(k)), back at the wall at speed -1, then one more time unit of flight.
fn end_time() -> f64 {
    2.0 + std::f64::consts::PI / K.sqrt()
}

fn options(piecewise: bool) -> IntegratorOptions {
    IntegratorOptions {
        piecewise,
        ..IntegratorOptions::with_tolerances(1e-10, 1e-12)
    }
}

/// The state at the end is (0, -1); the transition matrix is the product of the pieces'
/// (the force is continuous, so no saltation term): flight, half a turn of the spring
/// (-I), flight: -[[1, 2], [0, 1]]; and dx/dk = -d(pi / sqrt(k))/dk = -pi / (2 k^1.5)
/// (a stiffer wall returns the particle earlier), dv/dk = 0. Tolerances: 1e-8, a
/// hundred times the integrator's.
#[test]
fn a_wall_spring_is_integrated_piece_by_piece_to_its_closed_form() {
    let mut ode = VariationalOde::new(Wall, K);
    let y0 = ode.initial_value(&[0.0, 1.0]);
    let mut integrator = Dop853::new(options(true));
    let y = integrator
        .integrate(&mut ode, 0.0, &y0, end_time())
        .unwrap();
    let expected = [
        0.0,
        -1.0,
        -1.0,
        0.0,
        -2.0,
        -1.0,
        -std::f64::consts::PI / (2.0 * K.powf(1.5)),
        0.0,
    ];
    for (i, (a, b)) in y.iter().zip(&expected).enumerate() {
        assert!((a - b).abs() < 1e-8, "component {i}: {a} against {b}");
    }
    let stats = integrator.stats();
    assert_eq!(stats.landings, 2, "{stats:?}");
    // Backwards in time from the end state: the same two landings, back to the start.
    let mut back = Dop853::new(options(true));
    let x0 = back
        .integrate(&mut FieldOde::new(Wall, K), end_time(), &[0.0, -1.0], 0.0)
        .unwrap();
    assert!(x0[0].abs() < 1e-9 && (x0[1] - 1.0).abs() < 1e-9, "{x0:?}");
    assert_eq!(back.stats().landings, 2);

    // The same flow with the kinks left to the step size control: as accurate at these
    // tolerances, and more expensive.
    let mut smooth = Dop853::new(options(false));
    let ys = smooth.integrate(&mut ode, 0.0, &y0, end_time()).unwrap();
    for (a, b) in ys.iter().zip(&expected) {
        assert!((a - b).abs() < 1e-7, "{a} against {b}");
    }
    let s = smooth.stats();
    assert_eq!(s.landings, 0);
    assert!(
        stats.evaluations * 3 < s.evaluations,
        "piecewise {stats:?} against smooth {s:?}"
    );
}

/// A start on the surface: moving into the wall (the start's own piece, s = 0 counts as
/// the wall's side) and moving away from it (the start's piece is the one the solution
/// leaves at once, and the integrator takes the other). Both are exact in closed form.
#[test]
fn a_start_on_the_surface_goes_on_the_side_it_moves_to() {
    let omega = K.sqrt();
    let mut ode = FieldOde::new(Wall, K);
    let mut integrator = Dop853::new(options(true));
    // Into the wall: x = 1 + sin(omega t) / omega until t = pi / omega.
    let t = 0.5 * std::f64::consts::PI / omega;
    let y = integrator.integrate(&mut ode, 0.0, &[1.0, 1.0], t).unwrap();
    assert!((y[0] - (1.0 + 1.0 / omega)).abs() < 1e-10, "{y:?}");
    assert!(y[1].abs() < 1e-9, "{y:?}");
    // Away from the wall: free flight at speed -1.
    let y = integrator
        .integrate(&mut ode, 0.0, &[1.0, -1.0], 0.5)
        .unwrap();
    assert!(
        (y[0] - 0.5).abs() < 1e-12 && (y[1] + 1.0).abs() < 1e-12,
        "{y:?}"
    );
    assert_eq!(integrator.stats().landings, 0);
}

/// The dense output of a step that landed on the surface interpolates the piece the
/// step evaluated: the free flight's straight line up to the wall, x = t.
#[test]
fn the_dense_output_of_a_landing_step_is_its_own_piece() {
    let mut ode = FieldOde::new(Wall, K);
    let mut integrator = Dop853::new(options(true));
    integrator.start(&mut ode, 0.0, &[0.0, 1.0], 3.0).unwrap();
    while integrator.stats().landings == 0 {
        integrator.step(&mut ode, 3.0).unwrap();
    }
    assert!(
        (integrator.t() - 1.0).abs() < 1e-12,
        "landed at {}",
        integrator.t()
    );
    let (t0, t1) = (integrator.t_prev(), integrator.t());
    let mut y = [0.0; 2];
    for theta in [0.1, 0.5, 0.9, 1.0] {
        let t = t0 + theta * (t1 - t0);
        integrator.dense(&mut ode, t, &mut y);
        assert!(
            (y[0] - t).abs() < 1e-12 && (y[1] - 1.0).abs() < 1e-12,
            "{t}: {y:?}"
        );
    }
    // The next step is in the wall: x = 1 + sin(omega (t - 1)) / omega.
    let t = integrator.step(&mut ode, 3.0).unwrap();
    let omega = K.sqrt();
    let x = 1.0 + (omega * (t - 1.0)).sin() / omega;
    assert!(
        (integrator.y()[0] - x).abs() < 1e-10,
        "{:?} against {x}",
        integrator.y()
    );
}

/// A field without switching functions is integrated as before: no piece is set.
#[test]
fn a_smooth_field_has_no_pieces() {
    let ode = FieldOde::new(continuation::test_problems::Brusselator { a: 1.0 }, 3.0);
    assert_eq!(ode.switching_count(), 0);
}

/// A relay, x' = -1 for x >= 0 and +1 for x < 0: the field jumps at x = 0 and the
/// solution slides on the surface, where a step on either piece ends on the other. The
/// integrator lands on x = 0 at t = 0.5 and then stops with an explicit error naming
/// the surface, not with a state chattering about it.
struct Relay;

impl VectorField for Relay {
    fn dim(&self) -> usize {
        1
    }
    fn eval(&self, x: &[f64], _p: f64, f: &mut [f64]) {
        f[0] = if x[0] >= 0.0 { -1.0 } else { 1.0 };
    }
    fn jacobian(&self, _x: &[f64], _p: f64, jac: &mut DMatrix<f64>) {
        jac[(0, 0)] = 0.0;
    }
    fn dfdp(&self, _x: &[f64], _p: f64, fp: &mut [f64]) {
        fp[0] = 0.0;
    }
    fn switching_count(&self) -> usize {
        1
    }
    fn switching(&self, x: &[f64], _p: f64, s: &mut [f64]) {
        s[0] = x[0];
    }
    fn eval_on(&self, piece: Piece, _x: &[f64], _p: f64, f: &mut [f64]) {
        f[0] = if piece.side(0) { -1.0 } else { 1.0 };
    }
}

#[test]
fn a_sliding_motion_is_an_explicit_failure() {
    let mut ode = FieldOde::new(Relay, 0.0);
    let mut integrator = Dop853::new(options(true));
    let err = integrator
        .integrate(&mut ode, 0.0, &[0.5], 2.0)
        .expect_err("a sliding motion has no piece to go on with");
    assert!(
        (integrator.t() - 0.5).abs() < 1e-12,
        "stuck at t = {}",
        integrator.t()
    );
    assert!(
        matches!(
            err,
            continuation::Error::Integration(
                continuation::error::IntegrationError::StuckOnSurface { surface: 0, .. }
            )
        ),
        "{err}"
    );
}
