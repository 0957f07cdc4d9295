"""Benchmark: a 40 s transient of the 10-ball washer (``examples/washer-ten-balls.toml`` with
0.3 kg m of unbalance: the balls collide, then gather into one pressed chain) against the
usual researcher's path, in one run.

Baseline: sympy ``lambdify`` (``cse=True``) of the same model's M and f, solved with
``numpy.linalg.solve`` at every call; the same contact law (the closed pairs' forces from
the acceleration-level complementarity problem, Newton impacts at every touching pair,
approaches slower than the capture speed plastic) written in numpy; SciPy ``solve_ivp``
(DOP853) with one terminal event per open pair, restarted at every impact and every
release; a gap event fires 1e-10 rad into contact (at exactly 0 a pair that touches would fire
again at every restart and stall the run).  Closed pairs are not projected back onto contact,
so the baseline's pressed chain drifts into overlap (its least gap at 40 s is −0.26 rad, its
whirl 4.42 mm against the 4.62 mm of the stable chain that ours and find_equilibria give).
Goal (issue 12): ours <= 1 s warm.

Run:  python benchmarks/bench_contact.py [t_end]
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np
import scipy.integrate
import sympy as sp

from ballbalancer import IntegratorOptions, load_case, simulate
from ballbalancer.analysis import CONTACT_EVENTS, contact_pairs
from ballbalancer.model import derive_lagrange
from ballbalancer.transient import initial_state, state_scales

CASE = Path(__file__).resolve().parent.parent / "examples" / "washer-ten-balls.toml"
HEAVY = {"rotor.unbalance": "0.3 kg*m"}


def lcp(matrix: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """Murty's least-index principal pivoting, in numpy."""
    m = len(vector)
    basis = np.zeros(m, bool)
    for _ in range(4096):
        z = np.zeros(m)
        if basis.any():
            z[basis] = np.linalg.solve(matrix[np.ix_(basis, basis)], -vector[basis])
        w = matrix @ z + vector
        w[basis] = 0.0
        bad = np.flatnonzero((basis & (z < -1e-13)) | (~basis & (w < -1e-13)))
        if not len(bad):
            return np.maximum(z, 0.0)
        basis[bad[0]] = ~basis[bad[0]]
    raise RuntimeError("LCP pivot limit")


def baseline(case, t_end: float, rtol: float, atol: np.ndarray, budget: float = 60.0):
    """The baseline run, stopped after ``budget`` seconds of wall time (it can stall where
    events restart the solver at every step): returns its time, the time reached, …"""
    model = derive_lagrange(case.layout)
    s = model.symbols
    args = (s.q, s.u, s.a, s.params, s.omega_d)
    mass = sp.lambdify(args, model.mass_matrix, cse=True)
    forcing = sp.lambdify(args, model.forcing, cse=True)
    params = case.parameter_vector()
    size = case.layout.size
    zero = np.zeros(size)
    y = initial_state(case)
    pairs = contact_pairs(case, y[:size])
    columns = np.zeros((size, len(pairs)))
    columns[pairs.second, np.arange(len(pairs))] = 1.0
    columns[pairs.first, np.arange(len(pairs))] = -1.0
    closed = np.zeros(len(pairs), bool)
    capture = 1e-9 * case.operation.speed

    def accelerations(q, u):
        matrix = np.asarray(mass(q, u, zero, params, 0.0))
        acc = np.linalg.solve(matrix, np.ravel(forcing(q, u, zero, params, 0.0)))
        lam = np.zeros(len(pairs))
        if closed.any():
            w = columns[:, closed]
            response = np.linalg.solve(matrix, w)
            lam[closed] = lcp(w.T @ response, w.T @ acc)
            acc = acc + response @ lam[closed]
        return acc, lam

    def rhs(t, y):
        return np.concatenate([y[size:], accelerations(y[:size], y[size:])[0]])

    def gap_event(k):
        def event(t, y):
            gap = y[pairs.second[k]] - y[pairs.first[k]] - pairs.offsets[k]
            return 1.0 if closed[k] else gap + 1e-10  # fires 1e-10 rad into contact

        event.terminal, event.direction = True, -1
        return event

    def release_event(k):
        def event(t, y):
            return accelerations(y[:size], y[size:])[1][k] if closed[k] else 1.0

        event.terminal, event.direction = True, -1
        return event

    events = [gap_event(k) for k in range(len(pairs))] + [
        release_event(k) for k in range(len(pairs))
    ]
    t, nfev, impacts = 0.0, 0, 0
    start = time.perf_counter()
    while t < t_end and time.perf_counter() - start < budget:
        sol = scipy.integrate.solve_ivp(
            rhs, (t, t_end), y, method="DOP853", rtol=rtol, atol=atol, events=events
        )
        nfev += sol.nfev
        t, y = float(sol.t[-1]), sol.y[:, -1].copy()
        if sol.status != 1:
            break
        released = [k for k in range(len(pairs)) if len(sol.t_events[len(pairs) + k])]
        closed[released] = False
        for _ in range(200):  # Newton impacts at the touching pairs
            gaps = columns.T @ y[:size] - pairs.offsets
            rates = columns.T @ y[size:]
            active = (gaps <= 1e-9) & (rates < capture) & ~np.isin(np.arange(len(pairs)), released)
            if not active.any() or (rates[active] >= -capture).all():
                break
            impacts += 1
            w = columns[:, active]
            response = np.linalg.solve(np.asarray(mass(y[:size], zero, zero, params, 0.0)), w)
            bounce = np.where(rates[active] < -capture, pairs.restitution[active], 0.0)
            y[size:] += response @ lcp(w.T @ response, (1 + bounce) * rates[active])
        gaps, rates = columns.T @ y[:size] - pairs.offsets, columns.T @ y[size:]
        resting = (gaps <= 1e-9) & (np.abs(rates) <= 1e-6)  # at rest in contact: closed
        resting[released] = False
        closed |= resting
    return time.perf_counter() - start, t, y, nfev, impacts


def main() -> None:
    t_end = float(sys.argv[1]) if len(sys.argv) > 1 else 40.0
    case = load_case(CASE).with_overrides(HEAVY)
    options = IntegratorOptions(rtol=1e-8)
    simulate(case, 0.5, options=options)  # compile before timing: warm figures
    times = []
    for _ in range(5):
        start = time.perf_counter()
        ours = simulate(case, t_end, options=options)
        times.append(time.perf_counter() - start)
    t_ours = min(times)
    atol = options.rtol * options.atol_scale * state_scales(case, case.operation.speed)
    t_base, reached, y, nfev, impacts = baseline(case, t_end, options.rtol, atol)
    print(f"{CASE.name}, 0.3 kg m, {t_end:g} s from the default start, rtol 1e-8; ", end="")
    print(f"{os.cpu_count()} cores")
    if reached < t_end:
        print("the baseline stopped at its wall-time budget: the ratio is of simulated seconds")
        t_base *= t_end / max(reached, 1e-12)  # per simulated second, scaled to t_end
    print(
        f"baseline lambdify(cse) + linalg.solve + numpy LCP + solve_ivp DOP853 with events: "
        f"{t_base:8.3f} s (reached {reached:.4g} s, {impacts} impact solves, nfev {nfev})"
    )
    print(
        f"ours, compiled event-driven DOP853 (warm): {t_ours:8.4f} s, "
        f"{t_base / t_ours:.0f}x the baseline (goal <= 1 s); events "
        f"{dict(zip(CONTACT_EVENTS, ours.contact_events.tolist(), strict=True))}"
    )
    whirl = np.hypot(*ours.final_state[:2]), np.hypot(*y[:2])
    size = case.layout.size
    touching = (
        (ours.contact.gaps(y[:size]) < 1e-6).sum(),
        len(ours.contact_summary()["touching_at_end"]),
    )
    print(f"final whirl: ours {whirl[0]:.9e} m, baseline {whirl[1]:.9e} m")
    print(
        f"pairs touching at the end: ours {touching[1]}, baseline {touching[0]}; least gap: ours "
        f"{ours.gaps()[-1].min():.3g} rad, baseline {ours.contact.gaps(y[:size]).min():.3g} rad"
    )


if __name__ == "__main__":
    main()
