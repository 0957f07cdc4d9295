r"""Balancer design for a speed band: :func:`design`.

The designer varies registry parameters — continuous ones between bounds (a ball mass, a
track radius, a damping) and whole numbers (the balls per plane) — and asks for the design
that keeps the rotor quietest over a band of speeds, or the lightest one that still balances
it there.  At the band's first speed every stable equilibrium of the design is found
(:func:`find_equilibria`); from speed to speed they are followed by Newton
(:func:`follow_equilibrium`), and searched for again wherever none of them stays stable.
At each speed the least whirl of a stable one is kept (the worst whirl of the rotor axis
over the balance stations, as ``Equilibrium.balanced`` measures it).  Following is exact for
the states it follows; a stable state born inside the band while a followed one stays
stable is not seen (it could only lower the whirl).

* **Constraint:** at every band speed a stable state whirls at most ``limit`` (default 5 %
  of ε, the ``balanced`` rule); the design must build (the balls fit on their track); and,
  optionally, P(balanced) ≥ ``min_p_balanced`` at every band speed
  (:func:`~ballbalancer.transient.basin_estimate`, with ``basin_samples`` runs).
* **Objective:** the worst over the band of that least whirl (``"whirl"``), of the tilt of
  the same state (``"tilt"``), or the total ball mass Σ n m_b (``"mass"``).

SciPy's ``differential_evolution`` (Storn & Price, J. Global Optim. 11 (1997) 341–359) with
``integrality`` for the whole numbers and the constraint as a ``NonlinearConstraint``
(Lampinen's feasibility rules) searches the box; every design it evaluates is kept, and the
feasible ones give the Pareto front of total ball mass against worst whirl.  With ``"mass"``
the optimum lies on the constraint's boundary, which the population approaches from the
feasible side; a bisection on the line from it to the best infeasible design then places it
on the boundary to ``1e-4`` of the box.

At θ = 0 a stable balanced state exists above the critical speed iff the balls can cancel
the unbalance, n m_b R ≥ m ε: the lightest design is m_b = m ε/(n R) (``tests/test_design.py``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._status import RESULTS
from ..case import Case, CaseError, parameter
from ._contact import has_contact
from ._equilibria import find_equilibria, follow_equilibrium, station_whirl, tilt_angle

__all__ = [
    "OBJECTIVES",
    "DesignCost",
    "DesignPoint",
    "DesignResult",
    "DesignVariable",
    "check_design",
    "design",
    "design_cost",
]

#: What a design minimises.
OBJECTIVES = ("whirl", "tilt", "mass")
_NO_STATE = 1e3  # constraint value per band speed without a stable state
_NOT_BUILT = 1e6  # constraint value of a design that does not build
_SPEED = "operation.speed"  # set by the band, never a design variable


@dataclass(frozen=True)
class DesignVariable:
    """A registry ``key`` varied from ``low`` to ``high`` (SI), a whole number if
    ``integer``."""

    key: str
    low: float
    high: float
    integer: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise ValueError(
                f"design variable {self.key}: need low < high, got {self.low}…{self.high}"
            )


@dataclass(frozen=True, eq=False)
class DesignPoint:
    """One evaluated design: its ``values`` (registry key → SI), its total ball mass (kg),
    worst whirl (m) and tilt (rad) over the band (inf where some speed has no stable
    state), the constraint value (≤ 0: feasible) and whether it is ``feasible``."""

    values: dict[str, float]
    ball_mass: float
    whirl: float
    tilt: float
    constraint: float

    @property
    def feasible(self) -> bool:
        return self.constraint <= 0.0

    def to_dict(self) -> dict[str, Any]:
        return {
            "values": dict(self.values),
            "ball_mass": self.ball_mass,
            "worst_whirl": _finite(self.whirl),
            "worst_tilt": _finite(self.tilt),
            "feasible": self.feasible,
        }


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


@dataclass(frozen=True, eq=False)
class DesignResult:
    """The best design (None if none is feasible), its objective value, the Pareto front
    (total ball mass against worst whirl, of the feasible designs evaluated), how many
    designs were evaluated, and a status."""

    case: Case
    variables: tuple[DesignVariable, ...]
    band: np.ndarray
    objective_name: str
    best: DesignPoint | None
    objective: float
    pareto: tuple[DesignPoint, ...]
    evaluations: int
    status: RESULTS
    message: str

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``ballbalancer design`` (SI)."""
        return {
            "best": None if self.best is None else dict(self.best.values),
            "objective": _finite(self.objective),
            "objective_name": self.objective_name,
            "best_point": None if self.best is None else self.best.to_dict(),
            "pareto": [p.to_dict() for p in self.pareto],
            "band": [float(v) for v in self.band],
            "evaluations": self.evaluations,
            "status": self.status.name,
            "message": self.message,
        }


class _Evaluator:
    """Builds and measures designs, remembering each (the optimiser asks twice: for the
    objective and for the constraint)."""

    def __init__(
        self,
        case: Case,
        variables: Sequence[DesignVariable],
        band: np.ndarray,
        limit: float,
        min_p_balanced: float | None,
        basin_samples: int,
    ) -> None:
        self.case, self.variables, self.band, self.limit = case, tuple(variables), band, limit
        self.min_p, self.samples = min_p_balanced, basin_samples
        self.points: dict[tuple[float, ...], DesignPoint] = {}

    def values(self, x: np.ndarray) -> dict[str, float]:
        return {
            v.key: int(round(value)) if v.integer else float(value)
            for v, value in zip(self.variables, x, strict=True)
        }

    def __call__(self, x: np.ndarray) -> DesignPoint:
        values = self.values(x)
        key = tuple(values.values())
        if key not in self.points:
            self.points[key] = self._measure(values)
        return self.points[key]

    def _measure(self, values: dict[str, float]) -> DesignPoint:
        overrides = {
            k: int(v) if var.integer else v
            for (k, v), var in zip(values.items(), self.variables, strict=True)
        }
        try:
            built = self.case.with_overrides(overrides)
        except (CaseError, ValueError):
            return DesignPoint(values, math.nan, math.inf, math.inf, _NOT_BUILT)
        mass = sum(plane.balls * plane.ball_mass for plane in built.planes)
        whirls, tilts, missing = [], [], 0
        states: list[np.ndarray] = []
        for speed in self.band:
            at = built.at_speed(float(speed))
            states = _stable_states(at, states)
            if not states:
                missing += 1
                continue
            best = min(states, key=lambda q: station_whirl(at, q))
            whirls.append(station_whirl(at, best))
            tilts.append(tilt_angle(best))
        if missing:
            return DesignPoint(values, mass, math.inf, math.inf, _NO_STATE * missing)
        whirl, tilt = max(whirls), max(tilts)
        constraint = (whirl - self.limit) / self.limit
        if constraint <= 0 and self.min_p is not None:
            constraint = max(constraint, self._basin_shortfall(built))
        return DesignPoint(values, mass, whirl, tilt, constraint)

    def _basin_shortfall(self, built: Case) -> float:
        """(p − least P(balanced) over the band) / p: ≤ 0 where every speed balances often
        enough."""
        from ..transient import BasinOptions, basin_estimate

        assert self.min_p is not None
        options = BasinOptions(samples=self.samples)
        least = min(basin_estimate(built.at_speed(float(s)), options).p_balanced for s in self.band)
        return (self.min_p - least) / self.min_p


@dataclass(frozen=True)
class DesignCost:
    """What a :func:`design` run may cost: ``each`` s to evaluate the box's middle design
    (timed after a first evaluation, which compiles), ``designs`` at most (popsize · D ·
    (maxiter + 1): differential evolution stops sooner when its population converges), and
    ``seconds`` = each · designs / workers, an upper bound."""

    each: float
    designs: int
    seconds: float


def check_design(case: Case, variables: Sequence[DesignVariable], seed: int = 0) -> None:
    """ValueError unless ``variables`` are at least one, each key once, none of them
    ``operation.speed`` (the band sets the speed of every design), each a whole number
    where the registry counts (balls), with both ends values the case can take, and
    ``seed`` a whole number from 0 to 2³² − 1 (SciPy's seeds)."""
    if not variables:
        raise ValueError("design: give at least one variable to vary")
    keys = [v.key for v in variables]
    for key in keys:
        if keys.count(key) > 1:
            raise ValueError(f"design variable {key}: varied twice; give each key once")
    for v in variables:
        if v.key == _SPEED:
            raise ValueError(
                f"design variable {v.key} = {v.low!r}:{v.high!r}: the speed band (band) sets "
                "the speed of every design, so it cannot be varied; vary another parameter"
            )
        if parameter(v.key).kind == "count" and not v.integer:
            raise ValueError(f"design variable {v.key}: a whole number; vary it as A..B")
        for end in (v.low, v.high):
            value: float | int = int(end) if v.integer else end
            try:
                case.with_overrides({v.key: value})
            except (CaseError, ValueError) as exc:
                raise ValueError(f"design variable {v.key} = {value!r}: {exc}") from None
    if not (isinstance(seed, int) and 0 <= seed < 2**32):
        raise ValueError(f"design seed {seed!r}: must be a whole number from 0 to 2**32 - 1")


def design_cost(
    case: Case,
    variables: Sequence[DesignVariable],
    band: Sequence[float] | np.ndarray,
    *,
    limit: float | None = None,
    min_p_balanced: float | None = None,
    basin_samples: int = 32,
    maxiter: int = 40,
    popsize: int = 10,
    workers: int | None = None,
) -> DesignCost:
    """The cost of ``design(case, variables, band, …)`` with these settings (see
    :class:`DesignCost`), from one design timed at the middle of the box."""
    import time

    check_design(case, variables)
    bound = 0.05 * case.rotor.eccentricity if limit is None else float(limit)
    middle = np.array([0.5 * (v.low + v.high) for v in variables])
    speeds = np.asarray(band, dtype=float)
    _Evaluator(case, variables, speeds, bound, min_p_balanced, basin_samples)(middle)
    fresh = _Evaluator(case, variables, speeds, bound, min_p_balanced, basin_samples)
    started = time.perf_counter()
    fresh(middle)
    each = time.perf_counter() - started
    designs = popsize * len(variables) * (maxiter + 1)
    return DesignCost(each, designs, each * designs / max(workers or 1, 1))


def _stable_states(case: Case, previous: list[np.ndarray]) -> list[np.ndarray]:
    """The stable equilibria of ``case`` the band's whirl is taken over: those of the last
    speed (``previous``) followed here by Newton (:func:`follow_equilibrium`) while they stay
    stable; a full :func:`find_equilibria` at the band's first speed, wherever none of them
    stays stable, and for balls in contact."""
    if previous and not has_contact(case):
        followed = [follow_equilibrium(case, q) for q in previous]
        kept = [f[0] for f in followed if f is not None and f[1].label == "stable"]
        if kept:
            return kept
    found = find_equilibria(case).equilibria
    return [np.array(e.coordinates) for e in found if e.stability.label == "stable"]


def _pareto(points: Sequence[DesignPoint]) -> tuple[DesignPoint, ...]:
    """The feasible designs no other feasible design beats in both total ball mass and
    worst whirl, by increasing mass."""
    feasible = sorted((p for p in points if p.feasible), key=lambda p: (p.ball_mass, p.whirl))
    front: list[DesignPoint] = []
    for point in feasible:
        if not front or point.whirl < front[-1].whirl:
            front.append(point)
    return tuple(front)


def design(
    case: Case,
    variables: Sequence[DesignVariable],
    band: Sequence[float] | np.ndarray,
    *,
    objective: str = "whirl",
    limit: float | None = None,
    min_p_balanced: float | None = None,
    basin_samples: int = 32,
    seed: int = 0,
    maxiter: int = 40,
    popsize: int = 10,
    workers: int | None = None,
    progress: Callable[[int], None] | None = None,
) -> DesignResult:
    """The best design of ``case`` over the ``band`` speeds (rad/s), varying ``variables``
    (module docstring).  ``limit``: the largest whirl a balanced state may have (m; default
    5 % of ε).  ``workers`` > 1 threads evaluate each generation's designs side by side
    (the compiled equilibrium search releases the GIL), with SciPy's deferred updating,
    which converges differently: the default is one, with immediate updating.
    ``progress(evaluations)`` is called after each generation."""
    from concurrent.futures import ThreadPoolExecutor

    from scipy.optimize import NonlinearConstraint, differential_evolution

    if objective not in OBJECTIVES:
        raise ValueError(f"objective {objective!r}: must be one of {', '.join(OBJECTIVES)}")
    check_design(case, variables, seed)
    speeds = np.asarray(band, dtype=float)
    bound = 0.05 * case.rotor.eccentricity if limit is None else float(limit)
    if not bound > 0:
        raise ValueError(f"limit = {limit!r} m: must be > 0 (the rotor's ε is 0: give a limit)")
    evaluate = _Evaluator(case, variables, speeds, bound, min_p_balanced, basin_samples)

    def cost(x: np.ndarray) -> float:
        point = evaluate(x)
        if objective == "mass":
            return point.ball_mass if math.isfinite(point.ball_mass) else 1e30
        value = point.whirl if objective == "whirl" else point.tilt
        return value if math.isfinite(value) else 1e30

    def report(*_: Any) -> None:
        if progress is not None:
            progress(len(evaluate.points))

    settings: dict[str, Any] = {
        "integrality": [v.integer for v in variables],
        "constraints": NonlinearConstraint(lambda x: evaluate(x).constraint, -np.inf, 0.0),
        "seed": seed,
        "maxiter": maxiter,
        "popsize": popsize,
        "polish": False,
        "callback": report,
    }
    bounds = [(v.low, v.high) for v in variables]
    if workers is None or workers <= 1:
        found = differential_evolution(cost, bounds, **settings)
    else:  # a generation at a time ("deferred"): its designs evaluated side by side
        with ThreadPoolExecutor(max_workers=workers) as pool:
            found = differential_evolution(
                cost, bounds, workers=pool.map, updating="deferred", **settings
            )
    best = evaluate(found.x)
    if objective == "mass" and best.feasible:
        best = _to_the_boundary(evaluate, variables, found.x, list(evaluate.points.values()))
    points = list(evaluate.points.values())
    if not best.feasible:
        return DesignResult(
            case,
            tuple(variables),
            speeds,
            objective,
            None,
            math.inf,
            _pareto(points),
            len(points),
            RESULTS.search_failed,
            f"no design in the box keeps a stable state within {bound:.3g} m at every speed",
        )
    value = {"mass": best.ball_mass, "whirl": best.whirl, "tilt": best.tilt}[objective]
    message = (
        f"{len(points)} designs evaluated over {len(speeds)} speeds; best {objective} "
        f"{value:.6g} ({'kg' if objective == 'mass' else 'm' if objective == 'whirl' else 'rad'})"
    )
    return DesignResult(
        case,
        tuple(variables),
        speeds,
        objective,
        best,
        value,
        _pareto(points),
        len(points),
        RESULTS.successful,
        message,
    )


def _to_the_boundary(
    evaluate: _Evaluator,
    variables: Sequence[DesignVariable],
    x: np.ndarray,
    points: list[DesignPoint],
) -> DesignPoint:
    """The lightest design, moved onto the constraint's boundary: bisection on the line
    from the feasible ``x`` to the lightest infeasible design evaluated with the same whole
    numbers (to 1e-4 of the box)."""
    best = evaluate(x)
    same = [
        p
        for p in points
        if not p.feasible
        and math.isfinite(p.ball_mass)
        and p.ball_mass < best.ball_mass
        and all(p.values[v.key] == best.values[v.key] for v in variables if v.integer)
    ]
    if not same:
        return best
    target = max(same, key=lambda p: p.ball_mass)  # the heaviest of the too-light ones
    inside = np.array([best.values[v.key] for v in variables])
    outside = np.array([target.values[v.key] for v in variables])
    span = max(float(np.max(np.abs(outside - inside) / [v.high - v.low for v in variables])), 0)
    while span > 1e-4:
        middle = 0.5 * (inside + outside)
        if evaluate(middle).feasible:
            inside = middle
        else:
            outside = middle
        span *= 0.5
    return evaluate(inside)
