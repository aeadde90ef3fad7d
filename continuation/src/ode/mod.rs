//! Time integration: the [`Ode`] interface, an adaptive Dormand-Prince 8(5,3) integrator
//! with 7th-order dense output, and event location on the dense output.
//!
//! Why a hand-written integrator rather than a crate: shooting needs (i) the state, the
//! state-transition matrix and d/dp integrated on one step sequence, so that the matrix is
//! the derivative of the very map Newton solves, (ii) dense output on every step for
//! Poincare sections and threshold crossings, (iii) steps held to one piece of a
//! piecewise-smooth field and ended on its switching surfaces ([`Dop853::step`]), and
//! (iv) no allocation per step. The Rust ODE crates checked for this project
//! (`ode_solvers`, `differential-equations`, `diffsol`, `russell_ode`) each miss one of
//! these; see docs/decisions.md.

mod dop853;
// The tableau keeps the published 30 digits (rounded by the compiler).
#[allow(clippy::excessive_precision)]
mod dop853_tableau;
mod events;
pub(crate) mod kernels;

use crate::system::Piece;
pub use dop853::{Dop853, IntegratorOptions, Stats, StepEnds};
pub use events::{Crossing, EventHit};

/// A first-order system y' = g(t, y) as the integrator sees it. Any vector field, an
/// augmented system with variational equations, or a Galerkin system is an `Ode`.
pub trait Ode {
    /// Number of components of y.
    fn dim(&self) -> usize;
    /// Writes g(t, y) into `dy` (same length as `y`). Takes `&mut self` so that an
    /// implementation may keep scratch space and allocate nothing per call.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]);

    /// The number of switching functions of a piecewise-smooth right-hand side (0, the
    /// default: smooth; see [`crate::VectorField::switching_count`]).
    fn switching_count(&self) -> usize {
        0
    }

    /// Writes the switching functions at y into `s`.
    fn switching(&self, _y: &[f64], _s: &mut [f64]) {}

    /// Evaluates `rhs` on `piece` from now on, whatever piece y lies on; None: on the
    /// piece y lies on.
    fn set_piece(&mut self, _piece: Option<Piece>) {}
}
