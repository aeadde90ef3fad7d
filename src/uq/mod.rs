//! Uncertainty quantification of the critical speeds: random inputs, quadrature and
//! sampling, polynomial chaos, estimators, and the studies built from them.

pub mod chaos;
pub mod checkpoint;
pub mod cubature;
pub mod estimators;
pub mod evaluate;
pub mod figures;
pub mod galerkin;
pub mod hermite;
pub mod inputs;
pub mod multi_index;
pub mod sampling;
pub mod shard;
pub mod study;
pub mod table1;
pub mod transient;
