r"""The stability of a periodic orbit from perturbed transients: :func:`perturbed_stability`.

For the flows that have no variational equations — balls in contact (impacts and closed
pairs, event by event) and rolling friction (stiff, through SciPy's Radau) — the Floquet
multipliers are not computed.  Instead, runs started on the orbit with its state moved by
1e-4 of its scales (every rate and the rotor's coordinates; the balls' angles too unless
they touch, where moving one would make a pair overlap) are compared, return by return on
the section x_c = x̄, with the run from the orbit itself.  Their distance shrinks by ρ a
period, ρ the largest modulus of the nontrivial multipliers that the perturbation excites
(the phase along the orbit is not a distance on the section).  ρ is the least-squares
slope of log distance over the returns or, where the distance falls a hundredfold within
k periods, the bound 0.01^(1/k) (the sampled section's own error, ~1e-8 of the scales, is
the floor).  ``stable`` if every ρ < 0.99, ``unstable`` if one > 1.01, else ``marginal``.
A finite-time test: it sees a multiplier of modulus 1.01 as growth of 13 % over the 12
periods, no finer.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from ._orbit import section_returns

__all__ = ["PerturbedStability", "perturbed_stability"]

_PERIODS = 12
_PERTURBATIONS = 4
_DISTANCE = 1e-4
_BAND = 0.01
_FLOOR = 1e-2
_BOUNDS = {_FLOOR ** (1 / k) for k in range(1, _PERIODS + 1)}


def _after_one(
    returns: list[tuple[float, np.ndarray]], period: float
) -> list[tuple[float, np.ndarray]]:
    """The returns from half a period on (the start lies on the section, perturbed or not,
    so the first return of each run is the one after a period)."""
    return [(t, y) for t, y in returns if t > 0.5 * period]


def _rate(gaps: np.ndarray) -> float:
    """ρ from the distances of the returns after the first period to the orbit's, the
    start's being :data:`_DISTANCE`: where one falls below 1e-2 of that, at return k, the
    bound 0.01^(1/k) (below it the sampled section's own error, ~1e-8, takes over); else
    the least-squares slope of log distance."""
    below = np.flatnonzero(gaps < _FLOOR * _DISTANCE)
    if len(below):
        return float(_FLOOR ** (1 / (below[0] + 1)))
    slope = np.polyfit(np.arange(1, len(gaps) + 1), np.log(gaps), 1)[0]
    return math.exp(float(slope))


class PerturbedStability(NamedTuple):
    """The verdict, the largest contraction ρ a period, and how it was found (a phrase)."""

    stability: str
    rate: float
    how: str


def perturbed_stability(
    flow: Callable[[np.ndarray, float, int], tuple[np.ndarray, np.ndarray]],
    z: np.ndarray,
    period: float,
    scale: np.ndarray,
    size: int,
    moved: np.ndarray,
) -> PerturbedStability:
    """The stability of the orbit through z of ``period``: ``flow(z, duration, samples)``
    gives (times, states); ``scale`` weighs the components, the balls (``5:size``) are
    compared modulo whole turns, and ``moved`` indexes the components perturbed."""
    duration, samples = _PERIODS * period, 2000 * _PERIODS + 1
    times, states = flow(z, duration, samples)
    level = float(states[:, 0].mean())
    reference = _after_one(section_returns(times, states, level), period)
    rng = np.random.default_rng(0)
    rates = []
    for _ in range(_PERTURBATIONS):
        direction = np.zeros(len(z))
        direction[moved] = rng.normal(size=len(moved))
        direction *= _DISTANCE / float(np.linalg.norm(direction))
        perturbed = flow(z + direction * scale, duration, samples)
        returns = _after_one(section_returns(*perturbed, level), period)
        count = min(len(returns), len(reference))
        if count < _PERIODS // 2:
            return PerturbedStability("unstable", math.inf, "a perturbed run left the orbit")
        gaps = []
        for (_, a), (_, b) in zip(returns[:count], reference[:count], strict=True):
            gap = a - b
            gap[5:size] -= 2 * math.pi * np.round(gap[5:size] / (2 * math.pi))
            gaps.append(float(np.linalg.norm(gap / scale)))
        rates.append(_rate(np.array(gaps)))
    rate = max(rates)
    label = "stable" if rate < 1 - _BAND else "unstable" if rate > 1 + _BAND else "marginal"
    how = (
        f"perturbed runs: the state moved by {_DISTANCE:g} of its scales "
        f"{_PERTURBATIONS} times, their returns approach the orbit's by ρ "
        f"{'≤' if rate in _BOUNDS else '='} {rate:.3g} a period over {_PERIODS} periods"
    )
    return PerturbedStability(label, rate, how)
