"""Benchmark: continuation over 1000 speed points and θ × ω stability maps, vs the baseline.

Baseline (same run): natural-parameter continuation the usual way — at each of the speeds,
``scipy.optimize.root`` (hybr) on sympy-``lambdify``'d equations (cse=True) started from the
previous speed's solution, for each branch found at the first speed; and, for maps, the
multi-start root search of bench_equilibria.py at every grid point (timed on a few points,
extrapolated).  Ours: :func:`continuation` (pseudo-arclength, passes folds, locates
bifurcations) and :func:`stability_map` (every equilibrium + stability per point, on all
cores), at three sizes to show the cost is linear in the number of points.

Run:  python benchmarks/bench_continuation.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np
import scipy.optimize

from ballbalancer import (
    ContinuationOptions,
    continuation,
    find_equilibria,
    reference_case,
    stability_map,
)
from ballbalancer.analysis import scales_of

sys.path.insert(0, str(Path(__file__).parent))
from bench_equilibria import baseline_equilibria, baseline_functions  # noqa: E402


def baseline_continuation(case, speeds: np.ndarray) -> tuple[float, int]:
    _, residual = baseline_functions(case.n_balls, True)
    start = time.perf_counter()
    seeds = find_equilibria(case.with_overrides({"operation.speed": float(speeds[0])}))
    solved = 0
    for seed in seeds:
        x = seed.coordinates.copy()
        for speed in speeds:
            params = case.with_overrides({"operation.speed": float(speed)}).parameter_vector()
            scale = scales_of(case).residual
            sol = scipy.optimize.root(
                lambda v, p=params, s=scale: np.asarray(residual(v, p)) / s, x, method="hybr"
            )
            if not sol.success:
                break  # a fold: natural continuation cannot pass it
            x = sol.x
            solved += 1
    return time.perf_counter() - start, solved


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    quick = parser.parse_args().quick
    case = reference_case()
    omega_c = case.critical_speed
    low, high = 0.5 * omega_c, 5 * omega_c
    print(f"reference case; {os.cpu_count()} cores")

    options = ContinuationOptions(points=1000)
    continuation(case, "operation.speed", low, high, options=options)  # load kernels
    times = []
    for _ in range(3):
        start = time.perf_counter()
        found = continuation(case, "operation.speed", low, high, options=options)
        times.append(time.perf_counter() - start)
    ours = min(times)
    speeds = np.linspace(low, high, 200 if quick else 1000)
    base, solved = baseline_continuation(case, speeds)
    print(
        f"continuation of all branches, ~1000 points each over [0.5, 5] ω_c: ours {ours:.3f} s "
        f"({sum(len(b) for b in found.branches)} points, {len(found.branches)} branches, "
        f"{len(found.bifurcations)} bifurcations located; goal <= 0.5 s); baseline natural "
        f"continuation with hybr: {base:.2f} s for {solved} points (stops at folds) -> "
        f"{base / ours:.0f}x"
    )

    _, residual = baseline_functions(2, True)
    sample = [
        case.with_overrides({"operation.speed": float(w), "balancer.tilt": float(t)})
        for w, t in zip(np.linspace(low, high, 4), np.radians([0.5, 1.5, 3.0, 4.5]), strict=True)
    ]
    start = time.perf_counter()
    for point in sample:
        baseline_equilibria(point, residual, 300)
    per_point_base = (time.perf_counter() - start) / len(sample)
    sizes = (10, 25, 50) if quick else (25, 50, 100)
    for size in sizes:
        grid_w = np.linspace(low, high, size)
        grid_t = np.radians(np.linspace(0.0, 5.0, size))
        start = time.perf_counter()
        stability_map(case, ("operation.speed", grid_w), ("balancer.tilt", grid_t))
        seconds = time.perf_counter() - start
        points = size * size
        print(
            f"θ × ω map {size}x{size}: {seconds:6.2f} s, {seconds / points * 1e3:.2f} ms/point, "
            f"{points / seconds:.0f} points/s; baseline multi-start extrapolated "
            f"{per_point_base * points:.0f} s -> {per_point_base * points / seconds:.0f}x"
            + ("  (goal <= 30 s)" if size == 100 else "")
        )


if __name__ == "__main__":
    main()
