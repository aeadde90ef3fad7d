//! The Cooperrider bogie model: parameters, creep law, flange law and the vector field.

mod bogie;
mod creep;
mod flange;
mod params;

pub use bogie::{AffineParts, Bogie, Contact};
pub use creep::{CreepForce, creep_force};
pub use flange::{flange_force, flange_force_on};
pub use params::{BogieParams, ParamError};
