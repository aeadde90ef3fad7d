//! Hunting risk at a given speed by structural-reliability methods (`bifur reliability`):
//! the limit state g(u) = v(theta(u)) - V in the standard normal space u of the random
//! inputs (v = v_NL: failure is a hunting orbit existing at V; or v = v_L: straight
//! running unstable), with its gradient from the critical speeds' sensitivities
//! (`critical::gradient`) and the isoprobabilistic transform's Jacobian. At each speed:
//! FORM (the design point, beta, Phi(-beta), the importance factors), SORM
//! (Hohenbichler-Rackwitz and Breitung) and importance sampling centred at the design
//! points (FORM from the origin and from the previous speed's design point; a mixture
//! where they differ), to a target coefficient of variation. The importance samples
//! start v_NL warm from the design point's folds (certified, cold where refused).

use super::error::StudyError;
use super::inputs::RandomInputs;
use super::quantity::{NodeState, RetryPolicy, SpeedPath, chained_speeds};
use super::risk::RiskResult;
use crate::critical::gradient::{linear_sensitivities, sensitivities};
use crate::critical::{
    BranchOptions, CriticalAnalysis, CriticalOptions, LinearCritical, NonlinearCritical, analyze,
    linear_critical_speed,
};
use crate::model::BogieParams;
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use uq::reliability::{
    DesignPoint, FormOptions, ImportanceOptions, ImportanceSampling, LimitState, ModelError,
    design_points, importance_sampling, sorm,
};

/// Which critical speed the limit state compares with the speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// v_NL: a hunting orbit exists at the speed (a large disturbance can start hunting).
    VNonlinear,
    /// v_L: straight running is unstable at the speed.
    VLinear,
}

/// Options of a reliability study.
#[derive(Debug, Clone, PartialEq)]
pub struct ReliabilityOptions {
    /// The speeds [m/s], increasing.
    pub speeds: Vec<f64>,
    /// The critical speed of the limit state.
    pub quantity: Quantity,
    /// FORM's options.
    pub form: FormOptions,
    /// Importance sampling's options.
    pub importance: ImportanceOptions,
    /// The difference step of SORM's Hessian in u.
    pub sorm_step: f64,
    /// A risk whose speed to report (interpolated between the speeds).
    pub risk: Option<f64>,
}

impl Default for ReliabilityOptions {
    fn default() -> Self {
        Self {
            speeds: vec![60.0],
            quantity: Quantity::VNonlinear,
            form: FormOptions {
                // v is accurate to 1e-9 m/s and its gradient to 1e-6: steps below 1e-4
                // (along the limit state, where beta changes to second order) and |g|
                // below 1e-8 of g(0) (4e-8 m/s on the paper's model, across it).
                step_tol: 1e-4,
                g_tol: 1e-8,
                ..FormOptions::default()
            },
            importance: ImportanceOptions::default(),
            sorm_step: 0.05,
            risk: None,
        }
    }
}

/// The results at one speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedReliability {
    /// The speed [m/s].
    pub speed: f64,
    /// The reliability index (negative where the mean inputs fail).
    pub beta: f64,
    /// FORM's probability Phi(-beta).
    pub p_form: f64,
    /// SORM's probability (Hohenbichler-Rackwitz), where SORM applies (beta > 0).
    pub p_sorm: Option<f64>,
    /// SORM's probability by Breitung's formula.
    pub p_sorm_breitung: Option<f64>,
    /// The principal curvatures at the design point.
    pub curvatures: Vec<f64>,
    /// Importance sampling at the design point.
    pub p_is: ImportanceSampling,
    /// The design point in the parameters' SI units.
    pub design_point: BTreeMap<String, f64>,
    /// The design point in the standard normal space.
    pub design_point_u: Vec<f64>,
    /// The importance factors alpha_i^2 by parameter.
    pub importance: BTreeMap<String, f64>,
    /// Further design points FORM found from other starts (farther from the origin);
    /// importance sampling draws from all of them.
    pub other_design_points: Vec<OtherDesignPoint>,
    /// Critical-speed analyses (with and without gradients).
    pub evaluations: usize,
    /// Of them, the importance samples warm-started from the design point's folds.
    pub warm_evaluations: usize,
    /// Wall time of this speed [s].
    pub wall_time_s: f64,
}

/// A further design point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OtherDesignPoint {
    /// Its reliability index.
    pub beta: f64,
    /// It in the standard normal space.
    pub design_point_u: Vec<f64>,
    /// It in the parameters' SI units.
    pub design_point: BTreeMap<String, f64>,
}

/// Two FORM results are one design point where they lie within this (relative to
/// max(1, |u*|)) of each other: FORM stops at steps of 1e-4.
const DISTINCT_DESIGN_POINTS: f64 = 1e-2;

/// The speed at which the failure probability reaches a given risk, interpolated
/// between the two computed speeds that bracket it (log P linear in the speed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RiskSpeed {
    /// The risk R.
    pub risk: f64,
    /// Where importance sampling's estimate reaches R [m/s].
    pub speed: Option<f64>,
    /// Where the upper end of its 95 % interval reaches R (the interval's low speed).
    pub lower: Option<f64>,
    /// Where the lower end reaches R (the interval's high speed).
    pub upper: Option<f64>,
    /// Where FORM's Phi(-beta) reaches R.
    pub speed_form: Option<f64>,
}

impl RiskSpeed {
    /// The risk's speeds in the results `speeds` (None where R is not bracketed).
    pub fn of(risk: f64, speeds: &[SpeedReliability]) -> Self {
        let at = |p: &dyn Fn(&SpeedReliability) -> f64| -> Option<f64> {
            speeds.windows(2).find_map(|w| {
                let (a, b) = (
                    p(&w[0]).max(f64::MIN_POSITIVE),
                    p(&w[1]).max(f64::MIN_POSITIVE),
                );
                let (la, lb, lr) = (a.ln(), b.ln(), risk.ln());
                ((la - lr) * (lb - lr) <= 0.0 && la != lb)
                    .then(|| w[0].speed + (lr - la) / (lb - la) * (w[1].speed - w[0].speed))
            })
        };
        Self {
            risk,
            speed: at(&|s| s.p_is.value),
            lower: at(&|s| s.p_is.upper),
            upper: at(&|s| s.p_is.lower),
            speed_form: at(&|s| s.p_form),
        }
    }
}

/// A reliability study's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReliabilityResult {
    /// The limit state's critical speed.
    pub quantity: Quantity,
    /// The uncertain parameters, in the order of u.
    pub parameters: Vec<String>,
    /// One entry per speed.
    pub speeds: Vec<SpeedReliability>,
    /// The speed of the risk asked for, if any.
    pub risk: Option<RiskSpeed>,
    /// `bifur risk`'s chaos surrogate over the same speeds, with its direct Monte Carlo
    /// checks, for comparison (with `--compare`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surrogate: Option<RiskResult>,
    /// Total wall time [s].
    pub wall_time_s: f64,
}

/// The limit state v(theta(u)) - speed. Its values (the importance samples) are
/// warm-started from the folds of `anchor` (the design point's analysis) where it is
/// set, through the studies' certified warm starts (`quantity::chained_speeds`, cold
/// where a warm result is refused); gradients (FORM's and SORM's points) come from cold
/// analyses.
struct CriticalSpeedLimit<'a> {
    inputs: &'a RandomInputs,
    base: &'a BogieParams,
    quantity: Quantity,
    speed: f64,
    anchor: Option<NodeState>,
    evaluations: AtomicUsize,
    warm: AtomicUsize,
}

impl<'a> CriticalSpeedLimit<'a> {
    fn new(
        inputs: &'a RandomInputs,
        base: &'a BogieParams,
        quantity: Quantity,
        speed: f64,
    ) -> Self {
        Self {
            inputs,
            base,
            quantity,
            speed,
            anchor: None,
            evaluations: AtomicUsize::new(0),
            warm: AtomicUsize::new(0),
        }
    }

    /// The UQ options first; where their one tier cannot certify v_NL, `critical`'s two
    /// tiers (a point in the far tail of k6, u = (-3.73, -1.64, 0.02), is certified
    /// there, at the same fold to 2e-9 m/s).
    fn analysis(
        &self,
        params: &BogieParams,
    ) -> Result<(LinearCritical, NonlinearCritical, BranchOptions), ModelError> {
        let first = BranchOptions::fold_search();
        match found(params, &first) {
            Ok((lin, nl)) => Ok((lin, nl, first)),
            Err(_) => {
                let second = BranchOptions::default();
                found(params, &second).map(|(lin, nl)| (lin, nl, second))
            }
        }
    }

    /// The critical speed at u alone.
    fn speed_at(&self, u: &[f64]) -> Result<f64, ModelError> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let params = self.inputs.params_at(self.base, u)?;
        if self.quantity == Quantity::VLinear {
            return Ok(linear_critical_speed(&params, &CriticalOptions::default())?.v_linear);
        }
        if let Some(anchor) = &self.anchor {
            let params_at = |z: &[f64]| self.inputs.params_at(self.base, z);
            let copts = CriticalOptions::default();
            let (speeds, _) = chained_speeds(
                u,
                Some(anchor),
                &params_at,
                &copts,
                &BranchOptions::fold_search(),
                &RetryPolicy::default(),
            );
            return match speeds {
                Ok(s) => {
                    if s.path == SpeedPath::Warm {
                        self.warm.fetch_add(1, Ordering::Relaxed);
                    }
                    Ok(s.v_nonlinear)
                }
                // The studies' path has already traced the branch cold at the UQ
                // options (and retried it finer): on to `critical`'s.
                Err(_) => Ok(found(&params, &BranchOptions::default())?.1.v_nonlinear),
            };
        }
        Ok(self.analysis(&params)?.1.v_nonlinear)
    }

    /// The critical speed at u with its gradient in u.
    fn speed_gradient_at(&self, u: &[f64]) -> Result<(f64, Vec<f64>), ModelError> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let params = self.inputs.params_at(self.base, u)?;
        let (v, dv_dtheta) = match self.quantity {
            Quantity::VLinear => {
                let lin = linear_critical_speed(&params, &CriticalOptions::default())?;
                (lin.v_linear, linear_sensitivities(&params, &lin)?)
            }
            Quantity::VNonlinear => {
                let (lin, nl, bopts) = self.analysis(&params)?;
                let s = sensitivities(&params, &lin, &nl, &bopts)?;
                let g = s.v_nonlinear.ok_or_else(|| {
                    s.v_nonlinear_unavailable
                        .clone()
                        .unwrap_or_else(|| "no gradient of v_NL".into())
                })?;
                (nl.v_nonlinear, g)
            }
        };
        // dtheta/du by central differences of the (analytic) transform.
        let names = self.inputs.names();
        let mut grad = vec![0.0; u.len()];
        for (j, g) in grad.iter_mut().enumerate() {
            let h = 1e-6;
            let (mut up, mut um) = (u.to_vec(), u.to_vec());
            up[j] += h;
            um[j] -= h;
            let (tp, tm) = (self.inputs.values_at(&up), self.inputs.values_at(&um));
            *g = names
                .iter()
                .enumerate()
                .map(|(k, n)| dv_dtheta[n] * (tp[k] - tm[k]) / (2.0 * h))
                .sum();
        }
        Ok((v, grad))
    }

    /// Sets the anchor of the warm starts: the cold analysis at u with its folds.
    fn anchor_at(&mut self, u: &[f64]) {
        if self.quantity == Quantity::VLinear {
            return;
        }
        let params_at = |z: &[f64]| self.inputs.params_at(self.base, z);
        let (speeds, state) = chained_speeds(
            u,
            None,
            &params_at,
            &CriticalOptions::default(),
            &BranchOptions::fold_search(),
            &RetryPolicy::default(),
        );
        self.anchor = speeds.ok().and(state).filter(|s| s.seed.is_some());
    }
}

impl LimitState for CriticalSpeedLimit<'_> {
    fn dim(&self) -> usize {
        self.inputs.dim()
    }
    fn value(&self, u: &[f64]) -> Result<f64, ModelError> {
        Ok(self.speed_at(u)? - self.speed)
    }
    fn value_gradient(&self, u: &[f64]) -> Result<(f64, Vec<f64>), ModelError> {
        let (v, grad) = self.speed_gradient_at(u)?;
        Ok((v - self.speed, grad))
    }
}

/// v_L and v_NL of `params` at the options `bopts` in the default window.
fn found(
    params: &BogieParams,
    bopts: &BranchOptions,
) -> Result<(LinearCritical, NonlinearCritical), ModelError> {
    match analyze(
        params,
        &CriticalOptions::default(),
        bopts,
        None,
        &mut |_, _| {},
    )? {
        CriticalAnalysis::Found {
            linear, nonlinear, ..
        } => Ok((linear, nonlinear)),
        CriticalAnalysis::NoHopf(n) => Err(format!("no Hopf point: {}", n.reason).into()),
    }
}

/// The reliability study of `inputs` around `base` at every speed of `opts`.
pub fn reliability(
    inputs: &RandomInputs,
    base: &BogieParams,
    opts: &ReliabilityOptions,
) -> Result<ReliabilityResult, StudyError> {
    let start = Instant::now();
    let names = inputs.names();
    let mut out = Vec::with_capacity(opts.speeds.len());
    let mut previous: Option<Vec<f64>> = None;
    for &speed in &opts.speeds {
        let t0 = Instant::now();
        let mut limit = CriticalSpeedLimit::new(inputs, base, opts.quantity, speed);
        let failed = |what: &str, e: uq::reliability::ReliabilityError| {
            StudyError::Reliability(format!("{what} at {speed} m/s: {e}"))
        };
        // FORM from the origin and from the previous speed's design point: every distinct
        // design point found is kept, the closest is the primary one.
        let starts: Vec<Vec<f64>> = previous.iter().cloned().collect();
        let points = design_points(&limit, &starts, &opts.form, DISTINCT_DESIGN_POINTS)
            .map_err(|e| failed("FORM", e))?;
        let dp: DesignPoint = points[0].clone();
        let centres: Vec<Vec<f64>> = points.iter().map(|d| d.u.clone()).collect();
        let second = (dp.beta > 0.0)
            .then(|| sorm(&limit, &dp, opts.sorm_step))
            .transpose()
            .map_err(|e| failed("SORM", e))?;
        limit.anchor_at(&dp.u);
        let p_is = importance_sampling(&limit, &centres, &opts.importance)
            .map_err(|e| failed("importance sampling", e))?;
        eprintln!(
            "reliability: v = {speed} m/s: beta {:.4}, P_FORM {:.3e}, P_SORM {}, P_IS {:.3e} (cov {:.3}, {} samples)",
            dp.beta,
            dp.p_form,
            second
                .as_ref()
                .map_or("-".to_string(), |s| format!("{:.3e}", s.p_hohenbichler)),
            p_is.value,
            p_is.cov,
            p_is.samples
        );
        let values = inputs.values_at(&dp.u);
        out.push(SpeedReliability {
            speed,
            beta: dp.beta,
            p_form: dp.p_form,
            p_sorm: second.as_ref().map(|s| s.p_hohenbichler),
            p_sorm_breitung: second.as_ref().map(|s| s.p_breitung),
            curvatures: second.map(|s| s.curvatures).unwrap_or_default(),
            p_is,
            design_point: names.iter().cloned().zip(values).collect(),
            importance: names
                .iter()
                .cloned()
                .zip(dp.importance.iter().copied())
                .collect(),
            design_point_u: dp.u.clone(),
            other_design_points: points[1..]
                .iter()
                .map(|d| OtherDesignPoint {
                    beta: d.beta,
                    design_point_u: d.u.clone(),
                    design_point: names.iter().cloned().zip(inputs.values_at(&d.u)).collect(),
                })
                .collect(),
            evaluations: limit.evaluations.load(Ordering::Relaxed),
            warm_evaluations: limit.warm.load(Ordering::Relaxed),
            wall_time_s: t0.elapsed().as_secs_f64(),
        });
        previous = Some(dp.u);
    }
    Ok(ReliabilityResult {
        quantity: opts.quantity,
        parameters: names,
        risk: opts.risk.map(|r| RiskSpeed::of(r, &out)),
        surrogate: None,
        speeds: out,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(speed: f64, p: f64) -> SpeedReliability {
        SpeedReliability {
            speed,
            beta: 0.0,
            p_form: p,
            p_sorm: None,
            p_sorm_breitung: None,
            curvatures: vec![],
            p_is: ImportanceSampling {
                value: p,
                lower: 0.5 * p,
                upper: 2.0 * p,
                cov: 0.05,
                samples: 100,
                failures: 50,
                converged: true,
            },
            design_point: BTreeMap::new(),
            design_point_u: vec![],
            importance: BTreeMap::new(),
            other_design_points: vec![],
            evaluations: 0,
            warm_evaluations: 0,
            wall_time_s: 0.0,
        }
    }

    /// P = 10^(v - 60): R = 1e-3 is reached at 57 m/s, the interval's ends (P halved
    /// and doubled) at 57 -+ log10(2); a risk below the computed speeds is not bracketed.
    #[test]
    fn the_risk_speed_is_interpolated_in_log_p() {
        let speeds: Vec<SpeedReliability> = (0..5)
            .map(|k| at(55.0 + k as f64, 10f64.powf(k as f64 - 5.0)))
            .collect();
        let r = RiskSpeed::of(1e-3, &speeds);
        let d = 2f64.log10();
        assert!((r.speed.unwrap() - 57.0).abs() < 1e-12);
        assert!((r.lower.unwrap() - (57.0 - d)).abs() < 1e-12);
        assert!((r.upper.unwrap() - (57.0 + d)).abs() < 1e-12);
        assert!(RiskSpeed::of(1e-9, &speeds).speed.is_none());
    }
}
