"""Benchmark: a balancer design run against the usual researcher's path, in one run.

Case: the reference rotor, ball mass 5–200 g and 2–6 balls varied, worst whirl over 1.5–3
ω_c (6 speeds) minimised under a stable balanced state at every speed.  Ours:
:func:`ballbalancer.analysis.design` (SciPy's differential evolution over compiled
equilibrium searches), warm (each layout compiled before the clock starts).  Baseline: the
same differential evolution evaluating each design with sympy ``lambdify`` of the same model,
``scipy.optimize.root`` (hybr) from 100 random starts per speed for the equilibria
(``bench_equilibria.py``'s baseline) and ``numpy.linalg.eigvals`` of a central-difference
state matrix for their stability; timed on 5 designs and scaled to our number of
evaluations.  Goal (issue 14): a design run ≤ 60 s on 2 cores.

Run:  python benchmarks/bench_design.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_equilibria import baseline_equilibria, baseline_functions  # noqa: E402

from ballbalancer import find_equilibria, reference_case  # noqa: E402
from ballbalancer.analysis import DesignVariable, design, scales_of  # noqa: E402

VARIABLES = [
    DesignVariable("balancer.ball_mass", 5e-3, 200e-3),
    DesignVariable("balancer.balls", 2, 6, integer=True),
]


def baseline_design(case, speeds, functions) -> float:
    """Worst least stable whirl over the speeds, the baseline's way (inf: none stable)."""
    rhs, residual = functions
    worst = 0.0
    for speed in speeds:
        at = case.with_overrides({"operation.speed": float(speed)})
        params = at.parameter_vector()
        scale = np.concatenate([scales_of(at).variable, scales_of(at).variable * speed])
        whirls = []
        for q, _ in baseline_equilibria(at, residual, 100):
            y = np.concatenate([q, np.zeros(len(q))])
            matrix = np.empty((len(y), len(y)))
            for j in range(len(y)):
                step = np.zeros(len(y))
                step[j] = 1e-6 * scale[j]
                matrix[:, j] = (rhs(y + step, params) - rhs(y - step, params)) / (2 * step[j])
            if np.linalg.eigvals(matrix).real.max() < 0:
                whirls.append(float(np.hypot(q[0], q[1])))
        worst = max(worst, min(whirls, default=np.inf))
    return worst


def main() -> None:
    case = reference_case()
    speeds = np.linspace(1.5, 3.0, 6) * case.critical_speed
    for n in range(2, 7):  # compile every layout first: warm figures
        find_equilibria(case.with_overrides({"balancer.balls": n}))
    start = time.perf_counter()
    found = design(case, VARIABLES, speeds)
    t_ours = time.perf_counter() - start
    print(f"ours:     {t_ours:.1f} s for {found.evaluations} designs", flush=True)
    rng = np.random.default_rng(0)
    functions = {n: baseline_functions(n, True) for n in (2, 3, 4)}
    designs = [(float(rng.uniform(5e-3, 200e-3)), int(rng.integers(2, 5))) for _ in range(5)]
    start = time.perf_counter()
    for mass, balls in designs:
        trial = case.with_overrides({"balancer.ball_mass": mass, "balancer.balls": balls})
        baseline_design(trial, speeds, functions[balls])
    t_base = (time.perf_counter() - start) / len(designs)
    per_ours = t_ours / found.evaluations
    print(
        f"ours:     {t_ours:.1f} s for {found.evaluations} designs ({per_ours * 1e3:.1f} ms each)"
    )
    print(
        f"baseline: {t_base:.2f} s a design (2–4 balls; 5 designs), so "
        f"{t_base * found.evaluations:.0f} s for the same run"
    )
    print(f"ratio:    {t_base / per_ours:.0f}x")
    assert found.best is not None
    print(
        f"best:     {found.best.values}, worst whirl {found.best.whirl * 1e6:.4g} µm; "
        f"Pareto front of {len(found.pareto)} designs"
    )
    print(f"goal: a design run <= 60 s ({'met' if t_ours <= 60 else 'NOT met'}: {t_ours:.0f} s)")


if __name__ == "__main__":
    main()
