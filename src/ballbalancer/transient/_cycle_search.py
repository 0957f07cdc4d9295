r"""Every periodic orbit at a case's own parameters, found three ways: :func:`cycles_at`.

1. **Transients** at the case's speed from a lattice of ball positions
   (:func:`ball_lattice_states`), each run until it rests or repeats, its periodic ends refined
   by shooting (:func:`~._cycles.transient_cycles`).  These find the attracting cycles.
2. **Hopf branches.**  The equilibria are continued in speed over ω(1 ± ``window``); the
   cycles born at each Hopf point there (:func:`~._cycle_branch.hopf_cycle_branch`, by
   collocation) are continued by shooting, along the branch's own direction (so through
   folds of cycles), to the case's speed (:func:`~._cycle_shooting.shooting_branch`).  These
   find stable and unstable cycles alike.
3. **Nearby speeds.**  Transients at ω(1 + f) for each f of ``nearby`` find the attracting
   cycles there; each is continued by shooting to the case's speed, where it may have
   lost its stability (unstable cycles are often reached only this way).

Each cycle found is polished by shooting at the case's parameters
(:func:`~._orbit.shoot_orbit`, with its Floquet multipliers) and measured over one period.
Two cycles are one when their periods, mean whirl and ball drift rates agree to 1e-6
(relative; the largest whirl of 401 samples depends on where on the orbit they start):
symmetric copies (the balls exchanged) count once.  Each cycle lists the ways that found
it (``found_by``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from .._status import RESULTS
from ..case import Case
from ._basins import BasinOptions
from ._cycle_shooting import shooting_branch
from ._cycles import CycleSet, ball_lattice_states, transient_cycles
from ._orbit import shoot_orbit
from ._orbit_measures import measure_orbit
from ._outcome import Outcome, periodic_outcome

__all__ = ["cycles_at"]

_SAME = 1e-6
#: Cycles a Hopf branch heading away from the case's speed is followed for (to a fold).
_AWAY = 20
#: A Hopf branch is followed until its period passes this many times 2π/ω_H: beyond, it
#: nears a homoclinic orbit (the oscillating balls about to circulate), and each cycle
#: costs more for less change in speed.
_LONGEST = 2.0
_SPEED = "operation.speed"


def _polished(case: Case, state: np.ndarray, period: float) -> Outcome | None:
    """The cycle through (state, period) at the case's parameters, as a refined periodic
    :class:`~._outcome.Outcome`; None if shooting does not converge."""
    orbit = shoot_orbit(case, state, period)
    if orbit is None:
        return None
    message = f"a {orbit.stability} periodic orbit of period {orbit.period:.8g} s"
    return periodic_outcome(
        orbit, measure_orbit(case, orbit.state, orbit.period, orbit.turns), message
    )


def _invariants(orbit: Outcome) -> np.ndarray:
    rates = np.asarray(orbit.ball_drift_rates)
    return np.concatenate([[orbit.period, orbit.mean_whirl], rates])


class _Merged:
    """The distinct cycles so far, with how each was found and how many runs ended on it."""

    def __init__(self) -> None:
        self.cycles: list[Outcome] = []
        self.found_by: list[list[str]] = []
        self.runs: list[int] = []

    def add(self, orbit: Outcome, how: str, runs: int = 0) -> None:
        found = _invariants(orbit)
        for k, known in enumerate(self.cycles):
            other = _invariants(known)
            if len(other) == len(found) and np.allclose(found, other, rtol=_SAME, atol=1e-12):
                if how not in self.found_by[k]:
                    self.found_by[k].append(how)
                self.runs[k] += runs
                return
        self.cycles.append(orbit)
        self.found_by.append([how])
        self.runs.append(runs)


def cycles_at(
    case: Case,
    *,
    starts: int = 16,
    limit: float = 400.0,
    window: float = 0.5,
    nearby: tuple[float, ...] = (-0.03, 0.03),
    points: int = 60,
    transients: bool = True,
    progress: Callable[[str], None] | None = None,
) -> CycleSet:
    """Every periodic orbit of ``case`` at its own parameters (see the module docstring):
    ``starts`` lattice starts at the case's speed (and a quarter as many, at least 4, at
    each nearby speed ω(1 + f), f in ``nearby``), each run up to ``limit`` s; Hopf points
    in ω(1 ± ``window``), their branches continued for up to ``points`` cycles.  Each
    way can be left out: ``transients=False``, ``window=0``, ``nearby=()``.  ``progress``
    receives a line per step.  A time-periodic layout has no autonomous
    cycles: it is refused (its periodic steady states are :func:`steady_states`')."""
    if case.layout.periodic:
        raise ValueError(
            "cycles: a time-periodic layout (anisotropic bearings or transverse gravity) has "
            "forced periodic steady states; use steady"
        )
    _check_ways(starts, window, nearby, points)
    say = progress or (lambda _line: None)
    speed = case.operation.speed
    merged = _Merged()
    notes: list[str] = []
    failed = 0
    options = BasinOptions(
        samples=max(starts, 1), t_end=min(BasinOptions.t_end, limit), limit=limit
    )
    lattice = (
        ball_lattice_states(case, starts) if transients else np.zeros((0, 2 * case.layout.size))
    )
    say(f"transients from {len(lattice)} lattice starts")
    unplaced = transients and len(lattice) == 0  # touching balls that cannot lie apart
    found = transient_cycles(case, lattice, options)
    for orbit, runs in zip(found.cycles, found.runs, strict=True):
        merged.add(orbit, "transients", runs)
    failed += found.failed
    ends = dict(found.other_ends)
    notes.append(f"{len(lattice)} transients" if transients else "no transients")
    if unplaced:
        notes.append("no lattice start places the touching balls apart")
    branch_failures: list[str] = []
    if window > 0:
        hopfs, branch_failures = _from_hopf_points(case, window, points, merged, say)
        low, high = speed * (1 - window), speed * (1 + window)
        notes.append(f"{hopfs} Hopf points in {low:.6g} … {high:.6g} rad/s")
    notes += branch_failures
    for share in nearby:
        near = case.with_overrides({_SPEED: speed * (1 + share)})
        say(f"transients at {near.operation.speed:.6g} rad/s")
        there = transient_cycles(near, ball_lattice_states(near, max(4, starts // 4)), options)
        for orbit in there.cycles:
            assert orbit.state is not None
            traced = _traced(near, orbit.state, orbit.period, speed, points, None)
            if traced is None:
                notes.append(f"a cycle at {near.operation.speed:.6g} rad/s did not reach ω")
                continue
            polished = _polished(case, *traced)
            if polished is None:
                failed += 1
                continue
            merged.add(polished, f"nearby {near.operation.speed:.8g} rad/s")
    order = np.argsort([c.period for c in merged.cycles]).astype(int)
    status = RESULTS.partial if failed or branch_failures or unplaced else RESULTS.successful
    message = (
        f"{len(merged.cycles)} periodic orbits at {speed:.8g} rad/s ("
        + "; ".join(notes)
        + (f"; {failed} failed to converge" if failed else "")
        + ")"
    )
    return replace(
        found,
        cycles=tuple(merged.cycles[k] for k in order),
        runs=tuple(merged.runs[k] for k in order),
        found_by=tuple(tuple(merged.found_by[k]) for k in order),
        other_ends=ends,
        status=status,
        message=message,
    )


def _check_ways(starts: int, window: float, nearby: tuple[float, ...], points: int) -> None:
    """ValueError unless the search's settings are meaningful (see :func:`cycles_at`)."""
    if not (isinstance(starts, int) and starts >= 1):
        raise ValueError(f"cycles starts = {starts!r}: must be a whole number >= 1")
    if not (isinstance(points, int) and points >= 1):
        raise ValueError(f"cycles points = {points!r}: must be a whole number >= 1")
    if not (math.isfinite(window) and 0 <= window < 1):
        raise ValueError(f"cycles window = {window!r}: must be a share from 0 to below 1")
    if not all(math.isfinite(f) and -1 < f < 1 and f != 0 for f in nearby):
        raise ValueError(
            f"cycles nearby = {nearby!r}: must be shares of the speed, each between -1 and 1, not 0"
        )


def _traced(
    case: Case,
    state: np.ndarray,
    period: float,
    to: float,
    points: int,
    before: tuple[np.ndarray, float, float] | None,
    max_period: float = math.inf,
) -> tuple[np.ndarray, float] | None:
    """The cycle through (state, period) of ``case`` continued in speed to ``to``: its
    state and period there, or None if the branch does not reach it."""
    branch = shooting_branch(
        case,
        _SPEED,
        state,
        period,
        to=to,
        points=points,
        step=1e-2,
        land=True,
        before=before,
        max_period=max_period,
    )
    if not len(branch) or not math.isclose(branch.values[-1], to, rel_tol=1e-12):
        return None
    return np.array(branch.states[-1]), float(branch.periods[-1])


def _from_hopf_points(
    case: Case, window: float, points: int, merged: _Merged, say: Callable[[str], None]
) -> tuple[int, list[str]]:
    """The cycles of the Hopf branches that reach the case's speed (way 2), merged; the
    number of Hopf points and a note for each branch that failed."""
    from ..analysis import continuation
    from ._cycle_branch import hopf_cycle_branch

    speed = case.operation.speed
    say("equilibria continued in speed, for the Hopf points")
    found = continuation(case, _SPEED, speed * (1 - window), speed * (1 + window))
    hopfs = [b for b in found.bifurcations if b.type == "hopf"]
    notes = []
    for hopf in hopfs:
        say(f"cycles from the Hopf point at {hopf.parameter:.8g} rad/s")
        branch = hopf_cycle_branch(case, _SPEED, hopf, points=4, first=1e-3, growth=2.0)
        if len(branch) < 2:
            notes.append(f"no cycle branch from the Hopf point at {hopf.parameter:.8g}")
            continue
        at = case.with_overrides({_SPEED: float(branch.values[-1])})
        before = (branch.states[-2], float(branch.periods[-2]), float(branch.values[-2]))
        heading = (branch.values[-1] - branch.values[-2]) * (speed - branch.values[-1])
        reach = points if heading >= 0 else min(points, _AWAY)  # away: room for a fold only
        longest = _LONGEST * 2 * math.pi / hopf.frequency
        traced = _traced(
            at, branch.states[-1], float(branch.periods[-1]), speed, reach, before, longest
        )
        if traced is None:
            continue  # the branch stays on the other side of the case's speed
        polished = _polished(case, *traced)
        if polished is not None:
            merged.add(polished, f"hopf {hopf.parameter:.8g} rad/s")
    return len(hopfs), notes
