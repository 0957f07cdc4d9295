"""Benchmark: a Campbell diagram over 500 speeds against the usual researcher's path.

Case: the reference rotor, 50–1500 rad/s.  Ours: :func:`ballbalancer.analysis.campbell`,
warm, for the rotor alone and about the balanced state (which needs the equilibria at every
speed).  Baseline: sympy ``lambdify`` of the same model, the state matrix by central
differences of the lambdified right-hand side (``numpy.linalg.solve`` for q̈) about the
spin axis, and ``numpy.linalg.eig``, per speed (the rotor alone; timed on 50 speeds and
scaled to 500).  Goal (issue 14): 500 speeds ≤ 1 s.

Run:  python benchmarks/bench_campbell.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_equilibria import baseline_functions  # noqa: E402

from ballbalancer import reference_case  # noqa: E402
from ballbalancer.analysis import campbell, scales_of  # noqa: E402


def baseline_frequencies(case, speeds, rhs) -> list[np.ndarray]:
    """|Im λ| of the differenced state matrix about the spin axis, per speed."""
    out = []
    for speed in speeds:
        at = case.with_overrides({"operation.speed": float(speed)})
        params = at.parameter_vector()
        scale = np.concatenate([scales_of(at).variable, scales_of(at).variable * speed])
        y = np.zeros(len(scale))
        matrix = np.empty((len(y), len(y)))
        for j in range(len(y)):
            step = np.zeros(len(y))
            step[j] = 1e-6 * scale[j]
            matrix[:, j] = (rhs(y + step, params) - rhs(y - step, params)) / (2 * step[j])
        out.append(np.abs(np.linalg.eigvals(matrix).imag))
    return out


def main() -> None:
    case = reference_case()
    speeds = np.linspace(50.0, 1500.0, 500)
    campbell(case, speeds[:2], "rotor")  # compile before timing: warm figures
    campbell(case, speeds[:2], "balanced")
    timings = {}
    for state in ("rotor", "balanced"):
        start = time.perf_counter()
        campbell(case, speeds, state)
        timings[state] = time.perf_counter() - start
    rhs, _ = baseline_functions(case.n_balls, True)
    start = time.perf_counter()
    baseline_frequencies(case, speeds[:50], rhs)
    t_base = (time.perf_counter() - start) * 10
    print(f"ours, rotor alone:     {timings['rotor']:.3f} s for 500 speeds")
    print(f"ours, balanced state:  {timings['balanced']:.3f} s for 500 speeds")
    print(f"baseline, rotor alone: {t_base:.2f} s for 500 speeds (50 timed)")
    print(f"ratio (rotor alone):   {t_base / timings['rotor']:.1f}x")
    worst = max(timings.values())
    print(f"goal: 500 speeds <= 1 s ({'met' if worst <= 1 else 'NOT met'}: {worst:.2f} s)")


if __name__ == "__main__":
    main()
