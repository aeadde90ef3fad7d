//! The evaluation of a plan's points through the `uq` engine, with a progress bar and
//! failures recorded with their kind.

use super::plan::{StudyPlan, plan_digest};
use super::quantity::{CriticalSpeeds, critical_speeds};
use crate::critical::CriticalError;
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use uq::engine::{Checkpoint, Failure, evaluate};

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

/// A bad input point (a parameter outside its domain at these coordinates).
#[derive(Debug)]
struct InputPoint(String);
impl std::fmt::Display for InputPoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The error of one node: a bad input point or a critical-speed failure.
#[derive(Debug)]
enum NodeErr {
    Input(InputPoint),
    Critical(CriticalError),
}
impl std::fmt::Display for NodeErr {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NodeErr::Input(e) => e.fmt(f),
            NodeErr::Critical(e) => e.fmt(f),
        }
    }
}
impl uq::engine::NodeError for NodeErr {
    fn kind(&self) -> String {
        match self {
            NodeErr::Input(_) => "input".into(),
            NodeErr::Critical(e) => e.kind().into(),
        }
    }
}

/// The progress of an evaluation, as the engine's observer: a bar (indicatif) on a
/// terminal; otherwise (a batch job, a log file) a line on stderr every 10 % or every
/// 10 seconds, whichever comes first.
struct Progress {
    bar: ProgressBar,
    terminal: bool,
    label: String,
    total: AtomicUsize,
    done: AtomicUsize,
    last: Mutex<(Instant, usize)>,
}

impl Progress {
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
        if self.terminal {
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
    let inputs = &plan.inputs;
    let store = checkpoint
        .map(|d| {
            Checkpoint::open(d, &plan_digest(plan)?, &serde_json::to_string(plan)?)
                .map_err(anyhow::Error::from)
        })
        .transpose()?;
    let bar = ProgressBar::new(indices.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:30}] {pos}/{len} points, {elapsed} elapsed, ETA {eta}",
        )
        .map_err(|e| anyhow::anyhow!("progress bar template: {e}"))?
        .progress_chars("=> "),
    );
    bar.set_message(label.to_string());
    let f = |z: &[f64]| -> std::result::Result<Vec<f64>, NodeErr> {
        let p = inputs
            .params_at(&plan.base, z)
            .map_err(|e| NodeErr::Input(InputPoint(e)))?;
        let o = &plan.options;
        let v = critical_speeds(&p, &o.critical, &o.branch, &o.retry).map_err(NodeErr::Critical)?;
        Ok(vec![v.v_linear, v.v_nonlinear])
    };
    let progress = Progress {
        terminal: std::io::stderr().is_terminal(),
        bar,
        label: label.to_string(),
        total: AtomicUsize::new(0),
        done: AtomicUsize::new(0),
        last: Mutex::new((Instant::now(), 0)),
    };
    let results = evaluate(&plan.points, indices, 2, f, store.as_ref(), &progress)?;
    let mut values = Vec::with_capacity(indices.len());
    let mut failures = Vec::new();
    for (index, r) in results {
        match r {
            Ok(v) => values.push((
                index,
                Some(CriticalSpeeds {
                    v_linear: v[0],
                    v_nonlinear: v[1],
                }),
            )),
            Err(Failure { kind, reason }) => {
                let zi = &plan.points[index];
                let params = inputs
                    .inputs
                    .iter()
                    .zip(zi)
                    .map(|(g, &x)| (g.name.clone(), g.value(x)))
                    .collect();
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
        anyhow::bail!(
            "{} of {} points failed; the first, point {} at {:?}: {} (rerun with --allow-failures to exclude failed points)",
            failures.len(),
            indices.len(),
            f.index,
            f.params,
            f.reason
        );
    }
    Ok((values, failures))
}
