"""`bifur serve` against the real UM-Bridge client (umbridge.HTTPModel): sizes,
evaluation and gradients with the package's numbers, errors that leave the server
serving, 8 concurrent clients, and a clean stop on SIGTERM and Ctrl-C."""

import re
import signal
import subprocess
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import bifur
from conftest import NAMES, paper_samples

umbridge = pytest.importorskip("umbridge")

PRINTED = [2.71e6, 182300.0, 29200.0]


def start(binary, *args):
    """A server on a free port; (process, url)."""
    p = subprocess.Popen(
        [str(binary), "serve", "--port", "0", *args],
        stderr=subprocess.PIPE,
        text=True,
    )
    line = p.stderr.readline()
    m = re.search(r"at (http://[0-9.]+:\d+)", line)
    assert m, line
    return p, m.group(1)


@pytest.fixture(scope="module")
def server(bifur_bin):
    p, url = start(bifur_bin, "--threads", "2")
    yield url
    p.send_signal(signal.SIGTERM)
    p.wait(timeout=10)


def test_sizes_and_support(server):
    model = umbridge.HTTPModel(server, "critical_speeds")
    assert model.get_input_sizes() == [3]
    assert model.get_output_sizes() == [2]
    assert model.supports_evaluate() and model.supports_gradient()
    assert model.supports_apply_jacobian() and not model.supports_apply_hessian()


def test_evaluate_is_the_packages_numbers(server):
    model = umbridge.HTTPModel(server, "critical_speeds")
    r = bifur.critical()
    assert model([PRINTED]) == [[r["v_linear"], r["v_nonlinear"]]]
    heavy = bifur.critical(m=9926)
    assert model([PRINTED], {"set": {"m": 9926}}) == [[heavy["v_linear"], heavy["v_nonlinear"]]]


def test_gradient_and_jacobian(server):
    model = umbridge.HTTPModel(server, "critical_speeds")
    g = bifur.critical(gradient=True)["gradient"]
    jac = np.array([[g["v_linear"][n] for n in NAMES], [g["v_nonlinear"][n] for n in NAMES]])
    sens = [0.5, 2.0]
    got = np.array(model.gradient(0, 0, [PRINTED], sens))
    np.testing.assert_allclose(got, np.array(sens) @ jac, rtol=1e-8)
    vec = [1e-6, 0.0, 1e-4]
    np.testing.assert_allclose(model.apply_jacobian(0, 0, [PRINTED], vec), jac @ vec, rtol=1e-8)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda m: m([[1.0, 2.0]]), "InvalidInput"),
        (lambda m: m([[-1.0, 182300.0, 29200.0]]), "parameter k6 = -1 is invalid"),
        (lambda m: m([PRINTED], {"bogus": 1}), "config key 'bogus' is not known"),
        (lambda m: m([PRINTED], {"set": {"lambda": 0.001}}), "ModelError: no_hopf"),
        (lambda m: m.gradient(0, 0, [PRINTED], [1.0]), "\"sens\" has 1 entries"),
        (lambda m: m.gradient(1, 0, [PRINTED], [1.0, 0.0]), "outWrt = 1"),
    ],
)
def test_errors_leave_the_server_serving(server, call, message):
    model = umbridge.HTTPModel(server, "critical_speeds")
    with pytest.raises(Exception) as e:
        call(model)
    assert message in str(e.value)
    assert model([PRINTED])[0][1] == bifur.critical()["v_nonlinear"]


def test_unknown_model(server):
    with pytest.raises(Exception, match="not supported by server"):
        umbridge.HTTPModel(server, "nope")


def test_eight_concurrent_clients(server):
    x = paper_samples(32, seed=5)

    def client(rows):
        model = umbridge.HTTPModel(server, "critical_speeds")
        return [model([list(r)])[0] for r in rows]

    with ThreadPoolExecutor(8) as pool:
        parts = list(pool.map(client, np.array_split(x, 8)))
    got = np.array([v for part in parts for v in part])
    ref = bifur.critical_many(x, NAMES, warm=False).speeds
    assert np.array_equal(got, ref)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_stops_cleanly(bifur_bin, sig):
    p, url = start(bifur_bin, "--uncertain", "lambda")
    model = umbridge.HTTPModel(url, "critical_speeds")
    assert model.get_input_sizes() == [1]
    assert model([[0.05]]) == [[bifur.critical()["v_linear"], bifur.critical()["v_nonlinear"]]]
    p.send_signal(sig)
    assert p.wait(timeout=10) == 0
    assert "stopped after" in p.stderr.read()
