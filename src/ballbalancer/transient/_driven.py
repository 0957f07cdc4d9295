r"""The flow of a motor-driven run as an autonomous system: z = (q, q̇, ω).

With a motor the spin is free: ω is a state, and the spin angle φ enters the rotating-frame
equations of a time-invariant layout only through ω = φ̇ (isotropic supports, no transverse
gravity).  So z = (q, q̇, ω) follows an autonomous flow, whose periodic orbits are the
run's limit cycles: the balls lag or circulate and the speed oscillates with them (the
Sommerfeld effect with a balancer; Rodrigues et al., Nonlinear Dyn. 2011).

This module gives that flow over any time (:func:`driven_flow`), the state a driven run
reached (:func:`driven_state`), the scales of z, an orbit refined by Newton with its
Floquet multipliers, both from central differences of the flow (:func:`driven_orbit`: the
compiled variational equations do not cover the motor), and an orbit's measures.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from ..case import Case
from ._orbit_measures import OrbitMeasures, orbit_measures
from ._setup import named_state, state_scales
from ._trajectory import IntegratorOptions, Trajectory

__all__ = [
    "DRIVEN_CIRCLE",
    "driven_flow",
    "driven_label",
    "DrivenOrbit",
    "driven_measures",
    "driven_orbit",
    "driven_scales",
    "driven_state",
]

#: The flow's tolerance for the multipliers, and the central difference step (in units of
#: each component's scale): the multipliers are then good to ~1e-5.
_RTOL = 1e-11
_STEP = 1e-5
#: A multiplier of a driven orbit this close to the unit circle is ``marginal``: the
#: differences resolve no finer.
DRIVEN_CIRCLE = 1e-3


def driven_state(run: Trajectory, k: int = -1) -> np.ndarray:
    """z = (q, q̇, ω) of sample ``k`` of a motor-driven run."""
    return np.concatenate([run.states[k], [run.omega[k]]])


def driven_scales(case: Case, speed: float) -> np.ndarray:
    """The scales of z: the state's at ``speed``, and ``speed`` (at least 1 rad/s) for ω."""
    return np.concatenate([state_scales(case, speed), [max(abs(speed), 1.0)]])


def _initial(case: Case, z: np.ndarray) -> dict[str, float | list[float]]:
    values = named_state(case.layout.size, z[:-1])
    values["omega"] = float(z[-1])
    return values


def driven_flow(
    case: Case, options: IntegratorOptions
) -> Callable[[np.ndarray, float, int], Trajectory]:
    """``flow(z, duration, samples)``: the motor-driven run of ``duration`` s from z."""
    from ._simulate import simulate

    settled = replace(options, stop_on_settle=False)

    def flow(z: np.ndarray, duration: float, samples: int) -> Trajectory:
        return simulate(
            case,
            duration,
            initial=_initial(case, z),
            samples=samples,
            options=settled,
            outcome=False,
        )

    return flow


class DrivenOrbit(NamedTuple):
    """A driven orbit: one state z on it, its period, its Floquet multipliers (largest
    modulus first), their ``stability`` (:func:`driven_label`) and how closely one period
    returns to z (scaled)."""

    state: np.ndarray
    period: float
    multipliers: np.ndarray
    stability: str
    closure: float


def driven_orbit(
    case: Case, z: np.ndarray, period: float, options: IntegratorOptions
) -> DrivenOrbit:
    """The driven orbit near (z, ``period``): Newton on z(T) − z = 0 (balls modulo whole
    turns) with x_c fixed, its matrix [∂z(T)/∂z(0) − I, dz/dt at z(T)] by central
    differences of the flow at rtol 1e-11 and kept for up to 6 steps, then the monodromy
    matrix again at the orbit for its multipliers.  Raises FloatingPointError if a run
    fails."""
    flow = _checked(driven_flow(case, replace(options, rtol=_RTOL)))
    scale = driven_scales(case, float(z[-1]))
    z, period = np.array(z, dtype=float), float(period)
    monodromy = _monodromy(case, flow, z, period, scale)
    rate = (flow(z, period * (1 + _STEP)) - flow(z, period * (1 - _STEP))) / (2 * _STEP * period)
    matrix = np.column_stack([(monodromy - np.eye(len(z)))[:, 1:], rate]) / scale[:, None]
    for _ in range(6):
        gap = _wrapped(case, flow(z, period) - z) / scale
        if np.abs(gap).max() < 1e-9:
            break
        step = np.linalg.lstsq(matrix, -gap, rcond=None)[0]
        z[1:] += step[:-1]
        period += float(step[-1])
    monodromy = _monodromy(case, flow, z, period, scale)
    multipliers = np.linalg.eigvals(monodromy)
    closure = float(np.abs(_wrapped(case, flow(z, period) - z) / scale).max())
    multipliers = multipliers[np.argsort(-np.abs(multipliers))]
    return DrivenOrbit(z, period, multipliers, driven_label(multipliers), closure)


def _checked(flow: Callable[[np.ndarray, float, int], Trajectory]) -> Callable[..., np.ndarray]:
    def end(z: np.ndarray, duration: float) -> np.ndarray:
        run = flow(z, duration, 2)
        if not run.status.success:
            raise FloatingPointError(f"the driven flow failed: {run.message}")
        return driven_state(run)

    return end


def _wrapped(case: Case, change: np.ndarray) -> np.ndarray:
    """``change`` of z with each ball's angle taken modulo whole turns."""
    size = case.layout.size
    change[5:size] -= 2 * math.pi * np.round(change[5:size] / (2 * math.pi))
    return change


def _monodromy(
    case: Case, end: Callable[..., np.ndarray], z: np.ndarray, period: float, scale: np.ndarray
) -> np.ndarray:
    """∂z(T)/∂z(0) by central differences, steps of 1e-5 of each scale."""
    monodromy = np.empty((len(z), len(z)))
    for j in range(len(z)):
        step = np.zeros(len(z))
        step[j] = _STEP * scale[j]
        change = _wrapped(case, end(z + step, period) - end(z - step, period))
        monodromy[:, j] = change / (2 * step[j])
    return monodromy


def driven_label(multipliers: np.ndarray) -> str:
    """``stable``, ``unstable`` or ``marginal``, the multiplier nearest 1 (the flow's own
    direction) left out, with the band :data:`DRIVEN_CIRCLE`."""
    others = np.delete(multipliers, np.argmin(np.abs(multipliers - 1.0)))
    if np.all(np.abs(others) < 1 - DRIVEN_CIRCLE):
        return "stable"
    return "unstable" if np.any(np.abs(others) > 1 + DRIVEN_CIRCLE) else "marginal"


def driven_measures(
    case: Case, z: np.ndarray, period: float, options: IntegratorOptions, samples: int = 401
) -> tuple[OrbitMeasures, tuple[float, float]]:
    """The measures of the driven orbit through z over one period (as
    :func:`~._orbit_measures.measure_orbit`'s), and the least and largest speed on it."""
    lap = driven_flow(case, options)(z, period, samples)
    size = case.layout.size
    turns = np.round((lap.states[-1, 5:size] - lap.states[0, 5:size]) / (2 * math.pi))
    measures = orbit_measures(np.asarray(lap.times), np.asarray(lap.states), period, turns)
    return measures, (float(lap.omega.min()), float(lap.omega.max()))
