"""Benchmark: periodic orbits with their Floquet multipliers, against the usual researcher's
path, in one run.

Case: the reference rotor's cycles born at its Hopf point (99.895 rad/s).  Ours, warm:
- one orbit: :func:`ballbalancer.transient.shoot_orbit` (Newton on the Radau IIA map of 40
  steps over the period with its exact Jacobian, the monodromy matrix, at every iterate;
  the orbit then checked by the DOP853 flow at rtol 1e-10), from the baseline's perturbed
  start;
- branches: pseudo-arclength shooting (``continue_cycle``'s), every cycle with its
  multipliers, checked by the DOP853 flow and its trivial multiplier 1 to 1e-8:
  - the same family in the speed, from the last two cycles of the collocation branch
    towards 80 rad/s, for 40 cycles and then for as many as it has (200 asked): it ends
    at a homoclinic orbit at 99.7102 rad/s, where the period grows without bound and
    single shooting loses the trivial multiplier, after ~50 cycles;
  - the 200-point branch: the circulating orbit of 99.8 rad/s (T = 3.18 s, what every
    lattice run ends on; from a 400 s run, refined) continued in the balls' damping c_b
    from 0.01 towards 0 at the function's default step: periods 3.2 s → 0.4 s, through a
    period doubling at c_b ≈ 1.07e-4;
- collocation: :func:`ballbalancer.transient.hopf_cycle_branch` per cycle of a 6-cycle branch.
Baseline: sympy
``lambdify`` of the same model, ``numpy.linalg.solve`` for q̈, SciPy ``solve_ivp``
(DOP853, rtol 1e-9) as the flow, and ``scipy.optimize.root`` (hybr) on the single-shooting
residual φ_T(y₀) − y₀ with x_c(y₀) fixed, from the collocation orbit of the same speed
perturbed by 1e-3 in one ball angle; then the monodromy by central differences of the flow.
Goal (issue 13): one orbit with its multipliers ≤ 50 ms warm; a 200-point branch ≤ 5 s.

Run:  python benchmarks/bench_cycles.py
"""

from __future__ import annotations

import time

import numpy as np
import scipy.integrate
import scipy.optimize
import sympy as sp

from ballbalancer import reference_case
from ballbalancer.analysis import continuation, scales_of
from ballbalancer.model import derive
from ballbalancer.transient import (
    ball_lattice_states,
    hopf_cycle_branch,
    refine_outcome,
    simulate,
)


def baseline_flow(params: np.ndarray):
    model = derive(2)
    s = model.symbols
    args = (s.q, s.u, s.params, s.omega_d)
    mass = sp.lambdify(args, model.mass_matrix, modules="numpy", cse=True)
    forcing = sp.lambdify(args, model.forcing, modules="numpy", cse=True)

    def rhs(t, y):
        q, u = y[:7], y[7:]
        acc = np.linalg.solve(mass(q, u, params, 0.0), np.ravel(forcing(q, u, params, 0.0)))
        return np.concatenate([u, acc])

    def flow(y0: np.ndarray, period: float) -> np.ndarray:
        sol = scipy.integrate.solve_ivp(rhs, (0.0, period), y0, method="DOP853", rtol=1e-9)
        return sol.y[:, -1]

    return flow


def baseline_orbit(case, y_guess: np.ndarray, period: float):
    flow = baseline_flow(case.parameter_vector())
    scale = scales_of(case)
    weights = np.concatenate([scale.variable, scale.variable * case.operation.speed])

    def residual(free: np.ndarray) -> np.ndarray:
        y0 = np.concatenate([[y_guess[0]], free[:-1]])
        return (flow(y0, free[-1]) - y0) / weights

    start = np.concatenate([y_guess[1:], [period]])
    found = scipy.optimize.root(residual, start, method="hybr", options={"xtol": 1e-10})
    y0 = np.concatenate([[y_guess[0]], found.x[:-1]])
    monodromy = np.empty((14, 14))
    for j in range(14):
        step = np.zeros(14)
        step[j] = 1e-5 * weights[j]
        change = flow(y0 + step, found.x[-1]) - flow(y0 - step, found.x[-1])
        monodromy[:, j] = change / (2 * step[j])
    return found.x[-1], np.linalg.eigvals(monodromy), found.nfev


def main() -> None:
    from ballbalancer.transient import shoot_orbit
    from ballbalancer.transient._cycle_shooting import shooting_branch

    case = reference_case()
    hopf = next(b for b in continuation(case, "operation.speed", 90, 110).bifurcations)
    hopf_cycle_branch(case, "operation.speed", hopf, points=1)  # load the kernels
    start = time.perf_counter()
    branch = hopf_cycle_branch(case, "operation.speed", hopf, points=6, first=4e-3, growth=2.0)
    per_collocated = (time.perf_counter() - start) / len(branch)
    k = len(branch) - 1
    at = case.with_overrides({"operation.speed": float(branch.values[k])})
    guess = branch.states[k].copy()
    guess[5] += 1e-3
    shoot_orbit(at, guess, float(branch.periods[k]))  # warm
    times = []
    for _ in range(5):  # the best of five: this machine's timings vary by ±30 %
        start = time.perf_counter()
        orbit = shoot_orbit(at, guess, float(branch.periods[k]))
        times.append(time.perf_counter() - start)
    t_orbit = min(times)
    assert orbit is not None
    before = (branch.states[k - 1], float(branch.periods[k - 1]), float(branch.values[k - 1]))
    shots = {}
    for points in (40, 200):
        start = time.perf_counter()
        shot = shooting_branch(
            at,
            "operation.speed",
            branch.states[k],
            float(branch.periods[k]),
            to=80.0,
            points=points,
            step=1e-2,
            before=before,
        )
        shots[f"speed, {points} asked"] = (time.perf_counter() - start, shot)
    near = case.with_overrides({"operation.speed": 99.8})
    circulating = refine_outcome(simulate(near, 400.0, initial=ball_lattice_states(near, 4)[0]))
    assert circulating is not None and circulating.state is not None
    start = time.perf_counter()
    shot = shooting_branch(
        near, "balancer.ball_damping", circulating.state, circulating.period, to=0.0, points=200
    )
    shots["ball damping, 200"] = (time.perf_counter() - start, shot)
    start = time.perf_counter()
    period, multipliers, nfev = baseline_orbit(at, guess, float(branch.periods[k]))
    t_base = time.perf_counter() - start
    print(f"ours, one orbit:    {t_orbit:.3f} s (shooting with its multipliers, warm, best of 5)")
    for name, (spent, shot) in shots.items():
        worst = max(np.abs(m - 1.0).min() for m in shot.multipliers)
        print(
            f"ours, branch in {name}: {spent:.2f} s for {len(shot)} cycles "
            f"({1e3 * spent / len(shot):.0f} ms a cycle, {t_base / (spent / len(shot)):.0f}"
            f"x the baseline's one orbit; {shot.status.name}; periods {shot.periods.min():.3f}"
            f" … {shot.periods.max():.3f} s; trivial multipliers 1 to {worst:.1e})"
        )
        print(f"    {shot.message}")
    print(f"ours, collocation:  {per_collocated:.3f} s per cycle")
    print(f"baseline:           {t_base:.3f} s for one orbit ({nfev} flows, then the monodromy)")
    print(f"ratio (one orbit):  {t_base / t_orbit:.1f}x")
    print(
        f"periods:  ours {orbit.period:.12f} s, collocation {branch.periods[k]:.12f} s, "
        f"baseline {period:.12f} s"
    )
    print(
        f"trivial multiplier: ours 1 to {orbit.trivial_multiplier_error:.1e}, baseline 1 to "
        f"{np.abs(multipliers - 1).min():.1e}"
    )
    second = np.sort(np.abs(multipliers))[-2]
    print(
        f"second |multiplier|: ours {np.sort(np.abs(orbit.multipliers))[-2]:.8f}, "
        f"baseline {second:.8f}"
    )
    spent, shot = shots["ball damping, 200"]
    print(
        f"goals: one orbit <= 0.05 s ({'met' if t_orbit <= 0.05 else 'NOT met'}); "
        f"200-point branch <= 5 s ({'met' if spent <= 5 and len(shot) == 200 else 'NOT met'}: "
        f"{spent:.1f} s for {len(shot)} cycles)"
    )


if __name__ == "__main__":
    main()
