//! Critical speeds. The linear critical speed v_L is the Hopf point of the trivial
//! solution x = 0: the speed where the hunting mode's complex pair of eigenvalues of the
//! Jacobian crosses the imaginary axis (the paper's section 2.1).

use crate::model::{Bogie, BogieParams};
use anyhow::{Context, Result};
use continuation::{HopfOptions, HopfPoint, locate_hopf};
use serde::{Deserialize, Serialize};

/// Where and how to look for the critical speeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CriticalOptions {
    /// Lowest speed scanned for the Hopf point [m/s].
    pub v_min: f64,
    /// Highest speed scanned for the Hopf point [m/s].
    pub v_max: f64,
    /// Options of the Hopf search (scan grid, tolerances).
    pub hopf: HopfOptions,
}

impl Default for CriticalOptions {
    fn default() -> Self {
        Self {
            v_min: 5.0,
            v_max: 300.0,
            hopf: HopfOptions {
                scan_intervals: 59,
                ..HopfOptions::default()
            },
        }
    }
}

/// The linear critical speed with the Hopf data behind it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearCritical {
    /// Linear critical speed v_L [m/s].
    pub v_linear: f64,
    /// Angular frequency of the hunting mode at v_L [rad/s].
    pub hopf_omega: f64,
    /// Period 2 pi / omega [s].
    pub hopf_period: f64,
    /// The full Hopf point (equilibrium, critical eigenvector).
    pub hopf: HopfPoint,
}

/// The linear critical speed of the bogie with parameters `params`.
pub fn linear_critical_speed(
    params: &BogieParams,
    opts: &CriticalOptions,
) -> Result<LinearCritical> {
    let bogie = Bogie::new(params.clone());
    let hopf =
        locate_hopf(&bogie, &[0.0; 4], opts.v_min, opts.v_max, &opts.hopf).with_context(|| {
            format!(
                "locating the Hopf point of the trivial solution between {} and {} m/s",
                opts.v_min, opts.v_max
            )
        })?;
    Ok(LinearCritical {
        v_linear: hopf.p,
        hopf_omega: hopf.omega,
        hopf_period: hopf.period,
        hopf,
    })
}
