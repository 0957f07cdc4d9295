r"""A periodic orbit continued in a registry parameter by shooting: :func:`shooting_branch`.

The unknowns are x = (y₀/s, T/T₀, μ/μ̂) (μ̂ = |μ₀|: :func:`~._cycle_branch.parameter_scale`);
the equations are the scaled shooting residual (φ_T(y₀; μ) − y₀ − 2π k)/s, the Poincaré
phase condition ⟨F(y_k), y₀ − y_k⟩ = 0 anchored on the last cycle y_k, and the
pseudo-arclength step ⟨t, x − x_k⟩ = Δs along the secant t of the last two cycles (Keller
1977; the shooting form of Doedel, Keller & Kernévez, Int. J. Bifurcation Chaos 1 (1991)
493, §4).  The flow is :class:`~._orbit.OrbitFlow`'s Radau map; Newton's matrix, formed
at every iterate, is exact in y₀ (its monodromy matrix Φ), F(y(T)) in T, and ∂y(T)/∂μ from
differences of the field at each step carried by the steps' exact Jacobians.  Each cycle
is checked by the DOP853 flow (:meth:`~._orbit.OrbitFlow.closure`, whose 401 samples give
its max whirl) and by its trivial multiplier (:func:`~._orbit.checked_solution`), and the
Radau steps halved where a check fails.  The multipliers of each cycle are the
eigenvalues of Φ at the converged cycle, so the branch passes folds of cycles (μ turning)
and reports them, with the crossings of the unit circle
(:func:`~._cycle_branch.assemble_branch`).  With ``land`` the last cycle is
solved at μ = ``to`` exactly, once the branch has passed it.

A time-periodic layout (anisotropic bearings, transverse gravity) continued in the speed ω
has its period forced, T = 2π/ω: the phase condition is then replaced by T·ω = 2π (as
T/T₀ − 2π/(ω T₀) = 0), so the same corrector and predictor pass the folds of its periodic
steady states (:func:`~._steady.continue_steady`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._status import RESULTS
from ..case import PARAMETERS, Case
from ._cycle_branch import CycleBranch, CycleRow, assemble_branch, parameter_scale
from ._orbit import OrbitFlow, checked_solution, chord_newton
from ._orbit_measures import orbit_measures

__all__ = ["Shooting", "shooting_branch"]

_TOLERANCE = 1e-10  # the scaled shooting residual of every cycle
_NEWTON = 8
_HALVINGS = 4
#: A branch whose arclength steps fall below this share of the first ends (``partial``):
#: it crawls, as single shooting does towards a homoclinic orbit.
_SMALLEST_STEP = 1e-3
_DIFFERENCE = 1e-6  # ∂φ/∂μ: central difference step, relative to μ̂


@dataclass
class _Cycle:
    """A converged cycle: its unknowns ``x``, Φ(T) and its eigenvalues (largest modulus
    first), each ball's turns and the residual, with the blocks of Newton's matrix there
    (Φ's, F(y(T))'s and ∂φ/∂μ's columns, scaled) for the next cycle's corrector."""

    x: np.ndarray
    phi: np.ndarray
    multipliers: np.ndarray
    turns: np.ndarray
    residual: float
    blocks: np.ndarray
    max_whirl: float


class Shooting:
    """A branch's shooting problem for cycles of about ``period`` in ``key``: the scaled
    unknowns x = (y₀/s, T/T₀, μ/μ̂) (:meth:`pack`, :meth:`unpack`), the Radau flow and
    Newton's corrector (:meth:`correct`: the module docstring's equations, the last row
    any linear condition on x)."""

    def __init__(self, case: Case, key: str, period: float) -> None:
        self.flow = OrbitFlow(case, key, method="radau", period=period)
        self.key = key
        self.forced = case.layout.periodic
        if self.forced and key != "operation.speed":
            raise ValueError(f"a time-periodic case is continued in operation.speed, not {key}")
        self.mu_scale = parameter_scale(float(self.flow.params[self.flow.index]))
        self.period0 = float(period)
        self.width = 2 * self.flow.size

    def pack(self, y: np.ndarray, period: float, mu: float) -> np.ndarray:
        return np.concatenate([y / self.flow.scale, [period / self.period0, mu / self.mu_scale]])

    def unpack(self, x: np.ndarray) -> tuple[np.ndarray, float, float]:
        w = self.width
        return x[:w] * self.flow.scale, float(x[w] * self.period0), float(x[w + 1] * self.mu_scale)

    def correct(
        self,
        x: np.ndarray,
        anchor: np.ndarray,
        row: np.ndarray,
        target: float,
        blocks: np.ndarray | None = None,
    ) -> _Cycle | None:
        """Newton from ``x`` on the shooting residual, the phase condition at ``anchor``
        (a cycle's x) and the last row ``row``·x = ``target`` (a fixed μ, or the
        arclength step); None if it does not converge, or if no Radau mesh passes the
        DOP853 check.  Newton's first matrix is formed from ``blocks`` (a nearby cycle's,
        :class:`_Cycle`), the later ones afresh at each iterate (a DOP853 flow keeps one
        with Broyden's updates, :func:`~._orbit.chord_newton`).  A cycle is accepted only
        on the residual of an iterate whose Φ it keeps."""
        phase = self._phase(anchor)
        jac = None
        if blocks is not None and not self.flow.cheap_monodromy:  # else Newton forms its own
            jac = self._matrix(blocks, self._phase(x, phase), row)
        known = None if blocks is None else blocks[:, self.width + 1]

        flow = self.flow

        def evaluate(x: np.ndarray, fresh: bool) -> tuple[np.ndarray, tuple[Any, ...]]:
            y, period, mu = self.unpack(x)
            if not (period > 0 and math.isfinite(period) and np.all(np.isfinite(x))):
                raise FloatingPointError("the iterate left the domain")
            change = None
            if fresh and flow.cheap_monodromy:
                end, phi, change = flow.sensitivities(y, period, mu, self._step)
            elif fresh:
                end, phi = flow.variational(y, period, mu)
            else:
                end, phi = flow.end(y, period, mu), None
            value, turns = self._value(x, y, end, anchor, phase, row, target)
            return value, (end, phi, turns, change)

        def matrix(x: np.ndarray, data: tuple[Any, ...]) -> np.ndarray:
            nonlocal known
            blocks = self._blocks(data[1], data[0], *self.unpack(x), self._mu_column(data[3]))
            known = blocks[:, self.width + 1]
            return self._matrix(blocks, self._phase(x, phase), row)

        def solve(x: np.ndarray, share: float) -> tuple[np.ndarray, np.ndarray, Any] | None:
            newton, tolerance = flow.cheap_monodromy, share * _TOLERANCE
            return chord_newton(
                x, evaluate, matrix, np.linalg.solve, tolerance, _NEWTON, jac, newton
            )

        checked = checked_solution(flow, solve, x, self.unpack, not self.forced)
        if checked is None:
            return None
        x, value, (end, phi, turns, change) = checked.found
        times, states = checked.times, checked.states
        if checked.well_inside:
            flow.coarsen()  # the next cycle's mesh: fewer steps where these pass well
        if flow.adapted:  # the next cycle's mesh, along this one
            flow.adapt(times, states)
        mu_column = known if change is None else self._mu_column(change)
        blocks = self._blocks(phi, end, *self.unpack(x), mu_column)
        whirl = orbit_measures(times, states, times[-1], turns).max_whirl
        residual = float(np.abs(value[: self.width]).max())
        return _Cycle(x, phi, checked.multipliers, turns, residual, blocks, whirl)

    def solve_at(self, state: np.ndarray, period: float, mu: float) -> _Cycle | None:
        """The cycle at the fixed parameter value ``mu``, by Newton from (``state``,
        ``period``) (:meth:`correct`); None if it does not converge."""
        x = self.pack(np.asarray(state, dtype=float), period, mu)
        return self.correct(x, x, _fixed_mu(self.width), x[self.width + 1])

    @property
    def _step(self) -> float:
        """The difference step in μ of ∂φ/∂μ."""
        return _DIFFERENCE * self.mu_scale

    def _mu_column(self, change: np.ndarray | None) -> np.ndarray | None:
        """μ̂ ∂φ/∂μ / s from the flow's ∂y(T)/∂μ, or None."""
        return None if change is None else self.mu_scale * change / self.flow.scale

    def _value(
        self,
        x: np.ndarray,
        y: np.ndarray,
        end: np.ndarray,
        anchor: np.ndarray,
        phase: np.ndarray,
        row: np.ndarray,
        target: float,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The residual (scaled gap, second condition, last row) and each ball's turns."""
        gap, turns = self.flow.winding(y, end)
        extra = [self._condition(x, anchor, phase), row @ x - target]
        return np.concatenate([gap, extra]), turns

    def _phase(self, x: np.ndarray, anchor_row: np.ndarray | None = None) -> np.ndarray:
        """The row of the second condition's Jacobian at x: the Poincaré phase row
        ⟨F(y_k)⟩ at the anchor x (autonomous; ``anchor_row``, once made, is kept), or
        ∂/∂x of T/T₀ − 2π/(μ T₀) (forced: T·ω = 2π)."""
        w = self.width
        if self.forced:
            row = np.zeros(w + 2)
            row[w] = 1.0
            row[w + 1] = 2 * math.pi / (self.mu_scale * self.period0 * x[w + 1] ** 2)
            return row
        if anchor_row is not None:
            return anchor_row
        y_k, _, mu_k = self.unpack(x)
        field = self.flow.field(y_k, mu_k) / self.flow.scale
        return np.concatenate([field / max(float(np.linalg.norm(field)), 1e-300), [0.0, 0.0]])

    def _condition(self, x: np.ndarray, anchor: np.ndarray, phase: np.ndarray) -> float:
        """The second condition's value: ⟨phase, x − anchor⟩, or T/T₀ − 2π/(μ T₀)."""
        if self.forced:
            w = self.width
            return float(x[w] - 2 * math.pi / (self.mu_scale * x[w + 1]) / self.period0)
        return float(phase @ (x - anchor))

    def _blocks(
        self,
        phi: np.ndarray,
        end: np.ndarray,
        y: np.ndarray,
        period: float,
        mu: float,
        mu_column: np.ndarray | None = None,
    ) -> np.ndarray:
        """The first w rows of Newton's matrix: [S⁻¹(Φ − I)S, T₀F(y(T))/s, μ̂ ∂φ/∂μ / s],
        ∂φ/∂μ by a central difference of the flow, or ``mu_column`` where given (a nearby
        iterate's, for the next cycle's first steps: a corrector that then converges
        slowly forms its matrix afresh)."""
        flow, w = self.flow, self.width
        blocks = np.empty((w, w + 2))
        blocks[:, :w] = (phi - np.eye(w)) * flow.scale[None, :] / flow.scale[:, None]
        blocks[:, w] = self.period0 * flow.field(end, mu) / flow.scale
        if mu_column is None:
            step = self._step
            change = flow.end(y, period, mu + step) - flow.end(y, period, mu - step)
            mu_column = self.mu_scale * change / (2 * step) / flow.scale
        blocks[:, w + 1] = mu_column
        return blocks

    @staticmethod
    def _matrix(blocks: np.ndarray, phase: np.ndarray, row: np.ndarray) -> np.ndarray:
        """Newton's matrix: ``blocks`` over the second condition's row and the last row."""
        return np.vstack([blocks, phase, row])

    def row(self, cycle: _Cycle) -> CycleRow:
        y, period, mu = self.unpack(cycle.x)
        return CycleRow(mu, 0.0, period, cycle.max_whirl, y, cycle.multipliers)


def shooting_branch(
    case: Case,
    parameter: str,
    state: np.ndarray,
    period: float,
    *,
    to: float,
    points: int = 40,
    step: float = 5e-3,
    land: bool = False,
    before: tuple[np.ndarray, float, float] | None = None,
    max_period: float = math.inf,
    within: tuple[float, float] | None = None,
) -> CycleBranch:
    """The branch of periodic orbits through (``state``, ``period``) at the case's value of
    ``parameter``, continued by shooting for up to ``points`` cycles with arclength steps
    from ``step`` (scaled; module docstring), until μ passes ``to``.  The first step is a
    natural step towards ``to``; with ``before`` = (state, period, μ) of an earlier cycle of
    the same branch, the secant from it instead (the branch keeps its own direction, and may
    pass folds on its way to ``to``).  With a finite ``max_period`` the branch ends where
    the period passes it, or where the branch is seen to tend to a homoclinic orbit short
    of ``to`` (:func:`_homoclinic_limit`); there the period grows without bound.  The
    branch also ends where μ would leave the registry's range for ``parameter``, or
    ``within`` = (low, high) if given (a branch that turns at a fold and runs to the
    other end).  The status is ``partial`` where a step failed, or its steps fell below a
    thousandth of ``step`` (the branch crawls, as towards a homoclinic orbit)."""
    shooting = Shooting(case, parameter, period)
    w = shooting.width
    mu0 = float(shooting.flow.params[shooting.flow.index])
    start = shooting.pack(np.asarray(state, dtype=float), period, mu0)
    first = shooting.correct(start, start, _fixed_mu(w), start[w + 1])
    if first is None:
        message = "shooting did not converge on the given orbit"
        return assemble_branch(case, parameter, None, [], RESULTS.search_failed, message)
    history = [first.x]
    if before is not None:
        history.insert(0, shooting.pack(np.asarray(before[0], dtype=float), *before[1:]))
    cycles = [first]
    direction = 1.0 if to >= mu0 else -1.0
    target = to / shooting.mu_scale
    status, message, size = RESULTS.successful, "", step
    while len(cycles) < points and first.x[w + 1] != target:
        last = history[-1]
        at_mu = f"{parameter} = {last[w + 1] * shooting.mu_scale:.8g}"
        if size < _SMALLEST_STEP * step:
            status = RESULTS.partial
            message = f"; the steps fell below {_SMALLEST_STEP:g} of the first at {at_mu}"
            message += _ending(shooting, cycles)
            break
        trial, size = _stepped(shooting, history, size, direction, cycles[-1].blocks)
        if trial is None:
            status = RESULTS.partial
            message = f"; the steps failed at {at_mu}" + _ending(shooting, cycles)
            break
        if (trial.x[w + 1] - target) * (last[w + 1] - target) <= 0:  # passed ``to``
            if land:
                share = (target - last[w + 1]) / (trial.x[w + 1] - last[w + 1])
                guess = last + share * (trial.x - last)
                landed = shooting.correct(guess, last, _fixed_mu(w), target, trial.blocks)
                trial = landed if landed is not None else trial
            if _outside(shooting, trial, within) is None:
                cycles.append(trial)
            break
        left = _outside(shooting, trial, within)
        if left is not None:
            message = f"; the branch leaves {left} after {at_mu}"
            break
        cycles.append(trial)
        history.append(trial.x)
        size = min(size * 1.3, 4 * step)
        message = _period_end(shooting, cycles, max_period, to)
        if message:
            break
    rows = [shooting.row(c) for c in cycles]
    summary = f"{len(rows)} cycles continued by shooting from {parameter} = {mu0:.8g}" + message
    return assemble_branch(case, parameter, None, rows, status, summary)


def _stepped(
    shooting: Shooting,
    history: list[np.ndarray],
    size: float,
    direction: float,
    blocks: np.ndarray,
) -> tuple[_Cycle | None, float]:
    """The next cycle from an arclength step of ``size``, halved up to :data:`_HALVINGS`
    times where it fails (:func:`_advance`), and the size it took."""
    for _ in range(_HALVINGS + 1):
        trial = _advance(shooting, history, size, direction, blocks)
        if trial is not None:
            return trial, size
        size *= 0.5
    return None, size


def _outside(shooting: Shooting, cycle: _Cycle, within: tuple[float, float] | None) -> str | None:
    """The range a cycle's μ is outside of, said as the message does: the registry's for
    the parameter, or ``within``; None inside both."""
    key, mu = shooting.key, float(cycle.x[shooting.width + 1] * shooting.mu_scale)
    entry = PARAMETERS[key]
    if not entry.bounds.contains(mu):
        return f"{key}'s range ({entry.bounds.describe(entry.unit)})"
    if within is not None and not min(within) <= mu <= max(within):
        return f"{key} = {min(within):.8g} … {max(within):.8g}"
    return None


def _period_end(shooting: Shooting, cycles: list[_Cycle], max_period: float, to: float) -> str:
    """Why a branch with a finite ``max_period`` ends after its last cycle: the period
    passed it, or the cycles tend to a homoclinic orbit well short of ``to``; "" if
    neither."""
    if not math.isfinite(max_period):
        return ""
    w, key = shooting.width, shooting.key
    period = cycles[-1].x[w] * shooting.period0
    mu = float(cycles[-1].x[w + 1] * shooting.mu_scale)
    if period > max_period:
        return (
            f"; the period passed {max_period:.4g} s at {key} = {mu:.8g} "
            f"(towards a homoclinic orbit?)"
        )
    limit = _homoclinic_limit(shooting, cycles)
    if limit is not None and _short_of(limit, mu, to):
        return (
            f"; towards a homoclinic orbit at {key} ≈ {limit:.8g} (the period grows "
            f"like −ln|μ − μ_h|): the branch does not reach {to:.8g}"
        )
    return ""


#: The homoclinic extrapolation: cycles it needs, and how far its two estimates (of the
#: rate λ, and of μ_h relative to the distance left) may differ.
_HOMOCLINIC_CYCLES = 8
_HOMOCLINIC_AGREE = 0.05


def _homoclinic_limit(
    shooting: Shooting, cycles: list[_Cycle], agree: float = _HOMOCLINIC_AGREE
) -> float | None:
    """The μ_h a branch tends to if its last cycles follow μ − μ_h = C e^{−λT}, the
    approach to a homoclinic orbit (the period grows like −ln|μ − μ_h|/λ; Gaspard,
    J. Phys. Chem. 94 (1990) 1; Kuznetsov, *Elements of Applied Bifurcation Theory*,
    §6.2): from the slopes dμ/dT of four cycles, λ = −d ln|dμ/dT|/dT and
    μ_h = μ + (dμ/dT)/λ, twice over, agreeing to ``agree`` (the rates relative to λ, the
    limits relative to the distance left); None otherwise."""
    if len(cycles) < _HOMOCLINIC_CYCLES:
        return None
    w = shooting.width
    period = np.array([c.x[w] for c in cycles[-5:]]) * shooting.period0
    mu = np.array([c.x[w + 1] for c in cycles[-5:]]) * shooting.mu_scale
    if np.any(np.diff(period) <= 0):
        return None
    slope = np.diff(mu) / np.diff(period)
    middle = 0.5 * (period[1:] + period[:-1])
    if np.any(slope == 0) or np.any(np.sign(slope) != np.sign(slope[0])):
        return None
    rate = -np.diff(np.log(np.abs(slope))) / np.diff(middle)
    limits = mu[2:] + slope[1:] / rate  # one per pair of slopes
    if np.any(rate <= 0) or np.ptp(rate[-2:]) > agree * rate[-1]:
        return None
    left = abs(mu[-1] - limits[-1])
    if abs(limits[-1] - limits[-2]) > agree * left:
        return None
    return float(limits[-1])


#: The homoclinic estimate's agreement where it only explains why a branch ended.
_HOMOCLINIC_HINT = 0.25


def _ending(shooting: Shooting, cycles: list[_Cycle]) -> str:
    """What a branch whose steps failed tends to, where its cycles say: a homoclinic orbit
    (:func:`_homoclinic_limit`, its estimates to 25 %), or at least a period grown by half.
    Near a homoclinic orbit single shooting fails: Φ grows with the time spent near the
    saddle, and with it the errors of the residual and of the trivial multiplier."""
    w = shooting.width
    periods = np.array([c.x[w] for c in cycles]) * shooting.period0
    grown = f"the period grew from {periods.min():.4g} to {periods[-1]:.4g} s"
    limit = _homoclinic_limit(shooting, cycles, _HOMOCLINIC_HINT)
    if limit is not None:
        return f" ({grown}, towards a homoclinic orbit at ≈ {limit:.8g})"
    return f" ({grown}: towards a homoclinic orbit?)" if periods[-1] > 1.5 * periods.min() else ""


def _short_of(limit: float, mu: float, to: float) -> bool:
    """Whether a branch at ``mu`` tending to ``limit`` stops well before ``to``: ``to``
    beyond ``limit``, ten times farther than ``limit`` is."""
    return (to - limit) * (limit - mu) > 0 and abs(to - limit) > 10 * abs(limit - mu)


def _fixed_mu(width: int) -> np.ndarray:
    """The last row of a cycle at a fixed μ: (0, …, 0, 1)·x."""
    row = np.zeros(width + 2)
    row[width + 1] = 1.0
    return row


def _advance(
    shooting: Shooting,
    history: list[np.ndarray],
    size: float,
    direction: float,
    blocks: np.ndarray,
) -> _Cycle | None:
    """The next cycle: a natural step in μ from a lone first cycle, else the arclength
    condition along the secant of the last two cycles, from the secant's predictor (the
    parabola through the last three, where there are three); Newton's matrix starts from
    ``blocks`` (the last cycle's)."""
    w = shooting.width
    last = history[-1]
    if len(history) == 1:
        return shooting.correct(last, last, _fixed_mu(w), last[w + 1] + direction * size, blocks)
    secant = last - history[-2]
    length = float(np.linalg.norm(secant))
    if length == 0:
        return None
    tangent = secant / length
    guess = last + size * tangent
    if len(history) > 2:  # the parabola through the last three cycles, by chord length
        older = float(np.linalg.norm(history[-2] - history[-3]))
        if older > 0:
            guess = _parabola(history[-3:], (-length - older, -length, 0.0), size)
    return shooting.correct(guess, last, tangent, tangent @ last + size, blocks)


def _parabola(points: list[np.ndarray], at: tuple[float, float, float], s: float) -> np.ndarray:
    """The quadratic through ``points`` at parameters ``at``, evaluated at ``s``
    (Lagrange's form)."""
    (a, b, c), (xa, xb, xc) = at, points
    return (
        xa * (s - b) * (s - c) / ((a - b) * (a - c))
        + xb * (s - a) * (s - c) / ((b - a) * (b - c))
        + xc * (s - a) * (s - b) / ((c - a) * (c - b))
    )
