r"""The period-2 orbits born where a cycle's Floquet multiplier passes −1:
:func:`doubled_branch`.

At a period doubling μ_PD of a branch of cycles of period T, the doubled problem (period
2T) has a branch point: the primary cycle, run twice, and a branch of period-2 orbits
leaving it along v, the eigenvector of the multiplier −1 (the flip bifurcation:
Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed. 2004, ch. 4 and 5; the branch
switch of AUTO: Doedel, Keller & Kernévez, Int. J. Bifurcation Chaos 1 (1991) 745).  The
switch, from the primary cycle y* shot where its real multiplier is −1 (bisected in μ
between the branch's two cycles about the crossing, then interpolated; its Radau Φ gives
v):

* the 2T shooting corrector of :mod:`._cycle_shooting` with, as its last row, the
  hyperplane ⟨v̂, x − x*⟩ = ε (scaled; the primary branch, orthogonal to v, never meets it)
  from x* + ε v̂ gives the period-2 orbit of offset ε, at μ(ε) = μ_PD + a ε² + O(ε⁴);
* two offsets, ε and 2ε, give μ_PD = (4 μ(ε) − μ(2ε))/3 and a;
* the period-2 orbits start on the side where the primary's multiplier is beyond −1
  (a ε² has that sign, the primary losing its stability to them: ``supercritical``) or on
  the other (``subcritical``: they are born unstable, and the primary's loss of stability
  is hard);
* :func:`~._cycle_shooting.shooting_branch` then continues them from the orbit of offset
  2ε, along the secant from that of ε: away from the primary (a secant from x* itself,
  off μ_PD, would point along the primary's own change and fall back onto it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._results import ReadOnlyArrays, readonly
from ._cycle_branch import CycleBranch
from ._cycle_shooting import Shooting, shooting_branch

__all__ = ["PeriodDoubling", "doubled_branch"]


@dataclass(frozen=True, eq=False)
class PeriodDoubling(ReadOnlyArrays):
    """A period doubling of a cycle branch and the period-2 orbits born there: the
    parameter's ``value`` μ_PD and the primary's period ``period`` T there (from the ε²
    law, module docstring), its ``criticality`` (``"supercritical"`` or
    ``"subcritical"``), the ``curvature`` a of μ − μ_PD = a ε² (ε the scaled offset along
    the multiplier's eigenvector), the primary cycle it started from (``primary``: its
    state, period and parameter) and ``branch``, the period-2 orbits continued (its own
    status and message)."""

    value: float
    period: float
    criticality: str
    curvature: float
    primary: tuple[np.ndarray, float, float]
    branch: CycleBranch

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``cycles --param``'s ``doubled_branches``: the doubling, then the
        period-2 orbits (:meth:`CycleBranch.to_dict`)."""
        doubling = {
            "param": self.value,
            "period": self.period,
            "criticality": self.criticality,
            "curvature": self.curvature,
        }
        return {"doubling": doubling, **self.branch.to_dict()}


def doubled_branch(
    branch: CycleBranch,
    near: float,
    *,
    to: float | None = None,
    points: int = 40,
    step: float = 5e-3,
    offset: float = 1e-2,
    land: bool = False,
    within: tuple[float, float] | None = None,
) -> PeriodDoubling | None:
    """The period doubling of ``branch`` (of autonomous cycles) nearest ``near`` (a value
    of its ``crossings`` labelled ``period-doubling``) and the period-2 orbits born there,
    continued for up to ``points`` cycles with arclength ``step`` (scaled) until the
    parameter passes ``to`` (module docstring; ``land``: the last one at ``to``
    exactly), or leaves ``within`` = (low, high); ``to`` None: the end of ``within`` on
    the side where the primary is unstable.  ``offset`` is the switch's ε.  None where
    the corrector finds no period-2 orbit off the primary.  Raises ValueError where the
    branch has no period doubling, is of a time-periodic case, or neither ``to`` nor
    ``within`` is given."""
    if branch.case.layout.periodic:
        raise ValueError("a period doubling is switched on a branch of autonomous cycles")
    if to is None and within is None:
        raise ValueError("doubled_branch needs to= or within=")
    doublings = [value for value, kind in branch.crossings if kind == "period-doubling"]
    if not doublings:
        raise ValueError("the branch has no period-doubling crossing")
    chosen = min(doublings, key=lambda value: abs(value - near))
    middles = 0.5 * (branch.values[1:] + branch.values[:-1])
    k = int(np.argmin(np.abs(middles - chosen))) + 1
    primary = _primary_at_doubling(branch, k)
    if primary is None:
        return None
    key, (state, period, mu), phi = branch.parameter, primary[0], primary[1]
    state = readonly(state)  # the result's primary state, as its arrays are
    case = branch.case.with_overrides({key: mu})
    shooting = Shooting(case, key, 2 * period)
    centre = shooting.pack(state, 2 * period, mu)
    row = _flip_row(shooting, phi)
    found = [
        shooting.correct(centre + e * row, centre, row, row @ centre + e)
        for e in (offset, 2 * offset)
    ]
    if any(f is None for f in found):
        return None
    (y1, t1, mu1), (y2, t2, mu2) = (shooting.unpack(f.x) for f in found if f is not None)
    value, curvature = (4 * mu1 - mu2) / 3, (mu2 - mu1) / (3 * offset**2)
    beyond = _beyond(branch, k)  # +1: the primary's flip multiplier passes −1 as μ grows
    criticality = "supercritical" if curvature * beyond > 0 else "subcritical"
    if to is None:
        assert within is not None
        to = max(within) if beyond > 0 else min(within)
    doubled = shooting_branch(
        case.with_overrides({key: mu2}),
        key,
        y2,
        t2,
        to=to,
        points=points,
        step=step,
        land=land,
        before=(y1, t1, mu1),
        within=within,
    )
    return PeriodDoubling(
        value, (4 * t1 - t2) / 6, criticality, curvature, (state, period, mu), doubled
    )


#: The bisection of a doubling's primary: the most halvings, and how near −1 its real
#: multiplier must come (a multiplier that meets another just inside −1, as at the
#: reference rotor's second doubling, leaves a complex pair on the far row).
_BISECTIONS = 24
_NEAR_FLIP = 1e-3


def _primary_at_doubling(
    branch: CycleBranch, k: int
) -> tuple[tuple[np.ndarray, float, float], np.ndarray] | None:
    """The primary cycle (state, period, μ) where a real multiplier is −1, between rows
    k − 1 and k, with its Φ: the flip multiplier's modulus against 1 bisected in μ (each
    cycle shot from the last), then the linear interpolation of its real value between
    the two last cycles once both are real and within :data:`_NEAR_FLIP` of −1; None if
    shooting fails."""
    key = branch.parameter
    mus = [float(branch.values[k - 1]), float(branch.values[k])]
    shot: list[Any] = [None, None]  # the cycles shot at mus, once shot
    guess = (np.array(branch.states[k - 1]), float(branch.periods[k - 1]))
    base = Shooting(branch.case.with_overrides({key: mus[0]}), key, guess[1])
    outside = _beyond_flip(branch.multipliers[k - 1])
    for _ in range(_BISECTIONS):
        if all(c is not None and _real_near_flip(c) for c in shot):
            fa, fb = (_flip(c.multipliers).real for c in shot)
            mu = mus[0] + (-1.0 - fa) / (fb - fa) * (mus[1] - mus[0])
            cycle = base.solve_at(*guess, mu)
            if cycle is None:
                return None
            state, period, mu = base.unpack(cycle.x)
            return (state, period, mu), cycle.phi
        cycle = base.solve_at(*guess, 0.5 * (mus[0] + mus[1]))
        if cycle is None:
            return None
        y, t, mu = base.unpack(cycle.x)
        side = int(_beyond_flip(cycle.multipliers) != outside)
        mus[side], shot[side], guess = mu, cycle, (y, t)
    return None


def _beyond_flip(multipliers: np.ndarray) -> bool:
    """Whether a real multiplier is beyond −1 (the side of a doubling where it is out;
    unlike the modulus of the one nearest −1, this does not jump where two real ones are
    equally near)."""
    real = np.abs(multipliers.imag) < 1e-9
    return bool(np.any(real & (multipliers.real < -1.0)))


def _real_near_flip(cycle: Any) -> bool:
    """Whether a shot cycle's flip multiplier is real and within :data:`_NEAR_FLIP` of −1."""
    flip = _flip(cycle.multipliers)
    return abs(flip.imag) < 1e-9 and abs(flip + 1.0) < _NEAR_FLIP


def _beyond(branch: CycleBranch, k: int) -> float:
    """+1 where the flip multiplier of rows k − 1, k is beyond −1 on the side of larger
    μ, −1 where on the side of smaller μ."""
    outside = _beyond_flip(branch.multipliers[k])
    rising = branch.values[k] > branch.values[k - 1]
    return 1.0 if outside == rising else -1.0


def _flip(multipliers: np.ndarray) -> complex:
    """The real multiplier nearest −1 (the one a period doubling moves through it)."""
    negative = multipliers[(multipliers.real < 0) & (np.abs(multipliers.imag) < 1e-9)]
    if not len(negative):
        return complex(multipliers[np.argmin(np.abs(multipliers + 1.0))])
    return complex(negative[np.argmin(np.abs(negative + 1.0))])


def _flip_row(shooting: Shooting, phi: np.ndarray) -> np.ndarray:
    """The switch's unit row (v̂, 0, 0) in the scaled unknowns: v, the eigenvector of the
    primary cycle's Φ for its real multiplier nearest −1."""
    values, vectors = np.linalg.eig(phi)
    vector = np.real(vectors[:, np.argmin(np.abs(values + 1.0))])
    row = np.zeros(shooting.width + 2)
    row[: shooting.width] = vector / shooting.flow.scale
    return row / np.linalg.norm(row)
