//! Studies of the bogie under uncertain parameters: the bogie's random inputs, the
//! critical-speed quantity with its retry policy, the UQ studies of the critical speeds
//! (built on the railway-agnostic `uq` crate), Table 1, Figs. 4-6, and the stochastic
//! transient by Galerkin chaos (`GalerkinBogie`).

pub mod error;
pub mod evaluate;
pub mod figures;
pub mod galerkin;
pub mod grids;
pub mod inputs;
pub mod multi_element;
pub mod plan;
pub mod quantity;
pub mod reliability;
pub mod risk;
pub mod sensitivity;
pub mod shard;
pub mod study;
pub mod table1;
pub mod transient;
pub mod wide_box;

// The modules form a one-way stack, bottom up: inputs; quantity (one point's critical
// speeds); plan (settings and points); evaluate (many points through the uq engine);
// study (assembling moments and chaos); shard; table1, figures; galerkin, transient.
