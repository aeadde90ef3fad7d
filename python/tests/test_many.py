"""bifur.critical_many: single calls' numbers, any thread count, failures per row, bad
input, and Ctrl-C."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import bifur
from conftest import NAMES, ROOT, paper_samples


def single(row):
    r = bifur.critical(**dict(zip(NAMES, row)))
    return [r["v_linear"], r["v_nonlinear"]]


def test_cold_is_single_calls_bit_for_bit():
    x = paper_samples(12, seed=2)
    b = bifur.critical_many(x, NAMES, warm=False)
    assert b.status == ["ok"] * 12
    assert b.paths == ["cold"] * 12
    assert np.array_equal(b.speeds, np.array([single(r) for r in x]))


def test_warm_agrees_with_single_calls_to_the_study_tolerance():
    x = paper_samples(60, seed=3)
    b = bifur.critical_many(x, NAMES)
    assert b.status == ["ok"] * 60
    assert b.paths.count("warm") > 50
    ref = np.array([single(r) for r in x])
    # v_L is the same computation; v_NL warm is the fold solved for from a neighbour's,
    # certified at the study options, which agree with critical's to well below 1e-6.
    assert np.max(np.abs(b.speeds[:, 0] - ref[:, 0])) < 1e-9
    assert np.max(np.abs(b.speeds[:, 1] - ref[:, 1])) < 1e-6


@pytest.mark.parametrize("warm", [True, False])
def test_thread_count_does_not_change_a_bit(warm):
    x = paper_samples(50, seed=4)
    one = bifur.critical_many(x, NAMES, threads=1, warm=warm)
    two = bifur.critical_many(x, NAMES, threads=2, warm=warm)
    three = bifur.critical_many(x, NAMES, threads=3, warm=warm)
    assert np.array_equal(one.speeds, two.speeds)
    assert np.array_equal(one.speeds, three.speeds)
    assert one.paths == two.paths == three.paths


@pytest.mark.parametrize("warm", [True, False])
def test_a_failed_row_has_its_kind(warm):
    x = np.array([[0.05, 2.71e6], [0.001, 2.71e6], [0.06, 2.71e6]])
    b = bifur.critical_many(x, ["lambda", "k6"], warm=warm)
    assert b.status == ["ok", "no_hopf", "ok"]
    assert np.isnan(b.speeds[1]).all() and np.isfinite(b.speeds[[0, 2]]).all()
    assert b.reasons[0] is None and b.reasons[1]
    # The other parameters are the keywords'.
    k = bifur.critical_many(x[:1, :1], ["lambda"], warm=False, k6=2.71e6, D2=3e4)
    assert k.speeds[0, 1] == bifur.critical(lambda_=0.05, D2=3e4)["v_nonlinear"]


@pytest.mark.parametrize(
    "samples, names, message",
    [
        (np.ones((2, 2)), ["k6", "foo"], "names[1] = 'foo': unknown parameter"),
        (np.ones((2, 2)), ["k6", "k6"], "names[1] = 'k6' is listed twice"),
        (np.ones((2, 1)), ["beta"], "derived"),
        (np.array([[2.7e6], [-1.0]]), ["k6"], "row 1: parameter k6 = -1 is invalid"),
        (np.array([[2.7e6], [np.nan]]), ["k6"], "row 1: parameter k6 = NaN is invalid"),
        (np.ones((2, 3)), ["k6", "k4"], "3 columns for 2 names"),
        (np.ones((2, 2, 2)), ["k6", "k4"], "(N, d) array"),
    ],
)
def test_bad_input_is_a_value_error(samples, names, message):
    with pytest.raises(ValueError) as e:
        bifur.critical_many(samples, names)
    assert message in str(e.value)


def test_bad_threads():
    with pytest.raises(ValueError, match="threads = 0"):
        bifur.critical_many(paper_samples(2), NAMES, threads=0)


def test_ctrl_c_stops_a_long_batch():
    """SIGINT during a long batch: KeyboardInterrupt within a second, not at the end."""
    script = textwrap.dedent(
        """
        import sys, numpy as np, bifur
        x = np.tile([[2.71e6, 1.824e5, 2.92e4]], (20000, 1))
        print("started", flush=True)
        try:
            bifur.critical_many(x, ["k6", "k4", "D2"], warm=False)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
        print("finished", flush=True)
        """
    )
    p = subprocess.Popen(
        [sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, cwd=ROOT
    )
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.0)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    assert time.monotonic() - t0 < 2.0
    assert "interrupted" in out and p.returncode == 3
