"""Benchmark: transients vs the usual researcher's path, in one run.

Baseline: sympy ``lambdify`` (numpy, ``cse=True`` — the faster of lambdify's options, see
bench_equilibria.py) of the same symbolic model, ``numpy.linalg.solve`` for q̈, and SciPy
``solve_ivp(method="DOP853")`` with the same tolerances.  Case: the reference case from
balls at 30° and 75°, 40 s, rtol 1e-8.  Then 1000 trajectories from random ball angles with
``simulate_batch`` on all cores.

Run:  python benchmarks/bench_simulate.py [--quick]
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np
import scipy.integrate
import sympy as sp

from ballbalancer import IntegratorOptions, reference_case, simulate, simulate_batch
from ballbalancer.model import derive
from ballbalancer.transient import state_scales


def baseline_rhs(n_balls: int):
    model = derive(n_balls)
    s = model.symbols
    args = (s.q, s.u, s.params, s.omega_d)
    mass = sp.lambdify(args, model.mass_matrix, modules="numpy", cse=True)
    forcing = sp.lambdify(args, model.forcing, modules="numpy", cse=True)

    def rhs(t, y, params):
        size = len(y) // 2
        q, u = y[:size], y[size:]
        acc = np.linalg.solve(mass(q, u, params, 0.0), np.ravel(forcing(q, u, params, 0.0)))
        return np.concatenate([u, acc])

    return rhs


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="10 s and 100 trajectories")
    options = parser.parse_args()
    t_end = 10.0 if options.quick else 40.0
    count = 100 if options.quick else 1000
    case = reference_case()
    params = case.parameter_vector()
    settings = IntegratorOptions(method="dop853", rtol=1e-8)
    atol = settings.rtol * settings.atol_scale * state_scales(case, case.operation.speed)
    y0 = np.zeros(14)
    y0[5:7] = np.radians([30.0, 75.0])
    t_eval = np.linspace(0.0, t_end, 1001)

    rhs = baseline_rhs(2)
    start = time.perf_counter()
    base = scipy.integrate.solve_ivp(
        rhs,
        (0.0, t_end),
        y0,
        method="DOP853",
        rtol=settings.rtol,
        atol=atol,
        t_eval=t_eval,
        args=(params,),
    )
    t_base = time.perf_counter() - start

    simulate(case, 1.0, options=settings)  # load the kernels
    runs = []
    for _ in range(3):
        start = time.perf_counter()
        runs.append(
            simulate(case, t_end, initial={"beta": np.radians([30.0, 75.0])}, options=settings)
        )
        runs[-1] = (time.perf_counter() - start, runs[-1])
    t_ours, ours = min(runs, key=lambda r: r[0])
    difference = np.abs(ours.states[-1] - base.y[:, -1]).max()

    rng = np.random.default_rng(0)
    starts = [{"beta": rng.uniform(0, 2 * math.pi, 2)} for _ in range(count)]
    start = time.perf_counter()
    batch = simulate_batch(case, t_end, initials=starts, samples=201, options=settings)
    t_batch = time.perf_counter() - start
    settled = sum(not math.isnan(r.settle_time) for r in batch)

    print(f"reference case, {t_end:g} s from balls at 30°, 75°, rtol 1e-8; {os.cpu_count()} cores")
    print(f"baseline lambdify(cse) + solve_ivp DOP853: {t_base:8.3f} s, nfev {base.nfev}")
    print(
        f"ours, compiled DOP853 (warm):             {t_ours:8.4f} s, nfev {ours.nfev}, "
        f"{t_base / t_ours:.0f}x the baseline (goal >= 100x); final states differ by "
        f"{difference:.1e}"
    )
    print(
        f"{count} trajectories, simulate_batch on {os.cpu_count()} cores: {t_batch:.2f} s "
        f"({t_batch / count * 1e3:.1f} ms each; goal 1000 in <= 20 s); {settled} settled"
    )


if __name__ == "__main__":
    main()
