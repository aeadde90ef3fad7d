//! `bifur._native`: the Rust side of the Python package. Thin: it converts Python
//! arguments to `bifur::api` calls and the results back (records as JSON text, which
//! `bifur/__init__.py` turns into dicts, batches as numpy arrays); the package's public
//! functions, their docstrings and their checks of Python types live in
//! `bifur/__init__.py`. Every long call runs without the GIL and checks for Ctrl-C
//! every 50 ms.

use bifur::api::batch::{BatchOptions, critical_many as batch};
use bifur::api::critical::{CriticalRequest, critical_record};
use bifur::api::params::{parameter_table, params_with, window};
use bifur::api::study::{StudyRequest, study_record};
use bifur::api::{ApiError, ApiResult};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

pyo3::create_exception!(
    _native,
    CriticalError,
    PyRuntimeError,
    "A numerical failure of the analysis; `.kind` names it (\"branch\", \"start\", \"budget\", \"no_hopf\", ...)."
);

/// An API error as the Python exception the package promises: bad input a
/// `ValueError`, an interruption `KeyboardInterrupt`, anything else a `CriticalError`
/// with `.kind`.
fn to_py(py: Python<'_>, e: ApiError) -> PyErr {
    match e {
        ApiError::Input(m) => PyValueError::new_err(m),
        ApiError::Interrupted => PyKeyboardInterrupt::new_err("interrupted"),
        other => {
            let err = CriticalError::new_err(other.to_string());
            if let Err(set) = err.value(py).setattr("kind", other.kind()) {
                return set;
            }
            err
        }
    }
}

/// Runs `work` on a thread of its own without the GIL, polling for Ctrl-C (and any other
/// pending signal handler) every 50 ms; a raised signal sets the flag `work` watches and
/// is returned once `work` has stopped.
fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> ApiResult<T> + Send,
) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let finished = (Mutex::new(false), Condvar::new());
    std::thread::scope(|scope| {
        let (cancel, finished) = (&cancel, &finished);
        let handle = scope.spawn(move || {
            let r = work(cancel);
            *finished.0.lock().unwrap_or_else(|e| e.into_inner()) = true;
            finished.1.notify_all();
            r
        });
        // Waits up to 50 ms for the worker; true once it is done.
        let wait = || {
            let done = finished.0.lock().unwrap_or_else(|e| e.into_inner());
            let (done, _) = finished
                .1
                .wait_timeout_while(done, Duration::from_millis(50), |d| !*d)
                .unwrap_or_else(|e| e.into_inner());
            *done
        };
        let mut raised: Option<PyErr> = None;
        while !py.detach(wait) {
            if raised.is_none() {
                if let Err(e) = py.check_signals() {
                    cancel.store(true, Ordering::SeqCst);
                    raised = Some(e);
                }
            }
        }
        let result = py
            .detach(|| handle.join())
            .map_err(|_| PyRuntimeError::new_err("bifur: the worker thread panicked"))?;
        match (raised, result) {
            (Some(e), _) => Err(e),
            (None, r) => r.map_err(|e| to_py(py, e)),
        }
    })
}

/// The parameter table as JSON text (a list of records).
#[pyfunction]
fn parameters_json() -> PyResult<String> {
    serde_json::to_string(&parameter_table()).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// `bifur critical --json [--gradient]` for the printed parameters with `params` set.
#[pyfunction]
#[pyo3(signature = (params, v_range=None, gradient=false))]
fn critical_json(
    py: Python<'_>,
    params: Vec<(String, f64)>,
    v_range: Option<[f64; 2]>,
    gradient: bool,
) -> PyResult<String> {
    let p = params_with(&params).map_err(|e| to_py(py, e))?;
    let request = CriticalRequest {
        window: window(v_range).map_err(|e| to_py(py, e))?,
        gradient,
        ..CriticalRequest::default()
    };
    let record = interruptible(py, |_| critical_record(&p, &request))?;
    Ok(record.to_string())
}

/// The batch: speeds (N, 2), and per row the status ("ok" or the failure's kind), the
/// failure's reason (or None) and how v_NL was computed (or None).
type Batch<'py> = (
    Bound<'py, PyArray2<f64>>,
    Vec<String>,
    Vec<Option<String>>,
    Vec<Option<String>>,
);

/// The critical speeds of many rows of parameter values.
#[pyfunction]
#[pyo3(signature = (samples, names, params, v_range=None, threads=None, warm=true, progress=false))]
#[allow(clippy::too_many_arguments)]
fn critical_many<'py>(
    py: Python<'py>,
    samples: PyReadonlyArray2<'py, f64>,
    names: Vec<String>,
    params: Vec<(String, f64)>,
    v_range: Option<[f64; 2]>,
    threads: Option<usize>,
    warm: bool,
    progress: bool,
) -> PyResult<Batch<'py>> {
    let view = samples.as_array();
    let rows: Vec<Vec<f64>> = view.outer_iter().map(|r| r.to_vec()).collect();
    let base = params_with(&params).map_err(|e| to_py(py, e))?;
    let options = BatchOptions {
        warm,
        threads,
        window: window(v_range).map_err(|e| to_py(py, e))?,
        progress,
    };
    let out = interruptible(py, |cancel| batch(&base, &names, &rows, &options, cancel))?;
    let mut flat = Vec::with_capacity(2 * out.len());
    let (mut status, mut reasons, mut paths) = (Vec::new(), Vec::new(), Vec::new());
    for row in &out {
        match &row.speeds {
            Ok([a, b]) => {
                flat.extend([*a, *b]);
                status.push("ok".to_string());
                reasons.push(None);
            }
            Err(f) => {
                flat.extend([f64::NAN, f64::NAN]);
                status.push(f.kind.clone());
                reasons.push(Some(f.reason.clone()));
            }
        }
        paths.push(row.path.map(|p| p.to_string()));
    }
    let speeds = Array2::from_shape_vec((out.len(), 2), flat)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok((speeds.into_pyarray(py), status, reasons, paths))
}

/// `bifur diagram --json`'s record for the printed parameters with `params` set.
#[pyfunction]
#[pyo3(signature = (params, v_min, v_max, v_range=None))]
fn diagram_json(
    py: Python<'_>,
    params: Vec<(String, f64)>,
    v_min: f64,
    v_max: f64,
    v_range: Option<[f64; 2]>,
) -> PyResult<String> {
    let p = params_with(&params).map_err(|e| to_py(py, e))?;
    let copts = window(v_range).map_err(|e| to_py(py, e))?;
    let d = interruptible(py, |_| {
        bifur::api::critical::diagram(&p, v_min, v_max, &copts)
    })?;
    serde_json::to_string(&d).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// `bifur uq --json`'s record (progress on stderr).
#[pyfunction]
#[pyo3(signature = (params, method, order, uncertain, samples=None, seed=1, scrambles=8, tolerance=None, max_nodes=None, relative_std=None, preset="independent-sides".to_string(), inputs_toml=None, warm=true, allow_failures=false))]
#[allow(clippy::too_many_arguments)]
fn uq_json(
    py: Python<'_>,
    params: Vec<(String, f64)>,
    method: String,
    order: usize,
    uncertain: Vec<String>,
    samples: Option<usize>,
    seed: u64,
    scrambles: usize,
    tolerance: Option<f64>,
    max_nodes: Option<usize>,
    relative_std: Option<f64>,
    preset: String,
    inputs_toml: Option<String>,
    warm: bool,
    allow_failures: bool,
) -> PyResult<String> {
    let base = params_with(&params).map_err(|e| to_py(py, e))?;
    let d = StudyRequest::default();
    let request = StudyRequest {
        method,
        order,
        samples,
        seed,
        scrambles,
        tolerance: tolerance.unwrap_or(d.tolerance),
        max_nodes: max_nodes.unwrap_or(d.max_nodes),
        uncertain,
        relative_std,
        preset,
        inputs_toml,
        warm,
        allow_failures,
    };
    let record = interruptible(py, |_| study_record(&base, &request))?;
    Ok(record.to_string())
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CriticalError", m.py().get_type::<CriticalError>())?;
    m.add_function(wrap_pyfunction!(parameters_json, m)?)?;
    m.add_function(wrap_pyfunction!(critical_json, m)?)?;
    m.add_function(wrap_pyfunction!(critical_many, m)?)?;
    m.add_function(wrap_pyfunction!(diagram_json, m)?)?;
    m.add_function(wrap_pyfunction!(uq_json, m)?)?;
    Ok(())
}
