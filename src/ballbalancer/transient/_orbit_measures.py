"""An orbit's measures over one period: :func:`orbit_measures` from samples of it,
:func:`measure_orbit` from one period of the compiled flow."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..case import Case
from ._profile import SpeedProfile

__all__ = ["OrbitMeasures", "measure_orbit", "orbit_measures"]


@dataclass(frozen=True, eq=False)
class OrbitMeasures:
    """Over one period: the largest and the time-mean whirl radius (m), the largest tilt
    (rad), each ball's mean drift rate relative to the rotor (rad/s), and the samples
    (``times``, ``states``: 401 over the period, for plots)."""

    max_whirl: float
    mean_whirl: float
    max_tilt: float
    ball_drift_rates: np.ndarray
    times: np.ndarray
    states: np.ndarray


def measure_orbit(
    case: Case, state: np.ndarray, period: float, turns: np.ndarray, samples: int = 401
) -> OrbitMeasures:
    """The measures of the orbit through ``state`` (a cycle of ``case`` at its speed) of
    ``period`` with ``turns`` whole turns of each ball, from one period of the compiled
    flow sampled ``samples`` times."""
    from ._simulate import simulate

    lap = simulate(
        case,
        period,
        initial=np.array(state),
        profile=SpeedProfile.constant(case.operation.speed),
        samples=samples,
        outcome=False,
    )
    return orbit_measures(np.asarray(lap.times), np.asarray(lap.states), period, turns)


def orbit_measures(
    times: np.ndarray, states: np.ndarray, period: float, turns: np.ndarray
) -> OrbitMeasures:
    """The measures of one period sampled at ``times`` (``states`` (q, q̇) at them), each
    ball making ``turns`` whole turns."""
    whirl = np.hypot(states[:, 0], states[:, 1])
    tilt = np.arccos(np.clip(np.cos(states[:, 3]) * np.cos(states[:, 4]), -1, 1))
    return OrbitMeasures(
        float(whirl.max()),
        float(np.trapezoid(whirl, times) / period),
        float(tilt.max()),
        2 * math.pi * np.asarray(turns) / period,
        times,
        states,
    )
