//! `bifur uq`: one UQ study of v_L and v_NL.

use super::ParamArgs;
use super::choices::{MethodArg, PresetArg};
use super::input::{EvaluationArgs, InputError, check_output_path};
use super::output::write_output;
use crate::plot::multi_element::multi_element_svg;
use crate::studies::inputs::{Preset, RandomInputs};
use crate::studies::multi_element::{
    LocatedBoundary, MultiElementOptions, MultiElementResult, check_multi_element,
    figure as multi_element_figure, run_multi_element,
};
use crate::studies::shard::{ShardPart, eval_shard, merge, parse_shard};
use crate::studies::study::{
    Method, Moments, StudyOptions, StudyPlan, StudyResult, plan_study, run_adaptive, run_plan,
};
use anyhow::Result;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `bifur uq`.
#[derive(Debug, clap::Args)]
#[command(
    args_conflicts_with_subcommands = true,
    long_about = "Uncertainty quantification of the critical speeds v_L and v_NL under Gaussian \
    suspension parameters (docs/model.md: k6, k4, D2 with 5 % standard deviation as they enter the \
    equations). Each point runs the full deterministic analysis (Hopf point, then continuation \
    of the periodic branch to its fold).\n\n\
    --method scm: stochastic collocation; order N means N+1 Gauss-Hermite nodes per dimension \
    ((N+1)^d nodes) and a chaos of degree <= N in each variable.\n\
    --method sparse: Smolyak sparse grid of level N (chaos of total degree <= N).\n\
    --method mc: Monte Carlo with --samples seeded pseudo-random points.\n\
    --method qmc: quasi-Monte Carlo: --scrambles R (default 8) Owen-scrambled replicates of \
    --samples Sobol points (default 256, a power of two), with standard errors from their spread; \
    --scrambles 0 takes the plain sequence (the paper's: --scrambles 0 --samples 250).\n\
    --method adaptive: the dimension-adaptive nested sparse grid, grown until its (conservative) \
    error estimate falls below --tolerance (default 1e-2) or --max-nodes are spent; no plan, \
    checkpoint or shards.\n\n    For large studies: --checkpoint DIR resumes a killed run; `bifur uq plan`, `bifur uq eval     --shard I/N` and `bifur uq merge` split a study over processes or cluster jobs (README)."
)]
pub struct Args {
    #[command(subcommand)]
    action: Option<Action>,
    #[command(flatten)]
    study: StudyArgs,
    /// Write the result (moments, Sobol indices, every node and value) as JSON.
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
    /// Directory for the JSON result (as uq-METHOD.json) when --json is not given.
    #[arg(long = "out-dir", value_name = "DIR")]
    out_dir: Option<PathBuf>,
    /// Record every finished point in DIR; a rerun of the same command resumes from it.
    #[arg(long, value_name = "DIR")]
    checkpoint: Option<PathBuf>,
    /// multi-element with one input: the figure (v_NL against the input by element, and
    /// its density), with its numbers in FILE.json beside it.
    #[arg(long, value_name = "FILE.svg")]
    out: Option<PathBuf>,
    /// multi-element: a `bifur uq --method mc --json` result of the same input, whose
    /// values the figure's histogram shows.
    #[arg(long, value_name = "MC.json")]
    compare: Option<PathBuf>,
}

/// Sharded evaluation for clusters.
#[derive(Debug, clap::Subcommand)]
enum Action {
    /// Write the points of a study to a plan file (the same options as `bifur uq`).
    Plan {
        #[command(flatten)]
        study: StudyArgs,
        /// The plan file to write.
        #[arg(long, value_name = "plan.json")]
        out: PathBuf,
    },
    /// Evaluate one shard of a plan into a part file.
    Eval {
        /// The plan file from `bifur uq plan`.
        #[arg(long, value_name = "plan.json")]
        plan: PathBuf,
        /// Which shard: I/N with 1 <= I <= N (every N-th point from the I-th).
        #[arg(long, value_name = "I/N")]
        shard: String,
        /// The part file to write.
        #[arg(long, value_name = "part-I.json")]
        out: PathBuf,
        /// Record finished points in DIR and resume from them.
        #[arg(long, value_name = "DIR")]
        checkpoint: Option<PathBuf>,
    },
    /// Merge the part files of all shards into the study result.
    Merge {
        /// The part files.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Write the result as JSON (the same as a single `bifur uq --json`).
        #[arg(long, value_name = "FILE.json")]
        json: Option<PathBuf>,
    },
}

/// The definition of a study (shared by `bifur uq` and `bifur uq plan`).
#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    /// The method.
    #[arg(long, value_enum, default_value = "scm")]
    method: MethodArg,
    /// Order (scm) or level (sparse), 1-12; scm at most 20,000 tensor nodes.
    #[arg(long, default_value_t = StudyOptions::default().order)]
    order: usize,
    /// Number of samples, 2 to 1e7: mc (default 500), qmc per replicate (default 256; a
    /// power of two unless --scrambles 0).
    #[arg(long)]
    samples: Option<usize>,
    /// Tolerance of the adaptive grid's error estimate (adaptive; default 1e-2), or the
    /// relative change of the moments that ends a multi-element study (default 1e-5).
    #[arg(long, allow_negative_numbers = true)]
    tolerance: Option<f64>,
    /// The input a multi-element study resolves along lines (default: the first bounded
    /// input, else the first).
    #[arg(long, value_name = "NAME")]
    split: Option<String>,
    /// Node budget of the adaptive grid (adaptive).
    #[arg(long = "max-nodes", default_value_t = uq::adaptive::AdaptiveOptions::default().max_nodes)]
    max_nodes: usize,
    /// Make the --uncertain parameters (any, e.g. m,I,lambda) lognormal with this
    /// standard deviation relative to their values, instead of the presets.
    #[arg(long = "relative-std", allow_negative_numbers = true)]
    relative_std: Option<f64>,
    /// Uncertain parameters, comma-separated: from k6, k4, D2 with the presets, any with
    /// --relative-std.
    #[arg(
        long = "uncertain",
        visible_alias = "params-uncertain",
        default_value = "k6,k4,D2",
        value_name = "k6,k4,D2"
    )]
    uncertain: String,
    /// How the per-side k4 and D2 enter the equations (docs/model.md, correction 3).
    #[arg(long, value_enum, default_value = "independent-sides")]
    preset: PresetArg,
    /// TOML file of distributions instead of the presets: `[k6]` with `mean` and `variance`.
    #[arg(long, value_name = "FILE.toml")]
    inputs: Option<PathBuf>,
    /// Seed of Monte Carlo and of the QMC shifts.
    #[arg(long, default_value_t = StudyOptions::default().seed)]
    seed: u64,
    /// Owen-scrambled QMC replicates, each of --samples points (the evaluations
    /// multiply); their spread gives the standard errors. 0: the plain Sobol sequence (the
    /// paper's 250 points: --scrambles 0 --samples 250).
    #[arg(long, default_value_t = StudyOptions::QMC_SCRAMBLES)]
    scrambles: usize,
    #[command(flatten)]
    evaluation: EvaluationArgs,
    #[command(flatten)]
    params: ParamArgs,
}

/// Parses the list of uncertain parameters and the distributions: the file's, or
/// lognormal ones with `relative_std` around `base` for any listed parameters, or the
/// presets (k6, k4, D2). The file and the presets fix their own means, so a `--set` or
/// `--params` value of an uncertain parameter would be overridden without a word: that
/// is refused, naming the parameter (`--relative-std` varies it around the set value).
pub fn resolve_inputs(
    uncertain: &str,
    preset: Preset,
    file: Option<&PathBuf>,
    relative_std: Option<f64>,
    base: &crate::model::BogieParams,
) -> Result<RandomInputs, InputError> {
    let names: Vec<&str> = uncertain
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    let inputs = match (file, relative_std) {
        (Some(_), Some(_)) => {
            return Err(InputError(
                "--relative-std and --inputs exclude each other: the file gives the distributions"
                    .into(),
            ));
        }
        (None, Some(cv)) => {
            return RandomInputs::relative(&names, base, cv).map_err(|e| {
                InputError(format!(
                    "--uncertain '{uncertain}' --relative-std {cv}: {e}"
                ))
            });
        }
        (Some(path), None) => read_inputs_file(path)?,
        (None, None) => RandomInputs::preset(&names, preset)
            .map_err(|e| InputError(format!("--uncertain '{uncertain}': {e}")))?,
    };
    check_not_overridden(&inputs.names(), base)?;
    Ok(inputs)
}

/// Refuses a `--set`/`--params` value of a parameter that a preset or an inputs file
/// makes uncertain with its own mean: the study would override it without a word.
pub fn check_not_overridden(
    uncertain: &[impl AsRef<str>],
    base: &crate::model::BogieParams,
) -> Result<(), InputError> {
    let printed = crate::model::BogieParams::default();
    match uncertain
        .iter()
        .map(AsRef::as_ref)
        .find(|n| base.get(n) != printed.get(n))
    {
        Some(name) => Err(InputError(format!(
            "--set/--params give {name} = {}, but {name} is uncertain with its own distribution, which would override it; vary it around that value with --relative-std, or give its distribution in --inputs",
            base.get(name).unwrap_or(f64::NAN)
        ))),
        None => Ok(()),
    }
}

/// The distributions of a TOML inputs file (`RandomInputs::from_toml`).
pub fn read_inputs_file(path: &std::path::Path) -> Result<RandomInputs, InputError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError(format!("cannot read inputs file '{}': {e}", path.display())))?;
    RandomInputs::from_toml(&text)
        .map_err(|e| InputError(format!("inputs file '{}': {e}", path.display())))
}

/// A note on stderr when a tensor-rule chaos meets bounded inputs.
pub fn note_bounded(inputs: &RandomInputs, method: Method) {
    let bounded = inputs.bounded();
    if method == Method::Scm && !bounded.is_empty() {
        eprintln!(
            "note: {} bounded: their Hermite chaos converges slowly in the order (README, \"Any parameter\"); --method sparse or adaptive reach degree 25 per direction",
            bounded.join(", ")
        );
    }
}

/// A number for people: fixed point from 1e-3 to 1e6, scientific notation outside.
fn number(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        format!("{x:.7}")
    } else {
        format!("{x:.6e}")
    }
}

fn moments_rows(out: &mut String, name: &str, m: &Moments) {
    let _ = write!(
        out,
        "{name:<6} mean {:>12.6} m/s   variance {:>12} (m/s)^2   std {:>10.6} m/s",
        m.mean,
        number(m.variance),
        m.std
    );
    if let (Some(se), Some(sv)) = (m.std_error_mean, m.std_error_variance) {
        let _ = write!(out, "   s.e.(mean) {se:.2e}   s.e.(var) {sv:.2e}");
    }
    out.push('\n');
    if let (Some(f), Some(t)) = (&m.sobol_first, &m.sobol_total) {
        for (k, v) in f {
            let _ = writeln!(
                out,
                "         Sobol {k:<3} first {v:.5}   total {:.5}",
                t[k]
            );
        }
    }
}

/// The table a user reads.
pub fn summary(r: &StudyResult) -> String {
    let mut s = String::new();
    let size = match (r.order, r.samples) {
        (Some(o), _) if r.method == uq::engine::Method::Sparse => format!("level {o}"),
        _ if r.adaptive.is_some() => {
            let a = r.adaptive.as_ref().expect("checked");
            format!(
                "tolerance {:e}, error estimate {:.1e}{}",
                a.tolerance,
                a.error_estimate,
                if a.converged {
                    ""
                } else {
                    ", NOT converged: the node budget ran out"
                }
            )
        }
        (Some(o), _) => format!("order {o}"),
        (_, Some(m)) => format!("{m} samples"),
        _ => String::new(),
    };
    let _ = writeln!(
        s,
        "{} ({size}) over {}: {} evaluations in {:.2} s",
        r.method.title(),
        r.params.join(", "),
        r.evaluations,
        r.wall_time_s
    );
    moments_rows(&mut s, "v_L", &r.v_linear);
    moments_rows(&mut s, "v_NL", &r.v_nonlinear);
    if !r.failures.is_empty() {
        let _ = writeln!(
            s,
            "{} points failed and were excluded (see the JSON 'failures')",
            r.failures.len()
        );
    }
    s
}

/// The multi-element result for people: the moments with their error estimates, the
/// boundaries, the quantiles.
fn multi_element_summary(r: &MultiElementResult) -> String {
    let m = &r.v_nonlinear;
    let mut s = format!(
        "multi-element over {} (split {}, outer order {}): {} analyses in {:.2} s, {} elements, {} boundaries\n",
        r.inputs.names().join(", "),
        r.split,
        r.outer_order,
        r.evaluations,
        r.wall_time_s,
        r.elements.len(),
        r.boundaries.len()
    );
    let _ = writeln!(
        s,
        "v_NL   mean {:>14.8} m/s (+- {:.1e})   variance {:>14.8} (m/s)^2 (+- {:.1e})   P(Hopf point in the window) {:.6}",
        m.mean,
        m.error_mean,
        m.variance,
        m.error_variance,
        m.defined_probability + m.failed_probability
    );
    let unconverged = r.elements.iter().filter(|e| !e.converged).count();
    if unconverged > 0 {
        let _ = writeln!(
            s,
            "  {unconverged} of {} elements did not converge by their largest rule (a boundary the scan missed, or too few nodes): their last change is in the +-",
            r.elements.len()
        );
    }
    if m.failed_probability > 0.0 {
        let _ = writeln!(
            s,
            "  the analysis failed on a set of probability {:.1e} (excluded; its largest effect is in the +-)",
            m.failed_probability
        );
    }
    let mut kinds: Vec<(String, String)> = r
        .boundaries
        .iter()
        .map(|b| (b.below.clone(), b.above.clone()))
        .collect();
    kinds.sort();
    kinds.dedup();
    for (below, above) in kinds.iter().take(6) {
        let at: Vec<&LocatedBoundary> = r
            .boundaries
            .iter()
            .filter(|b| &b.below == below && &b.above == above)
            .collect();
        let first = at[0];
        let _ = writeln!(
            s,
            "  boundary {below} -> {above}: {} = {:.10} (+- {:.1e}){}",
            r.split,
            first.location,
            first.uncertainty,
            if at.len() > 1 {
                format!(" on the first of {} lines", at.len())
            } else {
                String::new()
            }
        );
    }
    let q: Vec<String> = r
        .quantiles
        .iter()
        .map(|(q, v)| format!("{:.0} % {v:.4}", 100.0 * q))
        .collect();
    let _ = writeln!(s, "  quantiles of v_NL [m/s]: {}", q.join(", "));
    s
}

impl StudyArgs {
    /// The uncertain inputs and the parameters they vary around.
    fn inputs_and_base(&self) -> Result<(RandomInputs, crate::model::BogieParams), InputError> {
        let base = self.params.resolve()?;
        let inputs = resolve_inputs(
            &self.uncertain,
            self.preset.into(),
            self.inputs.as_ref(),
            self.relative_std,
            &base,
        )?;
        Ok((inputs, base))
    }

    /// The inputs, base parameters and options of a multi-element study.
    fn multi_element(
        &self,
    ) -> Result<(RandomInputs, crate::model::BogieParams, MultiElementOptions)> {
        let (inputs, base) = self.inputs_and_base()?;
        let tolerance = self
            .tolerance
            .unwrap_or(MultiElementOptions::default().tolerance);
        let mut opts =
            MultiElementOptions::with_tolerance(tolerance, self.max_nodes).map_err(InputError)?;
        opts.split = self.split.clone();
        check_multi_element(&inputs, &opts).map_err(InputError)?;
        Ok((inputs, base, opts))
    }

    /// The plan this study evaluates.
    fn plan(&self) -> Result<StudyPlan> {
        let (inputs, base, opts) = self.study()?;
        if opts.method == Method::Adaptive {
            return Err(InputError(
                "--method adaptive has no plan: it chooses its nodes as it goes (run `bifur uq --method adaptive` in one process)".into(),
            )
            .into());
        }
        Ok(plan_study(&inputs, &base, &opts)?)
    }

    /// The inputs, base parameters and checked options of the study.
    fn study(&self) -> Result<(RandomInputs, crate::model::BogieParams, StudyOptions)> {
        let (inputs, base) = self.inputs_and_base()?;
        let method = self.method.engine()?;
        let opts = StudyOptions {
            method,
            order: self.order,
            samples: self
                .samples
                .unwrap_or(StudyOptions::default_samples(method)),
            seed: self.seed,
            scrambles: self.scrambles,
            allow_failures: self.evaluation.allow_failures,
            warm_start: !self.evaluation.cold,
            adaptive: uq::adaptive::AdaptiveOptions {
                tolerance: self
                    .tolerance
                    .unwrap_or(uq::adaptive::AdaptiveOptions::default().tolerance),
                max_nodes: self.max_nodes,
            },
            ..StudyOptions::default()
        };
        // The domain checks the sizes; its message names the flag here.
        opts.validate(inputs.dim()).map_err(|e| {
            InputError(format!("--{e}").replace("the sparse method", "--method sparse"))
        })?;
        note_bounded(&inputs, opts.method);
        Ok((inputs, base, opts))
    }
}

fn read_json<T: serde::de::DeserializeOwned>(what: &str, path: &PathBuf) -> Result<T> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError(format!("cannot read {what} '{}': {e}", path.display())))?;
    Ok(serde_json::from_str(&text)
        .map_err(|e| InputError(format!("{what} '{}' is not valid: {e}", path.display())))?)
}

/// Runs `bifur uq`.
pub fn run(args: Args) -> Result<()> {
    match args.action {
        Some(Action::Plan { study, out }) => {
            check_output_path("--out", &out, "json")?;
            let plan = study.plan()?;
            write_output(&out, serde_json::to_string(&plan)?.as_bytes())?;
            eprintln!("the plan has {} points", plan.points.len());
            Ok(())
        }
        Some(Action::Eval {
            plan,
            shard,
            out,
            checkpoint,
        }) => {
            let (i, n) = parse_shard(&shard).map_err(|e| InputError(e.to_string()))?;
            check_output_path("--out", &out, "json")?;
            let plan: StudyPlan = read_json("plan file", &plan)?;
            let part = eval_shard(&plan, i, n, checkpoint.as_deref())?;
            write_output(&out, serde_json::to_string(&part)?.as_bytes())?;
            eprintln!(
                "shard {i}/{n}: {} points in {:.2} s",
                part.values.len(),
                part.wall_time_s
            );
            Ok(())
        }
        Some(Action::Merge { parts, json }) => {
            if let Some(j) = &json {
                check_output_path("--json", j, "json")?;
            }
            let parts: Vec<ShardPart> = parts
                .iter()
                .map(|p| read_json("part file", p))
                .collect::<Result<_>>()?;
            let result = merge(&parts)?;
            print!("{}", summary(&result));
            if let Some(path) = json {
                write_output(&path, serde_json::to_string_pretty(&result)?.as_bytes())?;
            }
            Ok(())
        }
        None => {
            let json_path = args.json.clone().or_else(|| {
                args.out_dir.as_ref().map(|d| {
                    d.join(format!(
                        "uq-{}.json",
                        format!("{:?}", args.study.method).to_lowercase()
                    ))
                })
            });
            if let Some(dir) = &args.out_dir {
                super::input::create_out_dir("--out-dir", dir)?;
            }
            if let Some(j) = &json_path {
                check_output_path("--json", j, "json")?;
            }
            if args.study.method == MethodArg::MultiElement {
                return multi_element(&args, json_path);
            }
            let result = if args.study.method == MethodArg::Adaptive {
                if args.checkpoint.is_some() {
                    return Err(InputError(
                        "--checkpoint does not apply to --method adaptive: its nodes are chosen as it goes".into(),
                    )
                    .into());
                }
                let (inputs, base, opts) = args.study.study()?;
                run_adaptive(&inputs, &base, &opts)?
            } else {
                run_plan(&args.study.plan()?, args.checkpoint.as_deref())?
            };
            print!("{}", summary(&result));
            if let Some(path) = json_path {
                write_output(&path, serde_json::to_string_pretty(&result)?.as_bytes())?;
            }
            Ok(())
        }
    }
}

/// Runs `bifur uq --method multi-element`: the study, its summary, its JSON and, with
/// --out, its figure.
fn multi_element(args: &Args, json_path: Option<PathBuf>) -> Result<()> {
    if args.checkpoint.is_some() {
        return Err(InputError(
            "--checkpoint does not apply to --method multi-element: it locates its boundaries as it goes".into(),
        )
        .into());
    }
    if let Some(o) = &args.out {
        check_output_path("--out", o, "svg")?;
        if json_path.as_deref() == Some(o.with_extension("json").as_path()) {
            return Err(InputError(format!(
                "--json {} is where --out {} writes the figure's numbers: give the study's JSON another name",
                o.with_extension("json").display(),
                o.display()
            ))
            .into());
        }
    }
    let mc: Option<Vec<f64>> = args
        .compare
        .as_ref()
        .map(|p| -> Result<Vec<f64>> {
            let r: StudyResult = read_json("--compare file", p)?;
            Ok(r.nodes.iter().filter_map(|n| n.v_nonlinear).collect())
        })
        .transpose()?;
    let (inputs, base, opts) = args.study.multi_element()?;
    let result = run_multi_element(&inputs, &base, &opts)?;
    print!("{}", multi_element_summary(&result));
    if let Some(path) = json_path {
        write_output(&path, serde_json::to_string_pretty(&result)?.as_bytes())?;
    }
    if let Some(out) = &args.out {
        let fig = multi_element_figure(&result, mc.as_deref())?;
        write_output(out, multi_element_svg(&fig)?.as_bytes())?;
        write_output(
            &out.with_extension("json"),
            serde_json::to_string_pretty(&fig)?.as_bytes(),
        )?;
    }
    Ok(())
}
