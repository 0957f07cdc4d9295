r"""Periodic orbits at constant speed, by shooting on a Radau collocation map.

An autonomous orbit (the rotating-frame equations of a time-invariant layout) solves
φ_T(y₀) − y₀ − 2π k = 0 for (y₀, T) with x_c(y₀) fixed (the phase condition: the section
x_c = x̄ of the run it came from), k the whole turns each ball makes per period (balls that
circulate relative to the rotor return modulo 2π).  A time-periodic layout (anisotropic
bearings, transverse gravity: the spin angle φ = ω t enters) has a forced period, T = 2π/ω
times the number of turns asked for, and every component of y₀ free.

The flow is the discrete map of N Radau IIA steps over the period (4 stages, order 7,
L-stable: :mod:`ballbalancer.compiled._radau`), which gives its exact Jacobian, the
monodromy matrix Φ_N, at a sixth more than the map alone: Newton's matrix
[Φ_N − I, F(y(T))] is formed afresh at every iterate (:func:`chord_newton` with
``newton``), and its eigenvalues at the orbit are the Floquet multipliers; one of them is
1 for an autonomous orbit (the flow along it).  Stable: every other multiplier inside the
unit circle (all of them, for a forced orbit).  This is the condensed collocation of AUTO
(Doedel, Keller & Kernévez, Int. J. Bifurcation Chaos 1 (1991) 493, §3): its mesh is
uniform, or placed along the orbit once a uniform one has failed (:meth:`OrbitFlow.adapt`).

Every orbit is then checked by an independent integrator: the adaptive DOP853 at rtol
1e-10 from the orbit's state over its period must close it to
:data:`CLOSURE_TOLERANCE` (scaled; :meth:`OrbitFlow.closure`); where it does not, or where
a step's Newton fails, the Radau steps are halved (from :data:`RADAU_STEPS`, up to
:data:`REFINEMENTS` times), placed along the orbit, and the orbit solved again
(:func:`checked_solution`).

On the reference rotor's Hopf cycle (T = 6.05 s, the state matrix with |λ| up to 712/s
against the cycle's 1 rad/s): 40 Radau steps close the DOP853 flow to 2e-11 and give the
multipliers to 1e-11, in ~3.5 ms with Φ, where the DOP853 takes 1240 steps (bound by the
fast modes) and ~55 ms with its variational equations (``method="dop853"``, kept as the
check).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from .._results import ReadOnlyArrays
from .._status import IntegratorStatus
from ..case import PARAMETERS, Case
from ..compiled import Run, SettleControl, SpeedTable, StepControl, compile_model
from ._setup import phase_slot, state_scales

__all__ = [
    "CHORD_POLISH",
    "CHORD_RATE",
    "CHECK_SAMPLES",
    "CLOSURE_TOLERANCE",
    "COARSEN_SHARE",
    "CheckedSolution",
    "FLOW_METHODS",
    "FLOW_RTOL",
    "RADAU_STEPS",
    "POLISH_SHARE",
    "REFINEMENTS",
    "TRIVIAL_TOLERANCE",
    "OrbitFlow",
    "PeriodicOrbit",
    "checked_solution",
    "chord_newton",
    "floquet_label",
    "section_returns",
    "shoot_orbit",
]

#: The DOP853 flow's relative tolerance (orbits' checks, ``method="dop853"``).  On the planar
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
#: The flows of :class:`OrbitFlow`.
FLOW_METHODS = ("dop853", "radau")
#: The Radau IIA steps over one duration that an :class:`OrbitFlow` starts from.  On the
#: reference rotor's Hopf cycle (T = 6.05 s) 40 steps close the DOP853 flow (rtol 1e-10)
#: from the Radau orbit to 2e-11 (scaled), 20 steps to 1.4e-9 (order 7).
RADAU_STEPS = 40
#: An orbit's DOP853 closure (:meth:`OrbitFlow.closure`) above this refines the Radau
#: steps, up to :data:`REFINEMENTS` times.
CLOSURE_TOLERANCE = 1e-8
REFINEMENTS = 4
#: A closure below this share of :data:`CLOSURE_TOLERANCE` lets a branch's next cycle use
#: half as many Radau steps (:meth:`OrbitFlow.coarsen`): halving them multiplies the error
#: by ~2⁶ (the measured order), so the coarser mesh still passes, and a mesh refined after
#: a failure (its error then above a 64th of the tolerance) is not coarsened again.
COARSEN_SHARE = 2.0**-8
#: An autonomous orbit's multiplier nearest 1 (the flow's own direction) must be 1 to
#: this, or its Radau steps are refined as for the closure (:func:`checked_solution`): the
#: map's Φ carries its discretisation error, amplified where the orbit passes near a saddle
#: (on the reference rotor's branch towards its homoclinic end, 40 to 320 steps leave it
#: at 3e-7 … 5e-6 once the period passes 10 s).
TRIVIAL_TOLERANCE = 1e-8
#: Where only the trivial multiplier fails, Newton first goes on to this share of its
#: tolerance (the multiplier's error grows with the residual, by ~10⁴ on that branch once
#: the period passes 10 s), and keeps it through the refinements.
POLISH_SHARE = 1e-2
#: The DOP853 check's samples over the period: the orbit's measures, and its Radau mesh.
CHECK_SAMPLES = 401


class OrbitFlow:
    """The flow of a case at constant speed, with one parameter ``key`` free to change
    (``None``: none): its end state and monodromy matrix over any time, and the field.
    The state scale ``scale`` (:func:`~._setup.state_scales` at the case's speed) weighs
    the tolerances and the residuals.

    ``method`` (:data:`FLOW_METHODS`): ``"dop853"``, the adaptive DOP853 at
    :data:`FLOW_RTOL` with the variational equations, or ``"radau"``, the discrete map of
    Radau IIA steps and its exact Jacobian (:mod:`ballbalancer.compiled._radau`) for the
    orbits of about ``period`` (s): :attr:`radau_steps` steps of lengths T × :attr:`mesh`
    over a duration T near it, that many per period over longer ones (:meth:`refine`
    halves them, :meth:`adapt` places them along an orbit).  :meth:`closure` is the DOP853
    flow's check of an orbit, whichever the method."""

    def __init__(
        self,
        case: Case,
        key: str | None = None,
        method: str = "dop853",
        period: float | None = None,
    ) -> None:
        if method not in FLOW_METHODS:
            raise ValueError(f"method = {method!r}: must be one of {', '.join(FLOW_METHODS)}")
        if method == "radau" and not (period is not None and period > 0):
            raise ValueError(f"period = {period!r}: a Radau flow needs the orbits' period (> 0)")
        self.method = method
        self.period = period
        self.mesh = np.full(RADAU_STEPS, 1.0 / RADAU_STEPS)
        self.adapted = False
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

    @property
    def cheap_monodromy(self) -> bool:
        """Whether Φ costs about as much as the flow alone (``"radau"``), so that Newton
        takes it at every iterate."""
        return self.method == "radau"

    @property
    def radau_steps(self) -> int:
        """The Radau steps over one period (of lengths T × :attr:`mesh`)."""
        return len(self.mesh)

    def refine(self) -> bool:
        """Halve every Radau step, at most :data:`REFINEMENTS` times from
        :data:`RADAU_STEPS`; False if they are at their shortest."""
        if self.radau_steps >= RADAU_STEPS * 2**REFINEMENTS:
            return False
        self.mesh = np.repeat(self.mesh / 2, 2)
        return True

    def coarsen(self) -> bool:
        """Merge the Radau steps in pairs, down to :data:`RADAU_STEPS`; False if they are
        that few already (a branch's periods shrink, or its orbits smooth out)."""
        if self.radau_steps <= RADAU_STEPS:
            return False
        self.mesh = self.mesh[0::2] + self.mesh[1::2]
        return True

    def adapt(self, times: np.ndarray, states: np.ndarray) -> None:
        """Place the Radau steps along the orbit sampled at ``times`` (over one period from
        0, ``states`` its rows), their number kept: each step covers an equal share of the
        integral of |y‴|^(1/3) (scaled; plus a fifth of its mean, so that no stretch is
        left bare), de Boor's equidistribution, as AUTO adapts its mesh; :attr:`adapted`
        then says so.  On the reference rotor's cycle of period 15.67 s near its homoclinic
        end, 80 steps so placed close the orbit to 2.9e-7 where 80 even steps leave 7.8e-6;
        on the planar rotor's circulating orbit (4.34 s) even steps do 4× better, so a mesh
        follows the orbit only once an even one has failed (:func:`checked_solution`)."""
        middle = 0.5 * (times[1:] + times[:-1])
        rates = np.diff(states / self.scale, axis=0) / np.diff(times)[:, None]
        third = np.gradient(np.gradient(rates, middle, axis=0), middle, axis=0)
        density = np.linalg.norm(third, axis=1) ** (1 / 3)
        density += 2e-1 * density.mean() + 1e-300
        monitor = np.concatenate([[0.0], np.cumsum(density * np.diff(times))])
        levels = np.linspace(0.0, monitor[-1], self.radau_steps + 1)
        self.mesh = np.diff(np.interp(levels, monitor, times / times[-1]))
        self.adapted = True

    def variational(
        self, y0: np.ndarray, duration: float, mu: float | None = None, phase0: float = 0.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """y(duration) and Φ(duration) from y0 (a time-periodic layout's spin angle starting
        at ``phase0``); raises FloatingPointError if the flow fails."""
        if self.method == "radau":
            end, phi, _ = self._radau(y0, duration, mu, phase0, True)
            assert phi is not None
            return end, phi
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

    def sensitivities(
        self, y0: np.ndarray, duration: float, mu: float, step: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """y(duration), Φ(duration) and ∂y(duration)/∂μ of the free parameter (central
        differences ±``step`` of the field at each step, propagated by the steps' exact
        Jacobians) from y0, by the Radau map; raises FloatingPointError if it fails."""
        assert self.method == "radau" and self.index >= 0
        end, phi, change = self._radau(y0, duration, mu, 0.0, True, step)
        assert phi is not None and change is not None
        return end, phi, change

    def _radau(
        self,
        y0: np.ndarray,
        duration: float,
        mu: float | None,
        phase0: float,
        monodromy: bool,
        step: float = 0.0,
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """The Radau map (refined where a step's Newton fails: the steps too long for the
        orbit's fastest part, up to :data:`REFINEMENTS` times in all)."""
        assert self.period is not None
        periods = max(1, round(duration / self.period))
        while True:
            status, end, phi, change = self.model.radau_flow(
                np.asarray(y0, dtype=float),
                duration,
                self._params(mu),
                np.tile(self.mesh, periods) / periods,
                self.scale,
                self.phase_slot,
                phase0,
                monodromy,
                self.index if step > 0 else -1,
                step,
            )
            if status != IntegratorStatus.STEP_TOO_SMALL or not self.refine():
                break
        if status != IntegratorStatus.REACHED_END:
            raise FloatingPointError(f"the Radau flow failed: {status.name}")
        return end, phi, change

    def end(self, y0: np.ndarray, duration: float, mu: float | None = None) -> np.ndarray:
        """y(duration) from y0 (the flow alone, cheaper than :meth:`variational`); raises
        FloatingPointError if it fails."""
        if self.method == "radau":
            return self._radau(y0, duration, mu, 0.0, False)[0]
        return self._dop853_end(y0, duration, mu)[0]

    def closure(self, y0: np.ndarray, period: float, mu: float | None = None) -> float:
        """The scaled gap max |φ_T(y0) − y0 − 2π k|/s of the DOP853 flow at
        :data:`FLOW_RTOL`: an orbit's check by an integrator independent of the Radau
        map; raises FloatingPointError if the flow fails."""
        return self.closure_samples(y0, period, mu, 0)[0]

    def closure_samples(
        self, y0: np.ndarray, period: float, mu: float | None, samples: int
    ) -> tuple[float, np.ndarray, np.ndarray]:
        """:meth:`closure`, with the DOP853 flow's ``samples`` states evenly over the period
        (0 … T) and their times, for the orbit's measures."""
        times = np.linspace(0.0, float(period), samples)
        end, states = self._dop853_end(y0, period, mu, times)
        gap, _ = self.winding(y0, end)
        return float(np.abs(gap).max()), times, states

    def _dop853_end(
        self, y0: np.ndarray, duration: float, mu: float | None, times: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        p = self._params(mu)
        speed = float(p[_OMEGA])  # a constant profile sets ω from its table
        table = SpeedTable(np.zeros(1), np.array([speed]), self.phase_slot)
        y = np.array(y0, dtype=float)
        times = np.zeros(0) if times is None else times
        out = np.zeros((len(times), len(y)))
        run = Run(y, float(duration), times, p, table, self._state_steps, self._settle)
        done = self.model.integrate(run, out, np.zeros(0))
        if done.status != IntegratorStatus.REACHED_END:
            raise FloatingPointError(f"the flow failed: {done.status.name}")
        return y, out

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
    ``stability``, the shooting residual (scaled), whether the orbit is ``autonomous``
    (one trivial multiplier) or forced (a time-periodic layout), and its ``closure`` by
    the DOP853 flow (:meth:`OrbitFlow.closure`, scaled: the independent check)."""

    state: np.ndarray
    period: float
    turns: np.ndarray
    multipliers: np.ndarray
    stability: str
    residual: float
    autonomous: bool = True
    closure: float = math.nan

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
    flow = OrbitFlow(case, method="radau", period=period_guess)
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

    def solve(x: np.ndarray, share: float) -> tuple[np.ndarray, np.ndarray, Any] | None:
        return chord_newton(
            x, evaluate, matrix, _least_squares, share * tolerance, _MAX_NEWTON, newton=True
        )

    start = base[free] / scale
    if autonomous:
        start = np.append(start, float(period_guess))
    orbit_of = lambda x: (*unknowns(x), None)  # noqa: E731
    checked = checked_solution(flow, solve, start, orbit_of, autonomous)
    if checked is None:
        return None
    x, value, (_, _, turns) = checked.found
    y, period = unknowns(x)
    norm = float(np.abs(value).max())
    label = floquet_label(checked.multipliers, autonomous)
    return PeriodicOrbit(
        y, period, turns, checked.multipliers, label, norm, autonomous, checked.closure
    )


class CheckedSolution(NamedTuple):
    """An orbit that passed the checks: the Newton result ``found`` (x, residual, data
    whose second item is Φ), its Floquet ``multipliers`` (largest modulus first), its
    DOP853 ``closure``, the error of its trivial multiplier (``trivial``; 0 for a forced
    orbit) and the check's ``times`` and ``states`` over the period."""

    found: tuple[np.ndarray, np.ndarray, Any]
    multipliers: np.ndarray
    closure: float
    trivial: float
    times: np.ndarray
    states: np.ndarray

    @property
    def well_inside(self) -> bool:
        """Whether both checks pass by :data:`COARSEN_SHARE` of their tolerances: a
        coarser mesh would still pass them."""
        return (
            self.closure < COARSEN_SHARE * CLOSURE_TOLERANCE
            and self.trivial < COARSEN_SHARE * TRIVIAL_TOLERANCE
        )


def checked_solution(
    flow: OrbitFlow,
    solve: Callable[[np.ndarray, float], tuple[np.ndarray, np.ndarray, Any] | None],
    x: np.ndarray,
    orbit_of: Callable[[np.ndarray], tuple[np.ndarray, float, float | None]],
    autonomous: bool = True,
) -> CheckedSolution | None:
    """Newton from ``x`` (``solve(x, share)``: :func:`chord_newton` on ``flow``'s map to
    ``share`` of its tolerance, its data's second item Φ), then two checks of the orbit
    ``orbit_of(x)`` = (y₀, T, μ): the DOP853 closure within :data:`CLOSURE_TOLERANCE`
    (:meth:`OrbitFlow.closure`) and, if ``autonomous``, the multiplier nearest 1 within
    :data:`TRIVIAL_TOLERANCE` of it.  Where only the second fails, Newton first goes on to
    :data:`POLISH_SHARE` of its tolerance; where they still fail, the Radau steps are
    halved and placed along the orbit (:meth:`OrbitFlow.refine`, :meth:`OrbitFlow.adapt`)
    and Newton goes on from there.  None where Newton fails, a flow fails, or no mesh
    passes."""
    share = 1.0
    while True:
        try:
            found = solve(x, share)
            if found is None:
                return None
            x = found[0]
            closure, times, states = flow.closure_samples(*orbit_of(x), CHECK_SAMPLES)
            multipliers = np.linalg.eigvals(found[2][1])
        except (FloatingPointError, np.linalg.LinAlgError):
            return None
        multipliers = multipliers[np.argsort(-np.abs(multipliers))]
        trivial = float(np.abs(multipliers - 1.0).min()) if autonomous else 0.0
        if closure <= CLOSURE_TOLERANCE and trivial <= TRIVIAL_TOLERANCE:
            return CheckedSolution(found, multipliers, closure, trivial, times, states)
        if closure <= CLOSURE_TOLERANCE and share == 1.0:
            share = POLISH_SHARE
            continue
        if not flow.refine():
            return None
        flow.adapt(times, states)


def chord_newton(
    x: np.ndarray,
    evaluate: Callable[[np.ndarray, bool], tuple[np.ndarray, Any]],
    matrix: Callable[[np.ndarray, Any], np.ndarray],
    solve: Callable[[np.ndarray, np.ndarray], np.ndarray],
    tolerance: float,
    iterations: int,
    jac: np.ndarray | None = None,
    newton: bool = False,
) -> tuple[np.ndarray, np.ndarray, Any] | None:
    """Newton on a shooting residual whose exact matrix is dear: ``evaluate(x, fresh)``
    gives the residual and its data (``fresh``: with Φ(T), which ``matrix(x, data)`` needs);
    the matrix (``jac`` if given, else from the first iterate) is kept with Broyden's
    rank-one updates while the residual at least halves a step (:data:`CHORD_RATE`) and
    until it is a hundredth of the tolerance (:data:`CHORD_POLISH`); then the iterate is
    evaluated fresh, and accepted only on that residual.  ``solve(matrix, value)`` gives the
    step's −δ.  With ``newton`` every iterate is evaluated fresh (Newton's method: for a
    matrix that costs about as much as the residual, as :attr:`OrbitFlow.cheap_monodromy`
    says).  Returns (x, residual, fresh data) of the accepted iterate, or None after
    ``iterations``; raises FloatingPointError where the residual or the matrix is not
    finite, or the step cannot be solved."""
    before, last, delta = math.inf, np.zeros(0), np.zeros(0)
    x = np.array(x, dtype=float)
    for _ in range(iterations):
        fresh = jac is None or newton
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
