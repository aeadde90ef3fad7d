#!/usr/bin/env bash
# The Python package's tests and the model server's: a virtual environment (default
# target/python-venv, or $BIFUR_VENV) with maturin, numpy, scipy, pytest, umbridge and
# dask (for the example examples/dask_critical_many.py) and mypy (the type stubs),
# the package installed into it from ./python, the `bifur` binary built by cargo (the
# dev profile of the README's commands), then pytest on python/tests.
#
#   bash python/run_tests.sh            # all of them
#   bash python/run_tests.sh -k serve   # pytest's own options pass through
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${BIFUR_VENV:-target/python-venv}
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
venv=$(cd "$venv" && pwd)
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "maturin>=1.9,<2" numpy scipy pytest umbridge "dask[distributed]" mypy
"$venv/bin/python" -m pip install --quiet ./python
# The package's annotations and stubs hold (it ships py.typed).
(cd python && "$venv/bin/python" -m mypy --strict bifur)
cargo build --quiet --bin bifur
BIFUR_BIN="$PWD/target/debug/bifur" "$venv/bin/python" -m pytest -q python/tests "$@"
