r"""Periodic steady states of a time-periodic layout: :func:`steady_states`, continued in
speed by :func:`continue_steady`.

Anisotropic bearings and transverse gravity make the rotating-frame equations depend on the
spin angle φ = ω t: the forcing has the period T = 2π/ω (π/ω for anisotropy alone, whose
states are also 2π/ω-periodic).  A steady state is then a periodic orbit of period T, the
fixed point y₀ = φ_T(y₀) (balls modulo whole turns) of the stroboscopic map; it is found by
shooting with the variational equations (:func:`~._orbit.shoot_orbit`, every component of
y₀ free, T fixed) and its Floquet multipliers are the eigenvalues of the monodromy matrix:
stable when all lie inside the unit circle (no trivial multiplier: the flow is not
autonomous).

Starts: each equilibrium of the autonomous counterpart (:func:`autonomous_counterpart`:
the mean stiffness on every bearing, no transverse gravity), which the steady state of a
weak forcing lies near; where shooting from one does not converge, the state after
``relax`` forcing periods of a run from it.  Then runs from a lattice of ball positions,
``relax`` periods each, for attractors no equilibrium is near.  Two steady states are one
when their states agree to 1e-6 (scaled, balls modulo whole turns).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._results import ReadOnlyArrays
from .._status import RESULTS
from ..case import Case
from ._cycles import ball_lattice_states
from ._orbit import PeriodicOrbit, floquet_label, shoot_orbit
from ._orbit_measures import measure_orbit
from ._profile import SpeedProfile
from ._setup import named_state, state_scales

__all__ = [
    "MAX_LATTICE_PERIODS",
    "MAX_RELAX",
    "MAX_STEADY_POINTS",
    "MAX_STEADY_STARTS",
    "SteadyBranch",
    "SteadySet",
    "SteadyState",
    "autonomous_counterpart",
    "check_steady",
    "continue_steady",
    "steady_states",
]

#: The most lattice runs of :func:`steady_states` (``starts``).
MAX_STEADY_STARTS = 1000
#: The most forcing periods a run relaxes for before shooting (``relax``): 10⁴ periods are
#: 2 s of simulated time at 30 000 rpm, 10 min at 10 rpm.
MAX_RELAX = 10_000
#: The most forcing periods of all lattice runs together (``starts × relax``): about a
#: minute of integration for a two-ball rotor (10⁴ periods a second), more with more balls.
MAX_LATTICE_PERIODS = 1_000_000
#: The most speeds of a :func:`continue_steady` branch (``points``).
MAX_STEADY_POINTS = 1000

_SAME = 1e-6
_SPEED = "operation.speed"
_PAST_THE_FOLD = 8  # the fewest points continued by arclength once a step in speed fails
_SHORTEST = 16  # a step in speed is halved down to 1/16 of the first, then arclength


def autonomous_counterpart(case: Case) -> Case:
    """``case`` with every anisotropic bearing given its mean stiffness and transverse
    gravity removed: the time-invariant system the forcing perturbs."""
    data = case.to_dict()
    for bearing in data.get("support", {}).get("bearing", []):
        if "stiffness_x" in bearing:
            bearing["stiffness"] = 0.5 * (bearing.pop("stiffness_x") + bearing.pop("stiffness_y"))
    if data.get("environment", {}).get("gravity_direction") == "transverse":
        del data["environment"]
    return Case.from_dict(data, source="the autonomous counterpart")


@dataclass(frozen=True, eq=False)
class SteadyState(ReadOnlyArrays):
    """A periodic steady state: one ``state`` y₀ at t ≡ 0 (mod T), the forcing ``period``
    T (s), the Floquet ``multipliers`` (largest modulus first), ``stability``, its measures
    over one period (largest and mean whirl, m; largest tilt, rad; each ball's mean drift
    rate, rad/s) and where it was found from (``source``)."""

    state: np.ndarray
    period: float
    multipliers: np.ndarray
    stability: str
    max_whirl: float
    mean_whirl: float
    max_tilt: float
    ball_drift_rates: np.ndarray
    source: str

    def to_dict(self, size: int) -> dict[str, Any]:
        return {
            "period": self.period,
            "floquet_multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
            "stability": self.stability,
            "max_whirl": self.max_whirl,
            "mean_whirl": self.mean_whirl,
            "max_tilt": self.max_tilt,
            "ball_drift_rates": [float(v) for v in self.ball_drift_rates],
            "state": named_state(size, np.asarray(self.state)),
            "from": self.source,
        }


@dataclass(frozen=True, eq=False)
class SteadySet:
    """The distinct periodic steady states of a time-periodic case, with a status."""

    case: Case
    states: tuple[SteadyState, ...]
    status: RESULTS
    message: str

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``ballbalancer steady``."""
        size = self.case.layout.size
        return {
            "steady_states": [s.to_dict(size) for s in self.states],
            "period": 2 * math.pi / self.case.operation.speed,
            "status": self.status.name,
            "message": self.message,
        }


def _steady(case: Case, orbit: PeriodicOrbit, source: str) -> SteadyState:
    measures = measure_orbit(case, orbit.state, orbit.period, orbit.turns)
    return SteadyState(
        orbit.state,
        orbit.period,
        orbit.multipliers,
        orbit.stability,
        measures.max_whirl,
        measures.mean_whirl,
        measures.max_tilt,
        measures.ball_drift_rates,
        source,
    )


def _relaxed(case: Case, y0: np.ndarray, periods: int) -> np.ndarray | None:
    """The state after ``periods`` forcing periods of a run from y0 (None if it fails)."""
    from ._simulate import simulate

    period = 2 * math.pi / case.operation.speed
    run = simulate(
        case,
        periods * period,
        initial=y0,
        profile=SpeedProfile.constant(case.operation.speed),
        samples=2,
    )
    return np.array(run.final_state) if run.status.success else None


def _same(case: Case, a: np.ndarray, b: np.ndarray) -> bool:
    size = case.layout.size
    gap = a - b
    gap[5:size] -= 2 * math.pi * np.round(gap[5:size] / (2 * math.pi))
    return bool(np.abs(gap / state_scales(case, case.operation.speed)).max() < _SAME)


def check_steady(starts: int, relax: int) -> None:
    """ValueError unless ``starts`` is a whole number from 0 to :data:`MAX_STEADY_STARTS`,
    ``relax`` one from 1 to :data:`MAX_RELAX` and their product at most
    :data:`MAX_LATTICE_PERIODS` (the settings of :func:`steady_states`; the messages name
    them ``steady starts`` and ``steady relax``)."""
    for name, value, low, high in (
        ("starts", starts, 0, MAX_STEADY_STARTS),
        ("relax", relax, 1, MAX_RELAX),
    ):
        whole = isinstance(value, int) and not isinstance(value, bool)
        if not (whole and low <= value <= high):
            what = " of forcing periods" if name == "relax" else ""
            raise ValueError(
                f"steady {name} = {value!r}: must be a whole number{what} from {low} to {high}"
            )
    if starts * relax > MAX_LATTICE_PERIODS:
        raise ValueError(
            f"steady starts × relax = {starts} × {relax} = {starts * relax} forcing periods "
            f"of lattice runs: at most {MAX_LATTICE_PERIODS} in all"
        )


def steady_states(
    case: Case,
    *,
    starts: int = 16,
    relax: int = 200,
    progress: Callable[[str], None] | None = None,
) -> SteadySet:
    """The periodic steady states of time-periodic ``case`` (module docstring): from the
    equilibria of its autonomous counterpart, then from ``starts`` lattice runs of
    ``relax`` forcing periods each (``starts=0``: none).

    Raises ValueError for an autonomous case (its steady states are equilibria) and for
    settings :func:`check_steady` refuses (``relax`` < 1, too many periods in all)."""
    from ..analysis import find_equilibria

    check_steady(starts, relax)
    if not case.layout.periodic:
        raise ValueError(
            "steady: this layout is autonomous (its steady states are equilibria); use "
            "equilibria, or give anisotropic bearings or transverse gravity"
        )
    say = progress or (lambda _line: None)
    period = 2 * math.pi / case.operation.speed
    size = 2 * case.layout.size
    found: list[SteadyState] = []
    failed = 0

    def keep(y0: np.ndarray, source: str) -> bool:
        orbit = shoot_orbit(case, y0, period)
        if orbit is None:
            return False
        if not any(_same(case, orbit.state, s.state) for s in found):
            found.append(_steady(case, orbit, source))
        return True

    say("equilibria of the autonomous counterpart")
    counterpart = find_equilibria(autonomous_counterpart(case))
    for k, equilibrium in enumerate(counterpart.equilibria, start=1):
        say(f"shooting from equilibrium #{k}")
        y0 = np.concatenate([equilibrium.coordinates, np.zeros(size // 2)])
        if keep(y0, f"equilibrium #{k}"):
            continue
        relaxed = _relaxed(case, y0, relax)
        if relaxed is None or not keep(relaxed, f"equilibrium #{k}, after {relax} periods"):
            failed += 1
    lattice = ball_lattice_states(case, starts) if starts else np.zeros((0, size))
    for k, y0 in enumerate(lattice, start=1):
        say(f"run {k} of {len(lattice)} from the lattice")
        relaxed = _relaxed(case, y0, relax)
        if relaxed is not None:
            keep(relaxed, f"lattice run {k}")
    status = RESULTS.partial if failed else RESULTS.successful
    message = (
        f"{len(found)} periodic steady states of period {period:.8g} s (2π/ω), from "
        f"{len(counterpart.equilibria)} equilibria of the autonomous counterpart and "
        f"{len(lattice)} lattice runs of {relax} periods"
        + (f"; shooting failed from {failed} equilibria" if failed else "")
    )
    return SteadySet(case, tuple(found), status, message)


@dataclass(frozen=True, eq=False)
class SteadyBranch(ReadOnlyArrays):
    """One steady state continued in speed: per point, the ``speeds`` (rad/s), ``states``
    (rows), ``max_whirl`` (m), ``multipliers`` (rows) and ``stability``; a status; and
    ``folds``, the speeds where the branch turned back (its samples there)."""

    speeds: np.ndarray
    states: np.ndarray
    max_whirl: np.ndarray
    multipliers: np.ndarray
    stability: tuple[str, ...]
    status: RESULTS
    message: str
    folds: tuple[float, ...] = ()


def continue_steady(case: Case, state: np.ndarray, *, to: float, points: int = 20) -> SteadyBranch:
    """The steady state through ``state`` (at the case's speed) continued in speed to
    ``to`` in ``points`` equal steps, each shot from the secant prediction of the last two.
    A step that fails is halved, and stays so, down to 1/16 of the first; then, from the
    last two states, the branch goes on by pseudo-arclength shooting
    (:func:`~._cycle_shooting.shooting_branch`, the period forced to 2π/ω), which passes a
    fold of the branch (the speed turns back) — for the points left, or until the speed
    passes ``to``.  ``partial`` where a step fails there
    too (the state lost).

    Raises ValueError unless ``points`` is a whole number from 2 to
    :data:`MAX_STEADY_POINTS` and ``to`` a finite speed > 0 rad/s."""
    whole = isinstance(points, int) and not isinstance(points, bool)
    if not (whole and 2 <= points <= MAX_STEADY_POINTS):
        raise ValueError(
            f"continue_steady points = {points!r}: must be a whole number from 2 to "
            f"{MAX_STEADY_POINTS}"
        )
    if not (math.isfinite(to) and to > 0):
        raise ValueError(f"continue_steady to = {to!r}: must be a finite speed > 0 rad/s")
    speeds: list[float] = []
    rows: list[PeriodicOrbit] = []
    whirls: list[float] = []
    natural = (to - case.operation.speed) / max(points - 1, 1)
    speed, step = case.operation.speed, natural
    guess = np.asarray(state, dtype=float)
    status, message = RESULTS.successful, ""
    while len(rows) < points:
        at = case.with_overrides({_SPEED: speed})
        orbit = shoot_orbit(at, guess, 2 * math.pi / speed)
        while orbit is None and rows and abs(step) > abs(natural) / _SHORTEST:
            step *= 0.5  # the halved step is kept: steps that fail near a fold stay short
            speed = speeds[-1] + step
            at = case.with_overrides({_SPEED: speed})
            guess = _predict(rows, speeds, speed)
            orbit = shoot_orbit(at, guess, 2 * math.pi / speed)
        if orbit is None and len(rows) >= 2:
            return _past_the_fold(case, rows, speeds, whirls, to, points, natural)
        if orbit is None:
            status = RESULTS.partial if rows else RESULTS.search_failed
            message = f"; shooting failed at {speed:.8g} rad/s"
            break
        rows.append(orbit)
        speeds.append(speed)
        whirls.append(measure_orbit(at, orbit.state, orbit.period, orbit.turns).max_whirl)
        if math.isclose(speed, to, rel_tol=1e-12) or (speed - to) * step >= 0:
            break
        speed = min(speed + step, to) if step > 0 else max(speed + step, to)
        guess = _predict(rows, speeds, speed)
    width = len(np.asarray(state))
    return SteadyBranch(
        np.array(speeds),
        np.array([r.state for r in rows]).reshape(len(rows), width),
        np.array(whirls),
        np.array([r.multipliers for r in rows]).reshape(len(rows), width),
        tuple(r.stability for r in rows),
        status,
        f"{len(rows)} steady states from {case.operation.speed:.8g} to {to:.8g} rad/s" + message,
    )


def _past_the_fold(
    case: Case,
    rows: list[PeriodicOrbit],
    speeds: list[float],
    whirls: list[float],
    to: float,
    points: int,
    step: float,
) -> SteadyBranch:
    """The branch of ``rows`` (natural steps in speed that failed past the last) continued
    by pseudo-arclength shooting from its last two states, for the points left."""
    from ._cycle_shooting import shooting_branch

    at = case.with_overrides({_SPEED: speeds[-1]})
    before = (np.array(rows[-2].state), 2 * math.pi / speeds[-2], speeds[-2])
    arc = shooting_branch(
        at,
        _SPEED,
        np.array(rows[-1].state),
        2 * math.pi / speeds[-1],
        to=to,
        points=max(points - len(rows), _PAST_THE_FOLD) + 1,
        step=abs(step) / max(speeds[-1], 1.0),
        land=True,
        before=before,
    )
    width = 2 * case.layout.size
    natural = len(rows)
    found = [
        (float(arc.values[k]), arc.states[k], float(arc.max_whirl[k]), arc.multipliers[k])
        for k in range(1, len(arc.values))  # its first is the last natural point
    ]
    all_speeds = np.array(speeds + [f[0] for f in found])
    signs = np.sign(np.diff(all_speeds))
    moving = np.flatnonzero(signs)  # (equal speeds neither turn nor go on)
    turns = [int(b) for a, b in zip(moving, moving[1:], strict=False) if signs[a] != signs[b]]
    folds = "".join(f"; a fold at {all_speeds[k]:.8g} rad/s (the speed turned back)" for k in turns)
    return SteadyBranch(
        all_speeds,
        np.array([r.state for r in rows] + [f[1] for f in found]).reshape(-1, width),
        np.array(whirls + [f[2] for f in found]),
        np.array([r.multipliers for r in rows] + [f[3] for f in found]).reshape(-1, width),
        tuple(r.stability for r in rows)
        + tuple(floquet_label(f[3], autonomous=False) for f in found),
        arc.status if arc.status != RESULTS.search_failed else RESULTS.partial,
        f"{len(all_speeds)} steady states from {case.operation.speed:.8g} rad/s: {natural} by "
        f"steps in speed, then {len(found)} by pseudo-arclength to {all_speeds[-1]:.8g} "
        f"rad/s{folds}",
        tuple(float(all_speeds[k]) for k in turns),
    )


def _predict(rows: list[PeriodicOrbit], speeds: list[float], speed: float) -> np.ndarray:
    """The secant prediction of the state at ``speed`` from the last two points."""
    if len(rows) < 2:
        return np.array(rows[-1].state)
    share = (speed - speeds[-1]) / (speeds[-1] - speeds[-2])
    return np.array(rows[-1].state) + share * (np.array(rows[-1].state) - rows[-2].state)
