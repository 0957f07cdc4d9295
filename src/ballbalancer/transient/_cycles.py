"""The periodic orbits a case's runs end on: :func:`find_cycles`.

Runs from random ball positions (the starts of :func:`~._basins.random_starts`) or from a
lattice of them (:func:`ball_lattice_states`) go on, in doubling pieces, until they rest or
repeat (:mod:`._basins`); each periodic end is refined by shooting
(:func:`~._outcome.refine_outcome`: period, Floquet multipliers, measures), and orbits that
agree in period, mean whirl and ball drift rates (1e-5 relative) are one.
Transients find the attracting cycles only; :func:`~._cycle_search.cycles_at` adds the
cycle branches born at Hopf points and the cycles of nearby speeds, stable and unstable.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .._status import RESULTS
from ..case import Case
from ._basins import BasinOptions, random_starts, run_to_rest_or_repeat
from ._outcome import Outcome, refine_outcome
from ._setup import initial_state, named_state

__all__ = ["CycleSet", "find_cycles", "ball_lattice_states", "transient_cycles"]

_SAME = 1e-5  # relative agreement of two orbits' invariants


@dataclass(frozen=True, eq=False)
class CycleSet:
    """The distinct periodic orbits found (refined :class:`~._outcome.Outcome` s of kind
    ``periodic``), with how many runs ended on each (``runs``), how each was found
    (``found_by``; empty: by transients only), the runs that ended otherwise
    (``other_ends``, by verdict), the periodic ends shooting failed on (``failed``), and a
    status."""

    case: Case
    cycles: tuple[Outcome, ...]
    runs: tuple[int, ...]
    starts: int
    status: RESULTS
    message: str
    other_ends: dict[str, int] = field(default_factory=dict)
    found_by: tuple[tuple[str, ...], ...] = ()
    failed: int = 0

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``ballbalancer cycles``."""
        size = self.case.layout.size
        cycles = []
        found_by = self.found_by or (("transients",),) * len(self.cycles)
        for orbit, runs, how in zip(self.cycles, self.runs, found_by, strict=True):
            assert orbit.state is not None and orbit.multipliers is not None
            cycles.append(
                {
                    "period": orbit.period,
                    "floquet_multipliers": [
                        [float(m.real), float(m.imag)] for m in orbit.multipliers
                    ],
                    "stability": orbit.stability,
                    "max_whirl": orbit.max_whirl,
                    "mean_whirl": orbit.mean_whirl,
                    "max_tilt": orbit.max_tilt,
                    "ball_drift_rates": [float(v) for v in np.asarray(orbit.ball_drift_rates)],
                    "state": named_state(size, np.asarray(orbit.state)),
                    "runs": runs,
                    "found_by": list(how),
                }
            )
        return {
            "cycles": cycles,
            "starts": self.starts,
            "other_ends": self.other_ends,
            "status": self.status.name,
            "message": self.message,
        }


def _invariants(orbit: Outcome) -> np.ndarray:
    return np.concatenate([[orbit.period, orbit.mean_whirl], np.asarray(orbit.ball_drift_rates)])


def ball_lattice_states(case: Case, count: int) -> np.ndarray:
    """Initial states with the rotor at rest at the origin and the balls on a lattice of k
    angles per track, 2π j/k + π/(3k) (off the symmetric placings): the balls of one plane
    take distinct angles in increasing order (exchanging two identical balls gives the same
    motion, and balls on one spot would stay together, a motion real balls cannot have),
    k the least that gives ``count`` placings or more."""
    from itertools import combinations, product

    base = initial_state(case)
    n = case.n_balls
    if n == 0:
        return base[None, :]
    k = max(2, *(plane.balls for plane in case.planes))
    while math.prod(math.comb(k, p.balls) for p in case.planes) < count:
        k += 1
    angles = 2 * math.pi * np.arange(k) / k + math.pi / (3 * k)
    per_plane = [list(combinations(angles, p.balls)) for p in case.planes]
    rows = []
    for choice in product(*per_plane):
        row = base.copy()
        row[5 : 5 + n] = np.concatenate([np.asarray(c, dtype=float) for c in choice])
        if _apart_on_planes(case, row[5 : 5 + n]):
            rows.append(row)
    return np.array(rows).reshape(len(rows), len(base))


def _apart_on_planes(case: Case, angles: np.ndarray) -> bool:
    """No two touching balls of one plane overlap (always true for point masses)."""
    start = 0
    for plane in case.planes:
        mine = np.sort(angles[start : start + plane.balls])
        start += plane.balls
        if plane.contact and plane.balls > 1:
            gaps = np.diff(np.concatenate([mine, [mine[0] + 2 * math.pi]]))
            if gaps.min() <= plane.contact_angle:
                return False
    return True


def _run_end(case: Case, start: np.ndarray, options: BasinOptions) -> Outcome | None:
    """What the run from ``start`` ends on, a periodic end refined by shooting."""
    run, _, _ = run_to_rest_or_repeat(case, start, options)
    outcome = run.outcome
    if outcome is None or outcome.kind != "periodic":
        return outcome
    return refine_outcome(run)


def transient_cycles(
    case: Case,
    starts: np.ndarray,
    options: BasinOptions,
    kind: str = "lattice",
    workers: int | None = None,
) -> CycleSet:
    """The distinct periodic orbits that runs of ``case`` from the rows of ``starts`` end
    on (each run until it rests or repeats, up to ``options.limit`` s), refined by
    shooting; ``other_ends`` counts the runs that ended otherwise.  ``workers`` threads
    run the runs (default: all cores; the compiled integrators release the GIL); the
    result does not depend on their number (the ends are taken in the order of
    ``starts``)."""
    cycles: list[Outcome] = []
    runs: list[int] = []
    ends: dict[str, int] = {}
    failed = 0
    outcomes: list[Outcome | None] = []
    if len(starts):
        outcomes.append(_run_end(case, starts[0], options))  # compiles, before the threads
    count = max(1, workers if workers is not None else (os.cpu_count() or 1))
    with ThreadPoolExecutor(max_workers=count) as pool:
        outcomes += pool.map(lambda y0: _run_end(case, y0, options), starts[1:])
    for refined in outcomes:
        if refined is None or refined.kind != "periodic":
            end = "failed" if refined is None else refined.kind
            ends[end] = ends.get(end, 0) + 1
            continue
        if refined.multipliers is None:
            failed += 1
            continue
        found = _invariants(refined)
        for k, known in enumerate(cycles):
            other = _invariants(known)
            if len(other) == len(found) and np.allclose(found, other, rtol=_SAME, atol=0.0):
                runs[k] += 1
                break
        else:
            cycles.append(refined)
            runs.append(1)
    message = f"{len(cycles)} periodic orbits from {len(starts)} {kind} starts" + (
        f" ({', '.join(f'{v} ended {k}' for k, v in sorted(ends.items()))})" if ends else ""
    )
    if failed:
        message += f"; shooting did not converge on {failed} periodic ends"
    status = RESULTS.partial if failed else RESULTS.successful
    order = np.argsort([c.period for c in cycles]) if cycles else np.zeros(0, dtype=int)
    return CycleSet(
        case,
        tuple(cycles[k] for k in order),
        tuple(runs[k] for k in order),
        len(starts),
        status,
        message,
        ends,
        failed=failed,
    )


def find_cycles(case: Case, starts: int = 16, limit: float = 400.0, seed: int = 0) -> CycleSet:
    """The periodic orbits that runs of ``case`` from ``starts`` random ball positions end
    on within ``limit`` s (see the module docstring)."""
    options = BasinOptions(
        samples=starts, t_end=min(BasinOptions.t_end, limit), limit=limit, seed=seed
    )
    found = transient_cycles(case, random_starts(case, options), options, "random")
    note = (
        "; transients find attracting orbits only (cycles_at also follows the branches born "
        "at Hopf points and the cycles of nearby speeds)"
    )
    return replace(found, message=found.message + note)
