//! # continuation
//!
//! Numerical continuation and bifurcation analysis for smooth vector fields
//! x' = f(x, p) with one parameter. This crate knows nothing about any application.
//!
//! The layers, bottom up:
//! - [`system`]: the [`VectorField`] trait (f, df/dx, df/dp);
//! - [`ode`]: the Dormand-Prince 8(5,3) integrator with dense output and events;
//! - [`flow`]: the flow map with its state-transition matrix and parameter sensitivity;
//! - [`newton`], [`eigen`], [`roots`]: the dense linear algebra and scalar solvers;
//! - [`equilibrium`], [`hopf`]: equilibria, their stability and Hopf points;
//! - [`periodic`]: periodic orbits by shooting, Floquet multipliers, start at a Hopf point;
//! - [`branch`]: pseudo-arclength continuation with special points;
//! - [`test_problems`]: reference systems with closed-form answers.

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
pub use flow::{FlowDerivatives, flow, flow_with_derivatives};
pub use hopf::{HopfOptions, HopfPoint, locate_hopf};
pub use newton::{NewtonOptions, NewtonReport, newton};
pub use ode::{Crossing, Dop853, EventHit, IntegratorOptions, Ode, Stats};
pub use system::VectorField;
