//! The evaluation of a plan's points through the `uq` engine, with a progress bar and
//! failures recorded with their kind.

use super::error::{Result, StudyError};
use super::plan::{StudyPlan, plan_digest};
use super::quantity::{CriticalSpeeds, NodeState, SpeedPath, chained_speeds};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use uq::engine::{Checkpoint, Failure, default_chains, evaluate_chained};

/// A point's index with its critical speeds (None where the analysis failed).
pub type IndexedValue = (usize, Option<CriticalSpeeds>);

/// A point where the analysis failed even after a retry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeFailure {
    /// Index of the point.
    pub index: usize,
    /// The standard normal coordinates.
    pub z: Vec<f64>,
    /// The parameter values there.
    pub params: BTreeMap<String, f64>,
    /// The kind of failure (`CriticalError::kind`: "no_hopf", "start", "branch", ...).
    #[serde(default)]
    pub kind: String,
    /// Why it failed.
    pub reason: String,
}

/// The progress of an evaluation, as the engine's observer: a bar (indicatif) on a
/// terminal; otherwise (a batch job, a log file) a line on stderr every 10 % or every
/// 10 seconds, whichever comes first.
pub(crate) struct Progress {
    /// No bar, no lines (a caller that reports its own progress).
    silent: bool,
    bar: ProgressBar,
    terminal: bool,
    label: String,
    total: AtomicUsize,
    done: AtomicUsize,
    last: Mutex<(Instant, usize)>,
}

impl Progress {
    /// Progress of `count` points under `label` (None: silent): a bar on a terminal,
    /// else a line every few seconds.
    pub(crate) fn new(label: Option<&str>, count: usize) -> Result<Self> {
        let silent = label.is_none();
        let label = label.unwrap_or("");
        let bar = if silent {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(count as u64)
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{msg} [{bar:30}] {pos}/{len} points, {elapsed} elapsed, ETA {eta}",
            )
            .map_err(|e| StudyError::Progress(e.to_string()))?
            .progress_chars("=> "),
        );
        bar.set_message(label.to_string());
        Ok(Self {
            silent,
            terminal: std::io::stderr().is_terminal(),
            bar,
            label: label.to_string(),
            total: AtomicUsize::new(0),
            done: AtomicUsize::new(0),
            last: Mutex::new((Instant::now(), 0)),
        })
    }

    fn say(&self, line: String) {
        if self.terminal {
            self.bar.println(line);
        } else {
            eprintln!("{line}");
        }
    }
}

impl uq::engine::Observer for Progress {
    fn started(&self, total: usize, reused: usize) {
        self.total.store(total, Ordering::SeqCst);
        if reused > 0 {
            self.say(format!(
                "{}: resuming, {reused} of {total} points read from the checkpoint",
                self.label
            ));
        }
    }
    fn node_done(&self, _index: usize) {
        self.bar.inc(1);
        let done = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        if self.terminal || self.silent {
            return;
        }
        let total = self.total.load(Ordering::SeqCst).max(1);
        let mut last = self.last.lock().expect("progress lock");
        let step = (total / 10).max(1);
        if done == total || done >= last.1 + step || last.0.elapsed().as_secs() >= 10 {
            eprintln!(
                "{}: {done}/{total} points ({:.0} %)",
                self.label,
                100.0 * done as f64 / total as f64
            );
            *last = (Instant::now(), done);
        }
    }
    fn finished(&self) {
        self.bar.finish_and_clear();
    }
}

/// The folds at the centre of a plan's inputs, computed cold once per process for each
/// (centre parameters, options): the studies of one table share them. The cold result
/// is a deterministic function of that key, so the cache changes no number.
fn centre_state(
    plan: &StudyPlan,
    centre: &[f64],
    params_at: &dyn Fn(
        &[f64],
    ) -> std::result::Result<
        crate::model::BogieParams,
        super::inputs::InputsError,
    >,
) -> Option<NodeState> {
    static CACHE: Mutex<Vec<(String, Option<crate::critical::warm::FoldSeed>)>> =
        Mutex::new(Vec::new());
    let o = &plan.options;
    let params = params_at(centre).ok()?;
    let key = serde_json::to_string(&(&params, &o.critical, &o.branch, &o.retry)).ok()?;
    let seed = {
        let cached = CACHE
            .lock()
            .ok()?
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, s)| s.clone());
        match cached {
            Some(s) => s,
            None => {
                let state =
                    chained_speeds(centre, None, params_at, &o.critical, &o.branch, &o.retry).1;
                let seed = state.and_then(|s| s.seed);
                CACHE.lock().ok()?.push((key, seed.clone()));
                seed
            }
        }
    };
    Some(NodeState {
        z: centre.to_vec(),
        path: SpeedPath::Cold,
        refusal: None,
        seed,
        supercritical: false,
    })
}

/// Evaluates the critical speeds at the points of `plan` listed in `indices`, in
/// parallel, through the `uq` engine. Points already in the `checkpoint` directory (bound
/// to the plan's digest) are read, not recomputed; each newly finished point is recorded
/// there atomically. Returns (index, value) for each requested point (None where it
/// failed) and the failures; unless the plan allows failures, any failure is an error
/// naming the point.
pub fn evaluate_subset(
    plan: &StudyPlan,
    indices: &[usize],
    label: &str,
    checkpoint: Option<&Path>,
) -> Result<(Vec<IndexedValue>, Vec<NodeFailure>)> {
    evaluate_with(plan, indices, Some(label), checkpoint)
}

/// [`evaluate_subset`], silent without a label.
fn evaluate_with(
    plan: &StudyPlan,
    indices: &[usize],
    label: Option<&str>,
    checkpoint: Option<&Path>,
) -> Result<(Vec<IndexedValue>, Vec<NodeFailure>)> {
    let inputs = &plan.inputs;
    let store = checkpoint
        .map(|d| {
            Checkpoint::open(d, &plan_digest(plan)?, &serde_json::to_string(plan)?)
                .map_err(StudyError::from)
        })
        .transpose()?;
    let progress = Progress::new(label, indices.len())?;
    let o = &plan.options;
    let params_at = |z: &[f64]| inputs.params_at(&plan.base, z);
    // The engine carries each point's CriticalSpeeds and hands on its NodeState.
    let f = |z: &[f64], prev: Option<&NodeState>| {
        let prev = prev.filter(|_| o.warm_start);
        chained_speeds(z, prev, &params_at, &o.critical, &o.branch, &o.retry)
    };
    let chains = plan_chains(plan, indices);
    // Every chain starts from the folds at the centre of the inputs (z = 0), computed
    // once, cold; without them (a failure there) the chains start cold.
    let centre = vec![0.0; inputs.dim()];
    let root = if o.warm_start {
        centre_state(plan, &centre, &params_at)
    } else {
        None
    };
    let mut results = evaluate_chained(
        &plan.points,
        &chains,
        f,
        root.as_ref(),
        store.as_ref(),
        &progress,
    )?;
    let position: BTreeMap<usize, usize> =
        indices.iter().enumerate().map(|(k, &i)| (i, k)).collect();
    results.sort_by_key(|(i, _)| position[i]);
    collect_results(plan, indices.len(), results)
}

/// The plan's chains (they depend on the points alone), restricted to `indices`.
fn plan_chains(plan: &StudyPlan, indices: &[usize]) -> Vec<Vec<usize>> {
    let wanted: std::collections::HashSet<usize> = indices.iter().copied().collect();
    default_chains(&plan.points)
        .into_iter()
        .map(|c| {
            c.into_iter()
                .filter(|i| wanted.contains(i))
                .collect::<Vec<_>>()
        })
        .filter(|c| !c.is_empty())
        .collect()
}

/// The engine's results as the points' speeds, failed points as `None` with their
/// failure; an error naming the first failure unless the plan allows failures.
fn collect_results(
    plan: &StudyPlan,
    count: usize,
    results: Vec<uq::engine::NodeResult<CriticalSpeeds>>,
) -> Result<(Vec<IndexedValue>, Vec<NodeFailure>)> {
    let mut values = Vec::with_capacity(count);
    let mut failures = Vec::new();
    for (index, r) in results {
        match r {
            Ok(v) => values.push((index, Some(v))),
            Err(Failure { kind, reason }) => {
                let zi = &plan.points[index];
                let params = plan.inputs.named_values_at(zi);
                failures.push(NodeFailure {
                    index,
                    z: zi.clone(),
                    params,
                    kind,
                    reason,
                });
                values.push((index, None));
            }
        }
    }
    if let Some(f) = failures.first().filter(|_| !plan.options.allow_failures) {
        return Err(StudyError::FailedPoints {
            failed: failures.len(),
            points: count,
            index: f.index,
            params: f.params.clone(),
            reason: f.reason.clone(),
        });
    }
    Ok((values, failures))
}

/// The critical speeds at arbitrary points of `inputs` (standard normal coordinates),
/// evaluated like a plan's (chains, warm starts, retries, progress), for constructions
/// that choose their points as they go (the adaptive grid, pick-freeze sampling); with
/// no label, silently (the caller reports progress). Any failure is an error naming the
/// point.
pub fn evaluate_points(
    inputs: &super::inputs::RandomInputs,
    base: &crate::model::BogieParams,
    options: &super::plan::StudyOptions,
    points: &[Vec<f64>],
    label: Option<&str>,
) -> Result<Vec<CriticalSpeeds>> {
    let n = points.len();
    let plan = StudyPlan {
        options: super::plan::StudyOptions {
            allow_failures: false,
            ..options.clone()
        },
        inputs: inputs.clone(),
        base: base.clone(),
        points: points.to_vec(),
        weights: vec![1.0 / n.max(1) as f64; n],
        groups: vec![(0, n)],
    };
    let all: Vec<usize> = (0..n).collect();
    let (values, _) = evaluate_with(&plan, &all, label, None)?;
    Ok(values
        .into_iter()
        .map(|(_, v)| v.expect("failures are errors without --allow-failures"))
        .collect())
}
