"""The critical speeds of the rotor alone: :func:`rotor_critical_speeds`, every 1X crossing
of its Campbell diagram (:func:`~._campbell.campbell`, state ``"rotor"``: the rotor's own
mass m and inertias J_p, J_T, without the balls, on the case's supports, gyroscopic and
damped), from rest to the larger of :data:`REACH` × its highest frequency at rest and 2× the
operating speed.  A coarse scan of ``points`` speeds finds them; each is placed again on a
diagram of ``refine`` speeds across its interval (the crossing of the same kind and whirl
nearest the coarse one)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..case import Case
from ._campbell import campbell

__all__ = ["REACH", "RotorCriticalSpeeds", "rotor_critical_speeds"]

#: The scan reaches this many times the rotor's highest frequency at rest.
REACH = 4.0


@dataclass(frozen=True, eq=False)
class RotorCriticalSpeeds:
    """``crossings``: (Ω rad/s, ``"cylindrical"`` | ``"conical"``, ``"forward"`` |
    ``"backward"``) by speed; ``searched_to``: the top of the scan (rad/s)."""

    crossings: tuple[tuple[float, str, str], ...]
    searched_to: float


def rotor_critical_speeds(case: Case, points: int = 200, refine: int = 11) -> RotorCriticalSpeeds:
    """The 1X crossings of the rotor alone of ``case`` (module docstring).  Raises
    ArithmeticError where its frequencies at rest are not finite, ValueError for a
    time-periodic layout (no constant-coefficient modes)."""
    if case.layout.periodic:
        raise ValueError("a time-periodic layout has no constant-coefficient modes")
    rest = campbell(case, [1e-6]).frequency[0]
    top = max(REACH * float(np.nanmax(rest)), 2.0 * case.operation.speed)
    if not math.isfinite(top):
        raise ArithmeticError(f"the rotor's frequencies at rest are not finite ({top})")
    grid = np.linspace(1e-6, top, points)
    found = []
    for speed, kind, sense in campbell(case, grid).critical_speeds:
        k = int(np.clip(np.searchsorted(grid, speed), 1, len(grid) - 1))
        fine = campbell(case, np.linspace(grid[k - 1], grid[k], refine)).critical_speeds
        same = [s for s, kf, sf in fine if (kf, sf) == (kind, sense)]
        found.append((min(same, key=lambda s: abs(s - speed)) if same else speed, kind, sense))
    return RotorCriticalSpeeds(tuple(found), top)
