//! `bifur diagram`: the paper's Fig. 2 as SVG, with the numbers as JSON.

use super::ParamArgs;
use super::input::{InputError, WindowArgs, check_output_path, orbit_progress, positive};
use super::output::write_output;
use crate::diagram::{diagram, figure_options};
use crate::plot::diagram::diagram_svg;
use crate::ramp::RampOptions;
use anyhow::Result;
use std::path::PathBuf;

/// Arguments of `bifur diagram`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(
    long_about = "The bifurcation diagram of the Cooperrider bogie (the paper's Fig. 2): the \
    amplitude max |q1| [mm] of the trivial solution and of the periodic hunting orbits against the \
    speed v [m/s]. Stable solutions are solid, unstable dashed; the Hopf point (v_L) and the fold \
    (v_NL) are marked. The periodic branch is computed by pseudo-arclength continuation from the \
    Hopf point; --ramp overlays the paper's ramping trajectory."
)]
pub struct Args {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    window: WindowArgs,
    /// SVG file to write.
    #[arg(long, value_name = "FILE.svg", default_value = "fig2.svg")]
    out: PathBuf,
    /// JSON file with the numbers behind the figure.
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
    /// Lowest speed shown [m/s].
    #[arg(long = "v-min", default_value_t = 50.0)]
    v_min: f64,
    /// Highest speed shown [m/s].
    #[arg(long = "v-max", default_value_t = 80.0)]
    v_max: f64,
    /// Overlay a ramping trajectory from v-max down (at the default rate of `bifur ramp`).
    #[arg(long)]
    ramp: bool,
    /// Deceleration of the overlaid ramp [m/s^2].
    #[arg(long = "ramp-rate", default_value_t = 0.01)]
    ramp_rate: f64,
    /// Number of shooting segments per half period (1-64).
    #[arg(long, default_value_t = 1)]
    segments: usize,
}

/// Runs `bifur diagram`.
pub fn run(args: Args) -> Result<()> {
    let params = args.params.resolve()?;
    let v_min = positive("--v-min", args.v_min)?;
    let v_max = positive("--v-max", args.v_max)?;
    if v_min >= v_max {
        return Err(InputError(format!("--v-min {v_min} must be below --v-max {v_max}")).into());
    }
    check_output_path("--out", &args.out, "svg")?;
    if let Some(j) = &args.json {
        check_output_path("--json", j, "json")?;
    }
    let opts = figure_options().with_segments(super::input::segments(args.segments)?);
    let ramp = args.ramp.then(|| RampOptions {
        v_start: v_max,
        rate: args.ramp_rate,
        ..RampOptions::default()
    });
    if ramp.is_some() {
        positive("--ramp-rate", args.ramp_rate)?;
    }
    let copts = args.window.options()?;
    let start = std::time::Instant::now();
    let d = diagram(
        &params,
        v_min,
        v_max,
        &copts,
        &opts,
        ramp.as_ref(),
        &mut orbit_progress("periodic branch"),
    )?;
    let svg = diagram_svg(&d)?;
    write_output(&args.out, svg.as_bytes())?;
    if let Some(path) = &args.json {
        write_output(path, serde_json::to_string(&d)?.as_bytes())?;
    }
    eprintln!(
        "{} orbits in {:.2} s; v_L = {:.6} m/s, v_NL = {}",
        d.branch.orbits.len(),
        start.elapsed().as_secs_f64(),
        d.v_linear,
        d.v_nonlinear
            .map_or("none in range".to_string(), |v| format!("{v:.6} m/s")),
    );
    Ok(())
}
