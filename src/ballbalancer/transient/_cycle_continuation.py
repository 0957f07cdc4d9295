r"""A periodic orbit continued in a registry parameter: :func:`continue_cycle`, by shooting
(:mod:`._cycle_shooting`) or by collocation (here).

The orbit, given by one state y₀ on it and its period (e.g. a cycle that transients end on,
from :func:`~._cycles.find_cycles`), is the boundary-value problem of
:class:`~._cycle_branch.CycleProblem`, with each ball's whole turns per period k_i in its
periodicity (balls that circulate relative to the rotor return modulo 2π k_i).  The branch
is traced by pseudo-arclength continuation on the boundary data x = (z(0), T/T₀, μ/μ₀)
(Keller 1977; Doedel, Keller & Kernévez, Int. J. Bifurcation Chaos 1 (1991) 493): from the
two last cycles x_k, x_{k−1} the secant t = (x_k − x_{k−1})/|…| predicts the next, which
solves the problem with

    ⟨F(z_k(0)), z(0) − z_k(0)⟩ = 0   (Poincaré phase condition),
    ⟨t, x − x_k⟩ = Δs                 (the arclength step),

so the branch passes folds of cycles (where μ turns).  The first cycle is solved at the
given μ, the second a natural step Δs μ₀ towards ``to``; Δs is halved on a failed step (to
1/16 of it) and grows by 1.3 after a good one.  Multipliers, folds and crossings are those of
:func:`~._cycle_branch.assemble_branch`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._status import RESULTS
from ..case import Case
from ._cycle_branch import (
    CycleBranch,
    CycleProblem,
    CycleRow,
    assemble_branch,
    parameter_scale,
)
from ._cycle_shooting import shooting_branch
from ._profile import SpeedProfile
from ._trajectory import IntegratorOptions

__all__ = ["continue_cycle"]

_NODES = 121  # the first guess: samples of one period of a run from y₀
_HALVINGS = 4
#: solve_bvp's tolerance here: circulating balls need ~6000 nodes at 1e-9, ~1300 at 1e-8
_TOLERANCE = 1e-8


def _first_guess(
    case: Case, problem: CycleProblem, state: np.ndarray, period: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mesh, scaled samples of one period from ``state`` and each ball's whole turns."""
    from ._simulate import simulate

    tau = np.linspace(0.0, 1.0, _NODES)
    run = simulate(
        case,
        period,
        initial=np.asarray(state, dtype=float),
        t_eval=period * tau,
        profile=SpeedProfile.constant(case.operation.speed),
        options=IntegratorOptions(rtol=1e-11),
    )
    if not run.status.success:
        raise ValueError(f"continue_cycle: the run over one period failed ({run.message})")
    size = case.layout.size
    turns = np.round((run.states[-1, 5:size] - run.states[0, 5:size]) / (2 * math.pi))
    return tau, (run.states / problem.scale).T, turns


class _Arclength:
    """The phase condition at the last cycle and the arclength step (or a fixed μ)."""

    def __init__(self, problem: CycleProblem, period0: float, mu0: float) -> None:
        self.problem = problem
        self.weights = np.array([1.0 / period0, 1.0 / parameter_scale(mu0)])
        self.anchor = np.zeros(0)
        self.field = np.zeros(0)
        self.point = np.zeros(0)
        self.tangent: np.ndarray | None = None
        self.step = 0.0
        self.fixed = mu0

    def boundary(self, start: np.ndarray, unknowns: np.ndarray) -> np.ndarray:
        return np.concatenate([start, unknowns * self.weights])

    def at(self, start: np.ndarray, unknowns: np.ndarray) -> None:
        """Anchor the phase condition on the cycle through ``start`` (scaled) with (T, μ) =
        ``unknowns``."""
        problem = self.problem
        self.anchor = np.array(start, dtype=float)
        p = problem.params.copy()
        p[problem.index] = unknowns[1]
        field = problem.model.rhs(self.anchor * problem.scale, p) / problem.scale
        self.field = field / max(float(np.linalg.norm(field)), 1e-300)
        self.point = self.boundary(self.anchor, unknowns)

    def condition(self, start: np.ndarray, unknowns: np.ndarray) -> np.ndarray:
        phase = self.field @ (start - self.anchor)
        if self.tangent is None:
            return np.array([phase, unknowns[1] - self.fixed])
        return np.array(
            [phase, self.tangent @ (self.boundary(start, unknowns) - self.point) - self.step]
        )


def continue_cycle(
    case: Case,
    parameter: str,
    state: np.ndarray,
    period: float,
    *,
    to: float,
    points: int = 40,
    step: float = 5e-3,
    method: str = "shooting",
    land: bool = False,
) -> CycleBranch:
    """The branch of periodic orbits through the orbit of ``state`` (one point y₀ on it,
    with rates) and ``period`` at the case's value of ``parameter``, continued towards
    ``to`` for up to ``points`` cycles with arclength steps from ``step`` (scaled).

    ``method``: ``"shooting"`` (:func:`~._cycle_shooting.shooting_branch`: the compiled
    flow and its variational equations; with ``land`` the last cycle is at ``to``
    exactly) or ``"collocation"`` (the module docstring).  Both take the first step at the
    same μ, so that each checks the other.  The status is ``partial`` where a step failed
    at its smallest."""
    if method == "shooting":
        return shooting_branch(
            case, parameter, state, period, to=to, points=points, step=step, land=land
        )
    if method != "collocation":
        raise ValueError(f"method = {method!r}: must be 'shooting' or 'collocation'")
    mu0 = case.continued_value(parameter)
    mesh, guess, turns = _first_guess(case, CycleProblem(case, parameter, mu0), state, period)
    problem = CycleProblem(case, parameter, mu0, turns, _TOLERANCE)
    arclength = _Arclength(problem, period, mu0)
    problem.condition = arclength.condition
    arclength.at(guess[:, 0], np.array([period, mu0]))
    sol = problem.solve(mesh, guess, np.array([period, mu0]))
    if not sol.success:
        message = f"collocation failed on the given orbit: {sol.message}"
        return assemble_branch(case, parameter, None, [], RESULTS.search_failed, message)
    rows: list[CycleRow] = [problem.measure(sol, 0.0)]
    history = [sol]
    direction = 1.0 if to >= mu0 else -1.0
    status, message, size = RESULTS.successful, "", step
    while len(rows) < points:
        last = history[-1]
        arclength.at(last.y[:, 0], last.p)
        trial = _advance(problem, arclength, history, size, direction)
        halvings = 0
        while (trial is None or not trial.success) and halvings < _HALVINGS:
            size *= 0.5
            halvings += 1
            trial = _advance(problem, arclength, history, size, direction)
        if trial is None or not trial.success:
            status = RESULTS.partial
            message = f"; a step failed at {parameter} = {last.p[1]:.8g}"
            break
        history.append(trial)
        rows.append(problem.measure(trial, 0.0))
        size = min(size * 1.3, 4 * step)
        if direction * (trial.p[1] - to) >= 0:
            break
    summary = f"{len(rows)} cycles continued from {parameter} = {mu0:.8g}" + message
    return assemble_branch(case, parameter, None, rows, status, summary)


def _advance(
    problem: CycleProblem, arclength: _Arclength, history: list[Any], size: float, direction: float
) -> Any:
    """The next cycle: a natural step in μ after the first, else the secant predictor and
    the arclength condition."""
    last = history[-1]
    if len(history) == 1:
        arclength.tangent = None
        arclength.fixed = float(last.p[1]) + direction * size / arclength.weights[1]
        return problem.solve(last.x, last.y, last.p)
    before = history[-2]
    secant = arclength.point - arclength.boundary(before.y[:, 0], before.p)
    length = float(np.linalg.norm(secant))
    if length == 0:
        return None
    arclength.tangent = secant / length
    arclength.step = size
    share = size / length
    guess = last.y + share * (last.y - before.sol(last.x))
    unknowns = last.p + share * (last.p - before.p)
    return problem.solve(last.x, guess, unknowns)
