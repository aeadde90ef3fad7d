#!/usr/bin/env python3
"""critical_many inside Dask workers: a table of parameter sets split into chunks, one
chunk per task, each task on all of its worker's cores.

    pip install ./python "dask[distributed]"
    python examples/dask_critical_many.py                  # a local cluster
    python examples/dask_critical_many.py tcp://host:8786  # a running scheduler

Each task runs `bifur.critical_many` on its chunk. Warm starts chain the rows of a chunk
only, so the numbers depend on the chunking at the study tolerance (about 1e-8 m/s);
with warm=False they are bit for bit those of single `bifur.critical()` calls however
the table is split. Give a worker one Dask thread and let critical_many use the cores
(`threads=None`), or several Dask threads and `threads=1` each: bifur releases the GIL
either way. On Ray the same function is a `@ray.remote(num_cpus=...)` task.
"""

import sys

import numpy as np
from dask.distributed import Client, LocalCluster

import bifur

NAMES = ["k6", "k4", "D2"]


def chunk_speeds(rows: np.ndarray):
    """One task: the critical speeds of a chunk, and its statuses."""
    b = bifur.critical_many(rows, NAMES)
    return b.speeds, b.status


def main() -> None:
    rng = np.random.default_rng(1)
    mean = np.array([2.71e6, 1.824e5, 2.92e4])
    std = np.sqrt([1.84e10, 8.3e7, 2.14e6])
    x = mean + std * rng.standard_normal((4000, 3))
    if len(sys.argv) > 1:
        client = Client(sys.argv[1])
    else:
        client = Client(LocalCluster(n_workers=2, threads_per_worker=1, processes=True))
    futures = client.map(chunk_speeds, np.array_split(x, 8))
    parts = client.gather(futures)
    speeds = np.vstack([s for s, _ in parts])
    status = [st for _, part in parts for st in part]
    ok = np.array(status) == "ok"
    print(f"{ok.sum()} of {len(x)} rows: mean v_NL {speeds[ok, 1].mean():.4f} m/s")
    client.close()


if __name__ == "__main__":
    main()
