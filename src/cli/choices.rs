//! The command line's names for the domain's choices (clap value enums), kept here so
//! that the domain types carry no CLI code.

use crate::studies::inputs::Preset;
use crate::studies::study::Method;

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// Stochastic collocation on the tensor Gauss-Hermite rule with order + 1 points per
    /// dimension, chaos of degree <= order in each variable.
    Scm,
    /// Smolyak sparse grid of level `order` (1-4) on the nested Genz-Keister rules, chaos
    /// by the sparse pseudo-spectral projection.
    Sparse,
    /// Monte Carlo with `samples` seeded pseudo-random points.
    Mc,
    /// Quasi-Monte Carlo: `scrambles` Owen-scrambled replicates of `samples` Sobol points
    /// (the plain sequence with `scrambles` 0).
    Qmc,
    /// The dimension-adaptive nested sparse grid, grown until its error estimate falls
    /// below `tolerance` (or `max-nodes` are spent).
    Adaptive,
    /// Multi-element collocation for wide inputs: elements split where v_NL's character
    /// changes (located by bisection), Gauss-Legendre in each element's own measure.
    MultiElement,
}

impl MethodArg {
    /// The engine's method; multi-element has none (it is its own study).
    pub fn engine(self) -> Result<Method, super::InputError> {
        Ok(match self {
            MethodArg::Scm => Method::Scm,
            MethodArg::Sparse => Method::Sparse,
            MethodArg::Mc => Method::Mc,
            MethodArg::Qmc => Method::Qmc,
            MethodArg::Adaptive => Method::Adaptive,
            MethodArg::MultiElement => {
                return Err(super::InputError(
                    "--method multi-element has no plan of nodes (it locates its boundaries as it goes): run `bifur uq --method multi-element` in one process".into(),
                ));
            }
        })
    }
}

/// `--preset`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PresetArg {
    /// The equation's k4 (D2) is the sum of two independent per-side springs (dampers),
    /// each with the printed distribution: mean 2 x, variance 2 x the printed ones.
    IndependentSides,
    /// The equation's k4 (D2) is twice one per-side spring (damper), fully correlated
    /// sides: mean 2 x, variance 4 x the printed ones.
    CorrelatedSides,
}

impl From<PresetArg> for Preset {
    fn from(p: PresetArg) -> Self {
        match p {
            PresetArg::IndependentSides => Preset::IndependentSides,
            PresetArg::CorrelatedSides => Preset::CorrelatedSides,
        }
    }
}
