//! The bifurcation diagram of the paper's Fig. 2 as data: the trivial branch with its
//! Hopf point, the periodic branch from the Hopf point through the fold up to v_max, and
//! optionally a ramping trajectory.

use crate::critical::CriticalError;
use crate::critical::{
    BranchOptions, CriticalAnalysis, CriticalOptions, HuntingBranch, NonlinearCritical, analyze,
};
use crate::model::BogieParams;
use crate::ramp::{RampError, RampOptions, RampResult, ramp};
/// Why a diagram could not be drawn up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DiagramError {
    /// No Hopf point, so no periodic branch.
    #[error("no bifurcation diagram: {reason}")]
    NoHopf {
        /// What the spectrum at the window's ends says.
        reason: String,
    },
    /// The critical-speed analysis failed.
    #[error(transparent)]
    Critical(#[from] CriticalError),
    /// The ramp failed.
    #[error(transparent)]
    Ramp(#[from] RampError),
}

type Result<T> = std::result::Result<T, DiagramError>;
use serde::{Deserialize, Serialize};

/// The numbers behind Fig. 2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagram {
    /// Speed range [m/s].
    pub v_min: f64,
    /// See `v_min`.
    pub v_max: f64,
    /// Linear critical speed (Hopf point of x = 0) [m/s].
    pub v_linear: f64,
    /// Hopf angular frequency [rad/s].
    pub hopf_omega: f64,
    /// Nonlinear critical speed [m/s], by the definition `bifur critical` uses (the
    /// lowest speed of a stable orbit on the branch).
    pub v_nonlinear: Option<f64>,
    /// v_NL with its case and every fold met.
    pub nonlinear: NonlinearCritical,
    /// The periodic branch (orbits, folds, Hopf kind).
    pub branch: HuntingBranch,
    /// The ramping trajectory, when asked for.
    pub ramp: Option<RampResult>,
    /// The parameters used.
    pub params: BogieParams,
}

/// The branch options of a drawn diagram: `bifur critical`'s, with steps of at most 0.5
/// (in mm and m/s), which keep the polyline smooth at the figure's scale (v_NL is the
/// same to 1e-11).
pub fn figure_options() -> BranchOptions {
    let mut opts = BranchOptions::default();
    opts.continuation.ds_max = 0.5;
    opts
}

/// Computes the diagram over [v_min, v_max]: the branch is followed over the union of
/// that range and the window of `bifur critical` (`copts`), so v_NL is the same number
/// `critical` reports. `progress(step, v)` sees each orbit.
pub fn diagram(
    params: &BogieParams,
    v_min: f64,
    v_max: f64,
    copts: &CriticalOptions,
    opts: &BranchOptions,
    ramp_opts: Option<&RampOptions>,
    progress: &mut dyn FnMut(usize, f64),
) -> Result<Diagram> {
    let (lin, nonlinear, branch) =
        match analyze(params, copts, opts, Some([v_min, v_max]), progress)? {
            CriticalAnalysis::NoHopf(n) => return Err(DiagramError::NoHopf { reason: n.reason }),
            CriticalAnalysis::Found {
                linear,
                nonlinear,
                branch,
            } => (linear, nonlinear, *branch),
        };
    let v_nonlinear = Some(nonlinear.v_nonlinear);
    let ramp = ramp_opts.map(|r| ramp(params, r)).transpose()?;
    Ok(Diagram {
        v_min,
        v_max,
        v_linear: lin.v_linear,
        hopf_omega: lin.hopf_omega,
        v_nonlinear,
        nonlinear,
        branch,
        ramp,
        params: params.clone(),
    })
}
