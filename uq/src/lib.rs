//! Uncertainty quantification that knows nothing about the model it is applied to.
//!
//! - [`hermite`], [`multi_index`], [`cubature`]: Gauss-Hermite rules (Golub-Welsch),
//!   multi-indices, tensor rules and Smolyak sparse grids for standard normal inputs;
//! - [`sampling`], [`estimators`]: seeded Monte Carlo and Sobol quasi-Monte Carlo points,
//!   sample estimators with standard errors;
//! - [`chaos`]: Hermite polynomial chaos by projection, moments and Sobol indices;
//! - [`product`], [`moments`]: Galerkin products and weighted moments of series;
//! - [`reliability`]: FORM, SORM and importance sampling on a limit state in the standard
//!   normal space;
//! - [`engine`]: a study engine: a plan of nodes, the parallel evaluation of a user's
//!   `Fn(&[f64]) -> Result<Vec<f64>, E>` with named outputs, checkpoints keyed by one plan
//!   digest, shards and merge, and an observer for progress.
//!
//! Modules form a one-way stack: rules and indices at the bottom, cubature and sampling
//! on them, chaos on cubature, the engine on top; none imports one above it.

pub mod adaptive;
pub mod chaos;
pub mod cubature;
pub mod distributions;
pub mod engine;
pub mod estimators;
pub mod genz_keister;
pub mod hermite;
pub mod legendre;
pub mod moments;
pub mod multi_element;
pub mod multi_index;
pub mod product;
pub mod pseudo_spectral;
pub mod reliability;
pub mod sampling;
