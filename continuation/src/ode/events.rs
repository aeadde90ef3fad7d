//! Event location: the first time a scalar function of the state crosses zero, found by
//! Brent's method on the 7th-order dense output of the step where its sign changes.
//! This serves Poincare sections (g = a coordinate minus a level) and threshold crossings.

use super::{Dop853, Ode};
use crate::error::Result;
use crate::roots::brent;
use serde::{Deserialize, Serialize};

/// Which sign changes of the event function count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Crossing {
    /// From negative to non-negative.
    Rising,
    /// From positive to non-positive.
    Falling,
    /// Either.
    Either,
}

impl Crossing {
    fn matches(self, before: f64, after: f64) -> bool {
        match self {
            Crossing::Rising => before < 0.0 && after >= 0.0,
            Crossing::Falling => before > 0.0 && after <= 0.0,
            Crossing::Either => (before < 0.0 && after >= 0.0) || (before > 0.0 && after <= 0.0),
        }
    }
}

/// Where an event was found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventHit {
    /// Event time.
    pub t: f64,
    /// State at the event time (from the dense output).
    pub y: Vec<f64>,
}

impl Dop853 {
    /// Integrates from (t0, y0) toward `t_max` and stops at the first crossing of zero by
    /// `g(t, y)` in the direction `crossing`. A start on the zero set (up to round-off,
    /// as when restarting from a previous event) does not count. Returns `None` if no crossing happens before `t_max`. The event time is
    /// located to `t_tol` (absolute) on the dense output.
    #[allow(clippy::too_many_arguments)]
    pub fn integrate_until<O, G>(
        &mut self,
        ode: &mut O,
        t0: f64,
        y0: &[f64],
        t_max: f64,
        mut g: G,
        crossing: Crossing,
        t_tol: f64,
    ) -> Result<Option<EventHit>>
    where
        O: Ode + ?Sized,
        G: FnMut(f64, &[f64]) -> f64,
    {
        self.start(ode, t0, y0, t_max)?;
        let mut g_prev = g(t0, y0);
        let mut buf = vec![0.0; y0.len()];
        while self.t() != t_max {
            self.step(ode, t_max)?;
            let g_new = g(self.t(), self.y());
            if crossing.matches(g_prev, g_new) {
                let (ta, tb) = (self.t_prev(), self.t());
                let t_event = brent(
                    |t| {
                        self.dense(ode, t, &mut buf);
                        Ok(g(t, &buf))
                    },
                    ta,
                    tb,
                    g_prev,
                    g_new,
                    t_tol,
                )?;
                // A start on the zero set up to round-off (g(t0) ~ 1e-16 of either sign,
                // e.g. when restarting from the previous event) is not a crossing.
                if (t_event - t0).abs() <= 2.0 * t_tol + 8.0 * f64::EPSILON * t0.abs() {
                    g_prev = g_new;
                    continue;
                }
                self.dense(ode, t_event, &mut buf);
                return Ok(Some(EventHit { t: t_event, y: buf }));
            }
            if g_new != 0.0 {
                g_prev = g_new;
            }
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::IntegratorOptions;

    /// x'' = -x from (1, 0): x = cos t, so x falls through 0 at pi/2 and rises at 3 pi/2.
    struct Oscillator;
    impl Ode for Oscillator {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[1];
            dy[1] = -y[0];
        }
    }

    #[test]
    fn poincare_crossings_at_closed_form_times() {
        let mut s = Dop853::new(IntegratorOptions::with_tolerances(1e-12, 1e-14));
        let pi = std::f64::consts::PI;
        let down = s
            .integrate_until(
                &mut Oscillator,
                0.0,
                &[1.0, 0.0],
                10.0,
                |_, y| y[0],
                Crossing::Falling,
                1e-14,
            )
            .unwrap()
            .unwrap();
        assert!((down.t - pi / 2.0).abs() < 1e-11, "{}", down.t - pi / 2.0);
        assert!((down.y[1] + 1.0).abs() < 1e-10);
        let up = s
            .integrate_until(
                &mut Oscillator,
                0.0,
                &[1.0, 0.0],
                10.0,
                |_, y| y[0],
                Crossing::Rising,
                1e-14,
            )
            .unwrap()
            .unwrap();
        assert!((up.t - 1.5 * pi).abs() < 1e-11);
        // Starting on the section does not count: the next crossing of x' = 0 is at pi.
        let sec = s
            .integrate_until(
                &mut Oscillator,
                0.0,
                &[1.0, 0.0],
                10.0,
                |_, y| y[1],
                Crossing::Either,
                1e-14,
            )
            .unwrap()
            .unwrap();
        assert!((sec.t - pi).abs() < 1e-11);
        // restarting from an event (g there is round-off, not 0) finds the next one
        let again = s
            .integrate_until(
                &mut Oscillator,
                up.t,
                &up.y,
                20.0,
                |_, y| y[0],
                Crossing::Rising,
                1e-14,
            )
            .unwrap()
            .unwrap();
        assert!((again.t - 3.5 * pi).abs() < 1e-10, "{}", again.t);
    }

    /// y' = -y from 1 falls below 0.5 at t = ln 2 (a threshold crossing).
    #[test]
    fn threshold_crossing_time() {
        struct Decay;
        impl Ode for Decay {
            fn dim(&self) -> usize {
                1
            }
            fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
                dy[0] = -y[0];
            }
        }
        let mut s = Dop853::new(IntegratorOptions::with_tolerances(1e-12, 1e-14));
        let hit = s
            .integrate_until(
                &mut Decay,
                0.0,
                &[1.0],
                5.0,
                |_, y| y[0] - 0.5,
                Crossing::Falling,
                1e-15,
            )
            .unwrap()
            .unwrap();
        assert!((hit.t - 2f64.ln()).abs() < 1e-11);
        let none = s
            .integrate_until(
                &mut Decay,
                0.0,
                &[1.0],
                0.5,
                |_, y| y[0] - 0.5,
                Crossing::Falling,
                1e-15,
            )
            .unwrap();
        assert!(none.is_none());
    }
}
