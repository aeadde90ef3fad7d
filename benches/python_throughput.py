#!/usr/bin/env python3
"""Throughput of the Python package and of `bifur serve`, side by side in one run.

1. `critical_many` (warm, all cores) against `bifur uq --method mc` on the same 1000
   samples of the paper's inputs: the study's own in-process time (`wall_time_s`) and
   the Python call's wall time, alternated, medians of REPEATS.
2. `bifur serve --threads 2` with 8 concurrent umbridge clients against the same cold
   evaluations in process (`critical_many(warm=False)`), and the round trip's overhead:
   one Evaluate through HTTP against one `bifur.critical()` in process, and `GET /Info`.

Run from the repository root after `cargo build --release` and `pip install ./python`
(with umbridge installed):  python benches/python_throughput.py [REPEATS]
Prints a Markdown table (docs/performance.md has the measured one).
"""

import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import requests
import umbridge

import bifur

BIN = os.environ.get("BIFUR_BIN", "target/release/bifur")
NAMES = ["k6", "k4", "D2"]
REPEATS = int(sys.argv[1]) if len(sys.argv) > 1 else 5


def mc_study(samples: int):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "mc.json")
        subprocess.run(
            [BIN, "uq", "--method", "mc", "--samples", str(samples), "--json", path],
            check=True, capture_output=True,
        )
        with open(path) as f:
            r = json.load(f)
    rows = np.array([[n["params"][k] for k in NAMES] for n in r["nodes"]])
    return r["wall_time_s"], rows, np.array([[n["v_linear"], n["v_nonlinear"]] for n in r["nodes"]])


def batch_vs_study():
    study_t, batch_t = [], []
    for _ in range(REPEATS):
        t, rows, values = mc_study(1000)
        study_t.append(t)
        t0 = time.perf_counter()
        b = bifur.critical_many(rows, NAMES)
        batch_t.append(time.perf_counter() - t0)
        assert b.status == ["ok"] * len(rows)
        diff = np.max(np.abs(b.speeds - values))
    s, c = statistics.median(study_t), statistics.median(batch_t)
    print(f"| `bifur uq --method mc`, 1000 samples (in-process time) | {1000 / s:.0f} /s | |")
    print(f"| `critical_many`, the same 1000 rows, warm | {1000 / c:.0f} /s | {s / c:.3f} of the study's |")
    print(f"| (largest difference of the two, m/s) | {diff:.1e} | |")


def start_server():
    p = subprocess.Popen([BIN, "serve", "--port", "0", "--threads", "2"],
                         stderr=subprocess.PIPE, text=True)
    url = re.search(r"at (http://[0-9.:]+)", p.stderr.readline()).group(1)
    return p, url


def server_vs_process():
    rng = np.random.default_rng(7)
    mean = np.array([2.71e6, 1.824e5, 2.92e4])
    std = np.sqrt([1.84e10, 8.3e7, 2.14e6])
    rows = mean + std * rng.standard_normal((200, 3))
    p, url = start_server()
    try:
        served, local = [], []
        for _ in range(REPEATS):
            def client(part):
                m = umbridge.HTTPModel(url, "critical_speeds")
                return [m([list(r)])[0] for r in part]
            t0 = time.perf_counter()
            with ThreadPoolExecutor(8) as pool:
                list(pool.map(client, np.array_split(rows, 8)))
            served.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            bifur.critical_many(rows, NAMES, warm=False)
            local.append(time.perf_counter() - t0)
        m = umbridge.HTTPModel(url, "critical_speeds")
        one_http, one_local, info = [], [], []
        x = [2.71e6, 1.824e5, 2.92e4]
        for _ in range(20 * REPEATS):
            t0 = time.perf_counter(); m([x]); one_http.append(time.perf_counter() - t0)
            t0 = time.perf_counter(); bifur.critical(); one_local.append(time.perf_counter() - t0)
            t0 = time.perf_counter(); requests.get(f"{url}/Info"); info.append(time.perf_counter() - t0)
    finally:
        p.terminate()
        p.wait()
    s, c = statistics.median(served), statistics.median(local)
    print(f"| `bifur serve --threads 2`, 8 umbridge clients, 200 cold evaluations | {200 / s:.0f} /s | {c / s:.3f} of in-process |")
    print(f"| `critical_many(warm=False)`, the same 200 rows | {200 / c:.0f} /s | |")
    h, l, i = (statistics.median(v) * 1e3 for v in (one_http, one_local, info))
    print(f"| one Evaluate through HTTP / one `critical()` in process | {h:.2f} / {l:.2f} ms | overhead {h - l:.2f} ms |")
    print(f"| `GET /Info` round trip | {i:.2f} ms | |")


if __name__ == "__main__":
    print("| what | throughput | ratio |")
    print("|---|---|---|")
    batch_vs_study()
    server_vs_process()
