//! Periodic orbits by single or multiple shooting, as a [`ContinuationProblem`].
//!
//! Unknowns u = (x_0, ..., x_{M-1}, T): the starts of M segments of equal duration and the
//! period. With a spatio-temporal symmetry S (an involution with f(S x) = S f(x), and
//! orbits with x(t + T/2) = S x(t), such as the symmetric orbits of an odd field) only half
//! the period is shot, which halves the work. Residuals, with tau = T / (M k), k = 2 with
//! the symmetry and 1 without:
//!
//! ```text
//! x_{i+1} = phi_tau(x_i),  i < M - 1;     S x_0 = phi_tau(x_{M-1})     (S = I without symmetry)
//! <x_0 - x_ref, f_ref> = 0                                              (phase condition)
//! ```
//!
//! The phase condition puts x_0 on the hyperplane through a reference point orthogonal
//! to the reference velocity (integral-free, moved to each accepted orbit). The Newton
//! Jacobian is built from the segments' transition matrices, dphi/dT = f(x(tau)) / (M k)
//! and dphi/dp, all from the variational equations.

use super::extent::extents;
use super::floquet::{deflated_product_eigenvalues, product_eigenvalues, trivial_multiplier};
use crate::branch::{
    BranchEnd, ContinuationProblem, LocateMethod, SpecialKind, SpecialPoint, Spectrum,
    SpectrumKind, StopReason,
};
use crate::equilibrium::solve_equilibrium;
use crate::error::{Error, Guarded, IterateRejection, Result};
use crate::flow::{FlowDerivatives, StateTrace, flow, flow_traced, flow_with_derivatives_traced};
use crate::hopf::{HopfOptions, locate_hopf};
use crate::newton::{NewtonOptions, NewtonReport, newton};
use crate::ode::{Dop853, IntegratorOptions};
use crate::system::VectorField;
use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Options of the shooting discretization.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ShootingOptions {
    /// Number of shooting segments M >= 1 (per shot interval: half a period with symmetry).
    pub segments: usize,
    /// Integrator tolerances for the segments.
    pub integrator: IntegratorOptions,
    /// Typical size of each state component in the arclength norm (empty: all 1).
    pub state_scales: Vec<f64>,
    /// Typical size of the period in the arclength norm.
    pub period_scale: f64,
    /// A Newton iterate whose period leaves [T_ref / r, r T_ref] is rejected.
    pub period_ratio_guard: f64,
    /// A Newton iterate with some |x_c| / scale_c above this is rejected.
    pub state_guard: f64,
    /// A Newton iterate whose orbit crosses the phase condition's hyperplane at its start
    /// x_0 at a shallow angle, cos(f(x_0), f_ref) below this, is rejected (the step is
    /// cut). Where the orbit nearly touches the hyperplane the phase condition no longer
    /// fixes x_0 along the orbit, the corrector's tangent is dominated by x_0 sliding
    /// along it, and its parameter component can change sign without a fold: a false
    /// turn of the branch (AUTO-07p's demo `ab` near its second Hopf point; docs/method.md).
    pub min_phase_cosine: f64,
    /// Whether the phase condition's hyperplane at each accepted orbit also contains the
    /// orbit's centre (its time average): its normal is the velocity at x_0 without its
    /// component along x_0 - centre. Such a hyperplane cuts every orbit of a family that
    /// grows or shrinks about the centre at the same angle, where one through x_0 alone
    /// misses the shrinking orbits of a non-circular family (or meets them at a shallow
    /// angle) as the branch approaches a Hopf point; false: the hyperplane orthogonal to
    /// the velocity at x_0 (docs/method.md).
    pub phase_through_centre: bool,
    /// An accepted orbit whose start lies within this distance (max-norm in the state
    /// scales) of an equilibrium, or whose distance from it (shrinking along the
    /// tangent) would reach zero within one more step of the last one's length, and
    /// whose critical complex pair has the orbit's period (within 5 %), has collapsed
    /// onto a Hopf point: the branch ends there, with the Hopf point located on the
    /// equilibrium branch as its last special point (`StopReason::EndPoint`). None:
    /// never.
    pub collapse_tol: Option<f64>,
    /// The branch ends at the first orbit whose period exceeds this
    /// (`StopReason::PeriodBound`; AUTO-07p's UZSTOP on the period). None: no bound.
    pub period_max: Option<f64>,
    /// The branch ends approaching a homoclinic orbit (`StopReason::Homoclinic`) where
    /// its period grows along the branch while the parameter has all but stopped (the
    /// relative change of p per relative change of the period, |dp/dT| T / max(|p|, 1),
    /// below this) and the orbit passes close to an equilibrium (its slowest speed below
    /// `HOMOCLINIC_SPEED_RATIO` of its fastest). Near a homoclinic orbit p converges exponentially in the period (with
    /// the equilibrium's leading eigenvalue as the rate), so this falls without bound,
    /// where it is of order 1 on a branch of regular orbits (and zero only at a fold,
    /// where the period does not grow without bound either). None: never.
    pub homoclinic_elasticity: Option<f64>,
    /// The coarse evaluations ([`ContinuationProblem::residual_jacobian_coarse`], a
    /// corrector's predictor far from the branch) integrate at the tolerances times this
    /// factor (at least 1); None: they are accurate ones.
    pub coarse_tolerance_factor: Option<f64>,
    /// The orbits' extents ([`PeriodicOrbit::max_abs`]) are computed for the first this
    /// many state components (0: all). Each costs short integrations to the extrema.
    pub extent_components: usize,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        Self {
            segments: 1,
            integrator: IntegratorOptions::with_tolerances(1e-11, 1e-14),
            state_scales: Vec::new(),
            period_scale: 1.0,
            period_ratio_guard: 2.0,
            state_guard: f64::MAX,
            min_phase_cosine: 0.5,
            phase_through_centre: true,
            collapse_tol: Some(1e-3),
            period_max: None,
            homoclinic_elasticity: Some(1e-6),
            coarse_tolerance_factor: None,
            extent_components: 0,
        }
    }
}

/// One periodic orbit as plain data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeriodicOrbit {
    /// Parameter value.
    pub p: f64,
    /// Period T.
    pub period: f64,
    /// Start of each shooting segment.
    pub segment_starts: Vec<Vec<f64>>,
    /// Floquet multipliers of the full orbit (the trivial one included).
    pub multipliers: Vec<Complex<f64>>,
    /// |mu_trivial - 1| of the multiplier closest to 1 (0 for an exact orbit). Where a
    /// second multiplier joins the trivial one at +1 (at a fold, and next to a Hopf point)
    /// the pair is ill-conditioned and this grows like the square root of the
    /// integration error; [`PeriodicOrbit::trivial_defect`] does not.
    pub trivial_multiplier_distance: f64,
    /// The backward error of the trivial eigenpair (1, f(x_0)), |D (M v - v)| / |D v|
    /// (see [`PeriodicOrbitProblem::trivial_defect`]): the accuracy diagnostic that stays
    /// well conditioned at folds.
    #[serde(default)]
    pub trivial_defect: f64,
    /// Whether all non-trivial multipliers lie inside the unit circle.
    pub stable: bool,
    /// max over the orbit of |x_c|, per component (the first
    /// [`ShootingOptions::extent_components`] of them).
    pub max_abs: Vec<f64>,
}

/// The full period's segment starts and the critical mode's perturbations at them.
type StartsAndModes = (Vec<Vec<f64>>, Vec<DVector<f64>>);

/// Floquet multipliers (or the half-period map's eigenvalues).
type Multipliers = Vec<Complex<f64>>;

/// The periodic-orbit boundary-value problem of `field`.
#[derive(Debug, Clone)]
pub struct PeriodicOrbitProblem<F> {
    field: F,
    n: usize,
    opts: ShootingOptions,
    symmetry: Option<DMatrix<f64>>,
    integrator: Dop853,
    x_ref: Vec<f64>,
    f_ref: Vec<f64>,
    t_ref: f64,
    /// The segment flows of the last (u, p) integrated, with the state at their step
    /// ends: a second Jacobian, the multipliers or the extent at the same point cost no
    /// integration.
    cache: Option<(Traced, Vec<FlowDerivatives>)>,
    /// The step ends of the orbits accepted on a branch ([`ContinuationProblem::spectrum`]
    /// is asked at each), so that their extents need no second integration later.
    accepted: Vec<Traced>,
    /// The integrator of the coarse evaluations (None: they are accurate).
    coarse: Option<Dop853>,
}

/// The state at the step ends of each segment's integration at (u, p).
#[derive(Debug, Clone)]
struct Traced {
    u: DVector<f64>,
    p: f64,
    traces: Vec<StateTrace>,
}

impl Traced {
    fn is_at(&self, u: &DVector<f64>, p: f64) -> bool {
        self.u == *u && self.p == p
    }
}

impl<F: VectorField> PeriodicOrbitProblem<F> {
    /// The problem for `field`; `symmetry` is an involution S with f(S x) = S f(x) when
    /// the orbits satisfy x(t + T/2) = S x(t) (half-period shooting), else `None`.
    pub fn new(field: F, opts: ShootingOptions, symmetry: Option<DMatrix<f64>>) -> Result<Self> {
        let n = field.dim();
        if opts.segments == 0 {
            return Err(Error::InvalidArgument(
                "shooting needs at least one segment".into(),
            ));
        }
        if !opts.state_scales.is_empty()
            && (opts.state_scales.len() != n
                || opts.state_scales.iter().any(|s| s.is_nan() || *s <= 0.0))
        {
            return Err(Error::InvalidArgument(format!(
                "state_scales must be {n} positive numbers"
            )));
        }
        if let Some(s) = &symmetry {
            let id = DMatrix::<f64>::identity(n, n);
            if s.shape() != (n, n) || (s * s - id).abs().max() > 1e-12 {
                return Err(Error::InvalidArgument(
                    "the symmetry must be an n x n involution (S^2 = I)".into(),
                ));
            }
        }
        if let Some(k) = opts.coarse_tolerance_factor {
            if !(k >= 1.0 && k.is_finite()) {
                return Err(Error::InvalidArgument(format!(
                    "coarse_tolerance_factor {k} must be a finite number of at least 1"
                )));
            }
        }
        let integrator = Dop853::new(opts.integrator.clone());
        let coarse = coarse_integrator(&opts);
        Ok(Self {
            field,
            n,
            opts,
            symmetry,
            integrator,
            x_ref: vec![0.0; n],
            f_ref: vec![0.0; n],
            t_ref: 1.0,
            cache: None,
            accepted: Vec::new(),
            coarse,
        })
    }

    /// The symmetry S of half-period shooting, if any.
    pub fn symmetry(&self) -> Option<&DMatrix<f64>> {
        self.symmetry.as_ref()
    }

    /// At a symmetric orbit (u, p) of half-period shooting, the segment starts and the
    /// perturbations at them of the critical direction of a symmetry breaking: w at
    /// x_0 is the unit null vector of S Phi(T/2) + I (the half-period map's eigenvalue
    /// -1, the smallest singular vector), carried along the segments; the full
    /// period's 2 M starts are the M starts and their images under S, the perturbations
    /// there those at the M starts mapped by -S (w is antisymmetric). Errors without a
    /// symmetry.
    pub fn symmetry_breaking_mode(&mut self, u: &DVector<f64>, p: f64) -> Result<StartsAndModes> {
        let Some(s) = self.symmetry.clone() else {
            return Err(Error::InvalidArgument(
                "a symmetry-breaking mode needs half-period shooting with a symmetry".into(),
            ));
        };
        let factors = self.transition_matrices(u, p)?;
        let mut half = DMatrix::identity(self.n, self.n);
        for phi in &factors {
            half = phi * half;
        }
        let shifted = &s * half + DMatrix::identity(self.n, self.n);
        let svd = shifted.svd(false, true);
        let v_t = svd.v_t.expect("the right singular vectors were asked for");
        let k = svd.singular_values.imin();
        let mut w = DVector::from_iterator(self.n, v_t.row(k).iter().copied());
        let m = self.segments();
        let mut starts = Vec::with_capacity(2 * m);
        let mut modes = Vec::with_capacity(2 * m);
        for (i, phi) in factors.iter().enumerate() {
            starts.push(self.segment_start(u, i).to_vec());
            modes.push(w.clone());
            w = phi * w;
        }
        for i in 0..m {
            starts.push(
                (&s * DVector::from_column_slice(&starts[i]))
                    .as_slice()
                    .to_vec(),
            );
            modes.push(-(&s * &modes[i]));
        }
        Ok((starts, modes))
    }

    /// The vector field.
    pub fn field(&self) -> &F {
        &self.field
    }

    /// The options.
    pub fn options(&self) -> &ShootingOptions {
        &self.opts
    }

    fn segments(&self) -> usize {
        self.opts.segments
    }

    /// Replaces the integrator's tolerances (e.g. tighter ones to refine a point found
    /// on a branch traced at looser ones); the cached flows are dropped.
    pub fn set_integrator_options(&mut self, integrator: IntegratorOptions) {
        self.opts.integrator = integrator.clone();
        self.integrator = Dop853::new(integrator);
        self.coarse = coarse_integrator(&self.opts);
        self.cache = None;
    }

    /// Number of shooting segments M.
    pub fn segment_count(&self) -> usize {
        self.opts.segments
    }

    /// Shots per period: 2 with the half-period symmetry, else 1.
    pub fn shots_per_period(&self) -> f64 {
        if self.symmetry.is_some() { 2.0 } else { 1.0 }
    }

    /// The period in the unknowns.
    pub fn period(&self, u: &DVector<f64>) -> f64 {
        u[self.n * self.segments()]
    }

    /// The start of segment i in the unknowns.
    pub fn segment_start<'a>(&self, u: &'a DVector<f64>, i: usize) -> &'a [f64] {
        &u.as_slice()[i * self.n..(i + 1) * self.n]
    }

    /// The Hopf point the orbit (u, p) has collapsed onto, if it has (see
    /// `ShootingOptions::collapse_tol`): the equilibrium next to the orbit's start, close
    /// or approached along the `tangent` within a step `ds`, its critical pair of the
    /// orbit's period, and the Hopf point located on the equilibrium branch within 1 % of
    /// p (at least 0.01) ahead in the direction of travel.
    fn collapsed_onto_hopf(
        &self,
        u: &DVector<f64>,
        p: f64,
        tangent: &DVector<f64>,
        ds: f64,
    ) -> Result<Option<SpecialPoint>> {
        let dp_ds = tangent[self.n * self.segments() + 1];
        let Some(tol) = self.opts.collapse_tol else {
            return Ok(None);
        };
        let x0 = self.segment_start(u, 0);
        let Ok(eq) = solve_equilibrium(&self.field, x0, p, &Default::default()) else {
            return Ok(None);
        };
        let scale = |c: usize| self.opts.state_scales.get(c).copied().unwrap_or(1.0);
        let offset: Vec<f64> = (0..self.n).map(|c| (x0[c] - eq.x[c]) / scale(c)).collect();
        let distance = offset.iter().fold(0.0, |m: f64, d| m.max(d.abs()));
        // The Euclidean distance and its rate along the tangent (the equilibrium's own
        // motion, of order dp/ds, neglected: next to a Hopf point the orbit's amplitude
        // changes at a rate of order 1 and p at one of order the amplitude).
        let radius = offset.iter().map(|d| d * d).sum::<f64>().sqrt();
        let rate = (0..self.n)
            .map(|c| offset[c] * tangent[c] / scale(c))
            .sum::<f64>()
            / radius;
        let reached_within_a_step = rate < 0.0 && radius <= -rate * ds;
        let period = self.period(u);
        let of_the_period = eq
            .eigenvalues
            .iter()
            .any(|l| l.im > 0.0 && (2.0 * std::f64::consts::PI / l.im / period - 1.0).abs() < 0.05);
        if !((distance < tol || reached_within_a_step) && of_the_period) {
            return Ok(None);
        }
        let reach = 1e-2 * p.abs().max(1.0) * if dp_ds < 0.0 { -1.0 } else { 1.0 };
        // The Hopf point ahead must be the one collapsed onto: of the orbit's period too.
        let hopf = match locate_hopf(&self.field, &eq.x, p, p + reach, &HopfOptions::default()) {
            Ok(h) if (h.period / period - 1.0).abs() < 0.05 => h,
            _ => return Ok(None),
        };
        let mut end = hopf.x.repeat(self.segments());
        end.push(hopf.period);
        Ok(Some(SpecialPoint {
            kind: SpecialKind::Hopf,
            p: hopf.p,
            u: end,
            spectrum: None,
            period: Some(hopf.period),
            after: 0,
            test_value: hopf.real_part,
            p_uncertainty: 0.0,
            located_by: LocateMethod::Brent,
        }))
    }

    /// min |f| / max |f| over the step ends of the integration at (u, p) (integrated
    /// unless at hand): small where the orbit passes close to an equilibrium.
    fn slowest_speed_ratio(&mut self, u: &DVector<f64>, p: f64) -> Result<f64> {
        if self.traced_at(u, p).is_none() {
            self.segment_flows(u, p)?;
        }
        let at = self.traced_at(u, p).expect("the integration just done");
        let n = self.n;
        let speeds = at.traces.iter().flat_map(|tr| {
            tr.rates
                .chunks(n)
                .map(|f| f.iter().map(|v| v * v).sum::<f64>().sqrt())
        });
        let (lo, hi) = speeds.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        Ok(if hi > 0.0 { lo / hi } else { f64::NAN })
    }

    /// The step ends of the integration at (u, p) when it is the last one or an accepted
    /// branch point's.
    fn traced_at(&self, u: &DVector<f64>, p: f64) -> Option<&Traced> {
        self.cache
            .iter()
            .map(|(at, _)| at)
            .chain(self.accepted.iter().rev())
            .find(|at| at.is_at(u, p))
    }

    /// The normal of the phase hyperplane through x_0 and the centre of the orbit (u, p)
    /// closest to the velocity f0 at x_0: f0 without its component along x_0 - centre
    /// (see `ShootingOptions::phase_through_centre`). None where no integration of (u, p)
    /// is at hand, or where the hyperplane would meet the orbit at x_0 at a shallower
    /// angle than CENTRED_MIN_COSINE (a velocity nearly along the radius).
    fn centred_normal(&self, u: &DVector<f64>, p: f64, f0: &[f64]) -> Option<Vec<f64>> {
        let at = self.traced_at(u, p)?;
        let mut centre = orbit_mean(&at.traces, self.n)?;
        if let Some(s) = &self.symmetry {
            // The traces cover half the period; the other half is its image under S.
            let image = s * DVector::from_column_slice(&centre);
            for (c, i) in centre.iter_mut().zip(image.iter()) {
                *c = 0.5 * (*c + i);
            }
        }
        let radius: Vec<f64> = self
            .segment_start(u, 0)
            .iter()
            .zip(&centre)
            .map(|(x, c)| x - c)
            .collect();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let rr = dot(&radius, &radius);
        if rr.is_nan() || rr <= 0.0 {
            return None;
        }
        let along = dot(f0, &radius) / rr;
        let normal: Vec<f64> = f0.iter().zip(&radius).map(|(f, r)| f - along * r).collect();
        let cos = (dot(&normal, &normal) / dot(f0, f0)).sqrt();
        (cos >= CENTRED_MIN_COSINE).then_some(normal)
    }

    /// Sets the phase-condition reference: x_ref and the direction of f_ref (normalized).
    pub fn set_phase_reference(&mut self, x_ref: &[f64], velocity: &[f64], period: f64) {
        self.x_ref.copy_from_slice(x_ref);
        let norm = velocity
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt()
            .max(f64::MIN_POSITIVE);
        for (f, v) in self.f_ref.iter_mut().zip(velocity) {
            *f = v / norm;
        }
        self.t_ref = period;
    }

    /// Unknowns for an orbit through x0 with period guess T at p: the segment starts come
    /// from integrating x0 forward; the phase reference is set to x0.
    pub fn initial_unknowns(&mut self, x0: &[f64], period: f64, p: f64) -> Result<DVector<f64>> {
        let (n, m) = (self.n, self.segments());
        let tau = period / (m as f64 * self.shots_per_period());
        let mut u = DVector::zeros(n * m + 1);
        let mut x = x0.to_vec();
        for i in 0..m {
            u.as_mut_slice()[i * n..(i + 1) * n].copy_from_slice(&x);
            if i + 1 < m {
                x = flow(&self.field, &x, p, tau, &mut self.integrator)?;
            }
        }
        u[n * m] = period;
        let f0 = self.field.eval_vec(x0, p);
        self.set_phase_reference(x0, &f0, period);
        Ok(u)
    }

    /// Unknowns from an initial guess of each segment start (e.g. from a linear
    /// approximation); sets no reference.
    pub fn unknowns_from_starts(&self, starts: &[Vec<f64>], period: f64) -> DVector<f64> {
        let (n, m) = (self.n, self.segments());
        let mut u = DVector::zeros(n * m + 1);
        for (i, s) in starts.iter().enumerate().take(m) {
            u.as_mut_slice()[i * n..(i + 1) * n].copy_from_slice(s);
        }
        u[n * m] = period;
        u
    }

    /// Solves for the orbit at fixed p from the guess `u` (overwritten).
    pub fn solve(
        &mut self,
        u: &mut DVector<f64>,
        p: f64,
        opts: &NewtonOptions,
    ) -> Result<NewtonReport> {
        let nu = u.len();
        let mut full = DMatrix::zeros(nu, nu + 1);
        newton(
            |x, r, jac| {
                self.residual_jacobian(x, p, r, &mut full)?;
                jac.copy_from(&full.columns(0, nu));
                Ok(())
            },
            u,
            opts,
        )
    }

    /// Integrates every segment with its variational equations, or returns the flows of
    /// the last call when (u, p) is the same.
    fn segment_flows(&mut self, u: &DVector<f64>, p: f64) -> Result<Vec<FlowDerivatives>> {
        if let Some((at, flows)) = &self.cache {
            if at.is_at(u, p) {
                return Ok(flows.clone());
            }
        }
        let (flows, traces) = self.integrate_segments(u, p, false)?;
        let at = Traced {
            u: u.clone(),
            p,
            traces,
        };
        self.cache = Some((at, flows.clone()));
        Ok(flows)
    }

    /// Integrates every segment at (u, p) with its variational equations, accurately or
    /// with the coarse integrator (where there is one).
    fn integrate_segments(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        coarse: bool,
    ) -> Result<(Vec<FlowDerivatives>, Vec<StateTrace>)> {
        let m = self.segments();
        let tau = self.period(u) / (m as f64 * self.shots_per_period());
        if !(tau > 0.0 && tau.is_finite()) {
            return Err(Error::InvalidArgument(format!(
                "period {} is not positive",
                self.period(u)
            )));
        }
        let mut flows = Vec::with_capacity(m);
        let mut traces = Vec::with_capacity(m);
        for i in 0..m {
            let (fd, trace) = flow_with_derivatives_traced(
                &self.field,
                self.segment_start(u, i),
                p,
                tau,
                match (coarse, &mut self.coarse) {
                    (true, Some(c)) => c,
                    _ => &mut self.integrator,
                },
            )?;
            flows.push(fd);
            traces.push(trace);
        }
        Ok((flows, traces))
    }

    /// The shooting residual R(u, p) and its Jacobian [dR/du | dR/dp] from the segment
    /// flows at (u, p).
    fn write_residual_jacobian(
        &self,
        u: &DVector<f64>,
        p: f64,
        flows: &[FlowDerivatives],
        r: &mut DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) {
        let (n, m) = (self.n, self.segments());
        let nm = n * m;
        let k = self.shots_per_period();
        r.fill(0.0);
        jac.fill(0.0);
        let mut f_end = vec![0.0; n];
        for (i, fd) in flows.iter().enumerate() {
            self.field.eval(fd.x.as_slice(), p, &mut f_end);
            let row = i * n;
            let (target_col, closing) = if i + 1 < m {
                ((i + 1) * n, false)
            } else {
                (0, true)
            };
            for a in 0..n {
                let target = if closing {
                    match &self.symmetry {
                        Some(s) => (0..n).map(|b| s[(a, b)] * u[b]).sum::<f64>(),
                        None => u[a],
                    }
                } else {
                    u[target_col + a]
                };
                r[row + a] = fd.x[a] - target;
                for b in 0..n {
                    jac[(row + a, i * n + b)] += fd.phi[(a, b)];
                    let minus = if closing {
                        self.symmetry
                            .as_ref()
                            .map_or(if a == b { 1.0 } else { 0.0 }, |s| s[(a, b)])
                    } else if a == b {
                        1.0
                    } else {
                        0.0
                    };
                    jac[(row + a, target_col + b)] -= minus;
                }
                jac[(row + a, nm)] = f_end[a] / (m as f64 * k);
                jac[(row + a, nm + 1)] = fd.dxdp[a];
            }
        }
        let mut phase = 0.0;
        for a in 0..n {
            phase += (u[a] - self.x_ref[a]) * self.f_ref[a];
            jac[(nm, a)] = self.f_ref[a];
        }
        r[nm] = phase;
    }

    fn transition_matrices(&mut self, u: &DVector<f64>, p: f64) -> Result<Vec<DMatrix<f64>>> {
        Ok(self
            .segment_flows(u, p)?
            .into_iter()
            .map(|f| f.phi)
            .collect())
    }

    /// The backward error of the trivial eigenpair at a solution (u, p): |D (M v - v)| /
    /// |D v|, where v = f(x_0) is the velocity at the first segment start, M v the
    /// segments' transition matrices applied to it in turn (and S, with the symmetry) and
    /// D = diag(1 / state_scales). Every periodic orbit has M f(x_0) = f(x_0) exactly, so
    /// this measures how well the integrated orbit and its transition matrices honour that
    /// (closure and matrix error along the flow alike). Unlike the distance of the
    /// closest multiplier from 1, it stays well conditioned where a second multiplier
    /// reaches +1: at a fold of cycles the pair splits like the square root of the matrix
    /// error (5.8e-6 for a defect of 3e-11), which is not an inaccuracy of the orbit.
    pub fn trivial_defect(&mut self, u: &DVector<f64>, p: f64) -> Result<f64> {
        let flows = self.segment_flows(u, p)?;
        let v0 = DVector::from_vec(self.field.eval_vec(self.segment_start(u, 0), p));
        let mut w = v0.clone();
        for f in &flows {
            w = &f.phi * w;
        }
        if let Some(s) = &self.symmetry {
            w = s * w;
        }
        let scale = |i: usize| self.opts.state_scales.get(i).copied().unwrap_or(1.0);
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..self.n {
            num += ((w[i] - v0[i]) / scale(i)).powi(2);
            den += (v0[i] / scale(i)).powi(2);
        }
        Ok((num / den).sqrt())
    }

    /// The multipliers at a solution (u, p) with the trivial eigenpair's defect.
    pub fn multiplier_spectrum(&mut self, u: &DVector<f64>, p: f64) -> Result<Spectrum> {
        let (values, half_period) = self.multipliers_and_half_period(u, p)?;
        Ok(Spectrum {
            kind: SpectrumKind::Multipliers,
            values,
            trivial_defect: Some(self.trivial_defect(u, p)?),
            half_period,
        })
    }

    /// Floquet multipliers of the full orbit at a solution (u, p), from the segments'
    /// transition matrices without forming their product (see the `floquet` module).
    pub fn multipliers(&mut self, u: &DVector<f64>, p: f64) -> Result<Vec<Complex<f64>>> {
        Ok(self.multipliers_and_half_period(u, p)?.0)
    }

    /// The multipliers and, with a symmetry S, the half-period map's eigenvalues: x(T/2)
    /// = S x(0), so the full monodromy is (S Phi_{T/2})^2 for an involution S and the
    /// multipliers are the squares of the eigenvalues of S Phi_{T/2}.
    fn multipliers_and_half_period(
        &mut self,
        u: &DVector<f64>,
        p: f64,
    ) -> Result<(Multipliers, Option<Multipliers>)> {
        let mut factors = self.transition_matrices(u, p)?;
        if let (Some(s), Some(last)) = (&self.symmetry, factors.last_mut()) {
            *last = s * &*last;
        }
        let mut values = product_eigenvalues(&factors, 1)?;
        let off = trivial_multiplier(&values).map_or(f64::INFINITY, |(_, t)| (t - 1.0).norm());
        if off > DEFLATE_ABOVE {
            let velocities: Vec<Vec<f64>> = (0..self.segments())
                .map(|i| self.field.eval_vec(self.segment_start(u, i), p))
                .collect();
            values = deflated_product_eigenvalues(&factors, &velocities, 1)?;
        }
        if self.symmetry.is_none() {
            return Ok((values, None));
        }
        Ok((values.iter().map(|l| l.powu(2)).collect(), Some(values)))
    }

    /// max |x_c| over the orbit for each component ([`extents`]), from the step ends of
    /// the integration at (u, p) when it is the last one or an accepted branch point's,
    /// else from a new integration of the state.
    pub fn max_abs(&mut self, u: &DVector<f64>, p: f64) -> Result<Vec<f64>> {
        let known = self.traced_at(u, p).map(|at| at.traces.clone());
        let traces = match known {
            Some(t) => t,
            None => {
                let m = self.segments();
                let tau = self.period(u) / (m as f64 * self.shots_per_period());
                let mut traces = Vec::with_capacity(m);
                for i in 0..m {
                    let start = self.segment_start(u, i).to_vec();
                    let (_, trace) =
                        flow_traced(&self.field, &start, p, tau, &mut self.integrator)?;
                    traces.push(trace);
                }
                traces
            }
        };
        let components = match self.opts.extent_components {
            0 => self.n,
            k => k.min(self.n),
        };
        extents(&self.field, p, &traces, components, &mut self.integrator)
    }

    /// The orbit at a solution (u, p) as plain data.
    pub fn orbit(&mut self, u: &DVector<f64>, p: f64) -> Result<PeriodicOrbit> {
        let spectrum = self.multiplier_spectrum(u, p)?;
        self.orbit_with_spectrum(u, p, spectrum)
    }

    /// The orbit of a branch point as plain data (period, segment starts, multipliers,
    /// stability, extent), reusing the multipliers the continuation computed there.
    pub fn orbit_at(&mut self, point: &crate::branch::BranchPoint) -> Result<PeriodicOrbit> {
        self.orbit_from(&point.u, point.p, point.spectrum.as_ref())
    }

    /// The orbit of unknowns `u` at `p` as plain data, reusing `spectrum` (the
    /// multipliers of a branch point or special point, with their defect) when there is
    /// one.
    pub fn orbit_from(
        &mut self,
        u: &[f64],
        p: f64,
        spectrum: Option<&Spectrum>,
    ) -> Result<PeriodicOrbit> {
        let u = DVector::from_column_slice(u);
        match spectrum {
            Some(s) if s.kind == SpectrumKind::Multipliers && s.trivial_defect.is_some() => {
                self.orbit_with_spectrum(&u, p, s.clone())
            }
            _ => self.orbit(&u, p),
        }
    }

    /// The orbit as plain data, from its multiplier spectrum already computed (e.g. at
    /// a branch point), which saves integrating the variational equations again.
    fn orbit_with_spectrum(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        spectrum: Spectrum,
    ) -> Result<PeriodicOrbit> {
        let trivial = trivial_multiplier(&spectrum.values)
            .map(|(_, m)| (m - 1.0).norm())
            .unwrap_or(f64::NAN);
        Ok(PeriodicOrbit {
            p,
            period: self.period(u),
            segment_starts: (0..self.segments())
                .map(|i| self.segment_start(u, i).to_vec())
                .collect(),
            stable: spectrum.is_stable(),
            trivial_multiplier_distance: trivial,
            trivial_defect: spectrum.trivial_defect.unwrap_or(f64::NAN),
            multipliers: spectrum.values,
            max_abs: self.max_abs(u, p)?,
        })
    }
}

impl<F: VectorField> ContinuationProblem for PeriodicOrbitProblem<F> {
    fn dim(&self) -> usize {
        self.n * self.segments() + 1
    }

    fn residual_jacobian(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        r: &mut DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> Result<()> {
        let flows = self.segment_flows(u, p)?;
        self.write_residual_jacobian(u, p, &flows, r, jac);
        Ok(())
    }

    /// At the coarse integrator's tolerances (`ShootingOptions::coarse_tolerance_factor`);
    /// the flows are not cached, so nothing accurate is ever taken from them.
    fn residual_jacobian_coarse(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        r: &mut DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> Result<()> {
        if self.coarse.is_none() {
            return self.residual_jacobian(u, p, r, jac);
        }
        let (flows, _) = self.integrate_segments(u, p, true)?;
        self.write_residual_jacobian(u, p, &flows, r, jac);
        Ok(())
    }

    fn scales(&self) -> DVector<f64> {
        let (n, m) = (self.n, self.segments());
        // Each segment start is scaled by sqrt(M) so that the norm of the whole orbit, and
        // with it the meaning of a continuation step, does not depend on M.
        let root_m = (m as f64).sqrt();
        let mut s = DVector::from_element(n * m + 1, root_m);
        if !self.opts.state_scales.is_empty() {
            for i in 0..m {
                for c in 0..n {
                    s[i * n + c] = self.opts.state_scales[c] * root_m;
                }
            }
        }
        s[n * m] = self.opts.period_scale;
        s
    }

    fn check_iterate(&self, u: &DVector<f64>, p: f64) -> std::result::Result<(), IterateRejection> {
        let t = self.period(u);
        let g = self.opts.period_ratio_guard;
        if !(t > self.t_ref / g && t < self.t_ref * g) {
            return Err(IterateRejection {
                quantity: Guarded::Period,
                value: t,
                low: self.t_ref / g,
                high: self.t_ref * g,
            });
        }
        for (i, x) in u.iter().enumerate().take(self.n * self.segments()) {
            let s = self
                .opts
                .state_scales
                .get(i % self.n)
                .copied()
                .unwrap_or(1.0);
            if !x.is_finite() || (x / s).abs() > self.opts.state_guard {
                let limit = self.opts.state_guard * s;
                return Err(IterateRejection {
                    quantity: Guarded::StateComponent(i % self.n),
                    value: *x,
                    low: -limit,
                    high: limit,
                });
            }
        }
        let f0 = self.field.eval_vec(self.segment_start(u, 0), p);
        let norm = f0.iter().map(|v| v * v).sum::<f64>().sqrt();
        let cos = f0.iter().zip(&self.f_ref).map(|(a, b)| a * b).sum::<f64>() / norm;
        // A NaN cosine (a non-finite velocity) is rejected too.
        let shallow = cos.is_nan() || cos < self.opts.min_phase_cosine;
        if norm > 0.0 && shallow {
            return Err(IterateRejection {
                quantity: Guarded::PhaseCrossing,
                value: cos,
                low: self.opts.min_phase_cosine,
                high: 1.0,
            });
        }
        Ok(())
    }

    fn end_of_branch(
        &mut self,
        u: &DVector<f64>,
        p: f64,
        tangent: &DVector<f64>,
        ds: f64,
    ) -> Result<Option<BranchEnd>> {
        let period = self.period(u);
        if let Some(bound) = self.opts.period_max.filter(|b| period > *b) {
            let reason = StopReason::PeriodBound { period, bound };
            return Ok(Some(BranchEnd {
                reason,
                special: None,
            }));
        }
        let nm = self.n * self.segments();
        let (dt_ds, dp_ds) = (tangent[nm], tangent[nm + 1]);
        if let Some(limit) = self.opts.homoclinic_elasticity {
            let elasticity = (dp_ds / dt_ds).abs() * period / p.abs().max(1.0);
            let growing = dt_ds * period > 0.0 && elasticity < limit;
            if growing && self.slowest_speed_ratio(u, p)? < HOMOCLINIC_SPEED_RATIO {
                let reason = StopReason::Homoclinic { p, period };
                return Ok(Some(BranchEnd {
                    reason,
                    special: None,
                }));
            }
        }
        Ok(self
            .collapsed_onto_hopf(u, p, tangent, ds)?
            .map(|hopf| BranchEnd {
                reason: StopReason::EndPoint,
                special: Some(hopf),
            }))
    }

    fn period_of(&self, u: &[f64]) -> Option<f64> {
        u.get(self.n * self.segments()).copied()
    }

    fn accept(&mut self, u: &DVector<f64>, p: f64) -> Result<bool> {
        let x0 = self.segment_start(u, 0).to_vec();
        let f0 = self.field.eval_vec(&x0, p);
        let normal = match self.opts.phase_through_centre {
            true => self.centred_normal(u, p, &f0).unwrap_or(f0),
            false => f0,
        };
        let t = self.period(u);
        let old = (self.x_ref.clone(), self.f_ref.clone(), self.t_ref);
        self.set_phase_reference(&x0, &normal, t);
        Ok((self.x_ref.clone(), self.f_ref.clone(), self.t_ref) != old)
    }

    fn spectrum(&mut self, u: &DVector<f64>, p: f64) -> Result<Option<Spectrum>> {
        let spectrum = self.multiplier_spectrum(u, p)?;
        if let Some((at, _)) = &self.cache {
            if at.is_at(u, p) {
                self.accepted.push(at.clone());
            }
        }
        Ok(Some(spectrum))
    }
}

/// An orbit approaching a homoclinic one passes ever closer to its equilibrium, where it
/// slows down: the branch ends there (`ShootingOptions::homoclinic_elasticity`) only
/// where its slowest speed along the orbit is below this fraction of its fastest. A
/// canard explosion (AUTO-07p's `fhn`) also grows the period within a tiny parameter
/// interval, but its orbits keep a speed ratio of 0.05 (the Lorenz system's cycles have
/// 2e-6 where the elasticity reaches 1e-6).
const HOMOCLINIC_SPEED_RATIO: f64 = 1e-3;

/// Where the multiplier of the segments' product closest to 1 lies farther than this
/// from it, the product is ill-conditioned (multipliers spread over many orders of
/// magnitude, as near a homoclinic orbit) and the multipliers are computed again with
/// the trivial one deflated ([`deflated_product_eigenvalues`]). Well above the split
/// sqrt(e) of a fold's pair at the integration error e, so that regular orbits keep
/// the plain product's values.
const DEFLATE_ABOVE: f64 = 1e-3;

/// A phase hyperplane through the orbit's centre is used only where it meets the orbit
/// at x_0 with cos(f(x_0), normal) at least this (well above the iterates' guard
/// `min_phase_cosine`); else the hyperplane orthogonal to f(x_0) is.
const CENTRED_MIN_COSINE: f64 = 0.8;

/// The time average of the orbit pieces `traces` (step ends, by the trapezoidal rule);
/// None for an empty or zero-length trace.
fn orbit_mean(traces: &[StateTrace], n: usize) -> Option<Vec<f64>> {
    let mut sum = vec![0.0; n];
    let mut duration = 0.0;
    for tr in traces {
        for k in 1..tr.times.len() {
            let h = tr.times[k] - tr.times[k - 1];
            duration += h;
            let (a, b) = (
                &tr.states[(k - 1) * n..k * n],
                &tr.states[k * n..(k + 1) * n],
            );
            for ((s, x), y) in sum.iter_mut().zip(a).zip(b) {
                *s += 0.5 * h * (x + y);
            }
        }
    }
    (duration > 0.0).then(|| sum.iter().map(|s| s / duration).collect())
}

/// The integrator of the coarse evaluations, if `opts` asks for one.
fn coarse_integrator(opts: &ShootingOptions) -> Option<Dop853> {
    opts.coarse_tolerance_factor.map(|k| {
        Dop853::new(IntegratorOptions {
            rtol: opts.integrator.rtol * k,
            atol: opts.integrator.atol * k,
            ..opts.integrator.clone()
        })
    })
}
