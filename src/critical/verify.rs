//! An independent check of v_NL by direct simulation (`bifur critical --verify`): the
//! continuation says where stable hunting orbits begin; integrating the model in time on
//! both sides of that speed shows whether hunting persists above it and dies below it.
//!
//! - At a fold (v_f, orbit x_f of amplitude A_f): from x_f at v_f + dv the motion must
//!   stay on a hunting orbit (max |q1| over the last tenth of the run at least A_f / 2),
//!   and at v_f - dv it must die out (below A_f / 2), with dv = 2e-3 v_f, both from x_f
//!   and from one orbit of every other stable stretch of the branch (the one nearest in
//!   speed to v_f - dv): if a stable orbit of the branch existed below v_f, further along
//!   it, this is where the motion would keep hunting.
//! - At a supercritical Hopf point (v_NL = v_L): a small perturbation (a tenth of the
//!   branch orbit's amplitude a little above v_L, along that orbit) must not decay at
//!   v_L + dv and must stay below twice the orbit's amplitude, and must decay at
//!   v_L - dv, with dv = 1e-2 v_L.
//!
//! Each run lasts `t_end` model seconds (300 s by default: near the critical speeds
//! the trivial solution decays at a few hundredths per second, so shorter runs cannot
//! decide). A run below v_NL lasts at least 3 / |Re lambda| as well, lambda the
//! trivial solution's slowest eigenvalue there (at most 20 t_end): a fold just below v_L
//! leaves a motion that dies only as slowly as x = 0 attracts. Cost: two runs of 300 s plus one per further stable stretch of the branch;
//! about 0.3 s of wall time for the printed bogie.

use super::error::{CriticalError, CriticalResult as Result, numerical};
use super::hunting::HuntingBranch;
use super::linear::LinearCritical;
use super::nonlinear::{NonlinearCase, NonlinearCritical};
use crate::model::BogieParams;
use crate::simulate::simulate_window;
use serde::{Deserialize, Serialize};

/// What one run saw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerifyRun {
    /// Speed [m/s].
    pub v: f64,
    /// Model time integrated [s].
    pub t_end: f64,
    /// max |q1| at the start [m].
    pub initial_amplitude_q1: f64,
    /// max |q1| over the last tenth of the run [m].
    pub final_amplitude_q1: f64,
    /// What the run should show ("hunting persists", "decays", ...).
    pub expected: String,
    /// Whether it did.
    pub as_expected: bool,
}

/// The outcome of `--verify`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verification {
    /// Both runs behaved as the continuation predicts.
    pub verified: bool,
    /// The run above v_NL.
    pub above: VerifyRun,
    /// The run below v_NL.
    pub below: VerifyRun,
    /// At a fold, the runs below v_NL from the other stable stretches of the branch.
    pub below_other: Vec<VerifyRun>,
    /// Wall time of the check [s].
    pub wall_time_s: f64,
}

/// Largest |q1| over the last tenth of a run of `t_end` seconds (only that tenth is
/// sampled).
fn amplitude_after(params: &BogieParams, v: f64, x0: [f64; 4], t_end: f64) -> Result<f64> {
    let ts = simulate_window(params, v, x0, 0.9 * t_end, t_end, 2e-3).map_err(|e| {
        numerical(format!(
            "simulating at v = {} m/s from x0 = {:?}",
            e.v, e.x0
        ))(e.source)
    })?;
    Ok(ts.x.iter().map(|x| x[0].abs()).fold(0.0, f64::max))
}

/// How long a run below v_NL lasts: `t_end`, or 3 / |Re lambda| of the trivial
/// solution's slowest eigenvalue at `v`, whichever is longer, at most 20 t_end.
fn below_time(params: &BogieParams, v: f64, t_end: f64) -> Result<f64> {
    let bogie = crate::model::Bogie::new(params.clone());
    let eq = continuation::solve_equilibrium(&bogie, &[0.0; 4], v, &Default::default())
        .map_err(numerical(format!("the trivial solution at v = {v} m/s")))?;
    let slowest = eq
        .eigenvalues
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(if slowest < 0.0 {
        (3.0 / -slowest).clamp(t_end, 20.0 * t_end)
    } else {
        t_end
    })
}

fn state(x: &[f64], scale: f64) -> [f64; 4] {
    let mut s = [0.0; 4];
    for (o, v) in s.iter_mut().zip(x) {
        *o = v * scale;
    }
    s
}

/// Checks `nl` by simulation (see the module documentation).
pub fn verify(
    params: &BogieParams,
    lin: &LinearCritical,
    nl: &NonlinearCritical,
    branch: &HuntingBranch,
    t_end: f64,
) -> Result<Verification> {
    let start = std::time::Instant::now();
    let (above, below, below_other) = match nl.case {
        NonlinearCase::HopfPoint => {
            let (above, below) = verify_hopf_point(params, lin, branch, t_end)?;
            (above, below, Vec::new())
        }
        _ => verify_fold(params, nl, branch, t_end)?,
    };
    Ok(Verification {
        verified: above.as_expected
            && below.as_expected
            && below_other.iter().all(|r| r.as_expected),
        above,
        below,
        below_other,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// v_NL = v_L at a supercritical Hopf point: a small perturbation (a tenth of the stable
/// orbit of the first stretch closest to 1.01 v_L) holds above v_L and decays below.
fn verify_hopf_point(
    params: &BogieParams,
    lin: &LinearCritical,
    branch: &HuntingBranch,
    t_end: f64,
) -> Result<(VerifyRun, VerifyRun)> {
    let v_up = lin.v_linear * 1.01;
    let orbit = branch
        .orbits
        .iter()
        .take_while(|o| o.stable)
        .min_by(|a, b| (a.v - v_up).abs().total_cmp(&(b.v - v_up).abs()))
        .ok_or_else(|| {
            CriticalError::Uncertified("no stable orbit next to the Hopf point".into())
        })?;
    let a0 = orbit.amplitude_q1;
    let x0 = state(&orbit.x0, 0.1);
    let a_init = 0.1 * a0;
    let up = amplitude_after(params, orbit.v, x0, t_end)?;
    let down_v = lin.v_linear * 0.99;
    let down = amplitude_after(params, down_v, x0, t_end)?;
    Ok((
        VerifyRun {
            v: orbit.v,
            t_end,
            initial_amplitude_q1: a_init,
            final_amplitude_q1: up,
            expected: format!(
                "a small perturbation grows or holds, staying below twice the small orbit's amplitude {a0:.3e} m"
            ),
            as_expected: up >= 0.9 * a_init && up <= 2.0 * a0,
        },
        VerifyRun {
            v: down_v,
            t_end,
            initial_amplitude_q1: a_init,
            final_amplitude_q1: down,
            expected: "the perturbation decays".into(),
            as_expected: down < a_init,
        },
    ))
}

/// v_NL at a fold: from the fold orbit, hunting persists at v_NL (1 + 2e-3) and dies at
/// v_NL (1 - 2e-3); below, it dies from an orbit of every other stable stretch too.
fn verify_fold(
    params: &BogieParams,
    nl: &NonlinearCritical,
    branch: &HuntingBranch,
    t_end: f64,
) -> Result<(VerifyRun, VerifyRun, Vec<VerifyRun>)> {
    let a_f = nl.fold_amplitude_q1;
    let x0 = state(&nl.fold_x0, 1.0);
    let dv = 2e-3 * nl.v_nonlinear;
    let up = amplitude_after(params, nl.v_nonlinear + dv, x0, t_end)?;
    let v_test = nl.v_nonlinear - dv;
    let t_below = below_time(params, v_test, t_end)?;
    let down = amplitude_after(params, v_test, x0, t_below)?;
    let mut below_other = Vec::new();
    // The stretch that starts at the fold itself is the one checked from x_f.
    let own: Vec<usize> = branch
        .special_points
        .iter()
        .filter(|s| s.orbit.v == nl.v_nonlinear)
        .flat_map(|s| [s.after, s.after + 1])
        .collect();
    for run in branch.stable_runs() {
        if run.clone().any(|i| own.contains(&i)) {
            continue;
        }
        let o = branch.orbits[run]
            .iter()
            .min_by(|a, b| (a.v - v_test).abs().total_cmp(&(b.v - v_test).abs()))
            .expect("runs are not empty");
        let end = amplitude_after(params, v_test, state(&o.x0, 1.0), t_below)?;
        below_other.push(VerifyRun {
            v: v_test,
            t_end: t_below,
            initial_amplitude_q1: o.amplitude_q1,
            final_amplitude_q1: end,
            expected: format!(
                "hunting dies from the stable orbit of the branch at {:.3} m/s too",
                o.v
            ),
            as_expected: end < 0.5 * o.amplitude_q1.min(a_f),
        });
    }
    Ok((
        VerifyRun {
            v: nl.v_nonlinear + dv,
            t_end,
            initial_amplitude_q1: a_f,
            final_amplitude_q1: up,
            expected: "hunting persists (amplitude at least half the fold orbit's)".into(),
            as_expected: up >= 0.5 * a_f,
        },
        VerifyRun {
            v: v_test,
            t_end: t_below,
            initial_amplitude_q1: a_f,
            final_amplitude_q1: down,
            expected: "hunting dies (amplitude below half the fold orbit's)".into(),
            as_expected: down < 0.5 * a_f,
        },
        below_other,
    ))
}
