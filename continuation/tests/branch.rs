//! Pseudo-arclength continuation and special-point location on problems whose branches
//! and special points are known in closed form.

use continuation::Result;
use continuation::branch::{
    ContinuationParams, ContinuationProblem, SpecialKind, Spectrum, SpectrumKind, StopReason,
    continuation,
};
use nalgebra::{Complex, DMatrix, DVector};

/// R(u, p) = p - 1 + u^2 (u in R): a parabola with its fold at p = 1, u = 0.
struct Parabola;
impl ContinuationProblem for Parabola {
    fn dim(&self) -> usize {
        1
    }
    fn residual_jacobian(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        r: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<()> {
        r[0] = p - 1.0 + u[0] * u[0];
        j[(0, 0)] = 2.0 * u[0];
        j[(0, 1)] = 1.0;
        Ok(())
    }
}

#[test]
fn fold_of_a_parabola_is_located_to_tolerance() {
    let u0 = DVector::from_vec(vec![-0.8]);
    let p0 = 1.0 - 0.64;
    let params = ContinuationParams {
        ds: 0.1,
        max_steps: 60,
        p_min: 0.0,
        ..Default::default()
    };
    let branch = continuation(&mut Parabola, &u0, p0, None, params, &mut |_| {}).unwrap();
    let folds: Vec<_> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Fold)
        .collect();
    assert_eq!(folds.len(), 1, "{:?}", branch.special_points);
    assert!((folds[0].p - 1.0).abs() < 1e-10, "fold at {}", folds[0].p);
    assert!(folds[0].u[0].abs() < 1e-5);
    // the branch went round the fold and came back down to p_min
    assert_eq!(branch.stop_reason, StopReason::ParameterBound);
    assert!(branch.points.last().unwrap().u[0] > 0.9);
    // every point is on the parabola
    for pt in &branch.points {
        assert!((pt.p - 1.0 + pt.u[0] * pt.u[0]).abs() < 1e-10);
    }
}

/// u = p on a line; the spectrum is a prescribed function of p with a Hopf pair
/// (p - 2.5) +- i (eigenvalues) or, for multipliers, a real multiplier -(0.5 + 0.3 p)
/// (period doubling at p = 5/3) and a pair (0.8 + 0.1 p) e^{+-i} (Neimark-Sacker at p = 2).
struct Prescribed(SpectrumKind);
impl ContinuationProblem for Prescribed {
    fn dim(&self) -> usize {
        1
    }
    fn residual_jacobian(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        r: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<()> {
        r[0] = u[0] - p;
        j[(0, 0)] = 1.0;
        j[(0, 1)] = -1.0;
        Ok(())
    }
    fn spectrum(&mut self, _u: &DVector<f64>, p: f64) -> Result<Option<Spectrum>> {
        let values = match self.0 {
            SpectrumKind::Eigenvalues => vec![
                Complex::new(p - 2.5, 1.0),
                Complex::new(p - 2.5, -1.0),
                Complex::new(-3.0, 0.0),
            ],
            SpectrumKind::Multipliers => {
                let r = 0.8 + 0.1 * p;
                vec![
                    Complex::new(1.0, 0.0),
                    Complex::new(-(0.5 + 0.3 * p), 0.0),
                    Complex::from_polar(r, 1.0),
                    Complex::from_polar(r, -1.0),
                ]
            }
        };
        Ok(Some(Spectrum {
            kind: self.0,
            values,
        }))
    }
}

fn special(kind: SpectrumKind) -> Vec<(SpecialKind, f64)> {
    let params = ContinuationParams {
        ds: 0.13,
        ds_max: 0.13,
        p_max: 3.0,
        ..Default::default()
    };
    let u0 = DVector::from_vec(vec![0.0]);
    let b = continuation(&mut Prescribed(kind), &u0, 0.0, None, params, &mut |_| {}).unwrap();
    b.special_points.iter().map(|s| (s.kind, s.p)).collect()
}

#[test]
fn hopf_of_equilibria_is_detected_and_located() {
    let found = special(SpectrumKind::Eigenvalues);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].0, SpecialKind::Hopf);
    assert!((found[0].1 - 2.5).abs() < 1e-10);
}

#[test]
fn period_doubling_and_neimark_sacker_are_detected_and_located() {
    let found = special(SpectrumKind::Multipliers);
    assert_eq!(found.len(), 2, "{found:?}");
    assert_eq!(found[0].0, SpecialKind::PeriodDoubling);
    assert!((found[0].1 - 5.0 / 3.0).abs() < 1e-10, "{}", found[0].1);
    assert_eq!(found[1].0, SpecialKind::NeimarkSacker);
    assert!((found[1].1 - 2.0).abs() < 1e-10, "{}", found[1].1);
}

#[test]
fn bad_step_settings_are_rejected() {
    let u0 = DVector::from_vec(vec![0.0]);
    let params = ContinuationParams {
        ds: 1.0,
        ds_max: 0.5,
        ..Default::default()
    };
    assert!(continuation(&mut Parabola, &u0, 1.0, None, params, &mut |_| {}).is_err());
}
