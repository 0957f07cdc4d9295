r"""Periodic orbits of the autonomous rotating-frame equations (constant speed): found on a
Poincaré section of a run and refined by single shooting, with Floquet multipliers.

The section is x_c = x̄ crossed upwards (x̄ the mean over the run's last half).  Shooting
solves φ_T(y₀) − y₀ − 2π k = 0 for (y₀, T), x_c(y₀) = x̄ fixed (the phase condition), k the
whole turns the balls make per period (balls that circulate relative to the rotor return
modulo 2π), by Newton with the Jacobian from central differences of the compiled flow.
The monodromy matrix ∂φ_T/∂y₀ is that Jacobian; its eigenvalues are the Floquet
multipliers, one of which is 1 (the flow along the orbit).  Stable: every other multiplier
inside the unit circle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._results import ReadOnlyArrays
from ..analysis import scales_of
from ..case import Case
from ._profile import SpeedProfile
from ._trajectory import IntegratorOptions

__all__ = ["PeriodicOrbit", "section_returns", "shoot_orbit"]

_SHOOTING = IntegratorOptions(rtol=1e-12, atol_scale=1e-3)
#: The monodromy's difference step (scaled): where truncation and the flow's round-off
#: (rtol 1e-12) balance — the trivial multiplier comes out 1 to 4e-8 (3e-6 at 1e-6).
_MONODROMY_STEP = 1e-4


@dataclass(frozen=True, eq=False)
class PeriodicOrbit(ReadOnlyArrays):
    """A periodic orbit: one ``state`` y₀ on it (on the section), its ``period`` (s), the
    ``turns`` each ball makes per period, the Floquet ``multipliers`` (sorted by modulus,
    largest first), ``stability``, and the shooting residual (scaled)."""

    state: np.ndarray
    period: float
    turns: np.ndarray
    multipliers: np.ndarray
    stability: str
    residual: float

    @property
    def trivial_multiplier_error(self) -> float:
        """|μ − 1| of the multiplier nearest 1 (the flow's own direction)."""
        return float(np.abs(self.multipliers - 1.0).min())


def section_returns(times: np.ndarray, states: np.ndarray) -> list[tuple[float, np.ndarray]]:
    """The upward crossings of x_c = its mean over the samples: (time, state) each, by
    linear interpolation between samples."""
    x = states[:, 0]
    level = float(x.mean())
    out = []
    for k in np.flatnonzero((x[:-1] < level) & (x[1:] >= level)):
        share = (level - x[k]) / (x[k + 1] - x[k])
        time = times[k] + share * (times[k + 1] - times[k])
        out.append((float(time), states[k] + share * (states[k + 1] - states[k])))
    return out


def _flow(case: Case, y0: np.ndarray, period: float) -> np.ndarray:
    from ._simulate import simulate  # the flow map: one compiled run

    run = simulate(
        case,
        period,
        initial=y0,
        t_eval=np.array([0.0, period]),
        profile=SpeedProfile.constant(case.operation.speed),
        options=_SHOOTING,
    )
    if not run.status.success or len(run.states) < 2:
        raise FloatingPointError(f"the flow failed: {run.message}")
    return run.states[-1]


def shoot_orbit(
    case: Case, y_guess: np.ndarray, period_guess: float, tolerance: float = 1e-10
) -> PeriodicOrbit | None:
    """The periodic orbit through the section near (y_guess, period_guess), or None if
    shooting does not converge in 12 Newton steps."""
    size = case.layout.size
    scales = scales_of(case)
    omega = case.operation.speed
    scale = np.concatenate([scales.variable, scales.variable * omega])
    free = np.arange(1, 2 * size)  # x_c stays on the section
    y, period = np.array(y_guess, dtype=float), float(period_guess)
    balls = slice(5, size)

    def residual(y: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
        end = _flow(case, y, period)
        turns = np.round((end[balls] - y[balls]) / (2 * math.pi))
        gap = end - y
        gap[balls] -= 2 * math.pi * turns
        return gap / scale, turns

    value, turns = residual(y, period)
    for _ in range(12):
        jac = np.empty((2 * size, len(free) + 1))
        h = 1e-6
        for c, i in enumerate(free):
            step = np.zeros(2 * size)
            step[i] = h * scale[i]
            plus, _ = residual(y + step, period)
            minus, _ = residual(y - step, period)
            jac[:, c] = (plus - minus) / (2 * h)
        dt = h * period
        jac[:, -1] = (residual(y, period + dt)[0] - residual(y, period - dt)[0]) / (2 * dt)
        norm = float(np.abs(value).max())
        if norm < tolerance:
            break
        delta = np.linalg.lstsq(jac, -value, rcond=None)[0]
        y = y.copy()
        y[free] += delta[:-1] * scale[free]
        period += delta[-1]
        if not (period > 0 and math.isfinite(period)):
            return None
        value, turns = residual(y, period)
    else:
        return None
    monodromy = np.empty((2 * size, 2 * size))
    for j in range(2 * size):  # ∂φ_T/∂y₀ in the scaled state, differenced with step h
        step = np.zeros(2 * size)
        step[j] = _MONODROMY_STEP * scale[j]
        change = residual(y + step, period)[0] - residual(y - step, period)[0]
        monodromy[:, j] = change / (2 * _MONODROMY_STEP)
    monodromy += np.eye(2 * size)  # residual = (φ_T(y) − y)/s: add back the identity
    multipliers = np.linalg.eigvals(monodromy)
    multipliers = multipliers[np.argsort(-np.abs(multipliers))]
    others = np.delete(multipliers, np.argmin(np.abs(multipliers - 1.0)))
    stable = bool(np.all(np.abs(others) < 1 - 1e-6))
    label = (
        "stable" if stable else ("unstable" if np.any(np.abs(others) > 1 + 1e-6) else "marginal")
    )
    return PeriodicOrbit(y, period, turns, multipliers, label, float(np.abs(value).max()))
