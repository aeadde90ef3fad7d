"""bifur: critical speeds of the Cooperrider bogie by numerical continuation.

The linear critical speed v_L (the Hopf point of the trivial solution) and the nonlinear
critical speed v_NL (the lowest speed of a stable hunting orbit) of the two-axle bogie of
Bigoni, Engsig-Karup and True (2012), computed by pseudo-arclength continuation of
periodic orbits with shooting; batches of parameter sets on all cores; the bifurcation
diagram; UQ studies. The same engine, options and numbers as the ``bifur`` command.

Parameters are keyword arguments by their names in ``parameters()`` (SI units), e.g.
``bifur.critical(k4=2e5, lambda_=0.1)`` (``lambda`` is a Python keyword: write
``lambda_``). Bad input raises ``ValueError`` with the command's one-line message; a
numerical failure raises ``bifur.CriticalError``, whose ``.kind`` names it.
"""

from __future__ import annotations

import json
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import _native
from ._native import CriticalError

__all__ = [
    "CriticalError",
    "Batch",
    "parameters",
    "critical",
    "critical_many",
    "diagram",
    "uq",
]

__version__ = "0.1.0"


def _pairs(params: Dict[str, Any]) -> List[Tuple[str, float]]:
    """Keyword parameters as (name, value) pairs, ``lambda_`` as ``lambda``."""
    out = []
    for name, value in params.items():
        name = "lambda" if name == "lambda_" else name
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
            raise ValueError(f"parameter {name} = {value!r} is invalid: it must be a number")
        out.append((name, float(value)))
    return out


def _range(v_range: Optional[Sequence[float]]) -> Optional[Tuple[float, float]]:
    if v_range is None:
        return None
    if len(v_range) != 2:
        raise ValueError(f"v_range {tuple(v_range)!r}: needs two speeds (lo, hi) [m/s]")
    return (float(v_range[0]), float(v_range[1]))


def parameters() -> Dict[str, Dict[str, Any]]:
    """Every model parameter: name -> {unit, default, meaning, derived}.

    ``default`` is the paper's printed value in SI units; ``derived`` parameters (beta,
    kappa) follow alpha and x_f and cannot be set by themselves; ``meaning`` says what the
    parameter is and how it is coupled to others.
    """
    table = json.loads(_native.parameters_json())
    return {row.pop("name"): row for row in table}


def critical(
    v_range: Optional[Sequence[float]] = None, gradient: bool = False, **params: float
) -> Dict[str, Any]:
    """The critical speeds of the bogie with ``params`` set: ``bifur critical --json``.

    Returns a dict with the command's keys: ``v_linear`` [m/s], ``hopf_omega`` [rad/s],
    ``v_nonlinear`` [m/s], ``case``, ``folds``, ``hopf_kind``, ``fold_period`` [s],
    ``fold_amplitude_q1`` [m], ``branch_window``, ``params``, ...; with
    ``gradient=True`` also ``gradient`` ({"v_linear": {name: dv/dtheta}, "v_nonlinear":
    ...}), ``elasticity`` and ``gradient_unavailable``. Without a Hopf point in the
    window, ``v_linear`` and ``v_nonlinear`` are None and ``reason`` says why.

    v_range: the speed window (lo, hi) [m/s], default (5, 300).
    """
    text = _native.critical_json(_pairs(params), _range(v_range), bool(gradient))
    record: Dict[str, Any] = json.loads(text)
    return record


class Batch(NamedTuple):
    """The result of ``critical_many``."""

    speeds: np.ndarray
    """(N, 2): v_L and v_NL [m/s] per row (NaN where the row failed)."""
    status: List[str]
    """Per row "ok", or the failure's kind ("no_hopf", "branch", "budget", ...)."""
    reasons: List[Optional[str]]
    """Per row the failure's message, or None."""
    paths: List[Optional[str]]
    """Per row how v_NL was computed: "cold", "warm" or "fallback" (None where it failed)."""


def critical_many(
    samples: Any,
    names: Sequence[str],
    threads: Optional[int] = None,
    warm: bool = True,
    v_range: Optional[Sequence[float]] = None,
    progress: bool = False,
    **params: float,
) -> Batch:
    """The critical speeds of many parameter sets, on all cores, without the GIL.

    samples: an (N, d) array of values of the parameters ``names`` (SI units); the other
    parameters are the printed ones or ``params``.
    threads: worker threads (None: one per core). The numbers do not depend on it.
    warm: True runs the rows as ``bifur uq --method mc`` runs its samples: chains of
    nearby rows, each v_NL solved for from its neighbour's folds and certified (cold where
    refused), agreeing with single calls to the study tolerance (about 1e-8 m/s). False
    computes every row as ``critical()`` does, bit for bit.
    progress: a progress line on stderr.

    Returns ``Batch(speeds, status, reasons, paths)``; a failed row has NaN speeds and its
    kind in ``status``. Bad names or rows raise ValueError before any work; Ctrl-C stops
    the batch within a row's time and raises KeyboardInterrupt.
    """
    arr = np.ascontiguousarray(np.asarray(samples, dtype=np.float64))
    if arr.ndim == 1 and len(names) == 1:
        arr = arr.reshape(-1, 1)
    if arr.ndim != 2:
        raise ValueError(f"samples must be an (N, d) array, got shape {arr.shape}")
    names = ["lambda" if n == "lambda_" else str(n) for n in names]
    if arr.shape[1] != len(names):
        raise ValueError(f"samples have {arr.shape[1]} columns for {len(names)} names")
    if threads is not None and (isinstance(threads, bool) or int(threads) != threads or threads < 1):
        raise ValueError(f"threads = {threads!r}: needs a whole number of at least 1")
    speeds, status, reasons, paths = _native.critical_many(
        arr,
        names,
        _pairs(params),
        _range(v_range),
        None if threads is None else int(threads),
        bool(warm),
        bool(progress),
    )
    return Batch(speeds, status, reasons, paths)


def diagram(v_min: float = 50.0, v_max: float = 80.0, **params: float) -> Dict[str, Any]:
    """The bifurcation diagram (the paper's Fig. 2) over [v_min, v_max] [m/s].

    Returns a dict of numpy arrays and records:
    - ``orbits``: {"v" [m/s], "period" [s], "amplitude_q1" [m], "amplitude_q2" [rad],
      "stable" (bool)}, one entry per orbit along the branch;
    - ``folds``: the same for the located folds;
    - ``special_points``: every located special point (kind, v, ...) as records;
    - ``v_linear``, ``hopf_omega``, ``v_nonlinear``, ``hopf_kind``, ``stop_reason``,
      ``params``;
    - ``record``: the whole of ``bifur diagram --json``'s record.
    """
    record = json.loads(_native.diagram_json(_pairs(params), float(v_min), float(v_max)))
    branch = record["branch"]

    def columns(orbits: List[Dict[str, Any]]) -> Dict[str, np.ndarray]:
        return {
            "v": np.array([o["v"] for o in orbits], dtype=float),
            "period": np.array([o["period"] for o in orbits], dtype=float),
            "amplitude_q1": np.array([o["amplitude_q1"] for o in orbits], dtype=float),
            "amplitude_q2": np.array([o["amplitude_q2"] for o in orbits], dtype=float),
            "stable": np.array([o["stable"] for o in orbits], dtype=bool),
        }

    return {
        "orbits": columns(branch["orbits"]),
        "folds": columns(branch["folds"]),
        "special_points": branch["special_points"],
        "v_linear": record["v_linear"],
        "hopf_omega": record["hopf_omega"],
        "v_nonlinear": record["v_nonlinear"],
        "hopf_kind": branch["hopf_kind"],
        "stop_reason": branch["stop_reason"],
        "params": record["params"],
        "record": record,
    }


def uq(
    method: str = "scm",
    order: int = 4,
    uncertain: Sequence[str] = ("k6", "k4", "D2"),
    samples: Optional[int] = None,
    seed: int = 1,
    scrambles: int = 8,
    tolerance: Optional[float] = None,
    max_nodes: Optional[int] = None,
    relative_std: Optional[float] = None,
    preset: str = "independent-sides",
    inputs: Optional[str] = None,
    warm: bool = True,
    allow_failures: bool = False,
    **params: float,
) -> Dict[str, Any]:
    """One UQ study of v_L and v_NL: ``bifur uq --json``'s record as a dict.

    method: "scm" (tensor collocation of ``order``), "sparse" (Smolyak level ``order``),
    "mc" / "qmc" (``samples``; qmc with ``scrambles`` replicates), "adaptive"
    (``tolerance``, ``max_nodes``) or "multi-element" (wide inputs: elements split where
    v_NL's character changes; ``tolerance`` default 1e-5, the record's ``elements`` and
    ``boundaries``). uncertain: from k6, k4, D2 with the paper's Gaussian
    presets, any parameters with ``relative_std`` (lognormal), or the distributions as
    the text of an inputs TOML file in ``inputs``. Progress goes to stderr.

    The record has ``v_linear`` and ``v_nonlinear`` (moments, Sobol indices where the
    method gives them), ``nodes`` (every point and value), ``failures``, ``inputs``, ...
    """
    text = _native.uq_json(
        _pairs(params),
        str(method),
        int(order),
        [str(u) for u in uncertain],
        None if samples is None else int(samples),
        int(seed),
        int(scrambles),
        (1e-5 if method == "multi-element" else None) if tolerance is None else float(tolerance),
        None if max_nodes is None else int(max_nodes),
        None if relative_std is None else float(relative_std),
        str(preset),
        inputs,
        bool(warm),
        bool(allow_failures),
    )
    record: Dict[str, Any] = json.loads(text)
    return record
