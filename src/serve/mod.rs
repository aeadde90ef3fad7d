//! `bifur serve`: the critical speeds as an UM-Bridge model server (protocol 1.0), so
//! that UQ and optimization codes in any language (UM-Bridge's clients for Python, R,
//! Julia, MATLAB and C++, its load balancer on Slurm or Kubernetes) reach the analysis
//! as a function R^d -> R^2 with its gradient.
//!
//! - [`model`]: the model `critical_speeds`: its sizes, its `config`, evaluation,
//!   gradient and Jacobian action;
//! - [`protocol`]: the protocol's requests and replies as JSON, its error replies;
//! - [`http`]: the HTTP server: worker threads, a clean stop.

pub mod http;
pub mod model;
pub mod protocol;

pub use http::{Server, Stopper};
pub use model::CriticalSpeedsModel;
