"""bifur.diagram and bifur.uq against the command's JSON."""

import numpy as np

import bifur
from conftest import run_json


def test_diagram_arrays():
    d = bifur.diagram(v_min=55, v_max=75)
    o = d["orbits"]
    n = len(o["v"])
    assert n > 20 and all(len(o[k]) == n for k in ("period", "amplitude_q1", "stable"))
    assert o["stable"].dtype == bool
    # The branch starts at the Hopf point (amplitude 0 at v_L) and its stable orbits
    # begin at the fold v_NL, the lowest speed of a stable orbit.
    assert abs(o["v"][0] - d["v_linear"]) < 1e-2
    assert np.isclose(o["v"][o["stable"]].min(), d["v_nonlinear"], atol=0.5)
    assert np.isclose(d["folds"]["v"].min(), d["v_nonlinear"], rtol=0, atol=1e-9)
    # The drawn branch takes shorter steps (ds_max 0.5): the same fold to 1e-11 m/s.
    assert abs(d["v_nonlinear"] - bifur.critical()["v_nonlinear"]) < 1e-10


def test_diagram_same_as_the_command(bifur_bin, tmp_path):
    out = tmp_path / "d.json"
    import subprocess

    subprocess.run(
        [str(bifur_bin), "diagram", "--v-min", "55", "--v-max", "75",
         "--out", str(tmp_path / "d.svg"), "--json", str(out)],
        check=True, capture_output=True,
    )
    import json

    assert bifur.diagram(v_min=55, v_max=75)["record"] == json.loads(out.read_text())


def test_uq_same_as_the_command(bifur_bin, tmp_path):
    py = bifur.uq(method="mc", samples=40, seed=3)
    out = tmp_path / "uq.json"
    import subprocess

    subprocess.run(
        [str(bifur_bin), "uq", "--method", "mc", "--samples", "40", "--seed", "3",
         "--json", str(out)],
        check=True, capture_output=True,
    )
    import json

    cli = json.loads(out.read_text())
    for key in ("v_linear", "v_nonlinear", "nodes", "inputs"):
        assert py[key] == cli[key]


def test_uq_scm_mean_near_the_printed_bogie():
    r = bifur.uq(method="scm", order=2)
    mean = r["v_nonlinear"]["mean"]
    # 5 % inputs move v_NL's mean by far less than its 1.4 m/s spread (Table 1).
    assert abs(mean - bifur.critical()["v_nonlinear"]) < 0.1


def test_uq_bad_method():
    import pytest

    with pytest.raises(ValueError, match="method 'nope'"):
        bifur.uq(method="nope")


def test_uq_multi_element_for_a_wide_input():
    """A wide conicity: the multi-element record, with its boundaries, and the mean of
    the 1-D study in docs/method.md (35.43483 m/s, within 1.2 standard errors of 20,000
    Monte Carlo samples)."""
    toml = '[lambda]\ndistribution = "uniform"\nlower = 0.03\nupper = 0.40\n'
    r = bifur.uq(method="multi-element", uncertain=("lambda",), inputs=toml, tolerance=1e-4)
    assert r["method"] == "multi-element"
    assert len(r["boundaries"]) == 2
    assert abs(r["v_nonlinear"]["mean"] - 35.434828) < 1e-4
    assert r["evaluations"] <= 200
