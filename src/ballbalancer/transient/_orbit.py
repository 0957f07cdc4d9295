r"""Periodic orbits at constant speed, by shooting with the variational equations.

An autonomous orbit (the rotating-frame equations of a time-invariant layout) solves
φ_T(y₀) − y₀ − 2π k = 0 for (y₀, T) with x_c(y₀) fixed (the phase condition: the section
x_c = x̄ of the run it came from), k the whole turns each ball makes per period (balls that
circulate relative to the rotor return modulo 2π).  A time-periodic layout (anisotropic
bearings, transverse gravity: the spin angle φ = ω t enters) has a forced period, T = 2π/ω
times the number of turns asked for, and every component of y₀ free.

Newton's Jacobian is exact at the first iterate: [Φ(T) − I, F(y(T))] with the monodromy
matrix Φ(T) = ∂φ_T/∂y₀ integrated with the flow
(:meth:`~ballbalancer.compiled.CompiledModel.variational_flow`, the compiled DOP853 at
rtol 1e-10).  It is kept, with Broyden's rank-one updates, for steps that each take one
flow of the state alone (a fifth of the cost), while the residual at least halves a step
and until it is a hundredth of the tolerance; then Φ(T) is integrated again.  The orbit
is accepted only on the residual of that last variational flow, so the residual and Φ(T)
are those of one discrete flow and one multiplier is 1 to ~1e-12.  Φ(T)'s eigenvalues are
then the Floquet multipliers; one of them is 1 for an autonomous orbit (the flow along
it).  Stable: every other multiplier inside the unit circle (all of them, for a forced
orbit).

The floor of the cost, on the reference rotor's Hopf cycle (T = 6.05 s; the state matrix
has |λ| up to 712/s against the cycle's 1 rad/s): DOP853 takes about 1240 steps for the
period at rtol 1e-10 and 700 at 1e-8, where SciPy's Radau IIA (order 5) takes 3950 and
1250, so the period is bound by accuracy, not by stiffness alone, and an implicit method
would not shorten it.  Φ(T) costs ~40 µs a step (the exact linearisation at each of 12
stages), and an orbit takes at least two such flows: the first Jacobian, and Φ(T) at the
orbit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._results import ReadOnlyArrays
from .._status import IntegratorStatus
from ..case import PARAMETERS, Case
from ..compiled import Run, SettleControl, SpeedTable, StepControl, compile_model
from ._profile import SpeedProfile
from ._setup import phase_slot, state_scales

__all__ = [
    "CHORD_POLISH",
    "CHORD_RATE",
    "FLOW_RTOL",
    "OrbitFlow",
    "OrbitMeasures",
    "PeriodicOrbit",
    "chord_newton",
    "floquet_label",
    "measure_orbit",
    "orbit_measures",
    "section_returns",
    "shoot_orbit",
]

#: The flow's relative tolerance for shooting and monodromy matrices.  On the planar
#: rotor's circulating orbit (T = 4.34 s) the flow closes the orbit to 3e-11 (scaled) and
#: the trivial multiplier is 1 to 3e-12 at 1e-10; at 1e-12, to 3e-11 and 1e-12 (2× the time).
FLOW_RTOL = 1e-10
#: The absolute tolerance of Φ's entries, scaled (Φ_ij s_j/s_i); Φ's error norm is kept
#: apart from the state's, and a step must pass both.  On the reference rotor's Hopf cycle
#: (T = 6.05 s) Φ is then within 2e-10 of Φ at rtol 1e-13 over 1 ms … 6 s, with 1404 steps
#: for the period (1784 with 1e-13 and one norm over y and Φ; 1209 with y alone, where
#: Φ over the first steps is wrong by 2 %: the fast modes that y hardly excites).
PHI_ATOL = 1e-11
_MAX_NEWTON = 12
#: Chord steps go on to this share of the tolerance before Φ is integrated again: a
#: cycle near a fold or a Hopf point has a multiplier near 1, and there a residual just
#: under the tolerance leaves its state and period off by ~1/(1 − μ) times as much.
CHORD_POLISH = 1e-2
#: Φ is integrated afresh where a chord step leaves more than this share of the residual
#: (a flow of the state alone costs a fifth of one with Φ).
CHORD_RATE = 0.5
_OMEGA = PARAMETERS["operation.speed"].index
#: A multiplier this close to the unit circle is neither inside nor outside: ``marginal``.
_CIRCLE = 1e-6


class OrbitFlow:
    """The flow of a case at constant speed, with one parameter ``key`` free to change
    (``None``: none): its end state and monodromy matrix over any time, and the field.
    The state scale ``scale`` (:func:`~._setup.state_scales` at the case's speed) weighs
    the tolerances and the residuals."""

    def __init__(self, case: Case, key: str | None = None) -> None:
        self.case = case
        self.model = compile_model(case.layout)
        self.params = case.parameter_vector()
        self.index = -1
        if key is not None:
            index = case.resolve(key, need="continuable").index
            assert index is not None  # continuable: the case's model has its symbol
            self.index = index
        self.scale = state_scales(case, max(case.operation.speed, 1.0))
        self.phase_slot = phase_slot(case)
        self.size = case.layout.size
        width = 2 * self.size
        atol = FLOW_RTOL * 1e-3 * self.scale
        relative = np.outer(self.scale, 1 / self.scale).ravel()
        phi_atol = np.concatenate([atol, PHI_ATOL * relative])
        self.steps = StepControl(FLOW_RTOL, phi_atol, math.inf, 0.0, 10_000_000)
        self._state_steps = self.steps._replace(atol=atol)
        never = np.full(width, np.inf)
        self._settle = SettleControl(never, math.inf, False, never)

    def _params(self, mu: float | None) -> np.ndarray:
        if mu is None or self.index < 0:
            return self.params
        p = self.params.copy()
        p[self.index] = mu
        return p

    def variational(
        self, y0: np.ndarray, duration: float, mu: float | None = None, phase0: float = 0.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """y(duration) and Φ(duration) from y0 (a time-periodic layout's spin angle starting
        at ``phase0``); raises FloatingPointError if the flow fails."""
        done, end, phi = self.model.variational_flow(
            np.asarray(y0, dtype=float),
            duration,
            self._params(mu),
            self.steps,
            self.phase_slot,
            phase0,
        )
        if done.status != IntegratorStatus.REACHED_END:
            raise FloatingPointError(f"the variational flow failed: {done.status.name}")
        return end, phi

    def end(self, y0: np.ndarray, duration: float, mu: float | None = None) -> np.ndarray:
        """y(duration) from y0 (the flow alone, cheaper than :meth:`variational`); raises
        FloatingPointError if it fails."""
        p = self._params(mu)
        speed = float(p[_OMEGA])  # a constant profile sets ω from its table
        table = SpeedTable(np.zeros(1), np.array([speed]), self.phase_slot)
        y = np.array(y0, dtype=float)
        run = Run(y, float(duration), np.zeros(0), p, table, self._state_steps, self._settle)
        done = self.model.integrate(run, np.zeros((0, len(y))), np.zeros(0))
        if done.status != IntegratorStatus.REACHED_END:
            raise FloatingPointError(f"the flow failed: {done.status.name}")
        return y

    def field(self, y: np.ndarray, mu: float | None = None) -> np.ndarray:
        """dy/dt at y (at t = 0 of a forced layout)."""
        return self.model.rhs(np.asarray(y, dtype=float), self._params(mu))

    def winding(self, y0: np.ndarray, end: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The scaled gap (end − y0 − 2π k)/s and each ball's whole turns k."""
        balls = slice(5, self.size)
        turns = np.round((end[balls] - y0[balls]) / (2 * math.pi))
        gap = end - y0
        gap[balls] -= 2 * math.pi * turns
        return gap / self.scale, turns


@dataclass(frozen=True, eq=False)
class PeriodicOrbit(ReadOnlyArrays):
    """A periodic orbit: one ``state`` y₀ on it, its ``period`` (s), the ``turns`` each
    ball makes per period, the Floquet ``multipliers`` (largest modulus first),
    ``stability``, the shooting residual (scaled), and whether the orbit is ``autonomous``
    (one trivial multiplier) or forced (a time-periodic layout)."""

    state: np.ndarray
    period: float
    turns: np.ndarray
    multipliers: np.ndarray
    stability: str
    residual: float
    autonomous: bool = True

    @property
    def trivial_multiplier_error(self) -> float:
        """|μ − 1| of the multiplier nearest 1 (the flow's own direction)."""
        return float(np.abs(self.multipliers - 1.0).min())


def floquet_label(multipliers: np.ndarray, autonomous: bool = True) -> str:
    """``stable``, ``unstable`` or ``marginal`` from the Floquet multipliers; for an
    autonomous orbit the one nearest 1 is the flow's own and is left out."""
    others = multipliers
    if autonomous:
        others = np.delete(multipliers, np.argmin(np.abs(multipliers - 1.0)))
    if np.all(np.abs(others) < 1 - _CIRCLE):
        return "stable"
    return "unstable" if np.any(np.abs(others) > 1 + _CIRCLE) else "marginal"


def section_returns(
    times: np.ndarray, states: np.ndarray, level: float | None = None
) -> list[tuple[float, np.ndarray]]:
    """The upward crossings of x_c = ``level`` (default: its mean over the samples):
    (time, state) each, by linear interpolation between samples."""
    x = states[:, 0]
    level = float(x.mean()) if level is None else float(level)
    out = []
    for k in np.flatnonzero((x[:-1] < level) & (x[1:] >= level)):
        share = (level - x[k]) / (x[k + 1] - x[k])
        time = times[k] + share * (times[k + 1] - times[k])
        out.append((float(time), states[k] + share * (states[k + 1] - states[k])))
    return out


def shoot_orbit(
    case: Case, y_guess: np.ndarray, period_guess: float, tolerance: float = 1e-10
) -> PeriodicOrbit | None:
    """The periodic orbit near (y_guess, period_guess), or None if Newton does not bring
    the scaled residual below ``tolerance`` in 12 steps (module docstring).  For a
    time-periodic layout ``period_guess`` is the forced period and stays fixed."""
    flow = OrbitFlow(case)
    autonomous = not case.layout.periodic
    width = 2 * flow.size
    free = np.arange(1, width) if autonomous else np.arange(width)  # x_c on the section
    base, scale = np.array(y_guess, dtype=float), flow.scale[free]

    def unknowns(x: np.ndarray) -> tuple[np.ndarray, float]:
        """y₀ and T of x = (y₀'s free components, scaled; T if autonomous)."""
        y = base.copy()
        y[free] = x[: len(free)] * scale
        return y, float(x[-1]) if autonomous else float(period_guess)

    def evaluate(x: np.ndarray, fresh: bool) -> tuple[np.ndarray, tuple[Any, ...]]:
        y, period = unknowns(x)
        if not (period > 0 and math.isfinite(period) and np.all(np.isfinite(y))):
            raise FloatingPointError("the iterate left the domain")
        end, phi = flow.variational(y, period) if fresh else (flow.end(y, period), None)
        value, turns = flow.winding(y, end)
        return value, (end, phi, turns)

    def matrix(x: np.ndarray, data: tuple[Any, ...]) -> np.ndarray:
        return _newton_matrix(flow, data[1], data[0], free, autonomous)

    start = base[free] / scale
    if autonomous:
        start = np.append(start, float(period_guess))
    try:
        found = chord_newton(start, evaluate, matrix, _least_squares, tolerance, _MAX_NEWTON)
    except FloatingPointError:
        return None
    if found is None:
        return None
    x, value, (_, phi, turns) = found
    y, period = unknowns(x)
    norm = float(np.abs(value).max())
    multipliers = np.linalg.eigvals(phi)
    multipliers = multipliers[np.argsort(-np.abs(multipliers))]
    label = floquet_label(multipliers, autonomous)
    return PeriodicOrbit(y, period, turns, multipliers, label, norm, autonomous)


def chord_newton(
    x: np.ndarray,
    evaluate: Callable[[np.ndarray, bool], tuple[np.ndarray, Any]],
    matrix: Callable[[np.ndarray, Any], np.ndarray],
    solve: Callable[[np.ndarray, np.ndarray], np.ndarray],
    tolerance: float,
    iterations: int,
    jac: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, Any] | None:
    """Newton on a shooting residual whose exact matrix is dear: ``evaluate(x, fresh)``
    gives the residual and its data (``fresh``: with Φ(T), which ``matrix(x, data)`` needs);
    the matrix (``jac`` if given, else from the first iterate) is kept with Broyden's
    rank-one updates while the residual at least halves a step (:data:`CHORD_RATE`) and
    until it is a hundredth of the tolerance (:data:`CHORD_POLISH`); then the iterate is
    evaluated fresh, and accepted only on that residual.  ``solve(matrix, value)`` gives the
    step's −δ.  Returns (x, residual, fresh data) of the accepted iterate, or None after
    ``iterations``; raises FloatingPointError where the residual or the matrix is not
    finite, or the step cannot be solved."""
    before, last, delta = math.inf, np.zeros(0), np.zeros(0)
    x = np.array(x, dtype=float)
    for _ in range(iterations):
        fresh = jac is None
        value, data = evaluate(x, fresh)
        norm = float(np.abs(value).max())
        if not fresh and (norm < CHORD_POLISH * tolerance or norm > CHORD_RATE * before):
            value, data = evaluate(x, True)  # Φ at this iterate
            norm, fresh = float(np.abs(value).max()), True
        if fresh and norm < tolerance:
            return x, value, data
        if fresh:
            jac = matrix(x, data)
        elif len(delta):  # Broyden's update from the last step
            assert jac is not None
            jac = jac + np.outer(value - last - jac @ delta, delta) / (delta @ delta)
        assert jac is not None
        before, last = norm, value
        if not (np.all(np.isfinite(jac)) and np.all(np.isfinite(value))):
            raise FloatingPointError("the shooting residual or its matrix is not finite")
        try:
            delta = -solve(jac, value)
        except np.linalg.LinAlgError as exc:
            raise FloatingPointError(f"the Newton step failed ({exc})") from None
        x = x + delta
    return None


def _least_squares(matrix: np.ndarray, value: np.ndarray) -> np.ndarray:
    return np.linalg.lstsq(matrix, value, rcond=None)[0]


def _newton_matrix(
    flow: OrbitFlow, phi: np.ndarray, end: np.ndarray, free: np.ndarray, autonomous: bool
) -> np.ndarray:
    """The scaled Jacobian of the shooting residual in the free components of y₀ (and T,
    for an autonomous orbit): [S⁻¹(Φ − I)S, F(y(T))/s]."""
    scale = flow.scale
    scaled = (phi - np.eye(len(scale))) * scale[None, :] / scale[:, None]
    jac = scaled[:, free]
    if autonomous:
        jac = np.column_stack([jac, flow.field(end) / scale])
    return jac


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
