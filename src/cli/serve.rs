//! `bifur serve`: the critical speeds as an UM-Bridge model server.

use super::ParamArgs;
use super::input::InputError;
use crate::serve::{CriticalSpeedsModel, Server};
use anyhow::Result;

/// Arguments of `bifur serve`.
#[derive(Debug, clap::Args)]
#[command(
    long_about = "Serve the critical speeds as an UM-Bridge model (protocol 1.0) over \
    HTTP, for UQ and optimization codes in any language (umbridge.HTTPModel in Python, and the \
    clients for R, Julia, MATLAB and C++; UM-Bridge's load balancer runs many servers on a \
    cluster).\n\n\
    Model critical_speeds: the input is one vector of the --uncertain parameters in SI units, \
    the output one vector [v_L, v_NL] in m/s, computed as `bifur critical` does (each request \
    cold and independent of the others). Gradient and ApplyJacobian give sens^T J and J vec \
    from the sensitivities of `bifur critical --gradient`. A request's config may give \
    {\"set\": {\"m\": 9926}} (other parameters), \"v_range\": [lo, hi], \"segments\" and \
    \"max_orbits\"; other keys are refused. Bad requests and numerical failures get the \
    protocol's error JSON (type InvalidInput, ModelNotFound, UnsupportedFeature or ModelError \
    with the failure's kind) and the server goes on. Up to --threads requests run at once. \
    Ctrl-C or SIGTERM stops it after the requests in progress."
)]
pub struct Args {
    /// Address to listen on.
    #[arg(long, default_value = "127.0.0.1")]
    host: String,
    /// Port to listen on (0: a free one, printed at the start).
    #[arg(long, default_value_t = 4242)]
    port: u16,
    /// The model's input parameters, comma-separated, in the order of the input vector.
    #[arg(long, default_value = "k6,k4,D2", value_name = "k6,k4,D2")]
    uncertain: String,
    /// Requests evaluated at once (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    params: ParamArgs,
}

/// Runs `bifur serve` until Ctrl-C or SIGTERM.
pub fn run(args: Args) -> Result<()> {
    let base = args.params.resolve()?;
    let names: Vec<String> = args
        .uncertain
        .split(',')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect();
    let model = CriticalSpeedsModel::new(&names, base).map_err(|e| InputError(e.to_string()))?;
    let threads = match args.threads {
        Some(0) => return Err(InputError("--threads 0 must be at least 1".into()).into()),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let addr = format!("{}:{}", args.host, args.port);
    let server = Server::bind(&addr, model, threads).map_err(InputError)?;
    let stopper = server.stopper();
    ctrlc::set_handler(move || stopper.stop())
        .map_err(|e| anyhow::anyhow!("cannot install the Ctrl-C/SIGTERM handler: {e}"))?;
    let bound = server.local_addr().map_or(addr.clone(), |a| a.to_string());
    eprintln!(
        "bifur serve: model {} at http://{bound} (input: {}; output: v_L, v_NL [m/s]); {threads} threads; Ctrl-C stops",
        CriticalSpeedsModel::NAME,
        names.join(", ")
    );
    let served = server.run();
    eprintln!("bifur serve: stopped after {served} requests");
    Ok(())
}
