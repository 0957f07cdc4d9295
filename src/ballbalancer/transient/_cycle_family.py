r"""The cycle families of a parameter range: :func:`cycle_families`.

For a range low … high of a registry parameter: the equilibria continued over it
(:func:`~ballbalancer.analysis.continuation`), the branch of cycles born at each of its
Hopf points (:func:`hopf_family`: collocated near the point, where the amplitude grows
like √|μ − μ_H|, then continued by shooting, passing folds of cycles, until it leaves the
range), optionally the cycles that runs from a lattice of ball positions end on at the
case's own value, each continued both ways across the range (:func:`cycle_family`: the
orbits no Hopf point of the range gives birth to, such as circulating balls), and the
period-2 orbits born at each period doubling of all these branches
(:func:`~._cycle_doubling.doubled_branch`).  This is ``ballbalancer cycles CASE --param
KEY --from A --to B [--ways hopf,transients]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._status import RESULTS
from ..analysis import Bifurcation, BranchSet, continuation
from ..case import Case
from ._cycle_branch import CycleBranch, assemble_branch, hopf_cycle_branch
from ._cycle_doubling import PeriodDoubling, doubled_branch
from ._cycle_search import cycles_at
from ._cycle_shooting import shooting_branch
from ._cycles import CycleSet

__all__ = [
    "COLLOCATED",
    "FIRST_AMPLITUDE",
    "CycleFamilies",
    "cycle_families",
    "cycle_family",
    "hopf_family",
]

#: The cycles of a Hopf branch collocated before shooting takes over: amplitudes
#: :data:`FIRST_AMPLITUDE` × 2^k (k < 4), where the √μ law holds.
COLLOCATED = 4
#: The first collocated amplitude (scaled).  Closer to the Hopf point the multiplier born
#: there, 1 − O(ε²), sits beside the trivial one and makes it ill-conditioned: on the
#: reference rotor's Hopf branch the trivial multiplier is 1 to 2.6e-8 at ε = 1e-3, to
#: 1.2e-8 at 2e-3 and to 3.7e-9 at 4e-3 (where its neighbour is 1 − 3.5e-6).
FIRST_AMPLITUDE = 4e-3


@dataclass(frozen=True, eq=False)
class CycleFamilies:
    """The families of a range ``low`` … ``high`` of ``parameter``: the equilibria's
    ``continuation``, one ``hopf_branches`` entry per Hopf point, one
    ``cycle_branches`` entry per cycle the runs at the case's value ended on (``found``:
    those cycles), and the ``doublings`` of all these branches with their period-2
    orbits; ``status``: ``partial`` where a branch found no cycle at all or the runs
    failed (a branch that ends early, ``partial`` itself, still counts as found)."""

    parameter: str
    low: float
    high: float
    continuation: BranchSet
    hopf_branches: tuple[CycleBranch, ...]
    doublings: tuple[PeriodDoubling, ...]
    status: RESULTS
    cycle_branches: tuple[CycleBranch, ...] = ()
    found: CycleSet | None = None


def hopf_family(
    case: Case,
    parameter: str,
    hopf: Bifurcation,
    *,
    low: float,
    high: float,
    points: int = 20,
) -> CycleBranch:
    """The cycles born at ``hopf`` (a Hopf point of the continuation in ``parameter``),
    up to ``points``: the first :data:`COLLOCATED` by collocation from it
    (:func:`~._cycle_branch.hopf_cycle_branch`), the rest by pseudo-arclength shooting
    along the branch's own direction (:func:`~._cycle_shooting.shooting_branch`) until μ
    leaves low … high; one branch, its message both parts'."""
    start = hopf_cycle_branch(
        case, parameter, hopf, points=min(points, COLLOCATED), first=FIRST_AMPLITUDE, growth=2.0
    )
    if len(start) < 2 or len(start) >= points:
        return start
    at = case.with_overrides({parameter: float(start.values[-1])})
    to = high if start.values[-1] > start.values[-2] else low
    before = (start.states[-2], float(start.periods[-2]), float(start.values[-2]))
    state, period = start.states[-1], float(start.periods[-1])
    shot = shooting_branch(
        at,
        parameter,
        state,
        period,
        to=to,
        points=points - len(start) + 1,
        step=1e-2,
        before=before,
        within=(low, high),
    )
    rows = start.rows() + shot.rows()[1:]
    message = f"{start.message}; then {len(shot) - 1} more by shooting ({shot.message})"
    return assemble_branch(case, parameter, hopf, rows, shot.status, message)


def cycle_family(
    case: Case,
    parameter: str,
    state: np.ndarray,
    period: float,
    *,
    low: float,
    high: float,
    points: int = 20,
) -> CycleBranch:
    """The branch through the cycle (``state``, ``period``) of ``case``, continued by
    shooting from the case's value of ``parameter`` down to ``low`` and up to ``high``
    (landing on each, or until the branch turns away and leaves the range), up to
    ``points`` cycles each way; one branch from its low end to its high end."""
    ends = [
        shooting_branch(
            case,
            parameter,
            state,
            period,
            to=to,
            points=points,
            step=1e-2,
            land=True,
            within=(low, high),
        )
        for to in (low, high)
    ]
    down, up = ends[0].rows()[::-1], ends[1].rows()
    rows = down + up[1:] if down else up  # each starts with the given cycle
    status = RESULTS.successful if all(e.status.success for e in ends) else RESULTS.partial
    message = f"towards {low:.8g}: {ends[0].message}; towards {high:.8g}: {ends[1].message}"
    return assemble_branch(case, parameter, None, rows, status, message)


def cycle_families(
    case: Case,
    parameter: str,
    low: float,
    high: float,
    *,
    points: int = 20,
    starts: int = 0,
    limit: float = 400.0,
    hopf: bool = True,
) -> CycleFamilies:
    """The equilibria of low … high in ``parameter``, the cycles of each Hopf point
    (:func:`hopf_family`; none without ``hopf``), with ``starts`` > 0 the cycles that runs
    from that many lattice starts end on at the case's value within ``limit`` s each
    (:func:`~._cycle_search.cycles_at`, by transients alone; the value must lie in the
    range), each continued across it
    (:func:`cycle_family`), and the period-2 orbits of each period doubling on all of
    them (:func:`~._cycle_doubling.doubled_branch`, continued within the range), each
    branch up to ``points`` cycles (module docstring)."""
    if starts > 0:
        _check_own_value(case, parameter, low, high)
    found = continuation(case, parameter, low, high)
    hopfs = [b for b in found.bifurcations if b.type == "hopf"] if hopf else []
    branches = [hopf_family(case, parameter, h, low=low, high=high, points=points) for h in hopfs]
    cycles, own = _own_cycles(case, parameter, (low, high), points, starts, limit)
    doublings = []
    for branch in [*branches, *own]:
        for value, kind in branch.crossings:
            if kind != "period-doubling":
                continue
            doubled = doubled_branch(branch, value, points=points, step=1e-2, within=(low, high))
            if doubled is not None:
                doublings.append(doubled)
    parts = [*branches, *own, *(d.branch for d in doublings)]
    ok = all(b.status.success for b in parts) and (cycles is None or cycles.status.success)
    status = RESULTS.successful if ok else RESULTS.partial
    return CycleFamilies(
        parameter, low, high, found, tuple(branches), tuple(doublings), status, own, cycles
    )


def _check_own_value(case: Case, parameter: str, low: float, high: float) -> None:
    """Raises ValueError where the case's value of ``parameter``, from which its cycles
    are continued, is outside low … high."""
    mu = case.continued_value(parameter)
    if not min(low, high) <= mu <= max(low, high):
        raise ValueError(
            f"the case's {parameter} = {mu:.8g} is outside {low:.8g} … {high:.8g}: the "
            "cycles its runs end on are continued from there"
        )


def _own_cycles(
    case: Case,
    parameter: str,
    within: tuple[float, float],
    points: int,
    starts: int,
    limit: float,
) -> tuple[CycleSet | None, tuple[CycleBranch, ...]]:
    """The cycles the runs from ``starts`` lattice starts end on (each up to ``limit``
    s), and their branches across ``within`` = (low, high) (none for ``starts`` = 0)."""
    low, high = within
    if starts <= 0:
        return None, ()
    found = cycles_at(case, starts=starts, limit=limit, window=0.0, nearby=())
    branches = []
    for orbit in found.cycles:
        assert orbit.state is not None
        branches.append(
            cycle_family(
                case,
                parameter,
                np.array(orbit.state),
                orbit.period,
                low=low,
                high=high,
                points=points,
            )
        )
    return found, tuple(branches)
