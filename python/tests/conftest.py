"""Shared fixtures: the `bifur` command (for comparisons with the package and for the
server tests) and the paper's samples of k6, k4, D2."""

import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

# The installed package is the one under test: drop python/ (the source folder, without
# the compiled extension) from the path when pytest runs from there.
sys.path[:] = [p for p in sys.path if pathlib.Path(p or ".").resolve() != ROOT / "python"]

# The paper's Gaussian inputs as they enter the equations (docs/model.md; `bifur params
# --stochastic`): k6 ~ N(2.71e6, 1.84e10), k4 and D2 the sums of two independent sides.
NAMES = ["k6", "k4", "D2"]
MEAN = np.array([2.71e6, 2 * 9.12e4, 2 * 1.46e4])
STD = np.sqrt([1.84e10, 2 * 4.15e7, 2 * 1.07e6])


def paper_samples(n: int, seed: int = 1) -> np.ndarray:
    """n samples of (k6, k4, D2) from the paper's distributions."""
    rng = np.random.default_rng(seed)
    return MEAN + STD * rng.standard_normal((n, 3))


def find_bifur() -> pathlib.Path | None:
    """The `bifur` binary: $BIFUR_BIN, else the workspace's release or debug build."""
    env = os.environ.get("BIFUR_BIN")
    if env:
        path = pathlib.Path(env)
        if not path.is_file():
            raise FileNotFoundError(f"BIFUR_BIN={env} is not a file")
        return path
    for profile in ("release", "debug"):
        path = ROOT / "target" / profile / "bifur"
        if path.is_file():
            return path
    return None


@pytest.fixture(scope="session")
def bifur_bin() -> pathlib.Path:
    path = find_bifur()
    if path is None:
        pytest.skip("no bifur binary: run `cargo build --release` or set BIFUR_BIN")
    return path


def run_json(binary: pathlib.Path, *args: str) -> dict:
    """The JSON a `bifur` command prints on stdout."""
    out = subprocess.run([str(binary), *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)
