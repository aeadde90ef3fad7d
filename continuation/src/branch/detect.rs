//! Test functions for special points detected from the spectrum: a count that changes
//! between two points says that something crossed; a continuous value whose zero is the
//! crossing locates it.

use super::data::SpecialKind;
use super::problem::{Spectrum, SpectrumKind};
use crate::eigen::is_real;

/// Complex multipliers closer than this to +1 are not watched by the Neimark-Sacker
/// test: they are the two multipliers of a fold of cycles, a Jordan block at +1 that the
/// integration error e splits into 1 +- sqrt(e) i (1e-5 at e = 1e-10), not a torus
/// bifurcation (whose angle would make the period ratio thousands): an orbit of a fine
/// trace next to a fold can show such a pair just outside the unit circle.
pub const JORDAN_PAIR_RADIUS: f64 = 1e-3;

fn torus_candidate(m: &nalgebra::Complex<f64>) -> bool {
    !is_real(m) && (m - 1.0).norm() >= JORDAN_PAIR_RADIUS
}

/// A located spectral special point is confirmed where its test function's value (the
/// distance of the critical eigenvalue's real part from zero, relative to the spectrum's
/// largest modulus when that exceeds 1, or of the critical multiplier's modulus from 1)
/// is at most this: Brent's method puts it within rounding of the zero, so a larger
/// value means the test jumped (its candidate changed, e.g. a complex pair became real)
/// rather than crossed.
pub const SPECTRAL_ZERO_TOL: f64 = 1e-6;

/// A spectral test function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectralTest {
    /// Equilibria: a complex pair on the imaginary axis.
    Hopf,
    /// Periodic orbits: a real multiplier at -1.
    PeriodDoubling,
    /// Periodic orbits: a complex pair of multipliers on the unit circle.
    NeimarkSacker,
    /// Symmetric periodic orbits: a real eigenvalue of the half-period map at -1.
    SymmetryBreaking,
}

/// The tests that apply to a kind of spectrum.
pub fn spectral_tests(kind: SpectrumKind) -> &'static [SpectralTest] {
    match kind {
        SpectrumKind::Eigenvalues => &[SpectralTest::Hopf],
        SpectrumKind::Multipliers => &[
            SpectralTest::PeriodDoubling,
            SpectralTest::NeimarkSacker,
            SpectralTest::SymmetryBreaking,
        ],
    }
}

impl SpectralTest {
    /// The kind of special point this test finds.
    pub fn kind(self) -> SpecialKind {
        match self {
            SpectralTest::Hopf => SpecialKind::Hopf,
            SpectralTest::PeriodDoubling => SpecialKind::PeriodDoubling,
            SpectralTest::NeimarkSacker => SpecialKind::NeimarkSacker,
            SpectralTest::SymmetryBreaking => SpecialKind::SymmetryBreaking,
        }
    }

    /// Whether `value`, this test's value at a located point of spectrum `s`, is a zero
    /// ([`SPECTRAL_ZERO_TOL`]), or why not.
    pub fn confirm(self, s: &Spectrum, value: f64) -> Result<(), String> {
        let scale = match self {
            SpectralTest::Hopf => s.values.iter().map(|l| l.norm()).fold(1.0, f64::max),
            _ => 1.0,
        };
        if value.abs() <= SPECTRAL_ZERO_TOL * scale {
            Ok(())
        } else {
            Err(format!(
                "its test function is {value:.2e} at the located point, not zero (tolerance {:.1e}): the test jumped without a crossing",
                SPECTRAL_ZERO_TOL * scale
            ))
        }
    }

    /// How many values lie on the unstable side of the crossing this test watches.
    pub fn count(self, s: &Spectrum) -> usize {
        let values = s.nontrivial();
        match self {
            SpectralTest::Hopf => values.iter().filter(|l| !is_real(l) && l.re > 0.0).count(),
            SpectralTest::PeriodDoubling => {
                values.iter().filter(|m| is_real(m) && m.re < -1.0).count()
            }
            SpectralTest::NeimarkSacker => values
                .iter()
                .filter(|m| torus_candidate(m) && m.norm() > 1.0)
                .count(),
            SpectralTest::SymmetryBreaking => half_period_nontrivial(s)
                .iter()
                .filter(|l| is_real(l) && l.re < -1.0)
                .count(),
        }
    }

    /// A continuous value that changes sign at the crossing: for Hopf and Neimark-Sacker
    /// points the signed distance of the critical value from the stability boundary (NaN
    /// when there is no candidate), for the crossings of -1 a product over all the
    /// values (`through_minus_one`).
    pub fn value(self, s: &Spectrum) -> f64 {
        let values = s.nontrivial();
        let pick = |it: &mut dyn Iterator<Item = f64>| {
            it.min_by(|a, b| a.abs().total_cmp(&b.abs()))
                .unwrap_or(f64::NAN)
        };
        match self {
            SpectralTest::Hopf => pick(&mut values.iter().filter(|l| !is_real(l)).map(|l| l.re)),
            SpectralTest::PeriodDoubling => through_minus_one(&values),
            SpectralTest::NeimarkSacker => pick(
                &mut values
                    .iter()
                    .filter(|m| torus_candidate(m))
                    .map(|m| m.norm() - 1.0),
            ),
            SpectralTest::SymmetryBreaking => through_minus_one(&half_period_nontrivial(s)),
        }
    }
}

/// -Re prod (m + 1) / (1 + |m|) over `values`: continuous in the values (a complex pair
/// contributes |m + 1|^2 / (1 + |m|)^2 > 0), zero exactly where one of them is -1, and
/// of the sign of the number of real values below -1 (positive when it is odd). Unlike
/// the distance of a real candidate from -1, it is defined where a complex pair meets
/// the negative real axis and splits within the step (AUTO-07p's `tor`: the pair at
/// -0.58 +- 0.42i becomes -1.15 and -0.41 in one step), so Brent's method finds the
/// crossing there too. Each factor is at most 1 in modulus.
fn through_minus_one(values: &[nalgebra::Complex<f64>]) -> f64 {
    let product = values
        .iter()
        .fold(nalgebra::Complex::new(1.0, 0.0), |acc, m| {
            acc * (m + 1.0) / (1.0 + m.norm())
        });
    -product.re
}

/// The half-period map's eigenvalues without the trivial one (the closest to +1);
/// empty for a spectrum without them.
fn half_period_nontrivial(s: &Spectrum) -> Vec<nalgebra::Complex<f64>> {
    let Some(half) = &s.half_period else {
        return Vec::new();
    };
    let trivial = super::problem::trivial_multiplier(half).map(|(i, _)| i);
    half.iter()
        .enumerate()
        .filter(|(i, _)| Some(*i) != trivial)
        .map(|(_, l)| *l)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    fn multipliers(values: Vec<Complex<f64>>) -> Spectrum {
        Spectrum {
            kind: SpectrumKind::Multipliers,
            values,
            trivial_defect: None,
            half_period: None,
        }
    }

    /// At a fold of cycles rounding splits the double multiplier at +1 into a complex
    /// pair, here just outside the unit circle: not a Neimark-Sacker candidate. A pair at
    /// angle 0.5 outside the circle is.
    #[test]
    fn a_split_fold_pair_is_no_torus_bifurcation() {
        let split = multipliers(vec![
            Complex::new(1.0 + 1e-7, 1e-5),
            Complex::new(1.0 + 1e-7, -1e-5),
            Complex::new(0.3, 0.0),
            Complex::from_polar(0.9, 0.5),
            Complex::from_polar(0.9, -0.5),
        ]);
        assert_eq!(SpectralTest::NeimarkSacker.count(&split), 0);
        assert!((SpectralTest::NeimarkSacker.value(&split) + 0.1).abs() < 1e-12);
        let torus = multipliers(vec![
            Complex::new(1.0, 0.0),
            Complex::from_polar(1.01, 0.5),
            Complex::from_polar(1.01, -0.5),
        ]);
        assert_eq!(SpectralTest::NeimarkSacker.count(&torus), 2);
    }
}
