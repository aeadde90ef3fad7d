//! Time series of the bogie at constant speed, sampled on a uniform output grid from the
//! integrator's dense output.

use crate::model::{Bogie, BogieParams};
/// A simulation whose integration failed: where it started and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("integrating the bogie at v = {v} m/s from x0 = {x0:?}: {source}")]
pub struct SimulationError {
    /// The speed [m/s].
    pub v: f64,
    /// The initial state.
    pub x0: [f64; 4],
    /// The integrator's error.
    pub source: continuation::Error,
}

type Result<T> = std::result::Result<T, SimulationError>;
use continuation::flow::FieldOde;
use continuation::{Dop853, IntegratorOptions};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// A sampled trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeSeries {
    /// Running speed [m/s].
    pub v: f64,
    /// Sample times [s].
    pub t: Vec<f64>,
    /// States (q1 [m], q2 [rad], q1' [m/s], q2' [rad/s]) at the sample times.
    pub x: Vec<[f64; 4]>,
}

impl TimeSeries {
    /// The samples as CSV with a header naming the units.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("t_s,q1_m,q2_rad,q1dot_m_per_s,q2dot_rad_per_s\n");
        for (t, x) in self.t.iter().zip(&self.x) {
            let _ = writeln!(s, "{t},{},{},{},{}", x[0], x[1], x[2], x[3]);
        }
        s
    }
}

/// Integrator steps allowed for `t_end` model seconds: 5,000 per second (the printed
/// bogie in flange contact needs about 450), at least 200,000. The budget scales with the
/// work instead of capping long runs, and still stops a run that crawls (a stiff
/// parameter set) with a message.
pub fn step_budget(t_end: f64) -> usize {
    (5000.0 * t_end).clamp(200_000.0, 1e9) as usize
}

/// Integrates the bogie from x0 at speed v for t_end seconds, sampled every dt seconds.
pub fn simulate(
    params: &BogieParams,
    v: f64,
    x0: [f64; 4],
    t_end: f64,
    dt: f64,
) -> Result<TimeSeries> {
    simulate_window(params, v, x0, 0.0, t_end, dt)
}

/// Integrates the bogie from x0 (at t = 0) at speed v to t_end, keeping only the samples
/// t_from, t_from + dt, ..., t_end: a long run whose end alone matters stores no more
/// than that end.
pub fn simulate_window(
    params: &BogieParams,
    v: f64,
    x0: [f64; 4],
    t_from: f64,
    t_end: f64,
    dt: f64,
) -> Result<TimeSeries> {
    let n = ((t_end - t_from) / dt).round() as usize;
    let mut t: Vec<f64> = (0..=n)
        .map(|i| t_from + i as f64 * dt)
        .filter(|&t| t < t_end)
        .collect();
    t.push(t_end);
    let mut ode = FieldOde::new(Bogie::new(params.clone()), v);
    let ys = Dop853::new(IntegratorOptions {
        max_steps: step_budget(t_end),
        ..IntegratorOptions::with_tolerances(1e-10, 1e-13)
    })
    .sample(&mut ode, 0.0, &x0, &t)
    .map_err(|source| SimulationError { v, x0, source })?;
    let x = ys.into_iter().map(|y| [y[0], y[1], y[2], y[3]]).collect();
    Ok(TimeSeries { v, t, x })
}
