//! # continuation
//!
//! Numerical continuation and bifurcation analysis for smooth vector fields
//! x' = f(x, p) with one parameter. This crate knows nothing about any application.
//!
//! The layers, bottom up:
//! - [`system`]: the [`VectorField`] trait (f, df/dx, df/dp);
//! - [`ode`]: the Dormand-Prince 8(5,3) integrator with dense output and events;
//! - [`flow`](mod@flow): the flow map with its state-transition matrix and parameter sensitivity;
//! - [`newton`](mod@newton), [`eigen`], [`roots`]: the dense linear algebra and scalar solvers;
//! - [`equilibrium`], [`hopf`]: equilibria, their stability and Hopf points;
//! - [`periodic`]: periodic orbits by shooting, Floquet multipliers, start at a Hopf point;
//! - [`branch`]: pseudo-arclength continuation with special points;
//! - [`test_problems`]: reference systems with closed-form answers.
//!
//! A user's own ODE, from its right-hand side alone (derivatives by central differences,
//! [`FiniteDifferences`]) to its Hopf point, the periodic branch and the fold of cycles
//! with its two Floquet multipliers at +1 (`examples/user_ode.rs` prints the table):
//!
//! ```
//! use continuation::branch::{ContinuationParams, continuation};
//! use continuation::periodic::{HopfKind, HopfStartOptions, PeriodicOrbitProblem, start_at_hopf};
//! use continuation::{FiniteDifferences, HopfOptions, locate_hopf};
//!
//! // x'' + x = (mu + x^2 - x^4) x': a subcritical Hopf point at mu = 0.
//! let field = FiniteDifferences::new(2, |x: &[f64], mu: f64, f: &mut [f64]| {
//!     f[0] = x[1];
//!     f[1] = -x[0] + (mu + x[0] * x[0] - x[0].powi(4)) * x[1];
//! });
//! let hopf = locate_hopf(&field, &[0.0, 0.0], -0.7, 0.5, &HopfOptions::default())?;
//! assert!(hopf.p.abs() < 1e-9 && (hopf.omega - 1.0).abs() < 1e-9);
//!
//! let mut orbits = PeriodicOrbitProblem::new(&field, Default::default(), None)?;
//! let opts = HopfStartOptions { amplitude: 1e-2, ..Default::default() };
//! let start = start_at_hopf(&mut orbits, &hopf, &opts)?;
//! assert_eq!(start.kind, HopfKind::Subcritical);
//!
//! let params = ContinuationParams { p_min: -0.7, p_max: 0.5, ds_max: 0.2, ..Default::default() };
//! let branch = continuation(&mut orbits, &start.u, start.p, Some(&start.direction), params, &mut |_| {})?;
//! let fold = branch.folds().next().unwrap();
//! // First-order averaging predicts mu = -1/8 for the fold of cycles.
//! assert!((fold.p + 0.125).abs() < 1e-3);
//! let orbit = orbits.orbit_at(&branch.points[branch.points.len() - 1])?;
//! assert!(orbit.stable && orbit.trivial_multiplier_distance < 1e-6);
//! # Ok::<(), continuation::Error>(())
//! ```

pub mod branch;
pub mod eigen;
pub mod equilibrium;
pub mod error;
pub mod flow;
pub mod hopf;
pub mod newton;
pub mod ode;
pub mod periodic;
pub mod roots;
pub mod system;
pub mod test_problems;

pub use equilibrium::{Equilibrium, EquilibriumProblem, solve_equilibrium};
pub use error::{Error, Result};
pub use flow::{
    FlowDerivatives, StateTrace, flow, flow_traced, flow_with_derivatives,
    flow_with_derivatives_traced,
};
pub use hopf::{HopfOptions, HopfPoint, HopfSearch, hopf_points, locate_hopf};
pub use newton::{NewtonOptions, NewtonReport, newton};
pub use ode::{Crossing, Dop853, EventHit, IntegratorOptions, Ode, Stats, StepEnds};
pub use system::{FiniteDifferences, Piece, VectorField};
