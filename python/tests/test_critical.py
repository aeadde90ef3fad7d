"""bifur.critical and bifur.parameters: the command's numbers, and bad input."""

import math

import pytest

import bifur
from conftest import run_json

# The printed bogie's speeds as `bifur critical` gives them (docs/validation.md: v_L by
# the Hopf condition to 1e-12, v_NL the fold checked against ramping and AUTO-07p).
V_LINEAR = 66.7462099117
V_NONLINEAR = 63.8806624319


def test_printed_bogie():
    r = bifur.critical()
    assert math.isclose(r["v_linear"], V_LINEAR, rel_tol=0, abs_tol=1e-9)
    assert math.isclose(r["v_nonlinear"], V_NONLINEAR, rel_tol=0, abs_tol=1e-9)
    assert r["case"] == "fold"
    assert r["hopf_kind"] == "subcritical"
    # v_NL is a fold: the two multipliers nearest +1 are both at +1.
    assert len(r["folds"]) >= 1
    assert r["v_nonlinear"] < r["v_linear"]


def test_same_record_as_the_command(bifur_bin):
    """The package and `bifur critical --json` give the same record, bit for bit."""
    assert bifur.critical() == run_json(bifur_bin, "critical", "--json")
    py = bifur.critical(k4=2.0e5, lambda_=0.08, v_range=(10, 200), gradient=True)
    cli = run_json(
        bifur_bin, "critical", "--set", "k4=2e5", "--set", "lambda=0.08",
        "--v-range", "10,200", "--gradient", "--json",
    )
    assert py == cli
    assert set(py["gradient"]["v_nonlinear"]) >= {"k6", "k4", "D2", "lambda"}


def test_no_hopf_point_is_a_result():
    r = bifur.critical(lambda_=0.001)
    assert r["v_linear"] is None and r["v_nonlinear"] is None
    assert "reason" in r and r["reason"]


def test_parameters():
    p = bifur.parameters()
    assert p["k6"]["unit"] == "N m/rad"
    assert p["k6"]["default"] == 2.71e6
    assert p["beta"]["derived"] and not p["k6"]["derived"]
    assert all({"unit", "default", "meaning", "derived"} <= set(v) for v in p.values())
    assert bifur.critical()["params"]["k6"] == p["k6"]["default"]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"k4": -1.0}, "parameter k4 = -1 is invalid: it must be finite and non-negative"),
        ({"foo": 1.0}, "unknown parameter 'foo'"),
        ({"k4": float("nan")}, "k4 = NaN is invalid"),
        ({"k4": "stiff"}, "k4 = 'stiff' is invalid: it must be a number"),
        ({"b": 0.0095}, "must lie below the dead-band pole"),
        ({"v_range": (50, 40)}, "v_range (50, 40): needs 0 < lo < hi"),
        ({"v_range": (1, 2, 3)}, "needs two speeds"),
    ],
)
def test_bad_input_is_a_value_error(kwargs, message):
    with pytest.raises(ValueError) as e:
        bifur.critical(**kwargs)
    assert message in str(e.value)
    assert "\n" not in str(e.value)


def test_numerical_failure_is_a_critical_error():
    """No Hopf point is a result for critical() but an error for diagram(), with a kind."""
    with pytest.raises(bifur.CriticalError) as e:
        bifur.diagram(lambda_=0.001)
    assert e.value.kind == "no_hopf"
    assert "no linear critical speed" in str(e.value)
