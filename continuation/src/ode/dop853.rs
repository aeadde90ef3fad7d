//! The Dormand-Prince 8(5,3) stepper: Hairer's error estimator and step-size controller,
//! first-same-as-last derivative reuse and the 7th-order continuous extension.

use super::dop853_tableau::{A, C, D, E3, E5, STAGES, STAGES_DENSE};
use super::{Ode, kernels};
use crate::error::{Error, IntegrationError, Result};
use crate::system::Piece;
use serde::{Deserialize, Serialize};

/// Tolerances and limits of the integrator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct IntegratorOptions {
    /// Relative tolerance per component.
    pub rtol: f64,
    /// Absolute tolerance per component.
    pub atol: f64,
    /// First step size; 0 chooses one from the problem (Hairer's `hinit`). With
    /// `fixed_step` this is the constant step.
    pub h_init: f64,
    /// Largest step size allowed.
    pub h_max: f64,
    /// Largest number of accepted steps in one call.
    pub max_steps: usize,
    /// Take constant steps of `h_init` without error control (for convergence studies).
    pub fixed_step: bool,
    /// Only the first `error_components` components enter the error norm at the
    /// tolerances above; 0 means all. Used to let the state, not its variational matrix,
    /// choose the step sequence.
    pub error_components: usize,
    /// The components after the first `error_components` enter the error norm at the
    /// tolerances times this factor (None, the default: not at all). An Option rather
    /// than an infinite factor, so that the options survive a JSON round trip.
    pub tail_tolerance_factor: Option<f64>,
    /// For a piecewise-smooth right-hand side ([`Ode::switching_count`] > 0): evaluate
    /// one piece throughout each step and end steps on the switching surfaces (true,
    /// the default); false treats the right-hand side as smooth, so that the step size
    /// control shrinks the steps onto each kink.
    pub piecewise: bool,
    /// Gustafsson's predictive step size control on top of Hairer's: after two accepted
    /// steps, the next is no longer than the trend of their error constants err / h^8
    /// allows where that constant grows (as in RADAU5; Hairer and Wanner, Solving ODEs II,
    /// IV.8). It foresees a solution running into a steep stretch, where the standard
    /// controller proposes each step from the last one's error and has every step
    /// rejected once (a right-hand side approaching a pole).
    /// Default true; false is Hairer's DOP853 controller alone.
    pub predictive: bool,
    /// [`Dop853::integrate`] and [`Dop853::integrate_observed`] only: let the errors of
    /// this integrator's last complete integration of that kind (the same dimension and
    /// direction, a span within a factor 2, scaled to the new span, an initial state
    /// within 1 %) shorten the controller's steps where they foresee a rejection, and
    /// choose the first step.
    /// See [`Dop853::replay_step`]. Default false: each integration starts afresh.
    #[serde(default)]
    pub reuse_steps: bool,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-10,
            atol: 1e-12,
            h_init: 0.0,
            h_max: f64::MAX,
            max_steps: 200_000,
            fixed_step: false,
            error_components: 0,
            tail_tolerance_factor: None,
            piecewise: true,
            predictive: true,
            reuse_steps: false,
        }
    }
}

impl IntegratorOptions {
    /// Options with the given tolerances and all else default.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            ..Self::default()
        }
    }

    fn validate(&self) -> Result<()> {
        let ok = self.rtol > 0.0
            && self.rtol.is_finite()
            && self.atol >= 0.0
            && self.atol.is_finite()
            && self.h_init >= 0.0
            && self.h_max > 0.0
            && self.max_steps > 0
            && (!self.fixed_step || self.h_init > 0.0)
            && self
                .tail_tolerance_factor
                .is_none_or(|f| f > 0.0 && f.is_finite());
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidArgument(format!(
                "integrator options out of range: {self:?}"
            )))
        }
    }
}

/// Work counters of an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
    /// Accepted steps that end on a switching surface of a piecewise-smooth right-hand
    /// side (each costs one step attempt more: the one that found the crossing).
    #[serde(default)]
    pub landings: usize,
}

/// The ends of one accepted step: times, states and the states' derivatives.
#[derive(Debug, Clone, Copy)]
pub struct StepEnds<'a> {
    /// Start time.
    pub t0: f64,
    /// End time.
    pub t1: f64,
    /// y(t0).
    pub y0: &'a [f64],
    /// y(t1).
    pub y1: &'a [f64],
    /// y'(t0).
    pub f0: &'a [f64],
    /// y'(t1).
    pub f1: &'a [f64],
}

/// An adaptive Dormand-Prince 8(5,3) integrator. It owns all its work arrays, so a step
/// allocates nothing. Use [`Dop853::start`] and then [`Dop853::step`] for full control
/// (dense output of the last step via [`Dop853::dense`]), or the one-call helpers
/// [`Dop853::integrate`], [`Dop853::sample`] and [`Dop853::integrate_until`].
#[derive(Debug, Clone)]
pub struct Dop853 {
    opts: IntegratorOptions,
    n: usize,
    t: f64,
    y: Vec<f64>,
    /// g(t, y) at the current point (first same as last).
    f: Vec<f64>,
    /// Proposed size of the next step, signed in the direction of integration.
    h: f64,
    dir: f64,
    last_rejected: bool,
    t_old: f64,
    h_old: f64,
    y_old: Vec<f64>,
    k: Vec<Vec<f64>>,
    ytmp: Vec<f64>,
    dense: Vec<Vec<f64>>,
    /// Scratch for the 5th- and 3rd-order error vectors.
    e5: Vec<f64>,
    e3: Vec<f64>,
    dense_ready: bool,
    steps_this_call: usize,
    stats: Stats,
    /// (|h|, err) of the last accepted step on the current piece: the trend of
    /// [`IntegratorOptions::predictive`].
    trend: Option<(f64, f64)>,
    /// Switching functions of a piecewise-smooth right-hand side held to pieces (0: the
    /// right-hand side is treated as smooth).
    switches: usize,
    /// The piece the steps from the current point evaluate.
    piece: Piece,
    /// The piece the last accepted step evaluated (its dense output's).
    step_piece: Piece,
    /// The switching functions at the current point and at a step's candidate end.
    sw: Vec<f64>,
    sw_end: Vec<f64>,
    /// Scratch for locating a crossing: a state and its switching functions.
    probe: Vec<f64>,
    sw_probe: Vec<f64>,
    /// The step attempts of the last complete integration (`IntegratorOptions::reuse_steps`).
    memory: StepMemory,
    /// Those attempts mapped onto this integration, if they are of its kind.
    replay: Option<Replay>,
}

/// The step attempts of the last complete integration, and of the one being recorded.
#[derive(Debug, Clone, Default)]
struct StepMemory {
    attempts: Vec<Attempt>,
    /// Dimension and signed span of that integration, and its initial state's error
    /// components.
    n: usize,
    span: f64,
    y0: Vec<f64>,
    /// The integration being recorded: its start and signed span, its initial state's
    /// error components and its attempts.
    recording: Option<(f64, f64)>,
    recorded_y0: Vec<f64>,
    recorded: Vec<Attempt>,
}

/// One step attempt, accepted or rejected, as fractions of its integration's span:
/// where it started and ended, and the length of step its error test says would meet
/// the tolerances there (the controller's proposal from it, h SAFE / err^(1/8)).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Attempt {
    start: f64,
    end: f64,
    allowed: f64,
}

/// The remembered attempts mapped onto the current integration.
#[derive(Debug, Clone, Copy)]
struct Replay {
    t0: f64,
    span: f64,
    /// Attempts before this one end before the current point.
    first: usize,
}

/// A remembered attempt limits a step over it to this many times its allowed length: a
/// step that meets the tolerances with err = SAFE^8 (the allowed length's aim),
/// lengthened by 1.1, predicts err = 0.92.
const REPLAY_STRETCH: f64 = 1.1;

/// The remembered attempts are replayed onto an integration whose initial state (its
/// error components) lies within this relative distance of theirs.
const REPLAY_NEAR: f64 = 1e-2;

/// Where a candidate step leaves its piece.
enum Cross {
    /// At this time, across this surface.
    At(f64, usize),
    /// At the start, across this surface: the piece is stale.
    Stale(usize),
}

/// The step size controller's safety factor (Hairer's `safe`).
const SAFE: f64 = 0.9;

/// The next step's size after an accepted step of size h with factor fac: no longer than
/// h after a rejection.
fn proposal(h: f64, fac: f64, after_rejection: bool) -> f64 {
    let next = h.abs() / fac;
    if after_rejection {
        next.min(h.abs())
    } else {
        next
    }
}

/// The step that Gustafsson's predictive controller allows after an accepted step of size
/// `h` with error `err`, the last accepted one before it having had `h_prev` and `err_prev`
/// (all scaled as DOP853's err, which behaves like C h^8): where the error constant C
/// grew by gamma from that step to this one, the next step is sized for gamma C, as if
/// the constant kept growing at that rate. None where it did not grow (the standard
/// proposal stands) or the errors are too small to carry a trend. Never below a sixth of
/// h, the standard controller's own limit.
fn predictive_step(h: f64, err: f64, h_prev: f64, err_prev: f64) -> Option<f64> {
    if !(err_prev > 0.0 && err > 1e-12) {
        return None;
    }
    let gamma = (err / err_prev) * (h_prev / h).powi(8);
    (gamma > 1.0).then(|| (h * SAFE * (gamma * err).powf(-1.0 / 8.0)).max(h / 6.0))
}

impl Dop853 {
    /// A new integrator with the given options.
    pub fn new(opts: IntegratorOptions) -> Self {
        Self {
            opts,
            n: 0,
            t: 0.0,
            y: Vec::new(),
            f: Vec::new(),
            h: 0.0,
            dir: 1.0,
            last_rejected: false,
            t_old: 0.0,
            h_old: 0.0,
            y_old: Vec::new(),
            k: Vec::new(),
            ytmp: Vec::new(),
            dense: Vec::new(),
            e5: Vec::new(),
            e3: Vec::new(),
            dense_ready: false,
            steps_this_call: 0,
            stats: Stats::default(),
            trend: None,
            switches: 0,
            piece: Piece::default(),
            step_piece: Piece::default(),
            sw: Vec::new(),
            sw_end: Vec::new(),
            probe: Vec::new(),
            sw_probe: Vec::new(),
            memory: StepMemory::default(),
            replay: None,
        }
    }

    /// The options in force.
    pub fn options(&self) -> &IntegratorOptions {
        &self.opts
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Start time of the last accepted step.
    pub fn t_prev(&self) -> f64 {
        self.t_old
    }

    /// State at the start of the last accepted step.
    pub fn y_prev(&self) -> &[f64] {
        &self.y_old
    }

    /// Work counters since the last [`Dop853::start`].
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Sets the initial value y(t0) = y0 for an integration toward `t_end` (which fixes the
    /// direction and, with automatic `h_init`, the scale of the first step).
    pub fn start<O: Ode + ?Sized>(
        &mut self,
        ode: &mut O,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<()> {
        self.start_run(ode, t0, y0, t_end, false)
    }

    /// [`Dop853::start`], and where `replay`, recording this integration's attempts and
    /// replaying the remembered ones where they are of its kind (see
    /// [`Dop853::begin_replay`]).
    fn start_run<O: Ode + ?Sized>(
        &mut self,
        ode: &mut O,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        replay: bool,
    ) -> Result<()> {
        self.opts.validate()?;
        let n = ode.dim();
        if y0.len() != n {
            return Err(Error::InvalidArgument(format!(
                "initial state has {} components, the system {n}",
                y0.len()
            )));
        }
        if !t0.is_finite() || !t_end.is_finite() {
            return Err(Error::InvalidArgument(format!(
                "integration interval [{t0}, {t_end}] is not finite"
            )));
        }
        if y0.iter().any(|v| !v.is_finite()) {
            return Err(Error::Integration(IntegrationError::NonFiniteState {
                t: t0,
            }));
        }
        if self.n != n || self.k.len() != STAGES_DENSE {
            self.n = n;
            self.y = vec![0.0; n];
            self.f = vec![0.0; n];
            self.y_old = vec![0.0; n];
            self.ytmp = vec![0.0; n];
            self.k = vec![vec![0.0; n]; STAGES_DENSE];
            self.dense = vec![vec![0.0; n]; 8];
            self.e5 = vec![0.0; n];
            self.e3 = vec![0.0; n];
        }
        self.t = t0;
        self.y.copy_from_slice(y0);
        self.t_old = t0;
        self.h_old = 0.0;
        self.y_old.copy_from_slice(y0);
        self.dir = if t_end >= t0 { 1.0 } else { -1.0 };
        self.stats = Stats::default();
        self.trend = None;
        self.replay = None;
        self.last_rejected = false;
        self.dense_ready = false;
        self.steps_this_call = 0;
        self.switches = if self.opts.piecewise && !self.opts.fixed_step {
            ode.switching_count()
        } else {
            0
        };
        if self.switches > 64 {
            return Err(Error::InvalidArgument(format!(
                "{} switching functions: at most 64 are supported",
                self.switches
            )));
        }
        if self.switches > 0 {
            self.sw.resize(self.switches, 0.0);
            self.sw_end.resize(self.switches, 0.0);
            self.sw_probe.resize(self.switches, 0.0);
            self.probe.resize(n, 0.0);
            ode.switching(&self.y, &mut self.sw);
            self.piece = Piece::of(&self.sw);
            self.step_piece = self.piece;
            ode.set_piece(Some(self.piece));
        } else {
            ode.set_piece(None);
        }
        ode.rhs(t0, &self.y, &mut self.f);
        self.stats.evaluations += 1;
        let span = (t_end - t0).abs();
        let remembered = if replay {
            self.begin_replay(t0, t_end - t0)
        } else {
            self.memory.recording = None;
            None
        };
        self.h = if self.opts.fixed_step || self.opts.h_init > 0.0 {
            self.opts.h_init
        } else if let Some(h) = remembered {
            h
        } else {
            self.initial_step(ode, span)
        };
        self.h = self.dir * self.h.min(self.opts.h_max).min(span.max(f64::MIN_POSITIVE));
        Ok(())
    }

    /// Error scale of a component whose values at the step's ends are `a` and `b`.
    fn scale(&self, a: f64, b: f64) -> f64 {
        self.opts.atol + self.opts.rtol * a.abs().max(b.abs())
    }

    fn error_dim(&self) -> usize {
        match self.opts.error_components {
            0 => self.n,
            m => m.min(self.n),
        }
    }

    /// Hairer's starting step: a step whose explicit-Euler error estimate meets the tolerance.
    fn initial_step<O: Ode + ?Sized>(&mut self, ode: &mut O, span: f64) -> f64 {
        let m = self.error_dim();
        let (mut d0, mut d1) = (0.0, 0.0);
        for i in 0..m {
            let sk = self.scale(self.y[i], self.y[i]);
            d0 += (self.y[i] / sk).powi(2);
            d1 += (self.f[i] / sk).powi(2);
        }
        let (d0, d1) = ((d0 / m as f64).sqrt(), (d1 / m as f64).sqrt());
        let mut h0 = if d0 < 1e-10 || d1 < 1e-10 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(self.opts.h_max).min(span.max(1e-300));
        for i in 0..self.n {
            self.ytmp[i] = self.y[i] + self.dir * h0 * self.f[i];
        }
        let k = &mut self.k[1];
        ode.rhs(self.t + self.dir * h0, &self.ytmp, k);
        self.stats.evaluations += 1;
        let mut d2 = 0.0;
        for i in 0..m {
            let sk = self.opts.atol + self.opts.rtol * self.y[i].abs();
            d2 += ((self.k[1][i] - self.f[i]) / sk).powi(2);
        }
        let d2 = (d2 / m as f64).sqrt() / h0;
        let dmax = d1.max(d2);
        let h1 = if dmax <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dmax).powf(1.0 / 8.0)
        };
        (100.0 * h0).min(h1).min(self.opts.h_max)
    }

    /// Computes stages 1..=11 and the 8th-order solution for step `h` into `self.ytmp`,
    /// with AVX2 where the CPU has it (`kernels`; the same bits either way).
    fn try_step<O: Ode + ?Sized>(&mut self, ode: &mut O, h: f64) {
        #[cfg(target_arch = "x86_64")]
        if kernels::has_avx2() {
            // SAFETY: the CPU has AVX2, detected just above.
            return unsafe { self.try_step_avx2(ode, h) };
        }
        self.try_step_body(ode, h)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn try_step_avx2<O: Ode + ?Sized>(&mut self, ode: &mut O, h: f64) {
        self.try_step_body(ode, h)
    }

    /// Each stage is a sum of axpy updates over whole stage vectors (the loop the
    /// compiler vectorizes), skipping the tableau's zeros.
    #[inline(always)]
    fn try_step_body<O: Ode + ?Sized>(&mut self, ode: &mut O, h: f64) {
        self.k[0].copy_from_slice(&self.f);
        for s in 1..=STAGES {
            // Stage s < 12 is a Runge-Kutta stage; s == 12 forms the new solution.
            kernels::stage(&mut self.ytmp, &self.y, &self.k[..s], &A[s][..s], h);
            if s < STAGES {
                let (_, rest) = self.k.split_at_mut(s);
                ode.rhs(self.t + C[s] * h, &self.ytmp, &mut rest[0]);
                self.stats.evaluations += 1;
            }
        }
    }

    /// Hairer's combined 5th/3rd-order error estimate, scaled by the tolerances (the
    /// tail components at `tail_tolerance_factor` times them, when there is one), with
    /// AVX2 where the CPU has it.
    fn error_norm(&mut self, h: f64) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if kernels::has_avx2() {
            // SAFETY: the CPU has AVX2, detected just above.
            return unsafe { self.error_norm_avx2(h) };
        }
        self.error_norm_body(h)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn error_norm_avx2(&mut self, h: f64) -> f64 {
        self.error_norm_body(h)
    }

    #[inline(always)]
    fn error_norm_body(&mut self, h: f64) -> f64 {
        let head = self.error_dim();
        let tail = self.opts.tail_tolerance_factor;
        let m = if tail.is_some() { self.n } else { head };
        kernels::combination(&mut self.e5[..m], &self.k[..STAGES], &E5[..STAGES]);
        kernels::combination(&mut self.e3[..m], &self.k[..STAGES], &E3[..STAGES]);
        let (mut err5, mut err3) = (0.0, 0.0);
        for i in 0..m {
            let mut sk = self.scale(self.y[i], self.ytmp[i]);
            if let (Some(f), true) = (tail, i >= head) {
                sk *= f;
            }
            err5 += (self.e5[i] / sk).powi(2);
            err3 += (self.e3[i] / sk).powi(2);
        }
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        h.abs() * err5 / (deno * m as f64).sqrt()
    }

    /// Takes one accepted step that does not pass `t_stop` (which must lie ahead in the
    /// direction of integration, or equal t). Returns the new time.
    ///
    /// For a piecewise-smooth right-hand side a step evaluates one piece throughout
    /// (its formula extended past the switching surfaces, where it is smooth). An
    /// accepted step whose end lies on another piece is not kept: the first crossing is
    /// located on its dense output and the step is taken again to end there, on the
    /// surface, and the steps after it evaluate the piece beyond. So no step straddles
    /// a kink of the right-hand side, where the error estimate would shrink the steps
    /// by orders of magnitude, with several rejected attempts at each passage.
    pub fn step<O: Ode + ?Sized>(&mut self, ode: &mut O, t_stop: f64) -> Result<f64> {
        // A step cut to end on a switching surface: its size and the surface.
        let mut landing: Option<(f64, usize)> = None;
        // The step to go on with after a landing: the controller's proposal after the
        // step that found the crossing.
        let mut after_landing = 0.0;
        let mut stale_flips = 0;
        loop {
            let Some((h, last)) = self.next_attempt(landing, t_stop)? else {
                // t_stop is within rounding of t: arrive without a step.
                self.t = t_stop;
                return Ok(self.t);
            };
            let err = self.attempt(ode, h);
            if !err.is_finite() || err > 1.0 {
                self.reject(h, err)?;
                landing = None;
                continue;
            }
            let root = err.powf(1.0 / 8.0);
            let fac = (root / SAFE).clamp(1.0 / 6.0, 3.0);
            if self.switches > 0 && landing.is_none() {
                match self.crossing(ode, h)? {
                    None => {}
                    Some(Cross::Stale(i)) => {
                        // The step's start lies on surface i and the piece is the one
                        // the solution has just left: evaluate the other.
                        stale_flips += 1;
                        if stale_flips > 2 {
                            return Err(Error::Integration(IntegrationError::StuckOnSurface {
                                t: self.t,
                                surface: i,
                            }));
                        }
                        self.piece = self.piece.across(i);
                        ode.set_piece(Some(self.piece));
                        ode.rhs(self.t, &self.y, &mut self.f);
                        self.stats.evaluations += 1;
                        continue;
                    }
                    Some(Cross::At(t_cross, i)) => {
                        // Taken again even where the crossing is the step's end: locating
                        // it used `ytmp` as scratch for the dense output's stages.
                        after_landing = proposal(h, fac, self.last_rejected);
                        landing = Some((t_cross - self.t, i));
                        continue;
                    }
                }
            }
            let t_new = if last { t_stop } else { self.t + h };
            self.accept(ode, h, t_new, landing.map(|(_, i)| i), root);
            if !self.opts.fixed_step {
                let h_new = match landing {
                    // A new piece: the last steps' errors say nothing about it.
                    Some(_) => {
                        self.trend = None;
                        after_landing
                    }
                    None => self.next_step(h, err, fac),
                };
                self.h = self.dir * h_new;
            }
            self.last_rejected = false;
            return Ok(self.t);
        }
    }

    /// The step to attempt next toward `t_stop` and whether it ends there: the landing
    /// step where one is pending, else the controller's (shortened by the step memory),
    /// stretched to t_stop where it would end a hair short of it. None when t_stop is
    /// within rounding of t.
    fn next_attempt(
        &mut self,
        landing: Option<(f64, usize)>,
        t_stop: f64,
    ) -> Result<Option<(f64, bool)>> {
        if self.steps_this_call >= self.opts.max_steps {
            return Err(Error::Integration(IntegrationError::TooManySteps {
                t: self.t,
                t_end: t_stop,
                max_steps: self.opts.max_steps,
            }));
        }
        let remaining = t_stop - self.t;
        if remaining.abs() <= 4.0 * f64::EPSILON * self.t.abs() {
            return Ok(None);
        }
        let (h, last) = match landing {
            Some((h, _)) => (h, false),
            None => {
                let h = self.dir * self.replay_step(self.h.abs()).min(self.opts.h_max);
                let last = self.dir * (self.t + h * (1.0 + 1e-8) - t_stop) >= 0.0;
                (if last { remaining } else { h }, last)
            }
        };
        if h.abs() <= 4.0 * f64::EPSILON * self.t.abs().max(1e-300) {
            return Err(Error::Integration(IntegrationError::StepSizeTooSmall {
                t: self.t,
                h,
            }));
        }
        Ok(Some((h, last)))
    }

    /// The candidate step of size `h` into `ytmp` and its scaled error (0 for fixed
    /// steps, infinite for a non-finite state).
    fn attempt<O: Ode + ?Sized>(&mut self, ode: &mut O, h: f64) -> f64 {
        self.try_step(ode, h);
        let finite = self.ytmp.iter().all(|v| v.is_finite());
        if self.opts.fixed_step && finite {
            0.0
        } else if finite {
            self.error_norm(h)
        } else {
            f64::INFINITY
        }
    }

    /// A rejected attempt of size `h` with error `err`: the step shrinks (by at most 3
    /// for a finite error, by 10 for a non-finite state); with fixed steps, an error.
    fn reject(&mut self, h: f64, err: f64) -> Result<()> {
        self.stats.rejected += 1;
        self.last_rejected = true;
        if self.opts.fixed_step {
            return Err(Error::Integration(IntegrationError::NonFiniteState {
                t: self.t + h,
            }));
        }
        let root = err.powf(1.0 / 8.0);
        let fac = if err.is_finite() {
            (root / SAFE).min(3.0)
        } else {
            10.0
        };
        self.record_attempt(h, root);
        self.h = h / fac;
        Ok(())
    }

    /// Accepts the candidate step of size `h` as ending at `t_new`: the derivative at the
    /// new point is stage 12 (also the next step's k0), on the piece beyond switching
    /// surface `landed_on` where the step lands on one.
    fn accept<O: Ode + ?Sized>(
        &mut self,
        ode: &mut O,
        h: f64,
        t_new: f64,
        landed_on: Option<usize>,
        root: f64,
    ) {
        self.step_piece = self.piece;
        if let Some(i) = landed_on {
            self.piece = self.piece.across(i);
            ode.set_piece(Some(self.piece));
            self.stats.landings += 1;
        }
        {
            let (_, rest) = self.k.split_at_mut(STAGES);
            ode.rhs(t_new, &self.ytmp, &mut rest[0]);
        }
        self.stats.evaluations += 1;
        self.stats.steps += 1;
        self.steps_this_call += 1;
        self.record_attempt(h, root);
        self.t_old = self.t;
        self.h_old = h;
        std::mem::swap(&mut self.y_old, &mut self.y);
        self.y.copy_from_slice(&self.ytmp);
        self.f.copy_from_slice(&self.k[STAGES]);
        self.t = t_new;
        self.dense_ready = false;
        if self.switches > 0 {
            ode.switching(&self.y, &mut self.sw);
        }
    }

    /// The size of the step after an accepted step of size `h` with error `err` and
    /// factor `fac`: Hairer's proposal, no longer than the predictive control allows.
    fn next_step(&mut self, h: f64, err: f64, fac: f64) -> f64 {
        let next = proposal(h, fac, self.last_rejected);
        if self.opts.predictive {
            let predicted = self
                .trend
                .and_then(|(h_prev, err_prev)| predictive_step(h.abs(), err, h_prev, err_prev));
            self.trend = Some((h.abs(), err));
            predicted.map_or(next, |p| next.min(p))
        } else {
            next
        }
    }

    /// Whether the candidate step of size `h` (in `ytmp`, accepted by the error test)
    /// leaves the current piece, and where: the first sign change of a switching
    /// function, located on the candidate's dense output.
    fn crossing<O: Ode + ?Sized>(&mut self, ode: &mut O, h: f64) -> Result<Option<Cross>> {
        ode.switching(&self.ytmp, &mut self.sw_end);
        let mut first: Option<(f64, usize)> = None;
        let mut dense_built = false;
        for i in 0..self.switches {
            let end_side = self.sw_end[i] >= 0.0;
            if end_side == self.piece.side(i) {
                continue;
            }
            if (self.sw[i] >= 0.0) == end_side {
                // No sign change: the start lies on the surface (a step landed there)
                // on the side the solution goes on to.
                if dense_built {
                    self.undo_candidate();
                }
                return Ok(Some(Cross::Stale(i)));
            }
            if !dense_built {
                self.candidate_dense(ode, h);
                dense_built = true;
            }
            let (t0, s0, s1) = (self.t, self.sw[i], self.sw_end[i]);
            let mut probe = std::mem::take(&mut self.probe);
            let mut values = std::mem::take(&mut self.sw_probe);
            let root = crate::roots::brent(
                |t| {
                    self.dense(ode, t, &mut probe);
                    ode.switching(&probe, &mut values);
                    Ok(values[i])
                },
                t0,
                t0 + h,
                s0,
                s1,
                1e-12 * h.abs(),
            );
            self.probe = probe;
            self.sw_probe = values;
            let t_cross = match root {
                Ok(t) => t,
                Err(e) => {
                    self.undo_candidate();
                    return Err(e);
                }
            };
            if first.is_none_or(|(t, _)| self.dir * (t_cross - t) < 0.0) {
                first = Some((t_cross, i));
            }
        }
        if dense_built {
            self.undo_candidate();
        }
        Ok(first.map(|(t_cross, i)| {
            if (t_cross - self.t).abs() <= 1e-9 * h.abs() {
                // The crossing is at the start: the start lies on surface i.
                Cross::Stale(i)
            } else {
                Cross::At(t_cross, i)
            }
        }))
    }

    /// Makes the candidate step of size `h` the last accepted one for its dense output
    /// (undone by [`Dop853::undo_candidate`]).
    fn candidate_dense<O: Ode + ?Sized>(&mut self, ode: &mut O, h: f64) {
        {
            let (_, rest) = self.k.split_at_mut(STAGES);
            ode.rhs(self.t + h, &self.ytmp, &mut rest[0]);
        }
        self.stats.evaluations += 1;
        std::mem::swap(&mut self.y_old, &mut self.y);
        self.y.copy_from_slice(&self.ytmp);
        self.t_old = self.t;
        self.h_old = h;
        self.step_piece = self.piece;
        self.dense_ready = false;
        self.prepare_dense(ode);
    }

    /// Back to the start of the step after [`Dop853::candidate_dense`] (the last
    /// accepted step's dense output is gone: a step is taken next).
    fn undo_candidate(&mut self) {
        std::mem::swap(&mut self.y_old, &mut self.y);
        self.h_old = 0.0;
        self.dense_ready = false;
    }

    /// Prepares the continuous extension of the last accepted step (three extra stages).
    fn prepare_dense<O: Ode + ?Sized>(&mut self, ode: &mut O) {
        if self.dense_ready {
            return;
        }
        let (n, h) = (self.n, self.h_old);
        if self.switches > 0 {
            ode.set_piece(Some(self.step_piece));
        }
        for s in 13..STAGES_DENSE {
            for i in 0..n {
                let mut acc = 0.0;
                for (j, a) in A[s][..s].iter().enumerate() {
                    if *a != 0.0 {
                        acc += a * self.k[j][i];
                    }
                }
                self.ytmp[i] = self.y_old[i] + h * acc;
            }
            let (_, rest) = self.k.split_at_mut(s);
            ode.rhs(self.t_old + C[s] * h, &self.ytmp, &mut rest[0]);
            self.stats.evaluations += 1;
        }
        if self.switches > 0 {
            ode.set_piece(Some(self.piece));
        }
        for i in 0..n {
            let ydiff = self.y[i] - self.y_old[i];
            let bspl = h * self.k[0][i] - ydiff;
            self.dense[0][i] = self.y_old[i];
            self.dense[1][i] = ydiff;
            self.dense[2][i] = bspl;
            self.dense[3][i] = ydiff - h * self.k[STAGES][i] - bspl;
            for (r, drow) in D.iter().enumerate() {
                let mut acc = 0.0;
                for (j, d) in drow.iter().enumerate() {
                    if *d != 0.0 {
                        acc += d * self.k[j][i];
                    }
                }
                self.dense[4 + r][i] = h * acc;
            }
        }
        self.dense_ready = true;
    }

    /// Writes the 7th-order interpolant of the last accepted step at time `t` (which should
    /// lie in that step) into `out`.
    pub fn dense<O: Ode + ?Sized>(&mut self, ode: &mut O, t: f64, out: &mut [f64]) {
        if self.h_old == 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        self.prepare_dense(ode);
        let s = (t - self.t_old) / self.h_old;
        let s1 = 1.0 - s;
        let d = &self.dense;
        for (i, o) in out.iter_mut().enumerate() {
            *o = d[0][i]
                + s * (d[1][i]
                    + s1 * (d[2][i]
                        + s * (d[3][i]
                            + s1 * (d[4][i] + s * (d[5][i] + s1 * (d[6][i] + s * d[7][i]))))));
        }
    }

    /// Integrates from (t0, y0) to `t_end` and returns y(t_end).
    pub fn integrate<O: Ode + ?Sized>(
        &mut self,
        ode: &mut O,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<Vec<f64>> {
        self.integrate_observed(ode, t0, y0, t_end, &mut |_| {})
    }

    /// Integrates like [`Dop853::integrate`] and calls `on_step` with the ends of every
    /// accepted step (states and their derivatives, which the integrator holds anyway:
    /// observing costs no evaluation).
    pub fn integrate_observed<O: Ode + ?Sized>(
        &mut self,
        ode: &mut O,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        on_step: &mut dyn FnMut(StepEnds<'_>),
    ) -> Result<Vec<f64>> {
        self.start_run(ode, t0, y0, t_end, self.opts.reuse_steps)?;
        while self.t != t_end {
            let before = self.stats.steps;
            self.step(ode, t_end)?;
            if self.stats.steps > before {
                on_step(StepEnds {
                    t0: self.t_old,
                    t1: self.t,
                    y0: &self.y_old,
                    y1: &self.y,
                    f0: &self.k[0],
                    f1: &self.f,
                });
            }
        }
        if let Some((_, span)) = self.memory.recording.take() {
            let m = &mut self.memory;
            std::mem::swap(&mut m.attempts, &mut m.recorded);
            std::mem::swap(&mut m.y0, &mut m.recorded_y0);
            (m.n, m.span) = (self.n, span);
        }
        Ok(self.y.clone())
    }

    /// Starts recording the step attempts of an integration over `span` from `t0`, and
    /// maps the remembered ones onto it where they were recorded by one of the same kind
    /// (dimension, direction, a span within a factor 2, an initial state within
    /// [`REPLAY_NEAR`]): returns the first step they allow, to start with instead of
    /// Hairer's estimate.
    fn begin_replay(&mut self, t0: f64, span: f64) -> Option<f64> {
        let dim = self.error_dim();
        let m = &mut self.memory;
        m.recorded.clear();
        m.recording = Some((t0, span));
        m.recorded_y0.clear();
        m.recorded_y0.extend_from_slice(&self.y[..dim]);
        // Same direction and within a factor 2 (a negative ratio: the other direction).
        let ratio = span / m.span;
        let same_kind = m.n == self.n && (0.5..=2.0).contains(&ratio);
        if !same_kind || m.attempts.is_empty() || m.y0.len() != dim {
            return None;
        }
        let (mut d2, mut n2) = (0.0, 0.0);
        for (a, b) in m.y0.iter().zip(&m.recorded_y0) {
            d2 += (a - b) * (a - b);
            n2 += a * a;
        }
        if d2 > REPLAY_NEAR * REPLAY_NEAR * n2 {
            return None;
        }
        self.replay = Some(Replay { t0, span, first: 0 });
        Some(self.replay_step(span.abs()))
    }

    /// Records a step attempt of size `h` from the current point whose error was
    /// `root`^8 (in an integration that records them; the controller's eighth root,
    /// taken once for both).
    fn record_attempt(&mut self, h: f64, root: f64) {
        let m = &mut self.memory;
        let Some((t0, span)) = m.recording else {
            return;
        };
        // The controller's proposal, unclamped but for a rise of at most 6 (err = 0).
        let factor = if root.is_finite() {
            (SAFE / root).min(6.0)
        } else {
            0.1
        };
        m.recorded.push(Attempt {
            start: (self.t - t0) / span,
            end: (self.t + h - t0) / span,
            allowed: (h / span).abs() * factor,
        });
    }

    /// The size of the next step, given the controller's proposal `h_ctrl` (> 0): no
    /// longer than [`REPLAY_STRETCH`] times the allowed length of any remembered attempt
    /// it overlaps, unless it ends before that attempt starts.
    ///
    /// Why: the orbits a shooting Newton iteration or a continuation step integrates
    /// one after another differ little, and so do the errors along them; the
    /// controller proposes each step from the last one's error, and so meets each jump
    /// of the error constant with a rejection, on every integration again. The last
    /// integration's attempts know where those jumps lie. They
    /// only ever shorten the controller's steps, so the error test still decides every
    /// step, and they hold errors, not step sizes: a stretch the last integration took
    /// in short steps after a rejection does not keep this one's steps short.
    fn replay_step(&mut self, h_ctrl: f64) -> f64 {
        let Some(r) = &mut self.replay else {
            return h_ctrl;
        };
        let attempts = &self.memory.attempts;
        let length = r.span.abs();
        let s = (self.t - r.t0) / r.span;
        while r.first < attempts.len() && attempts[r.first].end <= s {
            r.first += 1;
        }
        let mut h = h_ctrl / length;
        loop {
            let mut limit = h;
            for a in &attempts[r.first..] {
                if a.start >= s + h {
                    break;
                }
                if a.end > s {
                    limit = limit.min((REPLAY_STRETCH * a.allowed).max(a.start - s));
                }
            }
            if limit >= h {
                return h * length;
            }
            h = limit;
        }
    }

    /// Integrates from (t0, y0) and returns the solution at each of `times` (monotone in
    /// the direction of integration, none before t0), from the dense output.
    pub fn sample<O: Ode + ?Sized>(
        &mut self,
        ode: &mut O,
        t0: f64,
        y0: &[f64],
        times: &[f64],
    ) -> Result<Vec<Vec<f64>>> {
        let Some(&t_end) = times.last() else {
            return Ok(Vec::new());
        };
        let dir = if t_end >= t0 { 1.0 } else { -1.0 };
        if times
            .windows(2)
            .any(|w| dir * (w[1] - w[0]) < 0.0 || !w[1].is_finite())
            || times.first().is_some_and(|&t| dir * (t - t0) < 0.0)
        {
            return Err(Error::InvalidArgument(
                "sample times must be finite, monotone and not before t0".into(),
            ));
        }
        self.start(ode, t0, y0, t_end)?;
        let mut out = Vec::with_capacity(times.len());
        let mut next = 0;
        let mut buf = vec![0.0; self.n];
        while next < times.len() && times[next] == t0 {
            out.push(y0.to_vec());
            next += 1;
        }
        while next < times.len() {
            self.step(ode, t_end)?;
            while next < times.len() && dir * (times[next] - self.t) <= 0.0 {
                if times[next] == self.t {
                    out.push(self.y.clone());
                } else {
                    self.dense(ode, times[next], &mut buf);
                    out.push(buf.clone());
                }
                next += 1;
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The options survive a JSON round trip (plans and checkpoints store them), with
    /// and without a tail factor; a factor that is not positive and finite is refused.
    #[test]
    fn options_round_trip_through_json() {
        for opts in [
            IntegratorOptions::default(),
            IntegratorOptions {
                error_components: 4,
                tail_tolerance_factor: Some(10.0),
                ..IntegratorOptions::default()
            },
        ] {
            let text = serde_json::to_string(&opts).unwrap();
            let back: IntegratorOptions = serde_json::from_str(&text).unwrap();
            assert_eq!(back, opts, "{text}");
        }
        let bad = IntegratorOptions {
            tail_tolerance_factor: Some(0.0),
            ..IntegratorOptions::default()
        };
        assert!(matches!(bad.validate(), Err(Error::InvalidArgument(_))));
    }

    /// y' = y cos t, y(0) = 1: y = exp(sin t).
    struct ExpSin;
    impl Ode for ExpSin {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[0] * t.cos();
        }
    }

    fn fixed_step_error(h: f64) -> f64 {
        let opts = IntegratorOptions {
            h_init: h,
            fixed_step: true,
            ..Default::default()
        };
        let y = Dop853::new(opts)
            .integrate(&mut ExpSin, 0.0, &[1.0], 4.0)
            .expect("fixed-step integration");
        (y[0] - 4.0f64.sin().exp()).abs()
    }

    /// y' = y^2, y(0) = 1: y = 1 / (1 - t), a pole at t = 1 that the error constant
    /// grows toward step after step.
    struct Pole;
    impl Ode for Pole {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[0] * y[0];
        }
    }

    /// y' = sum_k sech^2((t - c_k) / w) / w, three pulses of width w = 1e-2 at c_k =
    /// 0.2, 0.45, 0.7: y = y(0) + sum_k [tanh((t - c_k) / w) + tanh(c_k / w)]. Between
    /// the pulses the steps grow long, and the controller runs into each pulse with a
    /// step that is rejected.
    struct Pulses;
    const PULSES: [f64; 3] = [0.2, 0.45, 0.7];
    const PULSE_WIDTH: f64 = 1e-2;
    impl Ode for Pulses {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, _y: &[f64], dy: &mut [f64]) {
            dy[0] = PULSES
                .iter()
                .map(|c| 1.0 / (PULSE_WIDTH * ((t - c) / PULSE_WIDTH).cosh().powi(2)))
                .sum();
        }
    }
    fn pulses_exact(y0: f64, t: f64) -> f64 {
        y0 + PULSES
            .iter()
            .map(|c| ((t - c) / PULSE_WIDTH).tanh() + (c / PULSE_WIDTH).tanh())
            .sum::<f64>()
    }

    /// With `reuse_steps` the second integration of (nearly) the same problem foresees
    /// the rejections of the first: measured 2 rejections against 21 on the pulses, 7
    /// steps more (128 against 121), 8 % fewer attempts, the value as accurate. Where
    /// the remembered attempts are not of the same kind (initial state 1 % or more away,
    /// span more than twice or less than half as long, the other direction, another
    /// dimension), the integration is the fresh integrator's to the last bit.
    #[test]
    fn remembered_attempts_foresee_the_rejections() {
        let opts = |reuse_steps: bool| IntegratorOptions {
            reuse_steps,
            ..IntegratorOptions::with_tolerances(1e-10, 1e-12)
        };
        let fresh = |y0: f64, t_end: f64| {
            let mut integrator = Dop853::new(opts(false));
            let y = integrator
                .integrate(&mut Pulses, 0.0, &[y0], t_end)
                .unwrap();
            (y[0], integrator.stats())
        };
        let mut reusing = Dop853::new(opts(true));
        let mut run = |y0: f64, t_end: f64| {
            let y = reusing.integrate(&mut Pulses, 0.0, &[y0], t_end).unwrap();
            (y[0], reusing.stats())
        };
        // Nothing remembered yet: the fresh integration.
        let (y_first, first) = run(1.0, 1.0);
        assert_eq!((y_first, first), fresh(1.0, 1.0));
        assert!(first.rejected >= 6, "{first:?}");
        // Remembered: an initial state 1e-6 away.
        let y0 = 1.0 + 1e-6;
        let (y_again, again) = run(y0, 1.0);
        eprintln!("first {first:?}, again {again:?}");
        assert!(
            4 * again.rejected <= first.rejected,
            "{again:?} against {first:?}"
        );
        assert!(
            again.steps <= first.steps + first.steps / 10,
            "{again:?} against {first:?}"
        );
        assert!(
            again.steps + again.rejected < first.steps + first.rejected,
            "{again:?} against {first:?}"
        );
        for (y, y0) in [(y_first, 1.0), (y_again, y0)] {
            let exact = pulses_exact(y0, 1.0);
            assert!((y - exact).abs() < 1e-8 * exact, "{y} against {exact}");
        }
        // Not of the same kind: the fresh integration, bit for bit.
        for (y0, t_end) in [(1.05, 1.0), (1.0, 2.5), (1.0, 0.4)] {
            run(1.0, 1.0);
            assert_eq!(
                run(y0, t_end),
                fresh(y0, t_end),
                "y0 = {y0}, t_end = {t_end}"
            );
        }
        // Another dimension: the same pulses in two components.
        struct TwoPulses;
        impl Ode for TwoPulses {
            fn dim(&self) -> usize {
                2
            }
            fn rhs(&mut self, t: f64, _y: &[f64], dy: &mut [f64]) {
                Pulses.rhs(t, &[0.0], &mut dy[..1]);
                dy[1] = dy[0];
            }
        }
        run(1.0, 1.0);
        let y2 = reusing
            .integrate(&mut TwoPulses, 0.0, &[1.0, 1.0], 1.0)
            .unwrap();
        let mut fresh2 = Dop853::new(opts(false));
        let y2_fresh = fresh2
            .integrate(&mut TwoPulses, 0.0, &[1.0, 1.0], 1.0)
            .unwrap();
        assert_eq!((y2, reusing.stats()), (y2_fresh, fresh2.stats()));
        // The other direction: the same span backwards.
        reusing.integrate(&mut Pulses, 0.0, &[1.0], 1.0).unwrap();
        let back = reusing.integrate(&mut Pulses, 1.0, &[1.0], 0.0).unwrap();
        let mut fresh_back = Dop853::new(opts(false));
        let back_fresh = fresh_back.integrate(&mut Pulses, 1.0, &[1.0], 0.0).unwrap();
        assert_eq!((back, reusing.stats()), (back_fresh, fresh_back.stats()));
    }

    /// On the approach to a pole the standard controller has about every step rejected
    /// once; the predictive one foresees the growth of the error constant. Measured on
    /// the way to t = 1 - 1e-4: 76 rejections against none, 79 accepted steps each, the
    /// value to the same accuracy (relative errors 8.2e-8 and 9.3e-8).
    #[test]
    fn predictive_control_foresees_a_pole() {
        let t_end = 1.0 - 1e-4;
        let run = |predictive: bool| {
            let mut integrator = Dop853::new(IntegratorOptions {
                predictive,
                ..IntegratorOptions::with_tolerances(1e-10, 1e-12)
            });
            let y = integrator.integrate(&mut Pole, 0.0, &[1.0], t_end).unwrap();
            let exact = 1.0 / (1.0 - t_end);
            ((y[0] - exact).abs() / exact, integrator.stats())
        };
        let (err_std, std) = run(false);
        let (err_pred, pred) = run(true);
        eprintln!("standard {err_std:.1e} {std:?}, predictive {err_pred:.1e} {pred:?}");
        assert!(err_std < 1e-7 && err_pred < 1e-7, "{err_std} {err_pred}");
        assert!(4 * pred.rejected < std.rejected, "{pred:?} against {std:?}");
        assert!(
            pred.steps <= std.steps + std.steps / 10,
            "{pred:?} against {std:?}"
        );
    }

    /// Halving a constant step divides the global error by 2^8: the method has order 8.
    /// Observed orders within 0.5 of 8 pass (the asymptotic regime before round-off).
    #[test]
    fn convergence_order_is_eight() {
        let hs = [0.4, 0.2, 0.1];
        let errs: Vec<f64> = hs.iter().map(|&h| fixed_step_error(h)).collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (order - 8.0).abs() < 0.5,
                "observed order {order}, errors {errs:?}"
            );
        }
    }

    /// With error control the global error tracks the tolerance: within a factor 100
    /// of rtol over a range of tolerances (the controller bounds the local error only).
    #[test]
    fn adaptive_error_follows_tolerance() {
        for rtol in [1e-6, 1e-9, 1e-12] {
            let mut s = Dop853::new(IntegratorOptions::with_tolerances(rtol, rtol));
            let y = s.integrate(&mut ExpSin, 0.0, &[1.0], 10.0).unwrap();
            let err = (y[0] - 10.0f64.sin().exp()).abs();
            assert!(err < 100.0 * rtol, "rtol {rtol}: error {err}");
        }
    }

    /// The dense output is accurate to the tolerance between the steps, also backward:
    /// within 100 times rtol with Hairer's controller alone (measured: 47 times). The
    /// 7th-order interpolant's error is not what the step size control measures, and it
    /// grows with the step: with the predictive control (the default) the sequence
    /// differs and holds one step of 0.551 s where Hairer's longest is 0.403 s (both pass
    /// the error test at their ends), and the interpolant inside it is off by 190 times
    /// rtol; that run is held to 250 times. Over rtol 1e-7 to 1e-13 the two lie at 12-47
    /// and 6-190 times rtol.
    #[test]
    fn dense_output_matches_closed_form() {
        for (predictive, bound) in [(false, 1e-9), (true, 2.5e-9)] {
            let times: Vec<f64> = (0..=200).map(|i| 0.037 * i as f64).collect();
            let mut s = Dop853::new(IntegratorOptions {
                predictive,
                ..IntegratorOptions::with_tolerances(1e-11, 1e-13)
            });
            let ys = s.sample(&mut ExpSin, 0.0, &[1.0], &times).unwrap();
            for (t, y) in times.iter().zip(&ys) {
                let e = (y[0] - t.sin().exp()).abs();
                assert!(
                    e < bound,
                    "predictive {predictive}, t = {t}: dense error {e}"
                );
            }
            let back: Vec<f64> = times.iter().rev().map(|t| t - 7.4).collect();
            let y7 = 7.4f64.sin().exp();
            let yb = s.sample(&mut ExpSin, 7.4, &[y7], &back).unwrap();
            for (t, y) in back.iter().zip(&yb) {
                let e = (y[0] - t.sin().exp()).abs();
                assert!(
                    e < bound,
                    "predictive {predictive}, t = {t}: backward dense error {e}"
                );
            }
        }
    }

    #[test]
    fn rejects_bad_input() {
        let mut s = Dop853::new(IntegratorOptions::default());
        let invalid = |r: Result<Vec<f64>>| matches!(r, Err(Error::InvalidArgument(_)));
        assert_eq!(
            s.integrate(&mut ExpSin, 0.0, &[f64::NAN], 1.0),
            Err(Error::Integration(IntegrationError::NonFiniteState {
                t: 0.0
            }))
        );
        assert!(invalid(s.integrate(&mut ExpSin, 0.0, &[1.0, 2.0], 1.0)));
        let mut bad = Dop853::new(IntegratorOptions::with_tolerances(-1.0, 0.0));
        assert!(invalid(bad.integrate(&mut ExpSin, 0.0, &[1.0], 1.0)));
    }

    /// y' = y^2 blows up at t = 1: the integrator reports it instead of looping.
    #[test]
    fn blow_up_is_an_error() {
        let r = Dop853::new(IntegratorOptions::default()).integrate(&mut Pole, 0.0, &[1.0], 2.0);
        assert!(
            matches!(
                r,
                Err(Error::Integration(
                    IntegrationError::StepSizeTooSmall { .. }
                        | IntegrationError::NonFiniteState { .. }
                ))
            ),
            "{r:?}"
        );
    }
}
