//! Where and how the critical speeds are looked for: the speed window, the branch's
//! discretization and continuation knobs, the branch start and the work budgets.

use crate::model::BogieParams;
use continuation::branch::ContinuationParams;
use continuation::periodic::{HopfStartOptions, ShootingOptions};
use continuation::{HopfOptions, IntegratorOptions, NewtonOptions};
use serde::{Deserialize, Serialize};

/// Where to look for the critical speeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CriticalOptions {
    /// Lowest speed of the window [m/s]: the Hopf scan starts here and the periodic
    /// branch is followed down to here.
    pub v_min: f64,
    /// Highest speed of the window [m/s]: the Hopf scan ends here.
    pub v_max: f64,
    /// The periodic branch is followed up to min(v_max, upper_factor * v_L): well above
    /// v_L and above every fold met on the way (a branch that folds back from beyond
    /// that speed is not followed; the output names the speed).
    pub upper_factor: f64,
    /// Options of the Hopf search (scan grid, tolerances).
    pub hopf: HopfOptions,
}

impl Default for CriticalOptions {
    fn default() -> Self {
        Self {
            v_min: 5.0,
            v_max: 300.0,
            upper_factor: 1.5,
            hopf: HopfOptions {
                scan_intervals: 59,
                ..HopfOptions::default()
            },
        }
    }
}

impl CriticalOptions {
    /// The upper end of the branch window for a Hopf point at `v_linear`.
    pub fn branch_top(&self, v_linear: f64) -> f64 {
        self.v_max.min(self.upper_factor * v_linear)
    }
}

/// How the periodic (hunting) branch is computed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BranchOptions {
    /// Shooting discretization (segments, integrator tolerances, scales). The state
    /// scales are those of the printed bogie; [`BranchOptions::for_bogie`] rescales them
    /// to the amplitudes at which a given bogie's nonlinearity sets in.
    pub shooting: ShootingOptions,
    /// Pseudo-arclength continuation parameters; `max_steps` is the orbit budget.
    pub continuation: ContinuationParams,
    /// Amplitude of q1 [m] of the first orbit tried next to the Hopf point (printed
    /// bogie; rescaled like the state scales). Smaller ones are tried until the first
    /// orbits verifiably belong to the Hopf point (see `continuation::periodic::start_at_hopf`).
    pub start_amplitude_q1: f64,
    /// Newton options of the first orbits.
    pub newton: NewtonOptions,
    /// The accurate tier of a two-tier analysis (None: one tier, the trace's). The
    /// trace only brackets its folds (`continuation::branch::FoldLocation::Bracket`),
    /// and every fold is located at this tier from the two orbits of its step (the fold
    /// system from the interpolated turn, Brent's method on the tangent where that
    /// fails), on a second thread while the trace goes on, so the branch only has to be
    /// accurate enough to show where it turns and which orbits are stable, and the fold
    /// that is v_NL gets the last digits. An orbit whose trivial eigenpair defect (`HuntingOrbit::trivial_defect`)
    /// exceeds [`TRACE_TRIVIAL_TOL`] is solved again at it; when the trace fails, or
    /// such an orbit stays inaccurate, the whole branch is traced again at it (see
    /// `critical::analyze`).
    pub refinement: Option<Refinement>,
    /// Two-tier traces only: the branch above v_meet = v_L + upper_split (v_top - v_L)
    /// (v_top the window's top) is traced down from a stable orbit at v_top, found by a
    /// short simulation, on the helper thread while the trace climbs to v_meet, and
    /// joined to the trace where both land on v_meet with one orbit (see
    /// `critical::upper`); where it cannot be joined, or only one CPU is available, the
    /// trace goes on alone. None: the trace alone. Absent from options written before
    /// it existed, and so off there.
    #[serde(default)]
    pub upper_split: Option<f64>,
}

/// The accurate tier of a two-tier analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Refinement {
    /// The integrator.
    pub integrator: IntegratorOptions,
    /// max |R| at which its folds have converged, and the branch's corrector when the
    /// whole branch is traced again (the trace's own `ContinuationParams::newton_tol`
    /// suits the trace's noise). An orbit solved again converges to the Newton options
    /// of the first orbits, `BranchOptions::newton`.
    pub newton_tol: f64,
}

/// The largest backward error of the trivial eigenpair (`HuntingOrbit::trivial_defect`)
/// accepted along a branch traced at the trace's tolerances before it is traced again
/// at the refinement's (the accuracy the issue asks of the branch, "the trivial
/// multiplier within 1e-6 of 1", measured where it is well conditioned: the distance of
/// the multiplier closest to 1 reads the square root of the error at a fold).
pub const TRACE_TRIVIAL_TOL: f64 = 1e-6;

impl Default for BranchOptions {
    fn default() -> Self {
        Self {
            shooting: ShootingOptions {
                segments: 1,
                // Millimetres, milliradians, centimetres per second: the orbit's natural
                // units, so that a unit step weighs state and speed alike.
                state_scales: vec![1e-3, 1e-3, 1e-2, 1e-2],
                period_scale: 1e-2,
                state_guard: 100.0,
                // The amplitudes max |q1| and max |q2| (the extents of the velocities are
                // not reported; they cost a tenth of a millisecond of `bifur critical`).
                extent_components: 2,
                // The trace: see `TRACE_TOLERANCES`; the folds are refined at
                // `FOLD_TOLERANCES` (`refinement`).
                integrator: bogie_integrator(TRACE_TOLERANCES),
                // A predictor expected far from the branch (see `coarse_first_above`) is
                // integrated at 1e4 times the tolerances: its first Newton update needs a
                // direction, not ten digits, and a step whose first update turns too far
                // is rejected on it.
                coarse_tolerance_factor: Some(COARSE_TOLERANCE_FACTOR),
                // The hyperplane orthogonal to the velocity at x_0: the hunting orbits are
                // symmetric about the trivial solution, and one of the wide box's bogies
                // (seed 12, number 24) cannot pass a kink of its branch with the
                // hyperplane through the centre (docs/decisions.md).
                phase_through_centre: false,
                ..ShootingOptions::default()
            },
            continuation: ContinuationParams {
                ds: 0.02,
                ds_min: 1e-8,
                // Measured on the printed bogie: 48 orbits to 1.5 v_L instead of 79 at
                // ds_max 1, v_NL the same to 1e-12; the turn-angle limit keeps the steps
                // small where the branch turns.
                ds_max: 4.0,
                // The orbit budget: the printed bogie needs about 120 orbits from the
                // Hopf point to 1.5 v_L, the widest parameter sets tried a few hundred.
                max_steps: 1500,
                // Speed in units of 3 m/s and up to 0.6 rad of turn per step: 16 % fewer
                // integrations on the printed bogie than 1 m/s and 0.3 rad (119k against
                // 141k right-hand sides), 15-29 % fewer on five wide boxes of 100 random
                // bogies, every v_NL the same to 1e-8 (one a correction, see
                // `retrace_lowest_fold`). The lowest fold's neighbourhood is traced again at
                // short steps whatever these are. The UQ options keep 1 m/s and 0.3 rad
                // (`fold_search`).
                param_scale: 3.0,
                max_turn: 0.6,
                // Near the trace's integration noise (the velocities of an orbit in flange
                // contact, 0.1 m/s, carry errors of 1e-10 at rtol 1e-9): 13 % less time
                // than 1e-10 for the same v_NL (the folds are refined at 1e-10), the
                // trivial multiplier within 7.9e-7 of 1 instead of 4.3e-7, and 5 of the
                // wide box's 100 branches traced again instead of 9 (measured at 1 m/s
                // and 0.3 rad, with the multiplier as the gate; now 2 are). A residual that
                // stalls at the noise counts as converged when the update is this small
                // (scaled) and max |R| below 1e3 times newton_tol.
                newton_tol: 1e-9,
                newton_step_tol: 1e-9,
                coarse_first_above: Some(COARSE_FIRST_ABOVE),
                ..ContinuationParams::default()
            },
            start_amplitude_q1: 2e-5,
            newton: NewtonOptions {
                residual_tol: 1e-12,
                ..NewtonOptions::default()
            },
            refinement: Some(Refinement {
                integrator: bogie_integrator(FOLD_TOLERANCES),
                newton_tol: 1e-10,
            }),
            upper_split: Some(UPPER_SPLIT),
        }
    }
}

/// Where the trace of a two-tier analysis hands the branch over to the stretch traced
/// down from the window's top, where [`BranchOptions::upper_split`] asks for one: this
/// fraction of the way from v_L to the top, where the two threads finish about together
/// on the printed bogie (docs/decisions.md).
pub const UPPER_SPLIT: f64 = 0.15;

/// (rtol, atol) of the branch trace: loose enough to see where the branch turns and which
/// orbits are stable at a fraction of the accurate tier's cost, tight enough to keep the
/// trivial eigenpair's defect below [`TRACE_TRIVIAL_TOL`] on the whole branch (the folds
/// are located at the accurate tier; docs/method.md, "Two tiers").
pub const TRACE_TOLERANCES: (f64, f64) = (1e-9, 1e-12);

/// The coarse evaluations of a corrector's predictor integrate at this many times the
/// tolerances (rtol 1e-5 for the trace), where the predictor's residual is expected
/// above [`COARSE_FIRST_ABOVE`] (max |R|, the state's units, scaled like the state in
/// [`BranchOptions::for_bogie`]): the first Newton update from a predictor far from the
/// branch needs a direction, not ten digits. A coarse residual below the threshold is
/// computed again accurately, and no orbit is accepted on a coarse evaluation
/// (docs/decisions.md has the measurement).
pub const COARSE_TOLERANCE_FACTOR: f64 = 1e4;

/// See [`COARSE_TOLERANCE_FACTOR`].
pub const COARSE_FIRST_ABOVE: f64 = 1e-6;

/// (rtol, atol) at which the folds are refined: v_NL of the printed bogie is
/// 63.8806624319 m/s here and moves by 1.4e-11 m/s when the transition matrix is
/// controlled at these tolerances too.
pub const FOLD_TOLERANCES: (f64, f64) = (1e-11, 1e-14);

/// The bogie's integrator at (rtol, atol): the step size controls the state at these
/// tolerances and the transition matrix and d/dp at 10 times them (20 % less time than
/// all components at the state's tolerances, the same v_NL to 1.4e-11 m/s). At 100
/// times, 7 of the wide box's 100 random bogies fail (none at 10); with the matrix not
/// controlled at all the trivial multiplier drifts to 2e-4 in flange contact.
fn bogie_integrator((rtol, atol): (f64, f64)) -> IntegratorOptions {
    IntegratorOptions {
        error_components: 4,
        tail_tolerance_factor: Some(10.0),
        reuse_steps: true,
        ..IntegratorOptions::with_tolerances(rtol, atol)
    }
}

impl BranchOptions {
    /// The options for many evaluations (UQ): the whole branch at full error control
    /// (state and transition matrix alike) at tolerances 1e-10 / 1e-13, no refinement
    /// of the folds (one tier). Measured on the printed bogie's whole branch (Hopf point
    /// to 1.5 v_L): v_NL within 2e-11 m/s of the default, the trivial multiplier within
    /// 6e-8 of one. The default's looser tolerance on the matrix (10 times the state's)
    /// is not used here: at these tolerances it let the trivial multiplier reach 1.6e-6 at a
    /// 3-sigma point of the paper's study (k6, k4, D2 at z = 2.21, 3.00, -0.49;
    /// `tests/property.rs` found it), past the UQ accuracy gate. Step control on the
    /// state alone lets it drift to 2e-4 in flange contact.
    pub fn fold_search() -> Self {
        let mut o = Self::default();
        o.shooting.integrator.rtol = 1e-10;
        o.shooting.integrator.atol = 1e-13;
        o.shooting.integrator.error_components = 0;
        o.shooting.integrator.tail_tolerance_factor = None;
        o.continuation.newton_tol = 1e-10;
        o.continuation.newton_step_tol = ContinuationParams::default().newton_step_tol;
        // The steps of Table 1 as computed (at the default's larger steps one random
        // bogie's v_NL moves by 1.4e-8 m/s, a part in 1e10, at these tolerances).
        o.continuation.param_scale = 1.0;
        o.continuation.max_turn = ContinuationParams::default().max_turn;
        o.refinement = None;
        o.upper_split = None;
        o
    }

    /// The options of the second tier: the branch traced with the refinement's
    /// integrator (and no further refinement), or None for one-tier options.
    pub fn retrace(&self) -> Option<Self> {
        let accurate = self.refinement.clone()?;
        let mut o = self.clone();
        o.shooting.integrator = accurate.integrator;
        o.continuation.newton_tol = accurate.newton_tol;
        o.continuation.newton_step_tol = ContinuationParams::default().newton_step_tol;
        o.refinement = None;
        o.upper_split = None;
        Some(o)
    }

    /// These options with `m` shooting segments per half period. With m > 1 they are
    /// one tier, the accurate one ([`BranchOptions::retrace`]): at [`TRACE_TOLERANCES`]
    /// the product of the segments' transition matrices puts the trivial multiplier of
    /// the printed bogie 1.3e-6 (m = 2) to 2.3e-5 (m = 3) from 1, past the 1e-6 the
    /// branch is held to.
    pub fn with_segments(mut self, m: usize) -> Self {
        self.shooting.segments = m;
        match (m > 1, self.retrace()) {
            (true, Some(accurate)) => accurate,
            _ => self,
        }
    }

    /// These options for the bogie `params`: lengths (state scales, start amplitude,
    /// the guard on wild iterates, absolute tolerances) scaled by [`amplitude_scale`].
    pub fn for_bogie(&self, params: &BogieParams) -> Self {
        let s = amplitude_scale(params);
        let mut o = self.clone();
        if s != 1.0 {
            o.shooting.state_scales.iter_mut().for_each(|x| *x *= s);
            o.shooting.state_guard /= s;
            o.start_amplitude_q1 *= s;
            // Absolute tolerances on the state follow the state's size.
            o.shooting.integrator.atol *= s;
            if let Some(r) = &mut o.refinement {
                r.integrator.atol *= s;
                r.newton_tol *= s;
            }
            o.continuation.newton_tol *= s;
            if let Some(above) = &mut o.continuation.coarse_first_above {
                *above *= s;
            }
            o.newton.residual_tol *= s;
        }
        o
    }

    /// The checks on the first orbits at the Hopf point.
    pub fn hopf_start(&self) -> HopfStartOptions {
        HopfStartOptions {
            component: 0,
            amplitude: self.start_amplitude_q1,
            newton: self.newton.clone(),
            ..HopfStartOptions::default()
        }
    }
}

/// The ratio of the amplitude at which a bogie's nonlinearity sets in to the printed
/// bogie's, capped at 1: min(1, q_sat / delta), where q_sat = 3 mu N r0 / (G pi a b lambda)
/// is the lateral displacement whose creepage lambda q / r0 saturates the creep law
/// (u = 3) and delta the flange clearance. For the printed bogie q_sat = 42 mm > delta =
/// 9.1 mm, so the scale is 1 and the flange sets the amplitudes; a small mu N (say 1 N
/// instead of 1e4 N) makes the creep forces saturate at micrometres, and the orbits, the
/// start amplitude and the continuation's units shrink with it.
pub fn amplitude_scale(p: &BogieParams) -> f64 {
    let q_sat = 3.0 * p.mu_n * p.r0 / (p.g_pi_ab * p.lambda);
    let s = (q_sat / p.delta).min(1.0);
    if s.is_finite() && s > 0.0 { s } else { 1.0 }
}
