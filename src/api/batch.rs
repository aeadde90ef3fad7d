//! Many parameter sets at once: the critical speeds of every row of a table of values
//! of named parameters, on all cores (rayon), for the Python package's `critical_many`.
//!
//! Two ways, chosen by the caller:
//! - **cold** (`warm: false`): every row is `bifur critical` of its own (the same options,
//!   the same bits), the rows in parallel;
//! - **warm** (`warm: true`): the rows go through the UQ engine as a Monte Carlo study's
//!   samples do (`bifur uq --method mc`): chains of nearby rows along a nearest-neighbour
//!   tour, each row's v_NL solved for from its predecessor's folds and certified (cold
//!   where refused), the study's options and retry. The numbers agree with the cold ones
//!   to the study tolerance; they depend on which rows are neighbours, hence on the whole
//!   table, but never on the thread count.
//!
//! The chains are cut from the rows standardized per column (each parameter's deviation
//! from its column mean over its column's spread), so that no parameter's unit decides
//! which rows are neighbours; the rows' own values are what is evaluated.

use super::params::{apply, set_values};
use super::{ApiError, ApiResult};
use crate::critical::warm::SpeedPath;
use crate::critical::{BranchOptions, CriticalAnalysis, CriticalOptions, analyze};
use crate::model::BogieParams;
use crate::studies::evaluate::Progress;
use crate::studies::inputs::InputsError;
use crate::studies::plan::StudyOptions;
use crate::studies::quantity::{ChainError, CriticalSpeeds, NodeState, chained_speeds};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use uq::engine::{Failure, NodeError, Observer, default_chains, evaluate_chained};

/// How a batch runs.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchOptions {
    /// Through the UQ engine's warm chains (true) or each row cold (false).
    pub warm: bool,
    /// Worker threads (None: one per core).
    pub threads: Option<usize>,
    /// The speed window.
    pub window: CriticalOptions,
    /// A progress line on stderr (a bar on a terminal).
    pub progress: bool,
}

impl Default for BatchOptions {
    fn default() -> Self {
        Self {
            warm: true,
            threads: None,
            window: CriticalOptions::default(),
            progress: false,
        }
    }
}

/// One row's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct RowOutcome {
    /// [v_L, v_NL] in m/s, or why not ([`Failure::kind`]: "no_hopf", "branch", ...).
    pub speeds: Result<[f64; 2], Failure>,
    /// How v_NL was computed (cold, warm, fallback), where it was.
    pub path: Option<SpeedPath>,
}

/// A table of parameter values checked against the model: the columns' names and each
/// row's parameter set.
struct Table {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
    params: Vec<BogieParams>,
}

/// Checks the names (settable, not derived, each once) and every row (its length, finite
/// values, a valid parameter set), naming the first bad one.
fn check_table(base: &BogieParams, names: &[String], rows: &[Vec<f64>]) -> ApiResult<Table> {
    let known = BogieParams::names();
    for (i, n) in names.iter().enumerate() {
        if !known.contains(&n.as_str()) {
            return Err(ApiError::Input(format!(
                "names[{i}] = '{n}': unknown parameter (valid names: {})",
                known.join(", ")
            )));
        }
        if BogieParams::is_derived(n) {
            return Err(ApiError::Input(format!(
                "names[{i}] = '{n}' is derived from alpha and x_f and cannot be set by itself"
            )));
        }
        if names[..i].contains(n) {
            return Err(ApiError::Input(format!(
                "names[{i}] = '{n}' is listed twice"
            )));
        }
    }
    let mut params = Vec::with_capacity(rows.len());
    for (r, row) in rows.iter().enumerate() {
        if row.len() != names.len() {
            return Err(ApiError::Input(format!(
                "row {r} has {} values for {} names",
                row.len(),
                names.len()
            )));
        }
        let mut p = base.clone();
        let pairs: Vec<(&str, f64)> = names.iter().map(String::as_str).zip(row.clone()).collect();
        apply(&mut p, &pairs).map_err(|e| ApiError::Input(format!("row {r}: {e}")))?;
        params.push(p);
    }
    Ok(Table {
        names: names.to_vec(),
        rows: rows.to_vec(),
        params,
    })
}

/// The critical speeds of `base` with the columns `names` set to each row of `rows`.
/// Bad names or rows are an [`ApiError::Input`] before any work; a row whose analysis
/// fails is a row outcome with the failure's kind. Setting `cancel` (from another
/// thread) stops the batch at the next row: the call then returns
/// [`ApiError::Interrupted`].
pub fn critical_many(
    base: &BogieParams,
    names: &[String],
    rows: &[Vec<f64>],
    options: &BatchOptions,
    cancel: &AtomicBool,
) -> ApiResult<Vec<RowOutcome>> {
    let table = check_table(base, names, rows)?;
    if options.threads == Some(0) {
        return Err(ApiError::Input("threads = 0: needs at least 1".into()));
    }
    if rows.is_empty() {
        return Ok(Vec::new());
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads.unwrap_or(0))
        .build()
        .map_err(|e| ApiError::Input(format!("cannot start the worker threads: {e}")))?;
    let label = options.progress.then_some("critical_many");
    let progress = Progress::new(label, rows.len())?;
    let out = pool.install(|| {
        if options.warm {
            warm_rows(base, &table, &options.window, cancel, &progress)
        } else {
            Ok(cold_rows(&table, &options.window, cancel, &progress))
        }
    })?;
    if cancel.load(Ordering::SeqCst) {
        return Err(ApiError::Interrupted);
    }
    Ok(out)
}

/// Every row as `bifur critical` computes it, in parallel.
fn cold_rows(
    table: &Table,
    window: &CriticalOptions,
    cancel: &AtomicBool,
    progress: &Progress,
) -> Vec<RowOutcome> {
    let branch = BranchOptions::default();
    progress.started(table.params.len(), 0);
    let out = table
        .params
        .par_iter()
        .map(|p| {
            if cancel.load(Ordering::Relaxed) {
                return interrupted();
            }
            let r = match analyze(p, window, &branch, None, &mut |_, _| {}) {
                Ok(CriticalAnalysis::Found {
                    linear, nonlinear, ..
                }) => RowOutcome {
                    speeds: Ok([linear.v_linear, nonlinear.v_nonlinear]),
                    path: Some(SpeedPath::Cold),
                },
                Ok(CriticalAnalysis::NoHopf(n)) => failed("no_hopf", n.reason),
                Err(e) => failed(e.kind(), e.to_string()),
            };
            progress.node_done(0);
            r
        })
        .collect();
    progress.finished();
    out
}

/// Why a row of a warm batch has no speeds: its own failure, or the batch was stopped.
#[derive(Debug)]
enum RowError {
    Chain(ChainError),
    Interrupted,
}

impl std::fmt::Display for RowError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RowError::Chain(e) => e.fmt(f),
            RowError::Interrupted => f.write_str("interrupted"),
        }
    }
}

impl NodeError for RowError {
    fn kind(&self) -> String {
        match self {
            RowError::Chain(e) => e.kind(),
            RowError::Interrupted => "interrupted".into(),
        }
    }
}

/// The rows through the UQ engine's chains, as a Monte Carlo study evaluates its
/// samples (see the module's comment).
fn warm_rows(
    base: &BogieParams,
    table: &Table,
    window: &CriticalOptions,
    cancel: &AtomicBool,
    progress: &Progress,
) -> ApiResult<Vec<RowOutcome>> {
    let study = StudyOptions::default();
    let params_at = |x: &[f64]| -> Result<BogieParams, InputsError> {
        let mut p = base.clone();
        let pairs: Vec<(&str, f64)> = table
            .names
            .iter()
            .map(String::as_str)
            .zip(x.to_vec())
            .collect();
        set_values(&mut p, &pairs).map_err(|source| InputsError::Params {
            z: x.to_vec(),
            source,
        })?;
        Ok(p)
    };
    let f = |x: &[f64], prev: Option<&NodeState>| {
        if cancel.load(Ordering::Relaxed) {
            return (Err(RowError::Interrupted), None);
        }
        let (r, next) = chained_speeds(x, prev, &params_at, window, &study.branch, &study.retry);
        (r.map_err(RowError::Chain), next)
    };
    let chains = default_chains(&standardized(&table.rows));
    let centre = column_means(&table.rows);
    let root = chained_speeds(
        &centre,
        None,
        &params_at,
        window,
        &study.branch,
        &study.retry,
    )
    .1;
    let results = evaluate_chained(&table.rows, &chains, f, root.as_ref(), None, progress)
        .map_err(|e| ApiError::Input(format!("the batch's evaluation: {e}")))?;
    let mut out: Vec<Option<RowOutcome>> = vec![None; table.rows.len()];
    for (i, r) in results {
        out[i] = Some(match r {
            Ok(CriticalSpeeds {
                v_linear,
                v_nonlinear,
                path,
            }) => RowOutcome {
                speeds: Ok([v_linear, v_nonlinear]),
                path: Some(path),
            },
            Err(failure) => RowOutcome {
                speeds: Err(failure),
                path: None,
            },
        });
    }
    Ok(out
        .into_iter()
        .map(|r| r.unwrap_or_else(interrupted))
        .collect())
}

fn failed(kind: &str, reason: String) -> RowOutcome {
    RowOutcome {
        speeds: Err(Failure {
            kind: kind.into(),
            reason,
        }),
        path: None,
    }
}

fn interrupted() -> RowOutcome {
    failed("interrupted", "interrupted".into())
}

/// Each column's mean.
fn column_means(rows: &[Vec<f64>]) -> Vec<f64> {
    let d = rows.first().map_or(0, Vec::len);
    let n = rows.len().max(1) as f64;
    (0..d)
        .map(|j| rows.iter().map(|r| r[j]).sum::<f64>() / n)
        .collect()
}

/// The rows with each column centred on its mean and divided by its standard deviation
/// (a constant column stays 0).
fn standardized(rows: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mean = column_means(rows);
    let n = rows.len().max(1) as f64;
    let std: Vec<f64> = (0..mean.len())
        .map(|j| (rows.iter().map(|r| (r[j] - mean[j]).powi(2)).sum::<f64>() / n).sqrt())
        .collect();
    rows.iter()
        .map(|r| {
            r.iter()
                .zip(mean.iter().zip(&std))
                .map(|(x, (m, s))| if *s > 0.0 { (x - m) / s } else { 0.0 })
                .collect()
        })
        .collect()
}
