//! `bifur critical`: the linear critical speed v_L (Hopf point) and the nonlinear
//! critical speed v_NL (the lowest speed of a stable orbit on the periodic branch).

use super::ParamArgs;
use super::input::{WindowArgs, orbit_progress, positive};
use crate::critical::gradient::{Sensitivities, sensitivities};
use crate::critical::report::{found_report, no_hopf_report};
use crate::critical::verify::{Verification, verify};
use crate::critical::{
    BranchOptions, CriticalAnalysis, LinearCritical, NoHopf, NonlinearCritical, analyze,
};
use crate::model::BogieParams;
use anyhow::Result;

/// Arguments of `bifur critical`.
#[derive(Debug, clap::Args)]
#[command(long_about = "Critical speeds of the Cooperrider bogie.\n\n\
    v_L, the linear critical speed: the speed where the trivial solution loses stability in a \
    Hopf bifurcation (a complex pair of eigenvalues of the Jacobian crosses the imaginary axis), \
    searched in --v-range and located by Brent's method to about 1e-12 relative. A window without \
    such a crossing is a result, not an error: v_L is null and the reason is given (the trivial \
    solution is stable throughout, or no oscillatory mode exists).\n\n\
    v_NL, the nonlinear critical speed: the lowest speed at which a stable periodic orbit of the \
    branch from the Hopf point exists. The branch is followed by pseudo-arclength continuation \
    (half-period shooting with the variational equations) from a first orbit verified to sit next \
    to the Hopf point, past every fold, over [LO, min(HI, 1.5 v_L)]; every fold met is reported \
    (a second thread locates the folds and traces the branch down from a stable orbit at the \
    window's top, found by simulation, to meet the trace where both compute one orbit). \
    The cases: a fold where the stable hunting orbits begin (subcritical Hopf point, or a later \
    fold at a lower speed, or a supercritical branch that folds back below v_L), or v_NL = v_L \
    for a supercritical Hopf point with no stable orbit below v_L. The output names the case. \
    Stable orbits down to LO, a stability change without a located bifurcation, or a fold whose \
    multipliers do not show the second +1 are failures (exit 1), never numbers.\n\n\
    --verify integrates the model in time just above and just below v_NL (from the fold orbit; \
    for v_NL = v_L from a small perturbation) for --verify-time seconds each and reports what \
    it saw (below a fold also from an orbit of every other stable stretch of the branch; about 0.3 s of wall time for the printed bogie).\n\n\
    Budget: the branch may take at most --max-orbits orbits; past that the command stops with \
    exit code 1 and says where the branch was. Progress is printed on stderr every second \
    after the first.")]
pub struct Args {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    window: WindowArgs,
    /// Number of shooting segments per half period (1-64).
    #[arg(long, default_value_t = 1)]
    segments: usize,
    /// Largest number of orbits on the branch before giving up (exit 1).
    #[arg(long = "max-orbits", default_value_t = 1500)]
    max_orbits: usize,
    /// Check v_NL by direct simulation on both sides of it.
    #[arg(long)]
    verify: bool,
    /// Model time of each --verify run [s].
    #[arg(
        long = "verify-time",
        default_value_t = 300.0,
        allow_hyphen_values = true
    )]
    verify_time: f64,
    /// Also the sensitivities of v_L and v_NL to every settable parameter: dv/dtheta [m/s per
    /// SI unit of the parameter] and the elasticities (theta / v) dv/dtheta, from the
    /// Hopf and fold systems (JSON keys gradient, elasticity, gradient_unavailable).
    #[arg(long)]
    gradient: bool,
    /// Print one JSON object on stdout (keys v_linear [m/s] (null without a Hopf point,
    /// with `reason`), hopf_omega [rad/s], hopf_period [s], v_nonlinear [m/s], case,
    /// folds, fold_period [s], fold_amplitude_q1 [m], hopf_kind, lyapunov_coefficient,
    /// branch_window, verification, params, ...).
    #[arg(long)]
    json: bool,
}

/// Runs `bifur critical`.
pub fn run(args: Args) -> Result<()> {
    let params = args.params.resolve()?;
    let segments = super::input::segments(args.segments)?;
    let copts = args.window.options()?;
    let verify_time = positive("--verify-time", args.verify_time)?;
    if args.max_orbits == 0 {
        return Err(super::InputError("--max-orbits 0 must be at least 1".into()).into());
    }
    let mut opts = BranchOptions::default().with_segments(segments);
    opts.continuation.max_steps = args.max_orbits;
    let analysis = analyze(
        &params,
        &copts,
        &opts,
        None,
        &mut orbit_progress("periodic branch"),
    )?;
    let (lin, nl, branch) = match analysis {
        CriticalAnalysis::NoHopf(none) => return print_no_hopf(&none, &params, args.json),
        CriticalAnalysis::Found {
            linear,
            nonlinear,
            branch,
        } => (linear, nonlinear, branch),
    };
    let sensitivities = args
        .gradient
        .then(|| sensitivities(&params, &lin, &nl, &opts))
        .transpose()?;
    let verification: Option<Verification> = args
        .verify
        .then(|| verify(&params, &lin, &nl, &branch, verify_time))
        .transpose()?;
    if args.json {
        let out = found_report(
            &params,
            &lin,
            &nl,
            &branch,
            sensitivities.as_ref(),
            verification.as_ref(),
        );
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        print_speeds(&lin, &nl);
        if let Some(s) = &sensitivities {
            print_sensitivities(s);
        }
        if let Some(v) = &verification {
            print_verification(v);
        }
    }
    if let Some(v) = &verification {
        if !v.verified {
            anyhow::bail!(
                "--verify: the simulation does not confirm v_NL = {} m/s (see above)",
                nl.v_nonlinear
            );
        }
    }
    Ok(())
}

/// The sensitivities as a table: one row per parameter.
fn print_sensitivities(s: &Sensitivities) {
    println!(
        "{:<7} {:>14} {:>14} {:>12} {:>12}  unit of dv/dtheta",
        "param", "dv_L/dtheta", "dv_NL/dtheta", "elast. v_L", "elast. v_NL"
    );
    for (name, d_lin) in &s.v_linear {
        let d_nl = s.v_nonlinear.as_ref().and_then(|g| g.get(name));
        let e_nl = s.elasticity_nonlinear.as_ref().and_then(|g| g.get(name));
        let or_dash = |x: Option<&f64>| x.map_or("-".to_string(), |x| format!("{x:.6e}"));
        println!(
            "{name:<7} {d_lin:>14.6e} {:>14} {:>12.4e} {:>12}  m/s per {}",
            or_dash(d_nl),
            s.elasticity_linear[name],
            e_nl.map_or("-".to_string(), |x| format!("{x:.4e}")),
            BogieParams::unit(name).unwrap_or("-")
        );
    }
    if let Some(why) = &s.v_nonlinear_unavailable {
        println!("  dv_NL/dtheta: not available: {why}");
    }
}

/// The result without a Hopf point in the window, as JSON or text.
fn print_no_hopf(none: &NoHopf, params: &BogieParams, json: bool) -> Result<()> {
    if json {
        let out = no_hopf_report(none, params);
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "linear critical speed    v_L  = none in [{}, {}] m/s",
            none.v_min, none.v_max
        );
        println!("nonlinear critical speed v_NL = none (no Hopf point, no hunting branch)");
        println!("  {}", none.reason);
    }
    Ok(())
}

/// Both speeds with the Hopf data and every fold, as text.
fn print_speeds(lin: &LinearCritical, nl: &NonlinearCritical) {
    let tau = std::f64::consts::TAU;
    println!(
        "linear critical speed    v_L  = {:.10} m/s (Hopf point of the trivial solution)",
        lin.v_linear
    );
    println!(
        "  Hopf frequency omega        = {:.10} rad/s ({:.6} Hz), period {:.10} s",
        lin.hopf_omega,
        lin.hopf_omega / tau,
        lin.hopf_period
    );
    println!(
        "  Hopf kind                   = {} (amplitude-equation coefficient {:.6e}, order {:.3})",
        nl.hopf_kind, nl.lyapunov_coefficient, nl.amplitude_order
    );
    println!("nonlinear critical speed v_NL = {:.10} m/s", nl.v_nonlinear);
    println!("  case: {}", nl.case.describe(nl.hopf_kind));
    if nl.fold_amplitude_q1 > 0.0 {
        println!(
            "  orbit at v_NL: period {:.10} s, max |q1| {:.6} mm",
            nl.fold_period,
            nl.fold_amplitude_q1 * 1e3
        );
    }
    for (k, f) in nl.folds.iter().enumerate() {
        let side = |s: bool| if s { "stable" } else { "unstable" };
        println!(
            "  fold {}: v = {:.10} m/s, period {:.6} s, max |q1| {:.4} mm, {} -> {} along the branch",
            k + 1,
            f.v,
            f.period,
            f.amplitude_q1 * 1e3,
            side(f.stable_before),
            side(f.stable_after)
        );
    }
    println!(
        "  {} (trivial eigenpair defect at most {:.1e}; multiplier closest to 1 within {:.1e} of it)",
        nl.method, nl.max_trivial_defect, nl.max_trivial_multiplier_distance
    );
}

/// What the `--verify` runs saw, as text.
fn print_verification(v: &Verification) {
    println!(
        "verification by simulation: {} ({:.2} s)",
        if v.verified {
            "verified"
        } else {
            "NOT verified"
        },
        v.wall_time_s
    );
    for r in [&v.above, &v.below].into_iter().chain(&v.below_other) {
        println!(
            "  v = {:.4} m/s for {:.0} s: max |q1| {:.4} mm -> {:.4} mm; expected {}: {}",
            r.v,
            r.t_end,
            r.initial_amplitude_q1 * 1e3,
            r.final_amplitude_q1 * 1e3,
            r.expected,
            if r.as_expected { "yes" } else { "NO" }
        );
    }
}
