"""The README's Python example runs and prints what the README says it prints."""

import contextlib
import io
import re

from conftest import ROOT


def test_readme_example():
    text = (ROOT / "README.md").read_text()
    section = text.split("## From Python and other languages", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert len(code.strip().splitlines()) < 20
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})
    first = out.getvalue().splitlines()[0]
    claimed = re.search(r"It prints `([^`]*)`", section).group(1)
    assert first == claimed
    assert len(out.getvalue().splitlines()) == 11


def test_dask_example():
    """examples/dask_critical_many.py on a local cluster: every row, the paper's mean."""
    import subprocess
    import sys

    import pytest

    pytest.importorskip("dask.distributed")
    out = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "dask_critical_many.py")],
        check=True, capture_output=True, text=True, timeout=300,
    ).stdout
    m = re.search(r"(\d+) of 4000 rows: mean v_NL ([0-9.]+) m/s", out)
    assert m and m.group(1) == "4000"
    # 4000 samples: the mean within 3 standard errors (std 1.4 m/s) of the SCM mean.
    assert abs(float(m.group(2)) - 63.8757) < 3 * 1.4 / 4000**0.5
