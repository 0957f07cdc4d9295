"""The periodic orbits a case's runs end on: :func:`find_cycles`.

Runs from random ball positions (the starts of :func:`~._basins.random_starts`) go on, in
doubling pieces, until they rest or repeat (:mod:`._basins`); each periodic end is refined
by shooting (:func:`~._outcome.refine_outcome`: period, Floquet multipliers, measures), and
orbits that agree in period, largest and mean whirl and ball drift rates (1e-5 relative)
are one.  Transients find the attracting cycles only; the cycle branches born at Hopf
points, stable and unstable, are :func:`~._cycle_branch.hopf_cycle_branch`'s.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._status import RESULTS
from ..case import Case
from ._basins import BasinOptions, random_starts, run_to_rest_or_repeat
from ._outcome import Outcome, refine_outcome
from ._setup import named_state

__all__ = ["CycleSet", "find_cycles"]

_SAME = 1e-5  # relative agreement of two orbits' invariants


@dataclass(frozen=True, eq=False)
class CycleSet:
    """The distinct periodic orbits found (refined :class:`~._outcome.Outcome` s of kind
    ``periodic``), with how many runs ended on each (``runs``), and a status."""

    case: Case
    cycles: tuple[Outcome, ...]
    runs: tuple[int, ...]
    starts: int
    status: RESULTS
    message: str
    other_ends: dict[str, int] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``ballbalancer cycles``."""
        size = self.case.layout.size
        cycles = []
        for orbit, runs in zip(self.cycles, self.runs, strict=True):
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
    return np.concatenate(
        [[orbit.period, orbit.max_whirl, orbit.mean_whirl], np.asarray(orbit.ball_drift_rates)]
    )


def find_cycles(case: Case, starts: int = 16, limit: float = 400.0, seed: int = 0) -> CycleSet:
    """The periodic orbits that runs of ``case`` from ``starts`` random ball positions end
    on within ``limit`` s (see the module docstring)."""
    options = BasinOptions(samples=starts, limit=limit, seed=seed)
    cycles: list[Outcome] = []
    runs: list[int] = []
    ends: dict[str, int] = {}
    failed = 0
    for y0 in random_starts(case, options):
        run, _, _ = run_to_rest_or_repeat(case, y0, options)
        outcome = run.outcome
        if outcome is None or outcome.kind != "periodic":
            kind = "failed" if outcome is None else outcome.kind
            ends[kind] = ends.get(kind, 0) + 1
            continue
        refined = refine_outcome(run)
        if refined is None or refined.multipliers is None:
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
    message = (
        f"{len(cycles)} periodic orbits from {starts} random starts"
        + (f" ({', '.join(f'{v} ended {k}' for k, v in sorted(ends.items()))})" if ends else "")
        + "; transients find attracting orbits only (cycles --param follows the branches "
        "born at Hopf points)"
    )
    status = RESULTS.partial if failed else RESULTS.successful
    if failed:
        message += f"; shooting did not converge on {failed} periodic ends"
    order = np.argsort([c.period for c in cycles]) if cycles else np.zeros(0, dtype=int)
    return CycleSet(
        case,
        tuple(cycles[k] for k in order),
        tuple(runs[k] for k in order),
        starts,
        status,
        message,
        ends,
    )
