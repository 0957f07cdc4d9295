"""Benchmark: the first runs — the command line with an empty cache — and the warm ones.

Every figure is the wall time of a fresh ``python -m ballbalancer …`` process, with
``BALLBALANCER_CACHE_DIR`` a new empty folder for the cold runs (nothing compiled, nothing
derived: what a new user, a new container or a new numba version meets) and the same folder
again for the warm runs.  The baseline, measured in the same run, is the usual researcher's
path for the same 50 s transient written by hand in a fresh process: the symbolic model
lambdified with sympy (``cse=True``), ``numpy.linalg.solve`` for q̈ and SciPy's
``solve_ivp(method="Radau")`` at rtol 1e-6 (ours runs at 1e-8; the final states agree to
1e-8 deg: the transient settles).

Run:  python benchmarks/bench_first_use.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = str(ROOT / "examples" / "reference.toml")
SIMULATE = ["simulate", REFERENCE, "--t-end", "50", "--initial", "beta=30 deg,75 deg"]

BASELINE = """
import numpy as np, scipy.integrate, sympy as sp
from ballbalancer import reference_case
from ballbalancer.model import derive
case = reference_case()
model = derive(case.n_balls)
s = model.symbols
args = (s.q, s.u, s.params, s.omega_d)
mass = sp.lambdify(args, model.mass_matrix, modules="numpy", cse=True)
forcing = sp.lambdify(args, model.forcing, modules="numpy", cse=True)
params = case.parameter_vector()
def rhs(t, y):
    q, u = y[:7], y[7:]
    acc = np.linalg.solve(mass(q, u, params, 0.0), np.ravel(forcing(q, u, params, 0.0)))
    return np.concatenate([u, acc])
y0 = np.zeros(14)
y0[5:7] = np.radians([30.0, 75.0])
sol = scipy.integrate.solve_ivp(rhs, (0.0, 50.0), y0, method="Radau", rtol=1e-6, atol=1e-9)
assert sol.success, sol.message
"""


def seconds(command: list[str], cache: str) -> float:
    env = dict(os.environ, BALLBALANCER_CACHE_DIR=cache)
    start = time.perf_counter()
    subprocess.run(
        command, check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    return time.perf_counter() - start


def cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "ballbalancer", *args]


def cold_and_warm(args: list[str], repeat: int, *, primed: list[str] | None = None):
    """Cold times (each in a new cache; ``primed``: a command run first, not timed) and the
    best warm time afterwards."""
    colds, warm = [], float("inf")
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as cache:
            if primed:
                seconds(cli(*primed), cache)
            colds.append(seconds(cli(*args), cache))
            warm = min(warm, *(seconds(cli(*args), cache) for _ in range(2)))
    return min(colds), max(colds), warm


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="one cold run each, no n = 10")
    options = parser.parse_args()
    repeat = 1 if options.quick else 3
    rows = []
    lo, hi, warm = cold_and_warm(["equilibria", REFERENCE], repeat)
    rows += [
        ("`equilibria`, reference case, empty cache", lo, hi, "goal <= 4 s (<= 6 s)"),
        ("`equilibria`, reference case, warm", warm, warm, "goal <= 1.5 s"),
    ]
    lo, hi, warm = cold_and_warm(SIMULATE, repeat)
    sim_cold, sim_warm = lo, warm
    rows += [
        ("`simulate` 50 s from 30°/75°, empty cache", lo, hi, "goal <= 6 s"),
        ("`simulate` 50 s from 30°/75°, warm", warm, warm, ""),
    ]
    with tempfile.TemporaryDirectory() as cache:
        base = seconds([sys.executable, "-c", BASELINE], cache)
    rows.append(
        (
            "baseline: the same transient by hand (sympy + solve_ivp Radau, rtol 1e-6)",
            base,
            base,
            f"ours cold: {sim_cold / base:.2f}x its time; warm: {base / sim_warm:.1f}x faster",
        )
    )
    lo, hi, warm = cold_and_warm(
        [
            "continue",
            REFERENCE,
            "--param",
            "operation.speed",
            "--from",
            "2000 rpm",
            "--to",
            "4000 rpm",
        ],
        1,
    )
    rows += [
        ("`continue`, 2000-4000 rpm, empty cache", lo, hi, ""),
        ("`continue`, 2000-4000 rpm, warm", warm, warm, ""),
    ]
    if not options.quick:
        ten = ["equilibria", REFERENCE, "--set", "balancer.balls=10"]
        lo, hi, warm = cold_and_warm(ten, 1)
        rows += [
            ("`equilibria`, n = 10, empty cache", lo, hi, "goal <= 15 s"),
            ("`equilibria`, n = 10, warm", warm, warm, ""),
        ]
        lo, hi, _ = cold_and_warm(ten, 1, primed=["equilibria", REFERENCE])
        rows.append(
            (
                "`equilibria`, n = 10, first use after another n (drivers compiled)",
                lo,
                hi,
                "sympy derivation + kernels",
            )
        )
    load = os.getloadavg()[0]
    print(f"{os.cpu_count()} cores, Python {sys.version.split()[0]}, load {load:.2f} at the end")
    print(f"{'command line, fresh process':<70} {'best':>7} {'worst':>7}")
    for label, best, worst, note in rows:
        print(f"{label:<70} {best:>6.2f}s {worst:>6.2f}s  {note}")


if __name__ == "__main__":
    main()
