//! Periodic orbits: shooting (single, multiple, half-period with a symmetry), Floquet
//! multipliers, the start of a periodic branch at a Hopf point, the switch onto the
//! asymmetric branch at a symmetry breaking, and whether two computations give one orbit.

mod compare;
mod extent;
mod floquet;
mod from_hopf;
mod shooting;
mod switch;

pub use compare::{OrbitMatch, same_orbit};
pub use extent::extents;
pub use floquet::{
    FOLD_PAIR_MEAN_TOL, FOLD_PAIR_SPLIT_TOL, deflated_product_eigenvalues, is_fold_pair,
    product_eigenvalues, trivial_multiplier, unit_pair_distances,
};
pub use from_hopf::{HopfBranchStart, HopfKind, HopfStartOptions, orbit_near_hopf, start_at_hopf};
pub use shooting::{PeriodicOrbit, PeriodicOrbitProblem, ShootingOptions};
pub use switch::{SwitchedStart, switch_at_symmetry_breaking};
