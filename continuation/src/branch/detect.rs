//! Test functions for special points detected from the spectrum: a count that changes
//! between two points says that something crossed; a continuous value whose zero is the
//! crossing locates it.

use super::data::SpecialKind;
use super::problem::{Spectrum, SpectrumKind};
use crate::eigen::is_real;

/// A spectral test function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectralTest {
    /// Equilibria: a complex pair on the imaginary axis.
    Hopf,
    /// Periodic orbits: a real multiplier at -1.
    PeriodDoubling,
    /// Periodic orbits: a complex pair of multipliers on the unit circle.
    NeimarkSacker,
}

/// The tests that apply to a kind of spectrum.
pub fn spectral_tests(kind: SpectrumKind) -> &'static [SpectralTest] {
    match kind {
        SpectrumKind::Eigenvalues => &[SpectralTest::Hopf],
        SpectrumKind::Multipliers => &[SpectralTest::PeriodDoubling, SpectralTest::NeimarkSacker],
    }
}

impl SpectralTest {
    /// The kind of special point this test finds.
    pub fn kind(self) -> SpecialKind {
        match self {
            SpectralTest::Hopf => SpecialKind::Hopf,
            SpectralTest::PeriodDoubling => SpecialKind::PeriodDoubling,
            SpectralTest::NeimarkSacker => SpecialKind::NeimarkSacker,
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
                .filter(|m| !is_real(m) && m.norm() > 1.0)
                .count(),
        }
    }

    /// A continuous value that changes sign at the crossing: the signed distance of the
    /// critical value from the stability boundary (NaN when there is no candidate).
    pub fn value(self, s: &Spectrum) -> f64 {
        let values = s.nontrivial();
        let pick = |it: &mut dyn Iterator<Item = f64>| {
            it.min_by(|a, b| a.abs().total_cmp(&b.abs()))
                .unwrap_or(f64::NAN)
        };
        match self {
            SpectralTest::Hopf => pick(&mut values.iter().filter(|l| !is_real(l)).map(|l| l.re)),
            SpectralTest::PeriodDoubling => pick(
                &mut values
                    .iter()
                    .filter(|m| is_real(m) && m.re < 0.0)
                    .map(|m| -m.re - 1.0),
            ),
            SpectralTest::NeimarkSacker => pick(
                &mut values
                    .iter()
                    .filter(|m| !is_real(m))
                    .map(|m| m.norm() - 1.0),
            ),
        }
    }
}
