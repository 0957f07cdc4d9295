"""Benchmark: a θ × ω stability map with ``run_sweep`` vs the usual researcher's path.

The map: the reference case, ``balancer.tilt`` from 0 to 5 deg by ``operation.speed`` from
0.5 to 5 times the critical speed ``sqrt(k/M)``, at 25 × 25, 50 × 50 and 100 × 100 points, on
a local Dask cluster of 2 worker processes (and 25 × 25 also serially, in this process).
Each time is the whole :func:`run_sweep` call: store creation, cluster start and close, every
point's equilibria and stability, and the Zarr writes. A straight-line fit of time against
points separates the fixed cost (cluster start) from the cost per point, to show that the
cost is linear in the number of points.

Baseline, measured in the same run: for each point, all equilibria by ``scipy.optimize.root``
(hybrid Powell) from 300 random starts on the sympy-lambdified equations
(``baseline_equilibria`` of ``bench_equilibria.py``, ``cse=True``), on a few points of the
map, extrapolated to 100 × 100 on one core. It finds the equilibria only; the sweep also
classifies the stability of each (eigenvalues), so the ratio is a lower bound.

Run:  python benchmarks/bench_sweep.py [--sizes 25,50,100] [--workers 2]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ballbalancer import reference_case
from ballbalancer.sweep import GridAxis, run_sweep

HERE = Path(__file__).resolve().parent
GOAL_100 = 30.0  # s for 100 x 100 on 2 cores


def map_axes(case, size: int) -> list[GridAxis]:
    """Tilt 0..5 deg × speed 0.5..5 ω_c, ``size`` values each."""
    tilt = np.radians(np.linspace(0.0, 5.0, size))
    speed = np.linspace(0.5, 5.0, size) * case.critical_speed
    return [GridAxis("balancer.tilt", tilt), GridAxis("operation.speed", speed)]


def time_sweep(case, size: int, workers: int, folder: Path) -> float:
    out = folder / f"map_{size}_{workers}.zarr"
    result = run_sweep(case, map_axes(case, size), out, workers=workers, progress=False)
    assert result.n_computed == size * size, result.message
    return result.wall_time


def time_baseline(case, points: int, starts: int) -> float:
    """Seconds per point of the scipy multi-start baseline, on ``points`` points of the map."""
    # Imported here, not at the top: spawned Dask workers re-import this script, and need
    # neither sympy nor the baseline.
    sys.path.insert(0, str(HERE))
    from bench_equilibria import baseline_equilibria, baseline_functions

    _, residual = baseline_functions(case.n_balls, cse=True)
    axes = map_axes(case, 100)
    rng = np.random.default_rng(0)
    picks = rng.choice(100 * 100, size=points, replace=False)
    start = time.perf_counter()
    for flat in picks:
        i, j = divmod(int(flat), 100)
        point = case.with_overrides(
            {"balancer.tilt": float(axes[0].values[i]), "operation.speed": float(axes[1].values[j])}
        )
        baseline_equilibria(point, residual, starts)
    return (time.perf_counter() - start) / points


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--sizes", default="25,50,100", help="grid sizes n (n x n points)")
    parser.add_argument("--workers", type=int, default=2, help="local Dask worker processes")
    parser.add_argument("--baseline-points", type=int, default=5)
    parser.add_argument("--starts", type=int, default=300, help="baseline starts per point")
    options = parser.parse_args()
    sizes = [int(s) for s in options.sizes.split(",")]
    case = reference_case()
    print(
        f"reference case, n = {case.n_balls}; machine: {os.cpu_count()} cores, "
        f"{sys.version.split()[0]}; {options.workers} Dask workers; load average "
        f"{os.getloadavg()[0]:.2f} at start (other work skews every time)"
    )

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        # Kernels compiled (or loaded) once here, so no timing includes a first compile, and
        # one cluster started and closed, so the first timed one does not pay this process's
        # one-off imports (distributed). Every timed cluster run starts fresh workers.
        run_sweep(case, map_axes(case, 2), folder / "warm.zarr", workers=0, progress=False)
        run_sweep(
            case, map_axes(case, 2), folder / "warm2.zarr", workers=options.workers, progress=False
        )
        serial = time_sweep(case, sizes[0], 0, folder)
        rows.append((f"{sizes[0]} x {sizes[0]}", "serial", sizes[0] ** 2, serial))
        for size in sizes:
            seconds = time_sweep(case, size, options.workers, folder)
            rows.append((f"{size} x {size}", f"{options.workers} workers", size**2, seconds))

    print(f"\n{'grid':<12}{'mode':<12}{'points':>8}{'seconds':>10}{'points/s':>10}{'ms/point':>10}")
    for grid, mode, points, seconds in rows:
        print(
            f"{grid:<12}{mode:<12}{points:>8}{seconds:>10.2f}{points / seconds:>10.0f}"
            f"{1e3 * seconds / points:>10.3f}"
        )
    cluster_rows = [(p, s) for _, mode, p, s in rows if mode != "serial"]
    if len(cluster_rows) >= 2:
        points, seconds = np.array(cluster_rows, dtype=float).T
        slope, intercept = np.polyfit(points, seconds, 1)
        fitted = intercept + slope * points
        worst = float(np.max(np.abs(fitted - seconds) / seconds))
        print(
            f"\nlinear fit over the cluster runs: {intercept:.2f} s fixed (cluster start, "
            f"worker imports, close) + {1e3 * slope:.3f} ms per point ({1 / slope:.0f} "
            f"points/s); largest deviation from the line {100 * worst:.1f} %"
        )
        for k in range(1, len(points)):
            step = (seconds[k] - seconds[k - 1]) / (points[k] - points[k - 1])
            print(
                f"  marginal cost {points[k - 1]:.0f} -> {points[k]:.0f} points: "
                f"{1e3 * step:.3f} ms per point"
            )

    per_point = time_baseline(case, options.baseline_points, options.starts)
    extrapolated = per_point * 100 * 100
    print(
        f"\nbaseline (scipy.optimize.root, {options.starts} hybr starts, equilibria only): "
        f"{per_point:.3f} s per point over {options.baseline_points} points; "
        f"100 x 100 extrapolated: {extrapolated:.0f} s = {extrapolated / 3600:.2f} h "
        "on one core"
    )
    big = [s for grid, mode, _, s in rows if grid == "100 x 100" and mode != "serial"]
    if big:
        print(
            f"100 x 100 sweep: {big[0]:.1f} s (goal <= {GOAL_100:.0f} s on 2 cores): "
            f"{extrapolated / big[0]:.0f}x faster than the baseline on one core, "
            f"{extrapolated / options.workers / big[0]:.0f}x than the baseline spread "
            f"perfectly over {options.workers} cores"
        )
    if not math.isfinite(per_point):
        raise SystemExit("baseline failed")


if __name__ == "__main__":
    main()
