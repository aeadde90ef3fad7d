//! The paper's ramping method, as a baseline and a cross-check of the fold: settle on the
//! stable hunting orbit at a high speed, then decrease the speed at a constant rate and
//! report the speed at which the oscillation's amplitude falls below a threshold.
//!
//! The result depends on the rate and the threshold and lags the fold: past the fold the
//! orbit takes time to die out (the slow passage near a saddle-node of cycles), during
//! which the speed keeps falling. As the rate goes to zero the reported speed rises
//! toward the fold from below.

use crate::model::{Bogie, BogieParams};
/// Why a ramp gave no speed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RampError {
    /// The settling run at the start speed failed.
    #[error("settling at v_start = {v_start} m/s: {source}")]
    Settle {
        /// The start speed [m/s].
        v_start: f64,
        /// The integrator's error.
        source: continuation::Error,
    },
    /// The ramp's integration failed.
    #[error("ramping down from v = {v} m/s: {source}")]
    Ramp {
        /// The speed where the failed stretch began [m/s].
        v: f64,
        /// The integrator's error.
        source: continuation::Error,
    },
    /// The oscillation never fell below the threshold.
    #[error("the oscillation did not fall below {threshold} m before v = {v_floor} m/s")]
    NeverDropped {
        /// The threshold [m].
        threshold: f64,
        /// The lowest speed of the ramp [m/s].
        v_floor: f64,
    },
    /// No hunting at the start speed.
    #[error(
        "no hunting at v_start = {v_start} m/s: after {settle_time} s of settling the amplitude of q1 is {amplitude} m, below the threshold {threshold} m"
    )]
    NoHunting {
        v_start: f64,
        settle_time: f64,
        amplitude: f64,
        threshold: f64,
    },
}

type Result<T> = std::result::Result<T, RampError>;
use continuation::flow::FieldOde;
use continuation::{Crossing, Dop853, IntegratorOptions, Ode, Piece, VectorField};
use serde::{Deserialize, Serialize};

/// Settings of a ramp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RampOptions {
    /// Speed at which the hunting orbit is settled [m/s].
    pub v_start: f64,
    /// Deceleration [m/s^2].
    pub rate: f64,
    /// Amplitude of q1 below which the oscillation counts as dead [m].
    pub threshold: f64,
    /// Time spent at v_start before the ramp [s].
    pub settle_time: f64,
    /// Initial state for the settling (a large lateral disturbance).
    pub x0: [f64; 4],
    /// The ramp gives up below this speed [m/s].
    pub v_floor: f64,
}

impl Default for RampOptions {
    fn default() -> Self {
        Self {
            v_start: 70.0,
            rate: 0.01,
            threshold: 1e-3,
            settle_time: 30.0,
            x0: [0.009, 0.0, 0.0, 0.0],
            v_floor: 1.0,
        }
    }
}

/// One extremum of q1 during the ramp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RampPeak {
    /// Time since the ramp started [s].
    pub t: f64,
    /// Speed [m/s].
    pub v: f64,
    /// |q1| at the extremum [m].
    pub amplitude: f64,
}

/// The outcome of a ramp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RampResult {
    /// The speed at the first extremum with |q1| below the threshold [m/s].
    pub v_drop: f64,
    /// Time since the ramp started [s].
    pub t_drop: f64,
    /// The settings.
    pub options: RampOptions,
    /// Every extremum of q1 during the ramp.
    pub peaks: Vec<RampPeak>,
}

/// The bogie with the speed as a fifth state, v' = -rate; piecewise smooth like the
/// bogie (its switching functions, of the first four components).
struct RampOde {
    bogie: Bogie,
    rate: f64,
    piece: Option<Piece>,
}

impl Ode for RampOde {
    fn dim(&self) -> usize {
        5
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        match self.piece {
            Some(piece) => self.bogie.eval_on(piece, &y[..4], y[4], &mut dy[..4]),
            None => self.bogie.eval(&y[..4], y[4], &mut dy[..4]),
        }
        dy[4] = -self.rate;
    }
    fn switching_count(&self) -> usize {
        self.bogie.switching_count()
    }
    fn switching(&self, y: &[f64], s: &mut [f64]) {
        self.bogie.switching(&y[..4], y[4], s)
    }
    fn set_piece(&mut self, piece: Option<Piece>) {
        self.piece = piece;
    }
}

/// Runs a ramp.
pub fn ramp(params: &BogieParams, opts: &RampOptions) -> Result<RampResult> {
    let bogie = Bogie::new(params.clone());
    let mut integrator = Dop853::new(IntegratorOptions::with_tolerances(1e-10, 1e-13));
    let mut settle = FieldOde::new(&bogie, opts.v_start);
    let x = integrator
        .integrate(&mut settle, 0.0, &opts.x0, opts.settle_time)
        .map_err(|source| RampError::Settle {
            v_start: opts.v_start,
            source,
        })?;
    let mut ode = RampOde {
        bogie: bogie.clone(),
        rate: opts.rate,
        piece: None,
    };
    let mut y = vec![x[0], x[1], x[2], x[3], opts.v_start];
    let mut t = 0.0;
    let t_max = (opts.v_start - opts.v_floor) / opts.rate;
    let mut peaks = Vec::new();
    // Extrema of q1 alternate: q1' falls through 0 at a maximum, rises at a minimum.
    let mut crossing = if y[2] > 0.0 {
        Crossing::Falling
    } else {
        Crossing::Rising
    };
    loop {
        let hit = integrator
            .integrate_until(&mut ode, t, &y, t_max, |_, y| y[2], crossing, 1e-12)
            .map_err(|source| RampError::Ramp { v: y[4], source })?;
        let Some(hit) = hit else {
            return Err(RampError::NeverDropped {
                threshold: opts.threshold,
                v_floor: opts.v_floor,
            });
        };
        let peak = RampPeak {
            t: hit.t,
            v: hit.y[4],
            amplitude: hit.y[0].abs(),
        };
        peaks.push(peak);
        if peaks.len() == 1 && peak.amplitude < opts.threshold {
            return Err(RampError::NoHunting {
                v_start: opts.v_start,
                settle_time: opts.settle_time,
                amplitude: peak.amplitude,
                threshold: opts.threshold,
            });
        }
        if peak.amplitude < opts.threshold {
            return Ok(RampResult {
                v_drop: peak.v,
                t_drop: peak.t,
                options: opts.clone(),
                peaks,
            });
        }
        t = hit.t;
        y = hit.y;
        crossing = if crossing == Crossing::Falling {
            Crossing::Rising
        } else {
            Crossing::Falling
        };
    }
}
