//! Critical speeds. The linear critical speed v_L is the Hopf point of the trivial
//! solution x = 0 ([`linear`]). The nonlinear critical speed v_NL is the lowest speed at
//! which a stable periodic orbit of the branch from the Hopf point exists ([`nonlinear`]
//! has the definition and its cases), found on the whole branch ([`branch`]) and, on
//! demand, checked by direct simulation ([`verify`]). [`analyze`] is the one entry point
//! that `critical`, `diagram`, `curve` and the UQ studies share.

pub mod branch;
pub mod error;
pub mod gradient;
mod helper;
pub mod hunting;
pub mod linear;
pub mod nonlinear;
pub mod options;
pub mod report;
mod tiers;
mod upper;
pub mod verify;
pub mod warm;

pub use branch::{hopf_kind, hunting_branch};
pub use error::{CriticalError, CriticalResult};
pub use hunting::{
    BranchSpecialPoint, BranchStart, HuntingBranch, HuntingOrbit, bogie_orbit_problem,
};
pub use linear::{LinearCritical, LinearOutcome, NoHopf, linear_critical_speed, linear_outcome};
pub use nonlinear::{
    FOLD_PAIR_MEAN_TOL, FOLD_PAIR_SPLIT_TOL, FoldReport, NonlinearCase, NonlinearCritical,
    is_fold_pair, lowest_stable_speed, unit_pair_distances,
};
pub use options::{BranchOptions, CriticalOptions, Refinement, TRACE_TRIVIAL_TOL, amplitude_scale};

use crate::model::BogieParams;

/// Both critical speeds of one bogie, with the branch behind v_NL.
// One value per analysis, moved out at once: boxing the large variant (the branch is
// boxed already) would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum CriticalAnalysis {
    /// No Hopf point in the window: no v_L, no hunting branch, and the reason.
    NoHopf(NoHopf),
    /// The Hopf point, the branch from it and v_NL by the definition.
    Found {
        /// v_L with the Hopf data.
        linear: LinearCritical,
        /// v_NL with its case and every fold met.
        nonlinear: NonlinearCritical,
        /// The branch the definition was applied to.
        branch: Box<HuntingBranch>,
    },
}

/// v_L and v_NL of `params`: the Hopf point in [v_min, v_max], the whole periodic branch
/// over [v_min, min(v_max, upper_factor v_L)] (widened to `extra_window` when given, as
/// the diagram does for its plot range), and the lowest stable speed on it. `observer`
/// sees each orbit's (index, v). With two-tier options (`BranchOptions::refinement`)
/// a trace that fails or strays beyond [`TRACE_TRIVIAL_TOL`] is done again with the
/// accurate integrator, whose result (or error) is the one returned.
pub fn analyze(
    params: &BogieParams,
    copts: &CriticalOptions,
    bopts: &BranchOptions,
    extra_window: Option<[f64; 2]>,
    observer: &mut dyn FnMut(usize, f64),
) -> CriticalResult<CriticalAnalysis> {
    let linear = match linear_outcome(params, copts)? {
        LinearOutcome::Hopf(l) => l,
        LinearOutcome::None(n) => return Ok(CriticalAnalysis::NoHopf(n)),
    };
    let mut window = [copts.v_min, copts.branch_top(linear.v_linear)];
    if let Some([lo, hi]) = extra_window {
        window = [window[0].min(lo), window[1].max(hi)];
    }
    let trace = |opts: &BranchOptions, observer: &mut dyn FnMut(usize, f64)| {
        let branch = hunting_branch(params, &linear, opts, window[0], window[1], observer)?;
        let nonlinear = lowest_stable_speed(&linear, &branch)?;
        Ok((nonlinear, branch))
    };
    let first = trace(bopts, observer);
    // Two tiers: a trace that failed, or whose trivial eigenpair defect shows it too
    // inaccurate, is done again at the refinement's tolerances, and that one counts.
    let (nonlinear, branch) = match (first, bopts.retrace()) {
        (Ok((_, b)), Some(accurate)) if b.max_trivial_defect() > TRACE_TRIVIAL_TOL => {
            trace(&accurate, observer)?
        }
        (Err(_), Some(accurate)) => trace(&accurate, observer)?,
        (result, _) => result?,
    };
    Ok(CriticalAnalysis::Found {
        linear,
        nonlinear,
        branch: Box::new(branch),
    })
}

/// v_L and v_NL of `params`, or an error (also when the window holds no Hopf point).
pub fn critical_speeds(
    params: &BogieParams,
    copts: &CriticalOptions,
    bopts: &BranchOptions,
) -> CriticalResult<(LinearCritical, NonlinearCritical)> {
    match analyze(params, copts, bopts, None, &mut |_, _| {})? {
        CriticalAnalysis::NoHopf(n) => Err(CriticalError::NoHopf { reason: n.reason }),
        CriticalAnalysis::Found {
            linear, nonlinear, ..
        } => Ok((linear, nonlinear)),
    }
}
